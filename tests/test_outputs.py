"""Cheap outputs: the min/max envelope the figures draw, the vectorised signals.csv, and the
progress line's stages."""

import csv
import io
import re

import numpy as np
import pytest

from vicontrol.plots.envelope import envelope, line, pixel_columns
from vicontrol.progress import RunProgress
from vicontrol.simulation.result import CSV_BLOCK, SimulationResult


# ------------------------------------------------------------------ envelope
def _buckets(n: int, columns: int) -> list[slice]:
    k = -(-n // columns)
    return [slice(s, min(s + k, n)) for s in range(0, n, k)]


@pytest.mark.parametrize("n, columns", [(20001, 1140), (10007, 97), (999, 10)])
def test_envelope_keeps_min_and_max_of_every_bucket(n, columns):
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 20.0, n)
    y = rng.normal(size=n).cumsum()
    te, ye = envelope(t, y, columns)
    assert te.size == ye.size <= 2 * columns
    for b, sl in enumerate(_buckets(n, columns)):
        pair = ye[2 * b:2 * b + 2]
        assert min(pair) == y[sl].min() and max(pair) == y[sl].max()
        # each point at the time its value occurs
        for tv, yv in zip(te[2 * b:2 * b + 2], pair, strict=True):
            assert yv in y[sl][t[sl] == tv]


def test_envelope_keeps_a_one_sample_spike():
    t = np.arange(20001) * 1e-3
    y = np.zeros_like(t)
    y[12345], y[777] = 1e6, -3.0
    te, ye = envelope(t, y, 1140)
    assert ye.max() == 1e6 and te[np.argmax(ye)] == t[12345]
    assert ye.min() == -3.0 and te[np.argmin(ye)] == t[777]


def test_envelope_short_monotone_and_short_series_unchanged():
    t = np.arange(20001) * 1e-3
    y = np.sin(40 * t)
    te, ye = envelope(t, y, 1140)
    assert te.size <= 2280 and np.all(np.diff(te) >= 0)
    assert te[0] == t[0] and te[-1] == t[-1]
    ts, ys = envelope(t[:2000], y[:2000], 1140)  # at most two samples per column: kept
    np.testing.assert_array_equal(ts, t[:2000])
    np.testing.assert_array_equal(ys, y[:2000])


def test_envelope_nan_gaps_stay_gaps():
    t = np.arange(10000) * 1e-3
    y = np.where((t > 2.0) & (t < 6.0), np.cos(t), np.nan)  # values only in [2, 6] s
    te, ye = envelope(t, y, 100)
    finite = np.isfinite(ye)
    assert te[finite].min() > 2.0 and te[finite].max() < 6.0
    assert np.isnan(ye[0]) and np.isnan(ye[-1])
    assert np.nanmax(ye) == np.nanmax(y) and np.nanmin(ye) == np.nanmin(y)


def test_line_draws_the_envelope_at_the_figure_resolution():
    from vicontrol.plots.style import DPI, figure

    fig, (ax,) = figure(1)
    assert pixel_columns(ax) == int(np.ceil(9.5 * DPI))
    t = np.arange(20001) * 1e-3
    y = np.zeros_like(t)
    y[5000] = 7.0
    (ln,) = line(ax, t, y, label="y")
    assert len(ln.get_xdata()) <= 2 * pixel_columns(ax)
    assert max(ln.get_ydata()) == 7.0


# ------------------------------------------------------------------ signals.csv
def _record(n: int) -> SimulationResult:
    rng = np.random.default_rng(7)
    signals = {"t": np.arange(n) * 1e-3, "q": rng.normal(size=(n, 2)) * 1e3,
               "force_normal": rng.lognormal(size=n) * 1e-7,
               "X": rng.normal(size=(n, 1)), "saturated": rng.random((n, 2)) > 0.5,
               "gen_phi": np.where(rng.random(n) > 0.9, np.nan, rng.normal(size=n))}
    signals["gen_phi"][:3] = [np.inf, -np.inf, -0.0][:n]
    return SimulationResult(signals=signals)


def test_csv_round_trip_to_the_printed_precision():
    r = _record(2 * CSV_BLOCK + 17)  # more than one block
    rows = list(csv.reader(io.StringIO(r._csv_text())))
    assert rows[0] == ["t", "q[0]", "q[1]", "force_normal", "X", "saturated[0]",
                       "saturated[1]", "gen_phi"]
    back = np.array(rows[1:], float)
    assert back.shape == (2 * CSV_BLOCK + 17, 8)
    cols = np.column_stack([r["t"], r["q"], r["force_normal"], r["X"],
                            r["saturated"].astype(float), r["gen_phi"]])
    # byte for byte the text of the one-value-at-a-time writer (the block writer's reference)
    reference = "\n".join([",".join(rows[0])] + [",".join(f"{x:.9g}" for x in row)
                                                   for row in cols]) + "\n"
    assert r._csv_text() == reference
    expected = np.array([[float(f"{x:.9g}") for x in row] for row in cols])
    np.testing.assert_array_equal(back, expected)  # nan == nan here; inf, -0 kept
    assert rows[1][-1] == "inf" and rows[2][-1] == "-inf" and rows[3][-1] == "-0"
    assert set(np.unique(back[:, 5:7])) <= {0.0, 1.0}
    np.testing.assert_allclose(back[:, :5], cols[:, :5], rtol=1e-8)


def test_csv_of_an_empty_record_is_its_header():
    r = _record(0)
    assert r._csv_text() == "t,q[0],q[1],force_normal,X,saturated[0],saturated[1],gen_phi\n"


# ------------------------------------------------------------------ progress stages
def test_progress_names_each_stage_after_the_run():
    out = io.StringIO()
    bar = RunProgress("run", enabled=True, stream=out)
    bar(0.5)
    bar(1.0)
    for stage in ("csv", "figures", "replay", "report"):
        bar.stage(stage)
    bar.written()
    text = out.getvalue()
    for stage in ("csv", "figures", "replay", "report"):
        assert f"writing the run folder: {stage} (" in text
    assert text.index(": csv (") < text.index(": figures (") < text.index(": replay (")
    assert re.search(r"\rrun wrote the run folder in [0-9.]+ s \(csv [0-9.]+ s, figures "
                     r"[0-9.]+ s, replay [0-9.]+ s, report [0-9.]+ s\)\n$", text)
