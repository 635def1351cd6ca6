"""Parameter sweeps: a grid or a Monte Carlo draw over one scenario, on one machine or Dask.

:func:`run_sweep` (and ``vicontrol sweep``) runs many variants of one scenario file:

* a **grid**: for each dotted key path (``generator.alpha``) a list of values; the samples are
  the product of all lists, the first key varying slowest;
* a **Monte Carlo** draw of ``N`` samples from the distributions of the scenario's
  ``sweep.monte_carlo`` section (``{"environment.model.a1": {dist: uniform, low: 6, high: 10}}``).

Each sample is the scenario document (as :func:`~vicontrol.config.loader.load_document` reads
it) with its overrides merged in by :func:`~vicontrol.config.loader.deep_merge`, validated
against the scenario schema and built, for every sample, before anything runs: a bad key or
value is the usual :class:`~vicontrol.exceptions.ConfigError` naming the key.

The draws of sample ``i`` for key ``k`` come from ``numpy.random.default_rng([seed, i,
crc32(k)])``: they depend on the sweep seed, the sample index and the key only, never on the
order in which samples run, the engine or the number of samples, and adding a distribution does
not change the draws of the others.

Output layout (``OUT``)::

    sweep.json                 the plan: scenario, kind, grid or distributions, seed, samples
    samples/NNNN-<slug>/       one run folder per sample (see vicontrol.runner.write_run)
        overrides.json         the sample's index, name and overrides
        done.json              written last: the sample finished (its fingerprint, status)
    summary.csv, summary.md    main metrics per sample, then mean, std and worst case
    summary.json               the same, machine-readable
    figures/*.png              metric against parameter (grids), histograms (Monte Carlo)

A sample whose folder has ``metrics.json`` and ``done.json`` with the same fingerprint (a hash of
its validated document) is not run again, so an interrupted sweep resumes where it stopped when
rerun with the same ``--out``.

Engines: ``local`` (a :class:`concurrent.futures.ProcessPoolExecutor` with the ``spawn``
context, one process per core by default; ``workers=1`` runs in this process) and ``dask`` (a
``distributed`` cluster given by its scheduler address, or a ``LocalCluster`` started for the
sweep). Workers receive the sample's document (a plain dict) and build everything themselves.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import multiprocessing
import os
import re
import shutil
import sys
import time
import zlib
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from vicontrol.config.engine import show, validate
from vicontrol.config.loader import deep_merge, load_document
from vicontrol.config.scenario import DISTRIBUTION, SCENARIO, Scenario
from vicontrol.exceptions import ConfigError, VicontrolError
from vicontrol.runner import render_table
from vicontrol.simulation.result import json_clean, write_atomic

__all__ = [
    "MAIN_METRICS",
    "SampleRecord",
    "SweepResult",
    "draw_monte_carlo",
    "parse_grid",
    "run_sample",
    "run_sweep",
]

DONE = "done.json"
OVERRIDES = "overrides.json"
PLAN = "sweep.json"
ENGINES = ("local", "dask")
DASK_HINT = 'pip install "vicontrol[dask]"'

#: Main metrics of the summary: (key in metrics.json, label, worst case, scale for display).
#: ``worst`` is ``"max"`` (largest value) or ``"absmax"`` (largest magnitude, sign kept). The
#: RMS position error is one column per task axis (``position_rms_error_m.<axis>``).
MAIN_METRICS = (
    ("force_overshoot_pct", "overshoot [%]", "max", 1.0),
    ("force_settling_time_s", "settling 2% [s]", "max", 1.0),
    ("force_steady_state_error_n", "ss error [N]", "absmax", 1.0),
    ("force_rms_error_n", "RMS force error [N]", "max", 1.0),
    ("position_rms_error_m", "RMS e_{axis} [mm]", "max", 1e3),
    ("torque_peak_nm", "peak |tau| [N m]", "max", 1.0),
    ("saturated_fraction", "saturated [-]", "max", 1.0),
)

_KEY = re.compile(r"[A-Za-z_][\w-]*(\.[\w-]+)*")


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0)) or 1
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _slug(text: str, limit: int = 60) -> str:
    return re.sub(r"[^A-Za-z0-9.=_-]+", "_", text).strip("_")[:limit] or "sample"


# ------------------------------------------------------------------------------ parameters
def _check_key(key: object, where: str = "grid") -> str:
    if not isinstance(key, str) or not _KEY.fullmatch(key):
        raise ConfigError(f"bad key path {key!r}: expected a dotted scenario key such as "
                          "generator.alpha", where)
    return key


def _split_values(text: str) -> list[str]:
    """Split on commas outside brackets and quotes (``[1,0,0],[1.01,0,0]`` is two values)."""
    items, depth, quote, cur = [], 0, "", []
    for ch in text:
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            items.append("".join(cur))
            cur = []
            continue
        cur.append(ch)
    items.append("".join(cur))
    return [s.strip() for s in items]


def parse_grid(specs: str | Iterable[str] | dict | None) -> dict[str, list]:
    """Grid axes from ``KEY=V1,V2,...`` strings (or a mapping key -> list of values).

    Values are read as YAML scalars (``0.02`` is a number, ``[1, 0, 0]`` a list, ``pbavitg`` a
    string). A key given twice is an error.

    Raises:
        ConfigError: A spec without ``=``, an empty value, a bad key or a repeated key.
    """
    if specs is None:
        return {}
    if isinstance(specs, dict):
        out = {}
        for k, vals in specs.items():
            _check_key(k)
            vals = list(vals) if isinstance(vals, (list, tuple)) else [vals]
            if not vals:
                raise ConfigError("no values", f"grid {k}")
            out[k] = vals
        return out
    if isinstance(specs, str):
        specs = [specs]
    out: dict[str, list] = {}
    for spec in specs:
        key, eq, text = str(spec).partition("=")
        key = key.strip()
        if not eq:
            raise ConfigError(f"got {spec!r}: expected KEY=V1,V2,... (for example "
                              "generator.alpha=0.0005,0.0009)", "grid")
        _check_key(key)
        if key in out:
            raise ConfigError(f"key {key!r} given twice; give all its values in one --grid",
                              "grid")
        vals = []
        for item in _split_values(text):
            if not item:
                raise ConfigError(f"empty value in {spec!r}", key)
            try:
                vals.append(yaml.safe_load(item))
            except yaml.YAMLError as e:
                raise ConfigError(f"value {item!r} is not valid YAML: {e}", key) from None
        out[key] = vals
    return out


def _rng(seed: int, index: int, key: str) -> np.random.Generator:
    return np.random.default_rng([seed, index, zlib.crc32(key.encode("utf-8"))])


def _plain(x):
    """numpy value -> float / int / list (JSON- and YAML-friendly)."""
    a = np.asarray(x)
    return a.item() if a.ndim == 0 else a.tolist()


def _draw(key: str, dist: dict, rng: np.random.Generator, source: str | None):
    path = f"sweep.monte_carlo.{key}"
    kind = dist["dist"]
    if kind == "choice":
        vals = dist["values"]
        return json.loads(json.dumps(vals[int(rng.integers(len(vals)))]))
    if kind == "integers":
        if dist["high"] <= dist["low"]:
            raise ConfigError(f"high = {dist['high']} must be > low = {dist['low']} (the draw "
                              "is low <= x < high)", f"{path}.high", source)
        return int(rng.integers(dist["low"], dist["high"]))
    a_name, b_name = {"uniform": ("low", "high"), "normal": ("mean", "std"),
                      "lognormal": ("mean", "sigma")}[kind]
    a, b = np.asarray(dist[a_name], float), np.asarray(dist[b_name], float)
    try:
        shape = np.broadcast_shapes(a.shape, b.shape)
    except ValueError:
        raise ConfigError(f"{a_name} has {a.size} values and {b_name} {b.size}: give one "
                          "number or the same number of values", path, source) from None
    if kind == "uniform":
        if np.any(b < a):
            raise ConfigError(f"high {show(dist['high'])} is below low {show(dist['low'])}",
                              f"{path}.high", source)
        x = rng.uniform(a, b, size=shape)
    elif kind == "normal":
        x = rng.normal(a, b, size=shape)
    else:
        x = rng.lognormal(a, b, size=shape)
    return _plain(x)


def draw_monte_carlo(distributions: dict, n: int, seed: int = 0,
                     source: str | None = None) -> list[dict]:
    """The overrides of ``n`` Monte Carlo samples (one dict key path -> value per sample).

    ``distributions`` maps dotted key paths to distribution sections (validated here against the
    schema of ``sweep.monte_carlo``). Sample ``i`` is the same whatever ``n`` is.
    """
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ConfigError(f"got {n!r}: expected a whole number of samples >= 1", "monte_carlo")
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ConfigError(f"got {seed!r}: expected a whole number >= 0", "seed")
    if not distributions:
        raise ConfigError("no distributions: add a sweep: {monte_carlo: {KEY: {dist: ...}}} "
                          "section to the scenario (see docs/sweeps.md)", "sweep.monte_carlo",
                          source)
    dists = {}
    for key, d in distributions.items():
        _check_key(key, "sweep.monte_carlo")
        dists[key] = DISTRIBUTION.validate(d, f"sweep.monte_carlo.{key}", source)
    return [{k: _draw(k, d, _rng(seed, i, k), source) for k, d in dists.items()}
            for i in range(n)]


def _nest(key: str, value) -> dict:
    out = value
    for part in reversed(key.split(".")):
        out = {part: out}
    return out


def apply_overrides(doc: dict, overrides: dict) -> dict:
    """``doc`` with each dotted key of ``overrides`` set (deep-merged, ``doc`` is not changed)."""
    for key, value in overrides.items():
        doc = deep_merge(doc, _nest(key, value))
    return doc


# ---------------------------------------------------------------------------------- plan
@dataclass
class _Sample:
    index: int
    name: str
    overrides: dict
    doc: dict
    fingerprint: str = ""


def _fingerprint(cfg: dict) -> str:
    text = json.dumps(cfg, sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _leaf_names(keys: Sequence[str]) -> dict[str, str]:
    leaves = [k.rsplit(".", 1)[-1] for k in keys]
    return {k: (leaf if leaves.count(leaf) == 1 else k) for k, leaf in zip(keys, leaves,
                                                                            strict=True)}


def _plan(scenario_path, grid, monte_carlo, seed):
    """(source, files, base name, kind, parameters, spec, samples); validates every sample."""
    source = str(scenario_path)
    doc, files = load_document(source, path_keys=("urdf",))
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
        name = f"{i:0{width}d}-{_slug(label)}"
        sdoc = apply_overrides(base, ov)
        sdoc["name"] = f"{base_name} [{name}]"
        samples.append(_Sample(i, name, ov, sdoc))
    return source, files, base_name, kind, params, spec, samples


def _context(exc: ConfigError, sample: _Sample) -> ConfigError:
    ov = ", ".join(f"{k}={show(v)}" for k, v in sample.overrides.items())
    return ConfigError(f"{exc.detail} (sweep sample {sample.name}: {ov})", exc.key_path,
                       exc.source)


def _check(sample: _Sample, source: str, files: list[str], build: bool) -> None:
    """Validate (and build) one sample; set its fingerprint."""
    try:
        cfg = validate(sample.doc, SCENARIO, source=source)
        if build:
            Scenario(cfg, source=source, files=list(files)).build()
    except ConfigError as exc:
        raise _context(exc, sample) from None
    sample.fingerprint = _fingerprint(cfg)


def _read_json(path: Path):
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _finished(folder: Path) -> dict | None:
    """The done marker of a finished sample folder, or None."""
    if not (folder / "metrics.json").is_file():
        return None
    done = _read_json(folder / DONE)
    return done if isinstance(done, dict) else None


# -------------------------------------------------------------------------------- worker
def run_sample(task: dict) -> dict:
    """Run one sample and write its folder (the function the engines call; picklable input).

    ``task`` holds ``index``, ``name``, ``overrides``, ``doc`` (the sample's scenario document),
    ``source``, ``files``, ``folder``, ``plots`` and ``fingerprint``. The folder is emptied, then
    ``overrides.json``, the run folder and, last, ``done.json`` are written (not after an
    interrupted run). Returns ``index``, ``name``, ``status``, ``message`` and ``wall_time_s``.
    """
    from vicontrol.runner import simulate, write_run

    folder = Path(task["folder"])
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    write_atomic(folder / OVERRIDES, json.dumps(
        {"index": task["index"], "name": task["name"], "overrides": task["overrides"]},
        indent=2) + "\n")
    out = {"index": task["index"], "name": task["name"], "status": "error", "message": "",
           "wall_time_s": 0.0}
    t0 = time.perf_counter()
    try:
        cfg = validate(task["doc"], SCENARIO, source=task["source"])
        sc = Scenario(cfg, source=task["source"], files=list(task["files"]))
        result = simulate(sc)
    except VicontrolError as exc:
        out["message"] = str(exc)
        return out
    wall = time.perf_counter() - t0
    result.meta["wall_time_s"] = wall
    result.meta["sweep_sample"] = {"index": task["index"], "name": task["name"],
                                   "overrides": task["overrides"]}
    write_run(result, sc, folder, plots=task["plots"], overwrite=True)
    out.update(status=result.status, message=result.stop_message, wall_time_s=wall)
    if result.status != "interrupted":
        write_atomic(folder / DONE, json.dumps(
            {"fingerprint": task["fingerprint"], "status": result.status,
             "wall_time_s": wall, "finished": time.strftime("%Y-%m-%dT%H:%M:%S")},
            indent=2) + "\n")
    return out


def _failed(task: dict, exc: BaseException) -> dict:
    return {"index": task["index"], "name": task["name"], "status": "error",
            "message": f"{type(exc).__name__}: {exc}", "wall_time_s": 0.0}


# ------------------------------------------------------------------------------- engines
def _run_local(tasks: list[dict], workers: int | None, on_done: Callable[[dict], None]) -> None:
    from concurrent.futures import ProcessPoolExecutor, as_completed

    n = min(workers or _cores(), len(tasks))
    if n <= 1:
        for t in tasks:
            try:
                rec = run_sample(t)
            except Exception as exc:  # noqa: BLE001 - one bad sample must not stop the sweep
                rec = _failed(t, exc)
            on_done(rec)
        return
    ex = ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"))
    try:
        futs = {ex.submit(run_sample, t): t for t in tasks}
        for fut in as_completed(futs):
            try:
                rec = fut.result()
            except Exception as exc:  # noqa: BLE001
                rec = _failed(futs[fut], exc)
            on_done(rec)
    except BaseException:
        ex.shutdown(wait=False, cancel_futures=True)
        raise
    ex.shutdown()


def _dask():
    try:
        import distributed
    except ImportError:
        raise VicontrolError("the dask engine needs dask.distributed, which is not installed: "
                             f"{DASK_HINT}") from None
    return distributed


def _run_dask(tasks: list[dict], scheduler, workers: int | None,
              on_done: Callable[[dict], None]) -> None:
    distributed = _dask()
    owned = []
    try:
        if scheduler is None:
            cluster = distributed.LocalCluster(
                n_workers=workers or _cores(), threads_per_worker=1,
                processes=True, dashboard_address=None)
            owned.append(cluster)
            client = distributed.Client(cluster)
        elif isinstance(scheduler, distributed.Client):
            client = scheduler
        else:
            try:
                client = distributed.Client(scheduler)
            except (OSError, TimeoutError, ValueError) as exc:
                raise VicontrolError(f"cannot connect to the Dask scheduler {scheduler}: "
                                     f"{exc}") from None
        if client is not scheduler:
            owned.append(client)
        futs = [client.submit(run_sample, t, pure=False) for t in tasks]
        by_key = {f.key: t for f, t in zip(futs, tasks, strict=True)}
        try:
            for fut in distributed.as_completed(futs):
                try:
                    rec = fut.result()
                except Exception as exc:  # noqa: BLE001
                    rec = _failed(by_key[fut.key], exc)
                on_done(rec)
        except BaseException:
            client.cancel(futs)
            raise
    finally:
        for o in reversed(owned):
            o.close()


# ------------------------------------------------------------------------------ progress
class _Progress:
    """One line on stderr: rewritten in place on a terminal, one line per sample otherwise."""

    def __init__(self, todo: int, total: int, enabled: bool, stream=None):
        self.todo, self.total, self.enabled = todo, total, enabled
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.done = self.failed = 0
        self.t0 = time.perf_counter()

    def write(self, text: str) -> None:
        if self.enabled:
            self.stream.write(text)
            self.stream.flush()

    def __call__(self, rec: dict) -> None:
        self.done += 1
        if rec["status"] != "completed":
            self.failed += 1
        el = time.perf_counter() - self.t0
        eta = el / self.done * (self.todo - self.done)
        n = int(20 * self.done / max(self.todo, 1))
        line = (f"sweep [{'#' * n}{'.' * (20 - n)}] {self.done}/{self.todo}"
                f"{f' ({self.failed} not completed)' if self.failed else ''} "
                f"{el:.1f} s, eta {eta:.0f} s: {rec['name']} {rec['status']}")
        if self.tty:
            self.write("\r" + line + "\033[K" + ("\n" if self.done == self.todo else ""))
        else:
            self.write(line + "\n")
        if rec["status"] != "completed" and rec.get("message"):
            self.write(("\n" if self.tty and self.done < self.todo else "")
                       + f"  {rec['name']}: {rec['message']}\n")


# -------------------------------------------------------------------------------- result
@dataclass
class SampleRecord:
    """One sample of a sweep.

    Attributes:
        index: Position in the sweep (grid order, or Monte Carlo draw number).
        name: Folder name under ``samples/`` (``NNNN-<slug>``).
        overrides: Dotted key path -> value set in this sample.
        folder: Its run folder.
        status: The run's status (``completed``, ``stopped``, ``error``, ``interrupted``), or
            ``"unfinished"`` (started, not finished) or ``"not run"`` after an interruption.
        metrics: Its ``metrics.json`` (``None`` when it has none).
        ran: True when this call ran it, False when a finished folder was reused.
        message: Stop or error message, or ``""``.
    """

    index: int
    name: str
    overrides: dict
    folder: Path
    status: str
    metrics: dict | None = None
    ran: bool = False
    message: str = ""


@dataclass
class SweepResult:
    """What :func:`run_sweep` returns.

    Attributes:
        out_dir: The sweep folder.
        kind: ``"grid"`` or ``"monte_carlo"``.
        parameters: The swept key paths.
        samples: One :class:`SampleRecord` per sample, in index order.
        summary: ``{"columns": [...], "stats": {column: {mean, std, worst, worst_sample,
            defined}}, "n_samples", "n_completed"}`` over the completed samples.
        files: The summary files and figures written.
    """

    out_dir: Path
    kind: str
    parameters: list[str]
    samples: list[SampleRecord]
    summary: dict
    files: list[Path] = field(default_factory=list)

    @property
    def metrics(self) -> list[dict | None]:
        """The metrics of each sample, in index order."""
        return [s.metrics for s in self.samples]

    @property
    def ran(self) -> list[int]:
        """Indices of the samples this call ran."""
        return [s.index for s in self.samples if s.ran]

    @property
    def skipped(self) -> list[int]:
        """Indices of the samples reused from a previous call."""
        return [s.index for s in self.samples
                if not s.ran and s.status not in ("not run", "unfinished")]

    @property
    def ok(self) -> bool:
        """True when every sample completed."""
        return all(s.status == "completed" for s in self.samples)

    def table(self, fmt: str = "markdown") -> str:
        """The statistics table (``markdown`` or ``csv``)."""
        return _stats_table(self.summary, fmt)


# ------------------------------------------------------------------------------- summary
def _columns(records: list[SampleRecord]) -> list[tuple[str, str, str, float]]:
    axes: list[str] = []
    for r in records:
        for a in (r.metrics or {}).get("position_rms_error_m") or {}:
            if a not in axes:
                axes.append(a)
    cols = []
    for key, label, worst, scale in MAIN_METRICS:
        if key == "position_rms_error_m":
            cols += [(f"{key}.{a}", label.format(axis=a), worst, scale) for a in axes]
        else:
            cols.append((key, label, worst, scale))
    return cols


def _value(metrics: dict | None, key: str) -> float:
    v = metrics or {}
    for part in key.split("."):
        v = v.get(part) if isinstance(v, dict) else None
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan


def _summarize(records: list[SampleRecord]) -> dict:
    cols = _columns(records)
    done = [r for r in records if r.status == "completed"]
    stats = {}
    for key, label, worst, scale in cols:
        vals = np.array([_value(r.metrics, key) for r in done], float)
        ok = np.isfinite(vals)
        v = vals[ok]
        names = [r.name for r, o in zip(done, ok, strict=True) if o]
        if v.size:
            i = int(np.argmax(np.abs(v) if worst == "absmax" else v))
            w, wname = float(v[i]), names[i]
        else:
            w, wname = math.nan, None
        stats[key] = {"label": label, "scale": scale, "worst_rule": worst,
                      "mean": float(v.mean()) if v.size else math.nan,
                      "std": float(v.std(ddof=1)) if v.size > 1 else math.nan,
                      "worst": w, "worst_sample": wname, "defined": int(v.size)}
    return {"columns": [c[0] for c in cols], "stats": stats, "n_samples": len(records),
            "n_completed": len(done)}


def _num(v: float, scale: float = 1.0, csv: bool = False) -> str:
    if v is None or not math.isfinite(v):
        return "nan"
    return repr(v * scale) if csv else f"{v * scale:.4g}"


def _sample_table(records, params, summary, fmt: str) -> str:
    stats = summary["stats"]
    cols = summary["columns"]
    csv = fmt == "csv"
    header = ["sample", *params, "status"] + [stats[c]["label"] for c in cols]
    rows = []
    for r in records:
        rows.append([r.name, *[show(r.overrides.get(p), 1000 if csv else 40) for p in params],
                     r.status] + [_num(_value(r.metrics, c), stats[c]["scale"], csv)
                                  for c in cols])
    for what in ("mean", "std", "worst"):
        rows.append([what, *[""] * len(params), f"n={summary['n_completed']}"]
                    + [_num(stats[c][what], stats[c]["scale"], csv) for c in cols])
    return render_table(header, rows, fmt)


def _stats_table(summary: dict, fmt: str = "markdown") -> str:
    header = ["metric", "mean", "std", "worst", "worst sample", "defined"]
    rows = []
    for c in summary["columns"]:
        s = summary["stats"][c]
        rows.append([s["label"], _num(s["mean"], s["scale"]), _num(s["std"], s["scale"]),
                     _num(s["worst"], s["scale"]), s["worst_sample"] or "",
                     f"{s['defined']}/{summary['n_completed']}"])
    return render_table(header, rows, fmt)


def _write_summary(out: Path, records, params, kind, summary, title) -> list[Path]:
    md = (f"# Sweep: {title}\n\n{kind.replace('_', ' ')} over {', '.join(params)}: "
          f"{summary['n_completed']} of {summary['n_samples']} samples completed. Statistics "
          "over the completed samples (worst: the largest value; for the steady-state error "
          "the largest magnitude; nan settling: never settled).\n\n"
          + _stats_table(summary) + "\n## Samples\n\n"
          + _sample_table(records, params, summary, "markdown"))
    write_atomic(out / "summary.md", md)
    write_atomic(out / "summary.csv", _sample_table(records, params, summary, "csv"))
    data = {"kind": kind, "parameters": params, **summary,
            "samples": [{"index": r.index, "name": r.name, "overrides": r.overrides,
                         "status": r.status, "message": r.message,
                         "metrics": {c: _value(r.metrics, c) for c in summary["columns"]}}
                        for r in records]}
    write_atomic(out / "summary.json", json.dumps(json_clean(data), indent=2) + "\n")
    return [out / "summary.md", out / "summary.csv", out / "summary.json"]


# --------------------------------------------------------------------------------- plots
_RC = {"font.size": 10, "axes.titlesize": 11, "axes.labelsize": 10, "legend.fontsize": 9,
       "xtick.labelsize": 9, "ytick.labelsize": 9, "lines.linewidth": 1.3}
_DPI = 120


def _fig(width=7.0, height=4.2):
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots()


def _save(fig, path: Path, written: list[Path]) -> None:
    try:
        fig.savefig(path, dpi=_DPI)
        written.append(path)
    finally:
        fig.clear()


def _numeric(values: list) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _axis(ax, which: str, values: list, label: str):
    """Positions of ``values`` on an axis: the numbers, or 0..n-1 with text ticks."""
    if _numeric(values):
        pos = [float(v) for v in values]
        if min(pos) > 0 and max(pos) / min(pos) > 50:
            (ax.set_xscale if which == "x" else ax.set_yscale)("log")
    else:
        pos = list(range(len(values)))
        (ax.set_xticks if which == "x" else ax.set_yticks)(
            pos, [show(v, 24) for v in values])
    (ax.set_xlabel if which == "x" else ax.set_ylabel)(label)
    return pos


def _plot_grid_1d(records, key, axes, summary, fdir, written):
    values = axes[key]
    for c in summary["columns"]:
        s = summary["stats"][c]
        y = [_value(r.metrics, c) * s["scale"] if r.status == "completed" else math.nan
             for r in records]
        if not np.isfinite(y).any():
            continue
        fig, ax = _fig()
        x = _axis(ax, "x", values, key)
        ax.plot(x, y, "o-", color="C0")
        ax.set_ylabel(s["label"])
        ax.set_title(f"{s['label']} against {key}")
        ax.grid(True, alpha=0.4)
        _save(fig, fdir / f"{_slug(c.replace('.', '_'))}.png", written)


def _plot_grid_2d(records, keys, axes, summary, fdir, written):
    ka, kb = keys
    na, nb = len(axes[ka]), len(axes[kb])
    for c in summary["columns"]:
        s = summary["stats"][c]
        z = np.array([_value(r.metrics, c) * s["scale"] if r.status == "completed" else math.nan
                      for r in records], float).reshape(na, nb)
        if not np.isfinite(z).any():
            continue
        fig, ax = _fig(width=7.5, height=max(3.5, 1.0 + 0.55 * na))
        import matplotlib

        cmap = matplotlib.colormaps["viridis"].copy()
        cmap.set_bad("0.8")
        im = ax.imshow(np.ma.masked_invalid(z), cmap=cmap, aspect="auto", origin="lower")
        ax.set_xticks(range(nb), [show(v, 16) for v in axes[kb]])
        ax.set_yticks(range(na), [show(v, 16) for v in axes[ka]])
        ax.set_xlabel(kb)
        ax.set_ylabel(ka)
        fin = z[np.isfinite(z)]
        mid = (fin.min() + fin.max()) / 2 if fin.size else 0.0
        for i in range(na):
            for j in range(nb):
                txt = "nan" if not np.isfinite(z[i, j]) else f"{z[i, j]:.4g}"
                ax.text(j, i, txt, ha="center", va="center", fontsize=8,
                        color="k" if np.isfinite(z[i, j]) and z[i, j] > mid else "w")
        fig.colorbar(im, ax=ax, label=s["label"])
        ax.set_title(s["label"])
        _save(fig, fdir / f"{_slug(c.replace('.', '_'))}.png", written)


def _plot_grid_nd(records, keys, axes, summary, fdir, written):
    """Grouped lines: the metric against the first key, one line per value of the others."""
    first, rest = keys[0], keys[1:]
    for c in summary["columns"]:
        s = summary["stats"][c]
        fig, ax = _fig(width=8.5)
        x = _axis(ax, "x", axes[first], first)
        any_line = False
        for j, combo in enumerate(itertools.product(*(axes[k] for k in rest))):
            want = dict(zip(rest, combo, strict=True))
            y = [_value(r.metrics, c) * s["scale"] if r.status == "completed" else math.nan
                 for r in records if all(r.overrides[k] == want[k] for k in rest)]
            if np.isfinite(y).any():
                any_line = True
            ax.plot(x, y, "o-", color=f"C{j % 10}",
                    label=", ".join(f"{k.rsplit('.', 1)[-1]}={show(v, 16)}"
                                    for k, v in want.items()))
        if not any_line:
            fig.clear()
            continue
        ax.set_ylabel(s["label"])
        ax.set_title(f"{s['label']} against {first}")
        ax.grid(True, alpha=0.4)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), framealpha=0.9)
        _save(fig, fdir / f"{_slug(c.replace('.', '_'))}.png", written)


def _plot_histograms(records, summary, fdir, written):
    from matplotlib.ticker import MaxNLocator

    for c in summary["columns"]:
        s = summary["stats"][c]
        v = np.array([_value(r.metrics, c) * s["scale"] for r in records
                      if r.status == "completed"], float)
        v = v[np.isfinite(v)]
        if not v.size:
            continue
        fig, ax = _fig()
        ax.hist(v, bins=min(30, max(5, int(np.sqrt(v.size)) + 1)), color="C0", alpha=0.8)
        ax.axvline(s["mean"] * s["scale"], color="k", ls="--", lw=1.1, label="mean")
        ax.axvline(s["worst"] * s["scale"], color="C3", lw=1.3, label="worst")
        ax.set_xlabel(s["label"])
        ax.set_ylabel("samples")
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_title(f"{s['label']}: {v.size} samples")
        ax.grid(True, alpha=0.4)
        ax.legend(loc="upper right", framealpha=0.9)
        _save(fig, fdir / f"{_slug(c.replace('.', '_'))}.png", written)


def plot_summary(records, kind: str, params: list[str], spec: dict, summary: dict,
                 out_dir) -> list[Path]:
    """The summary figures (see the module docs), one PNG per main metric."""
    import matplotlib

    fdir = Path(out_dir)
    fdir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    with matplotlib.rc_context(_RC):
        if kind == "monte_carlo":
            _plot_histograms(records, summary, fdir, written)
        elif len(params) == 1:
            _plot_grid_1d(records, params[0], spec["grid"], summary, fdir, written)
        elif len(params) == 2:
            _plot_grid_2d(records, params, spec["grid"], summary, fdir, written)
        else:
            _plot_grid_nd(records, params, spec["grid"], summary, fdir, written)
    return written


# ------------------------------------------------------------------------------ run_sweep
def run_sweep(scenario_path, grid=None, monte_carlo: int | None = None, seed: int = 0,
              out_dir=None, engine: str = "local", scheduler=None, workers: int | None = None,
              plots: bool = True, progress: bool = True) -> SweepResult:
    """Run a grid or Monte Carlo sweep of a scenario file (see the module docs).

    Args:
        scenario_path: The scenario YAML (its ``extends:`` chain is read as usual).
        grid: ``KEY=V1,V2,...`` strings, or a mapping key path -> list of values.
        monte_carlo: Number of Monte Carlo samples drawn from the scenario's
            ``sweep.monte_carlo`` distributions (instead of ``grid``).
        seed: Monte Carlo seed, a whole number >= 0.
        out_dir: Sweep folder (default ``runs/sweep-<scenario file stem>``); rerunning into the
            same folder skips the samples already finished.
        engine: ``"local"`` (process pool) or ``"dask"``.
        scheduler: Dask scheduler address (``tcp://host:8786``) or a ``distributed.Client``;
            ``None`` with ``engine="dask"`` starts a ``LocalCluster``.
        workers: Processes (local) or LocalCluster workers; default: all cores.
        plots: Write each run's figures and the summary figures.
        progress: Show a progress line on stderr.

    Returns:
        A :class:`SweepResult`.

    Raises:
        ConfigError: A bad grid, distribution or seed, or a sample that does not validate or
            build (raised before any sample runs).
        VicontrolError: The folder holds other files or a different sweep's finished sample,
            or dask is missing (for ``engine="dask"``).
    """
    if engine not in ENGINES:
        raise ConfigError(f"got {engine!r}: allowed {', '.join(map(repr, ENGINES))}", "engine")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise ConfigError(f"got {workers!r}: expected a whole number >= 1", "workers")
    if engine == "local" and scheduler is not None:
        raise ConfigError("a scheduler needs the dask engine (--engine dask)", "scheduler")
    if engine == "dask":
        _dask()
    source, files, title, kind, params, spec, samples = _plan(scenario_path, grid, monte_carlo,
                                                              seed)
    stem = _slug(Path(source).stem)
    out = Path(out_dir) if out_dir is not None else Path("runs") / f"sweep-{stem}"
    if out.exists() and not out.is_dir():
        raise VicontrolError(f"sweep folder {out} is a file")
    if out.is_dir() and any(out.iterdir()) and not (out / PLAN).is_file():
        raise VicontrolError(f"folder {out} exists, is not empty and is not a sweep folder: "
                             "choose another --out")
    sdir = out / "samples"

    # validate (and build) every sample first; find the finished ones
    todo, reused = [], {}
    for s in samples:
        done = _finished(sdir / s.name)
        _check(s, source, files, build=done is None)
        if done is not None:
            if done.get("fingerprint") != s.fingerprint:
                raise VicontrolError(
                    f"{sdir / s.name} holds a finished run of another scenario or other "
                    "overrides (the scenario files or the sweep changed): choose another --out "
                    "or delete that folder")
            reused[s.index] = done
        else:
            todo.append(s)

    out.mkdir(parents=True, exist_ok=True)
    plan = {"scenario": os.path.abspath(source), "files": files, "kind": kind,
            "parameters": params, **spec, "engine": engine,
            "samples": [{"index": s.index, "name": s.name, "overrides": s.overrides,
                         "fingerprint": s.fingerprint} for s in samples]}
    write_atomic(out / PLAN, json.dumps(json_clean(plan), indent=2, default=str) + "\n")

    tasks = [{"index": s.index, "name": s.name, "overrides": s.overrides, "doc": s.doc,
              "source": source, "files": list(files), "folder": str(sdir / s.name),
              "plots": bool(plots), "fingerprint": s.fingerprint} for s in todo]
    results: dict[int, dict] = {}
    bar = _Progress(len(tasks), len(samples), progress)
    if progress:
        n_workers = min(workers or _cores(), max(len(tasks), 1))
        if engine == "local":
            where = f"{n_workers} local process{'es' if n_workers > 1 else ''}"
        elif scheduler is None:
            where = "a dask LocalCluster"
        else:
            where = f"dask ({scheduler if isinstance(scheduler, str) else 'the given client'})"
        bar.write(f"sweep: {len(samples)} samples in {out}, {len(reused)} already done, "
                  f"running {len(tasks)} on {where}\n")

    def on_done(rec: dict) -> None:
        results[rec["index"]] = rec
        bar(rec)

    try:
        if tasks:
            if engine == "local":
                _run_local(tasks, workers, on_done)
            else:
                _run_dask(tasks, scheduler, workers, on_done)
    finally:  # an interrupted sweep still gets a summary of what finished
        records = []
        for s in samples:
            folder = sdir / s.name
            rec = results.get(s.index)
            done = reused.get(s.index) or (_finished(folder) if rec else None)
            if done is not None:
                status = done.get("status", "completed")
            elif rec:
                status = rec["status"]
            else:
                status = "unfinished" if folder.exists() else "not run"
            metrics = _read_json(folder / "metrics.json") if done is not None else None
            message = (rec or {}).get("message", "")
            if rec is None and done is not None:
                message = (_read_json(folder / "run.json") or {}).get("stop_message") or ""
            records.append(SampleRecord(s.index, s.name, s.overrides, folder, status, metrics,
                                        ran=rec is not None, message=message))
        summary = _summarize(records)
        written = _write_summary(out, records, params, kind, summary, title)
        if plots and any(r.metrics for r in records):
            written += plot_summary(records, kind, params, spec, summary, out / "figures")
    return SweepResult(out, kind, params, records, summary, written)
