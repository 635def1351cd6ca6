"""The report page of a folder: ``index.html``, opened from disk with no network.

:func:`write_run_report` writes a run folder's page (status and stop reason, metrics table,
warnings, every figure, the scenario as run and the 3D replay, embedded from ``replay.html``
written beside it); :func:`write_collection_report` writes the page of a ``compare`` or
``sweep`` folder (its table, its figures and a link to each run's page). Everything is inline
(CSS) or relative (images, links, the replay), so the folder can be moved or archived whole.
"""

from __future__ import annotations

import contextlib
import csv
import html
import io
import json
import math
import os
import sys
from pathlib import Path

from vicontrol.io import read_json, write_text_atomic

__all__ = ["REPLAY_FILE", "REPORT_FILE", "replay_or_why", "write_collection_report",
           "write_run_report"]

#: The page of a folder.
REPORT_FILE = "index.html"
#: The offline 3D replay of a run (what ``vicontrol view RUN --html`` writes).
REPLAY_FILE = "replay.html"

_CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1200px;
       padding: 0 1em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; font-size: 0.9em; }
td, th { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
th { background: #f2f2f2; } td:first-child, th:first-child { text-align: left; }
.status { display: inline-block; padding: 0.2em 0.7em; border-radius: 0.3em; color: #fff; }
.completed { background: #2a7d2e; } .completed_degraded { background: #8f5500; }
.other { background: #b3261e; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
pre { background: #f6f6f6; padding: 0.8em; overflow-x: auto; font-size: 0.85em; }
iframe { width: 100%; height: 560px; border: 1px solid #ccc; }
.warn li { color: #8a4b00; } .scroll { overflow-x: auto; }
"""


def _page(title: str, body: list[str]) -> str:
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(title)}</title><style>{_CSS}</style></head>\n<body>\n"
            + "\n".join(body) + "\n</body></html>\n")


def _shown(cell: str) -> str:
    """A CSV cell as a page shows it: a number to 4 significant digits (a sweep's
    ``summary.csv`` keeps every digit), anything else as it is."""
    try:
        value = float(cell)
    except ValueError:
        return cell
    return cell if not math.isfinite(value) or cell.strip().isdigit() else f"{value:.4g}"


def _run_warnings(run_dir: Path) -> list:
    """The warnings of a run folder's ``run.json`` (none when it cannot be read)."""
    record = read_json(run_dir / "run.json")
    warnings = record.get("warnings") if isinstance(record, dict) else None
    return warnings if isinstance(warnings, list) else []


def _warning_list(warnings) -> str:
    """Warnings as an HTML list, ``""`` for none."""
    return ('<ul class="warn">' + "".join(f"<li>{html.escape(str(w))}</li>" for w in warnings)
            + "</ul>" if warnings else "")


def _csv_table(text: str) -> str:
    """An HTML table of CSV ``text`` (first row: the header), numbers to 4 digits."""
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return "<p>(no table)</p>"
    head = "".join(f"<th>{html.escape(c)}</th>" for c in rows[0])
    body = "".join("<tr>" + "".join(f"<td>{html.escape(_shown(c))}</td>" for c in r)
                   + "</tr>" for r in rows[1:])
    return (f'<div class="scroll"><table><thead><tr>{head}</tr></thead><tbody>{body}</tbody>'
            "</table></div>")


#: Figures in the order of the paper (then the others by name); ``compare_`` prefix ignored.
_FIGURE_ORDER = ("force", "position", "impedance", "fls", "torque", "joints",
                 "force_penetration")


def _figure_order(path: Path) -> tuple:
    stem = path.stem.removeprefix("compare_")
    key = "position" if stem.startswith("position_") else stem
    rank = _FIGURE_ORDER.index(key) if key in _FIGURE_ORDER else len(_FIGURE_ORDER)
    return rank, stem


def _figures(folder: Path, sub: str = "figures") -> list[str]:
    """``<figure>`` elements of the PNGs in ``folder/sub``, in the paper's order."""
    found = (folder / sub).glob("*.png") if (folder / sub).is_dir() else []
    pngs = sorted(found, key=_figure_order)
    if not pngs:
        return ["<p>No figures (written with <code>--no-plots</code> or "
                "<code>outputs.plots: false</code>, a sweep's sample without "
                "<code>--sample-figures</code>, or a run with too few samples).</p>"]
    return [f'<figure><img src="{sub}/{html.escape(p.name)}" '
            f'alt="figure: {html.escape(p.stem.replace("_", " "))}">'
            f"<figcaption>{html.escape(p.name)}</figcaption></figure>" for p in pngs]


def _status(status: str) -> str:
    cls = status if status in ("completed", "completed_degraded") else "other"
    return f'<span class="status {cls}">{html.escape(status)}</span>'


def write_replay(run_dir, timeout: float = 10.0) -> Path:
    """Write the run's offline 3D replay (:data:`REPLAY_FILE`) into ``run_dir``; return it.

    Raises:
        VicontrolError: Not a run folder, or too few samples.
        ViewerUnavailable: No meshcat server could start.
    """
    from vicontrol.viz.replay import run_viewer

    run_dir = Path(run_dir)
    # meshcat prints its URL on stdout when it starts a server: keep stdout for the CLI's output
    with contextlib.redirect_stdout(sys.stderr):
        result, viewer = run_viewer(run_dir, timeout=timeout)
        with viewer:
            viewer.animate(result)
            html_text = viewer.static_html()
    write_text_atomic(run_dir / REPLAY_FILE, html_text)
    return run_dir / REPLAY_FILE


def embed_written_replay(run_dir, written) -> Path | None:
    """After a replay was written to ``written``: when that is the run folder's own
    :data:`REPLAY_FILE`, write the folder's page again (without another replay) so that it
    embeds it; the page, or None."""
    run_dir = Path(run_dir)
    if (Path(written).resolve() != (run_dir / REPLAY_FILE).resolve()
            or not (run_dir / REPORT_FILE).exists()):
        return None
    return write_run_report(run_dir, replay=False)


def replay_or_why(run_dir) -> str:
    """Write the run's replay (:func:`write_replay`); why it could not be written, or ``""``."""
    try:
        write_replay(run_dir)
    except Exception as exc:  # the page matters more than its replay
        return f"{type(exc).__name__}: {exc}"
    return ""


def write_run_report(run_dir, replay: bool = True, stage=None, replay_error: str = "") -> Path:
    """Write ``index.html`` of a run folder (and ``replay.html`` when ``replay``); return it.

    The run's ``run.json``, ``metrics.json``, ``scenario.yaml`` and ``figures/`` are read from
    the folder. A replay that cannot be written (no meshcat server, fewer than 2 samples) is
    left out, and the page says why.

    Args:
        run_dir: A folder written by :func:`vicontrol.runner.write_run`.
        replay: Also write and embed the 3D replay (starts a meshcat server for a moment).
        stage: Called with ``"replay"`` and ``"report"`` as each part starts, or None.
        replay_error: Why the replay written beforehand (``replay`` False) failed, for the
            page (:func:`replay_or_why`).
    """
    from vicontrol.tables import metrics_table, metrics_table_notes

    run_dir = Path(run_dir)
    record = json.loads((run_dir / "run.json").read_text(encoding="utf-8"))
    metrics_path = run_dir / "metrics.json"
    metrics = (json.loads(metrics_path.read_text(encoding="utf-8"))
               if metrics_path.exists() else {})
    meta = record.get("meta", {})
    name = meta.get("scenario_name") or meta.get("scenario") or run_dir.name
    status = record.get("status", "unknown")
    body = [f"<h1>{html.escape(str(name))}</h1>",
            f"<p>Status: {_status(status)}"
            + (f" &nbsp; {'degraded by' if status == 'completed_degraded' else 'stop reason'}: "
               f"<code>{html.escape(record['stop_reason'])}</code>"
               if record.get("stop_reason") else "") + "</p>"]
    if record.get("stop_message"):
        body.append(f"<p>{html.escape(record['stop_message'])}</p>")
    warnings = record.get("warnings") or []
    body.append("<h2>Warnings</h2>" + (_warning_list(warnings) or "<p>None.</p>"))
    body.append("<h2>Metrics</h2>" + (
        _csv_table(metrics_table({str(name): metrics}, "csv"))
        + f"<p>{html.escape(metrics_table_notes({str(name): metrics}))}</p>"
        if metrics else "<p>No metrics.</p>"))
    body.append("<h2>3D replay</h2>")
    why = replay_error
    if replay:
        if stage is not None:
            stage("replay")
        why = replay_or_why(run_dir)
    if (run_dir / REPLAY_FILE).exists():
        body.append(f'<iframe src="{REPLAY_FILE}" title="3D replay"></iframe>'
                    f'<p><a href="{REPLAY_FILE}">open the replay on its own</a>; serve it '
                    "with <code>vicontrol view RUN_FOLDER</code> (an empty frame: "
                    f"<code>{REPLAY_FILE}</code> was removed; <code>vicontrol view RUN_FOLDER "
                    f"--html RUN_FOLDER/{REPLAY_FILE}</code> writes it again)</p>")
    else:
        body.append("<p>No replay" + (f" ({html.escape(why)})" if why else "")
                    + ": write one with <code>vicontrol view RUN_FOLDER --html "
                    f"RUN_FOLDER/{REPLAY_FILE}</code> (this page then embeds it).</p>")
    if stage is not None:
        stage("report")
    body.append("<h2>Figures</h2>")
    body += _figures(run_dir)
    scenario = run_dir / "scenario.yaml"
    if scenario.exists():
        body.append("<h2>Scenario as run (scenario.yaml)</h2><pre>"
                    + html.escape(scenario.read_text(encoding="utf-8")) + "</pre>")
    out = run_dir / REPORT_FILE
    write_text_atomic(out, _page(f"{name}: {status}", body))
    return out


def write_collection_report(folder, title: str, runs: dict, table_file: str | None = None,
                            figures: str = "figures", note: str = "") -> Path:
    """Write ``index.html`` of a ``compare`` or ``sweep`` folder; return it.

    Args:
        folder: The folder.
        title: The page's heading.
        runs: Label -> ``(run folder, status)``; each label links the run's page (its
            ``index.html``, relative to ``folder``).
        table_file: A CSV file of ``folder`` shown as the table (``metrics.csv``).
        figures: Subfolder of ``folder`` whose PNGs are shown.
        note: A line under the table (what its columns cover).

    Each run is listed with its status and the warnings of its ``run.json``.
    """
    folder = Path(folder)
    body = [f"<h1>{html.escape(title)}</h1>", "<h2>Runs</h2><ul>"]
    for label, (run_dir, status) in runs.items():
        rel = Path(os.path.relpath(Path(run_dir).resolve(), folder.resolve())).as_posix()
        warnings = _run_warnings(Path(run_dir))
        body.append(f'<li><a href="{html.escape(rel)}/{REPORT_FILE}">{html.escape(label)}</a> '
                    f"{_status(status)}{_warning_list(warnings)}</li>")
    body.append("</ul>")
    if table_file and (folder / table_file).exists():
        body.append(f"<h2>Table ({html.escape(table_file)})</h2>"
                    + _csv_table((folder / table_file).read_text(encoding="utf-8"))
                    + (f"<p>{html.escape(note)}</p>" if note else ""))
    body.append("<h2>Figures</h2>")
    body += _figures(folder, figures)
    out = folder / REPORT_FILE
    write_text_atomic(out, _page(title, body))
    return out
