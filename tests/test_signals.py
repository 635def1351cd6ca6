"""The names of the recorded signals: one table, its page, old names and old run folders."""

import json
import re

import numpy as np
import pytest

import vicontrol as vc
from vicontrol.controllers import FBAVIC
from vicontrol.environment import Duffing, Environment, Surface
from vicontrol.generators import PBAVITG
from vicontrol.simulation import SimulationResult, SimulationSettings, Simulator
from vicontrol.simulation.result import (
    RENAMED,
    SIGNAL_PREFIXES,
    SIGNALS,
    json_clean,
    signals_markdown,
)
from vicontrol.simulation.run_metrics import compute_metrics
from vicontrol.trajectory import paper_sinusoid

from .helpers import ROOT


@pytest.fixture(scope="module")
def short_run():
    """0.6 s of the paper's Example 2 (FBAVIC, PBAVITG): free space, then contact."""
    plant, nominal = vc.paper_robot(), vc.paper_robot(nominal=True)
    env = Environment(Surface([1, 0, 0], [-1, 0, 0]), Duffing.from_paper(2.0))
    gen = PBAVITG([1, 0], 1.0, 1e-3, Duffing.from_paper(2.0))
    r = Simulator(plant, nominal, FBAVIC(nominal), paper_sinusoid(), gen, env, 50.0,
                  settings=SimulationSettings(duration=0.6)).run()
    assert r.ok, r.stop_message
    return r


def test_docs_signals_page_is_up_to_date():
    text = (ROOT / "docs" / "signals.md").read_text(encoding="utf-8")
    assert text == signals_markdown(), "regenerate: vicontrol signals-docs -o docs/signals.md"
    assert "docs/signals.md" in (ROOT / "README.md").read_text(encoding="utf-8")


def test_every_signal_has_a_row_with_shape_and_unit():
    text = signals_markdown()
    for name, sig in SIGNALS.items():
        assert re.search(rf"^\| `{name}` \| \(N[^|]*\) \| {re.escape(sig.unit)} \| \w", text,
                         re.M), name
    for prefix in SIGNAL_PREFIXES:
        assert f"| `{prefix}<key>` |" in text
    for old, new in RENAMED.items():
        assert f"| `{old}` | `{new}` |" in text


def test_a_run_records_the_table_and_the_prefixed_values(short_run):
    names = list(short_run.signals)
    assert names[:len(SIGNALS)] == list(SIGNALS)
    assert all(n.startswith(tuple(SIGNAL_PREFIXES)) for n in names[len(SIGNALS):])
    assert not set(RENAMED) & set(names)
    for name, sig in SIGNALS.items():
        assert (short_run[name].dtype == bool) == (sig.dtype is bool), name


@pytest.mark.parametrize("old", sorted(RENAMED))
def test_an_old_name_says_its_new_name(short_run, old):
    with pytest.raises(KeyError, match=f"'{old}' was renamed '{RENAMED[old]}'"):
        short_run[old]


def test_an_unknown_name_lists_the_signals_with_units(short_run):
    with pytest.raises(KeyError) as err:
        short_run["force"]
    msg = str(err.value)
    assert "no signal 'force'" in msg
    for text in ("t [s]", "force_normal [N]", "tau_applied [N m]", "in_contact [-]",
                 "ctrl_theta_norm"):
        assert text in msg, text


def test_an_old_run_folder_loads_under_the_new_names(short_run, tmp_path):
    short_run.save(tmp_path / "run")
    new_to_old = {new: old for old, new in RENAMED.items()}
    np.savez(tmp_path / "run" / "signals.npz",
             **{new_to_old.get(k, k): v for k, v in short_run.signals.items()})
    with np.load(tmp_path / "run" / "signals.npz") as z:
        assert "f" in z.files and "force_normal" not in z.files
    run_json = tmp_path / "run" / "run.json"  # a folder of then had no content digests either
    run = json.loads(run_json.read_text())
    del run["files"]
    run_json.write_text(json.dumps(run))
    back = SimulationResult.load(tmp_path / "run")
    assert list(back.signals) == list(short_run.signals)
    for k, v in short_run.signals.items():
        np.testing.assert_array_equal(back[k], v)
    assert json.dumps(json_clean(back.metrics)) == json.dumps(json_clean(short_run.metrics))


def test_summary_metrics_come_from_the_signals_the_law_declares(short_run):
    assert short_run.meta["summary_signals"] == {"theta_norm": "ctrl_theta_norm"}
    th = short_run["ctrl_theta_norm"]
    assert short_run.metrics["theta_norm_max"] == float(np.nanmax(th))
    assert short_run.metrics["theta_norm_final"] == float(th[-1])
    # compute_metrics knows no controller: without the meta entry, no summary
    bare = SimulationResult(signals=short_run.signals,
                            meta={**short_run.meta, "summary_signals": {}})
    assert not {"theta_norm_max", "theta_norm_final"} & set(compute_metrics(bare))
    # and it summarises whatever signal the meta names
    other = SimulationResult(signals=short_run.signals,
                             meta={**short_run.meta, "summary_signals": {"depth": "depth"}})
    m = compute_metrics(other)
    assert m["depth_max"] == float(np.max(short_run["depth"]))
    assert m["depth_final"] == float(short_run["depth"][-1])
