"""The plan of a sweep: its samples (name, overrides, document, fingerprint), each validated
and built before anything runs, and the finished samples of an earlier call."""

from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from vicontrol.config.engine import show, validate
from vicontrol.config.loader import load_document
from vicontrol.config.scenario import SCENARIO, SCENARIO_PATH_KEYS, Scenario
from vicontrol.exceptions import ConfigError
from vicontrol.io import RunFolderError, read_json
from vicontrol.naming import slug
from vicontrol.runner import OutputFolderError  # the sweep runs runs: the layer above
from vicontrol.simulation.digests import check_digests
from vicontrol.sweep.params import apply_overrides, draw_monte_carlo, parse_grid

__all__ = ["DONE", "OVERRIDES", "PLAN", "Sample", "SweepFolderError", "SweepPlan", "check_sample",
           "finished", "make_plan", "plan_difference", "sample_slug"]

#: Written last into a sample folder: the sample finished (its fingerprint and status).
DONE = "done.json"
#: The sample's index, name and overrides, in its folder.
OVERRIDES = "overrides.json"
#: The plan of the whole sweep, in the sweep folder.
PLAN = "sweep.json"


def sample_slug(text: str) -> str:
    """A sweep's file name part: like a run's, ``=`` kept, at most 60 characters."""
    return slug(text, limit=60, default="sample", keep="._=-")


@dataclass
class Sample:
    """One sample: ``index``, folder ``name``, ``overrides`` (dotted key -> value), its
    scenario document ``doc`` and, once checked, the ``fingerprint`` of its validated
    document."""

    index: int
    name: str
    overrides: dict
    doc: dict
    fingerprint: str = ""


@dataclass
class SweepPlan:
    """What :func:`make_plan` found.

    Attributes:
        source: The scenario file.
        files: Every file its document was read from.
        title: The scenario's name (or file stem).
        kind: ``"grid"`` or ``"monte_carlo"``.
        params: The swept key paths.
        spec: ``{"grid": axes}`` or ``{"monte_carlo": distributions, "n": n, "seed": seed}``.
        samples: The samples, in index order.
    """

    source: str
    files: list[str]
    title: str
    kind: str
    params: list[str]
    spec: dict
    samples: list[Sample]


def _fingerprint(cfg: dict) -> str:
    text = json.dumps(cfg, sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _leaf_names(keys: Sequence[str]) -> dict[str, str]:
    leaves = [k.rsplit(".", 1)[-1] for k in keys]
    return {k: (leaf if leaves.count(leaf) == 1 else k) for k, leaf in zip(keys, leaves,
                                                                            strict=True)}


def make_plan(scenario_path, grid, monte_carlo: int | None, seed: int) -> SweepPlan:
    """The samples of a grid (``grid``) or Monte Carlo (``monte_carlo`` samples) sweep of a
    scenario file; each sample's document is merged here, validated by :func:`check_sample`.

    Raises:
        ConfigError: Both or neither of a grid and a sample count; a bad grid or
            distribution.
    """
    source = str(scenario_path)
    doc, files = load_document(source, path_keys=SCENARIO_PATH_KEYS, schema=SCENARIO)
    base_cfg = validate(doc, SCENARIO, source=source)  # also checks the sweep section
    base_name = base_cfg.get("name") or Path(source).stem
    axes = parse_grid(grid)
    if axes and monte_carlo is not None:
        raise ConfigError("give a grid or a Monte Carlo sample count, not both", "sweep")
    if axes:
        kind, params = "grid", list(axes)
        names = _leaf_names(params)
        spec = {"grid": axes}
        combos = [dict(zip(params, vals, strict=True))
                  for vals in itertools.product(*axes.values())]
        labels = ["_".join(f"{names[k]}={v if isinstance(v, str) else show(v, 30)}"
                           for k, v in o.items()) for o in combos]
    elif monte_carlo is not None:
        dists = (base_cfg.get("sweep") or {}).get("monte_carlo") or {}
        combos = draw_monte_carlo(dists, monte_carlo, seed, source)
        kind, params = "monte_carlo", list(dists)
        spec = {"monte_carlo": dists, "n": monte_carlo, "seed": seed}
        labels = ["mc"] * len(combos)
    else:
        raise ConfigError("nothing to sweep: give a grid (--grid KEY=V1,V2,...) or a Monte Carlo "
                          "sample count (--monte-carlo N)", "sweep")
    base = {k: v for k, v in doc.items() if k != "sweep"}
    width = max(4, len(str(len(combos) - 1)))
    samples = []
    for i, (ov, label) in enumerate(zip(combos, labels, strict=True)):
        name = f"{i:0{width}d}-{sample_slug(label)}"
        sdoc = apply_overrides(base, ov, schema=SCENARIO)
        sdoc["name"] = f"{base_name} [{name}]"
        samples.append(Sample(i, name, ov, sdoc))
    return SweepPlan(source, files, base_name, kind, params, spec, samples)


def _context(exc: ConfigError, sample: Sample) -> ConfigError:
    ov = ", ".join(f"{k}={show(v)}" for k, v in sample.overrides.items())
    return ConfigError(f"{exc.detail} (sweep sample {sample.name}: {ov})", exc.key_path,
                       exc.source)


def check_sample(sample: Sample, source: str, files: list[str], build: bool) -> None:
    """Validate (and, with ``build``, build) one sample; set its fingerprint.

    Raises:
        ConfigError: The sample does not validate or build, or its record would not fit in
            memory (:func:`~vicontrol.runner.check_record_memory`); the message names the
            sample.
    """
    from vicontrol.runner import check_record_memory

    try:
        cfg = validate(sample.doc, SCENARIO, source=source)
        if build:
            sc = Scenario(cfg, source=source, files=list(files))
            check_record_memory(sc, sc.build())
    except ConfigError as exc:
        raise _context(exc, sample) from None
    sample.fingerprint = _fingerprint(cfg)


def finished(folder: Path) -> dict | None:
    """The done marker of a finished sample folder, or None: also None when the folder's files
    do not match the content digests its run.json records (a resume runs such a sample
    again)."""
    if not (folder / "metrics.json").is_file():
        return None
    done = read_json(folder / DONE)
    if not isinstance(done, dict):
        return None
    run = read_json(folder / "run.json")
    digests = run.get("files") if isinstance(run, dict) else None
    try:  # the done marker itself is checked by its fingerprint, not its digest
        check_digests(folder, None if digests is None else
                      {k: v for k, v in digests.items() if k != DONE})
    except RunFolderError:
        return None
    return done


class SweepFolderError(OutputFolderError):
    """A sweep folder that holds another sweep: resuming into it would mix two plans.

    Attributes:
        why: What differs, briefly (``"its grid is ..., not ..."``).
    """

    def __init__(self, folder: Path, why: str, choose: str = "choose another folder",
                 force: str = "pass overwrite=True"):
        self.why = why
        super().__init__("sweep folder", Path(folder), True, choose, force,
                         problem=f"holds a different sweep ({why})")

    def reworded(self, choose: str, force: str) -> SweepFolderError:
        """The same error with other remedies (``"choose another --out"``, ``"pass
        --overwrite"``)."""
        return SweepFolderError(self.folder, self.why, choose, force)


_KINDS = {"grid": "grid", "monte_carlo": "Monte Carlo"}


def _grid_text(axes) -> str:
    if not isinstance(axes, dict):
        return "none"
    text = "; ".join(f"{k}={','.join(show(v, 30) for v in vals)}" if isinstance(vals, list)
                    else f"{k}={show(vals, 30)}" for k, vals in axes.items())
    return text if len(text) <= 100 else text[:96] + " ..."


def _sample_key(s) -> tuple | None:
    if not isinstance(s, dict):
        return None
    return s.get("index"), s.get("name"), s.get("overrides"), s.get("fingerprint")


def plan_difference(old, new: dict, samples_dir: Path) -> str | None:
    """Why a sweep folder whose :data:`PLAN` holds ``old`` (its JSON, None when unreadable)
    and whose sample folders are in ``samples_dir`` is not one of the plan ``new`` (a
    :data:`PLAN` document, JSON values), briefly; None when it is.

    It is when every sample ``old`` lists is the sample of ``new`` with its index (same name,
    overrides and fingerprint, so the same scenario documents) and every sample folder is one
    of ``new``'s: the same plan resumes, and one that only adds samples at the end (a larger
    Monte Carlo count, more values of the first grid key) extends it. The scenario file's path
    is not compared: a moved file with the same documents gives the same fingerprints.
    """
    if not isinstance(old, dict) or not isinstance(old.get("samples"), list):
        return f"its {PLAN} cannot be read"
    new_samples = new["samples"]
    keys = [_sample_key(s) for s in new_samples]
    changed = [s for s in old["samples"] if not (
        isinstance(s, dict) and isinstance(s.get("index"), int)
        and 0 <= s["index"] < len(keys) and _sample_key(s) == keys[s["index"]])]
    if changed:
        return _describe(old, new, changed[0])
    names = {s["name"] for s in new_samples}
    try:
        strays = sorted(p.name for p in samples_dir.iterdir()
                        if not p.name.startswith(".") and p.name not in names)
    except OSError:  # no samples folder yet
        strays = []
    if strays:
        return f"samples/{strays[0]} is not one of this sweep's samples"
    return None


def _describe(old: dict, new: dict, first) -> str:
    """What differs between the plans ``old`` and ``new``; ``first`` is the first sample of
    ``old`` that ``new`` does not have."""
    kind = new["kind"]
    if old.get("kind") != kind:
        return (f"it holds a {_KINDS.get(old.get('kind'), repr(old.get('kind')))} sweep, "
                f"not a {_KINDS[kind]} one")
    if kind == "grid":
        a, b = old.get("grid"), new["grid"]
        if not isinstance(a, dict) or list(a.items()) != list(b.items()):
            return f"its grid is {_grid_text(a)}, not {_grid_text(b)}"
    else:
        a, b = old.get("monte_carlo"), new["monte_carlo"]
        if a != b:
            a = a if isinstance(a, dict) else {}
            keys = [k for k in dict.fromkeys([*a, *b]) if a.get(k) != b.get(k)]
            return (f"its Monte Carlo distributions differ: {', '.join(keys)}"[:120]
                    if keys else "its Monte Carlo distributions differ")
        if old.get("seed") != new["seed"]:
            return f"its seed is {show(old.get('seed'))}, not {new['seed']}"
        if len(old["samples"]) > len(new["samples"]):
            return f"it has {len(old['samples'])} samples, not {len(new['samples'])}"
    if not isinstance(first, dict) or not isinstance(first.get("index"), int) \
            or not 0 <= first["index"] < len(new["samples"]):
        return f"it has {len(old['samples'])} samples, not {len(new['samples'])}"
    ours = new["samples"][first["index"]]
    if first.get("name") != ours["name"] or first.get("overrides") != ours["overrides"]:
        return f"its sample {first['index']} is {first.get('name')}, not {ours['name']}"
    if old.get("scenario") != new["scenario"]:
        return f"it is a sweep of {old.get('scenario')}"
    return f"the scenario files changed since it ran: sample {ours['name']} differs"
