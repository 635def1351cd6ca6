"""The ``vicontrol`` command line: thin, calls the library only.

Exit codes: 0 success; 1 a run that did not complete (its record is still written; also a run
that SIGTERM or SIGHUP stopped, as Ctrl-C does); 2 bad input or an output folder that cannot be
written or is in use (one line on stderr, no traceback); 3 completed_degraded (see
:data:`EXIT_DEGRADED`); 128 + N stopped by signal N outside the run loop (130 Ctrl-C, 129 SIGHUP,
143 SIGTERM), also when ``vicontrol view`` or a live run (``run --viz``) is stopped by that
signal, after its meshcat server is shut down. See docs/reliability.md.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from vicontrol.cli_viewer import (
    _live_view,
    _open_viewer,
    _servers_closed_on_signals,
    _show_end,
    _signal_exit,
    _Terminated,
)
from vicontrol.exceptions import VicontrolError
from vicontrol.interrupts import StopSignal, exit_code, pending, stop_on_signals
from vicontrol.io import write_output_file, write_text_atomic
from vicontrol.naming import slug

#: The shipped default: the paper's Example 2 with FBAVIC.
DEFAULT_SCENARIO = (Path(__file__).resolve().parents[1] / "configs" / "paper"
                    / "example2_fbavic.yaml")

#: Exit codes: 0 completed; 1 a run stopped, failed or was interrupted; 2 bad input; 3 every run
#: reached its end but at least one is completed_degraded (actuators beyond the tolerated
#: saturation or velocity, see simulation.saturation_tolerance_pct).
EXIT_OK, EXIT_RUN_FAILED, EXIT_BAD_INPUT, EXIT_DEGRADED = 0, 1, 2, 3
#: An internal or environmental failure (a write that failed, a bug): one line, the traceback
#: only with ``vicontrol --debug``.
EXIT_FAILURE = 4


def _exit_code(results) -> int:
    """The exit code of one or more finished runs (their results or sweep records)."""
    statuses = [r.status for r in results]
    if any(s not in ("completed", "completed_degraded") for s in statuses):
        return EXIT_RUN_FAILED
    return EXIT_DEGRADED if "completed_degraded" in statuses else EXIT_OK


#: Signals that stop ``vicontrol view`` and a live run cleanly (the meshcat server shut down).
def _check_out_dir(out: Path, overwrite: bool, what: str = "run folder") -> Path:
    """:func:`~vicontrol.runner.check_out_dir`, its remedies in this command's options."""
    from vicontrol.runner import OutputFolderError, check_out_dir

    try:
        return check_out_dir(out, overwrite, what)
    except OutputFolderError as exc:
        raise exc.reworded("choose another --out", "pass --overwrite") from None


def _run_one(sc, sim, out: Path, plots: bool, viewer=None, realtime: bool = False,
             quiet: bool = False):
    """Run the built simulator ``sim`` of scenario ``sc`` and write its folder ``out`` (already
    checked by :func:`_check_out_dir`)."""
    from vicontrol.progress import RunProgress
    from vicontrol.runner import simulate, write_run

    callback = None if viewer is None else _live_view(viewer, sim, realtime)
    t0 = time.perf_counter()
    progress = None if quiet else RunProgress(sc.name)
    result = simulate(sc, progress=progress, callback=callback, simulator=sim)
    wall = time.perf_counter() - t0
    if callback is not None and callback.error is not None:
        result.warnings.append(f"viewer lost during the run: {callback.error}")
    result.meta["wall_time_s"] = wall
    write_run(result, sc, out, plots=plots, overwrite=True,
              stage=None if progress is None else progress.stage)
    if progress is not None:
        progress.written()
    return result, wall


def cmd_run(args) -> int:
    # SIGTERM/SIGHUP from here on stop the run at its next step, as Ctrl-C does; one after
    # the run lets its folder be written, then exits 128 + N
    with stop_on_signals(defer=True):
        code = _cmd_run(args)
        signum = pending()
    if signum is not None:
        print(f"interrupted by {StopSignal(signum).name} after the run", file=sys.stderr)
        return exit_code(signum)
    return code


def _cmd_run(args) -> int:
    from vicontrol.io import folder_lock
    from vicontrol.runner import prepare
    from vicontrol.tables import metrics_table, metrics_table_notes

    if args.realtime and not args.viz:
        raise VicontrolError("--realtime paces the live view: give --viz too (a run without a "
                             "viewer runs as fast as it can)")
    path = args.scenario or DEFAULT_SCENARIO
    sc, sim = prepare(path)  # bad input is exit 2, before any viewer starts
    out = (Path(args.out) if args.out else
           Path("runs") / f"{slug(Path(path).stem)}-{time.strftime('%Y%m%d-%H%M%S')}")
    _check_out_dir(out, args.overwrite)  # before the run, not after it
    with folder_lock(out):  # a second run into this --out is refused until this one ends
        viewer = result = None
        with _servers_closed_on_signals(args.viz) as received:
            try:
                viewer = _open_viewer(args, sc, sim) if args.viz else None
                result, wall = _run_one(sc, sim, out, not args.no_plots, viewer, args.realtime)
                if viewer is not None:
                    _show_end(viewer, result, sc)
            except _Terminated:
                pass
            finally:
                if viewer is not None:
                    viewer.close()
        if result is None:  # stopped by a signal before the run folder was written
            return _signal_exit(received, EXIT_RUN_FAILED)
    print(metrics_table({sc.name: result.metrics}), end="")
    print(metrics_table_notes({sc.name: result.metrics}))
    sim_t = float(result.t[-1]) if result.n_samples else 0.0
    print(f"{result.status}: {sim_t:.2f} s simulated in {wall:.2f} s "
          f"({sim_t / max(wall, 1e-9):.1f}x real time)")
    if result.stop_message and result.status != "completed_degraded":  # a warning says that
        print(f"stop: {result.stop_message}", file=sys.stderr)
    for w in result.warnings:
        print(f"warning: {w}", file=sys.stderr)
    print(f"wrote {out}")
    if viewer is not None:
        print(f"replay it: vicontrol view {out}")
    return _signal_exit(received, _exit_code([result]))


def cmd_compare(args) -> int:
    from vicontrol.plots import plot_compare
    from vicontrol.report import write_collection_report
    from vicontrol.runner import prepare, run_folder_names
    from vicontrol.tables import metrics_table, metrics_table_notes

    out = Path(args.out) if args.out else Path("runs") / f"compare-{time.strftime('%Y%m%d-%H%M%S')}"
    # every scenario valid (first: a bad one leaves no folder behind), every run folder
    # writable, before anything runs
    prepared = [prepare(p) for p in args.scenarios]
    _check_out_dir(out, args.overwrite, what="folder")
    built = [(sc, sim, _check_out_dir(out / name, True)) for (sc, sim), name
             in zip(prepared, run_folder_names(args.scenarios), strict=True)]
    results, metrics = {}, {}
    for sc, sim, run_dir in built:
        result, _ = _run_one(sc, sim, run_dir, not args.no_plots)
        name = sc.name
        while name in results:
            name += "'"
        results[name] = result
        metrics[name] = result.metrics
        if result.status != "completed":
            print(f"{name}: {result.status}: {result.stop_message}", file=sys.stderr)
    notes = metrics_table_notes(metrics)
    md = metrics_table(metrics) + "\n" + notes + "\n"
    csv_text = metrics_table(metrics, "csv")
    write_text_atomic(out / "metrics.md", md)
    write_text_atomic(out / "metrics.csv", csv_text)
    if not args.no_plots:
        plot_compare(results, out / "figures")
    write_collection_report(out, "Comparison: " + " vs ".join(results), {
        n: (d, r.status) for n, r, (_, _, d) in zip(results, results.values(), built,
                                                   strict=True)}, "metrics.csv",
        note=notes)
    print(md, end="")
    print(f"wrote {out}")
    return _exit_code(results.values())


def cmd_validate(args) -> int:
    from vicontrol.config.scenario import load_scenario
    from vicontrol.runner import check_record_memory

    code = EXIT_OK
    for p in args.scenarios:  # every file checked, each bad one said on its own line
        try:
            sc = load_scenario(p)
            sim = sc.build()
            check_record_memory(sc, sim)
        except VicontrolError as exc:
            print(f"error: {exc}", file=sys.stderr)
            code = EXIT_BAD_INPUT
            continue
        print(f"ok: {p} ({sc.name}; {sim.plant.nv} joints, task axes "
              f"{', '.join(sim.plant.task_axes)}, {sc.config['generator']['type']} + "
              f"{sc.config['controller']['type']})")
        for w in sim.build_warnings:
            print(f"warning: {p}: {w}", file=sys.stderr)
    return code


def cmd_view(args) -> int:
    """Replay a run folder; SIGTERM and SIGHUP shut its meshcat server down (exit 128 + the
    signal's number), like Ctrl-C does (exit 0)."""
    from vicontrol.viz import replay

    code = EXIT_RUN_FAILED
    with _servers_closed_on_signals() as received:
        try:
            code = replay(args.run_dir, html=args.html, speed=args.speed,
                          zmq_url=args.zmq_url, timeout=args.viz_timeout,
                          wait=not args.no_wait)
            if code == 0 and args.html:  # the run's own replay.html: its page embeds it
                from vicontrol.report import embed_written_replay

                page = embed_written_replay(args.run_dir, args.html)
                if page is not None:
                    print(f"wrote {page} (its 3D replay embedded)")
        except _Terminated:
            pass
    return _signal_exit(received, code)


def cmd_sweep(args) -> int:
    from vicontrol.runner import OutputFolderError
    from vicontrol.sweep import run_sweep
    from vicontrol.sweep.summary import reached_end_text

    if args.monte_carlo is None and not args.grid:
        raise VicontrolError("nothing to sweep: give --grid KEY=V1,V2,... or --monte-carlo N")
    if args.scheduler and args.engine != "dask":
        raise VicontrolError("--scheduler needs --engine dask")
    # SIGTERM/SIGHUP stop the sweep as Ctrl-C does: its workers are stopped, the summary of
    # what finished is written, then exit 128 + N (main)
    with stop_on_signals(defer=False):
        try:
            res = run_sweep(args.scenario, grid=args.grid, monte_carlo=args.monte_carlo,
                            seed=args.seed, out_dir=args.out, engine=args.engine,
                            scheduler=args.scheduler, workers=args.workers,
                            plots=not args.no_plots, sample_figures=args.sample_figures,
                            sample_csv=args.sample_csv, overwrite=args.overwrite)
        except OutputFolderError as exc:
            raise exc.reworded("choose another --out", "pass --overwrite") from None
    print(res.table(), end="")
    print(f"{reached_end_text(res.samples)} ({len(res.ran)} run now, "
          f"{len(res.skipped)} already done)")
    for s in res.samples:
        if s.status != "completed":
            print(f"{s.name}: {s.status}" + (f": {s.message}" if s.message else ""),
                  file=sys.stderr)
    for note in res.notes:
        print(f"note: {note}", file=sys.stderr)
    print(f"wrote {res.out_dir}")
    return _exit_code(res.samples)


def _print_or_write(text: str, output: str | None) -> int:
    """Write ``text`` to the file ``output``, or print it when there is none."""
    if output:
        write_output_file(output, text)
        print(f"wrote {output}")
    else:
        print(text, end="")
    return EXIT_OK


def cmd_config_docs(args) -> int:
    from vicontrol.config.docs import config_markdown

    return _print_or_write(config_markdown(), args.output)


def cmd_signals_docs(args) -> int:
    from vicontrol.simulation.result import signals_markdown

    return _print_or_write(signals_markdown(), args.output)


def _add_output_options(p: argparse.ArgumentParser, out_help: str,
                        overwrite: bool = True) -> None:
    p.add_argument("--out", help=out_help)
    p.add_argument("--no-plots", action="store_true", help="do not write figures")
    if overwrite:
        p.add_argument("--overwrite", action="store_true", help="write into an existing folder")


def _add_meshcat_options(p: argparse.ArgumentParser, timeout_help: str) -> None:
    p.add_argument("--zmq-url", help="connect to a running meshcat-server at this URL")
    p.add_argument("--viz-timeout", type=float, default=5.0, help=timeout_help)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit code 2), as every other bad input gets."""

    def error(self, message: str):
        self.exit(EXIT_BAD_INPUT, f"error: {self.prog}: {message} (see `{self.prog} --help`)\n")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="vicontrol",
        description="Task-space force and variable-impedance control of arms in soft contact.")
    p.add_argument("--version", action="version", version="vicontrol 0.1.0")
    p.add_argument("--debug", action="store_true",
                   help="show the traceback of an internal failure (exit code 4 otherwise)")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    r = sub.add_parser("run", help="run one scenario and write its run folder",
                       description="Run one scenario (default: the paper's Example 2, FBAVIC), "
                       "write the run folder (inputs, signals, metrics.json, figures) and print "
                       "a metrics table.")
    r.add_argument("scenario", nargs="?", help=f"scenario YAML (default {DEFAULT_SCENARIO.name})")
    _add_output_options(r, "run folder (default runs/<scenario>-<time>)")
    r.add_argument("--viz", action="store_true", help="show the run live in Meshcat")
    _add_meshcat_options(r, "seconds to wait for the viewer before going on without it")
    r.add_argument("--realtime", action="store_true",
                   help="pace the run to wall time (with --viz; refused without)")
    r.set_defaults(func=cmd_run)

    c = sub.add_parser("compare", help="run several scenarios and overlay them",
                       description="Run several scenarios, overlay them in the paper's figure "
                       "layout and write one metrics table (Markdown and CSV).")
    c.add_argument("scenarios", nargs="+", help="scenario YAML files")
    _add_output_options(c, "output folder (default runs/compare-<time>)")
    c.set_defaults(func=cmd_compare)

    v = sub.add_parser("validate", help="check scenarios without simulating",
                       description="Load, validate and build every scenario (robot, models, "
                       "Routh bounds, initial state) without simulating.")
    v.add_argument("scenarios", nargs="+", help="scenario YAML files")
    v.set_defaults(func=cmd_validate)

    w = sub.add_parser("view", help="replay a run folder in Meshcat",
                       description="Replay a saved run in Meshcat (browser animation controls), "
                       "or write it as one self-contained HTML file.")
    w.add_argument("run_dir", help="a run folder written by vicontrol run")
    w.add_argument("--html", help="write a self-contained HTML file instead of serving")
    w.add_argument("--speed", type=float, default=1.0, help="playback speed factor")
    _add_meshcat_options(w, "viewer start timeout [s]")
    w.add_argument("--no-wait", action="store_true", help="exit after sending the animation")
    w.set_defaults(func=cmd_view)

    s = sub.add_parser("sweep", help="run a grid or Monte Carlo sweep of one scenario",
                       description="Run a grid (--grid, the product of all) or a Monte Carlo "
                       "draw (--monte-carlo N, distributions from the scenario's "
                       "sweep.monte_carlo section) of one scenario, one run folder per sample, "
                       "on local processes or a Dask cluster; write a summary table (mean, std "
                       "and worst case of the main metrics) and figures. Rerunning into the "
                       "same --out skips finished samples. See docs/sweeps.md.")
    s.add_argument("scenario", help="scenario YAML")
    s.add_argument("--grid", action="append", metavar="KEY=V1,V2,...",
                   help="a dotted scenario key and its values (YAML scalars; repeat for more "
                   "keys), e.g. generator.alpha=0.0005,0.0009")
    s.add_argument("--monte-carlo", type=int, metavar="N", help="number of Monte Carlo samples")
    s.add_argument("--seed", type=int, default=0, help="Monte Carlo seed (default 0)")
    _add_output_options(s, "sweep folder (default runs/sweep-<scenario>)")
    s.add_argument("--sample-figures", action="store_true",
                   help="also write each sample's figures and 3D replay (off by default: they "
                   "cost about as much as the sample's simulation; the summary figures are "
                   "written either way, unless --no-plots)")
    s.add_argument("--sample-csv", action="store_true",
                   help="also write each sample's signals.csv (off by default: its "
                   "signals.npz holds the same signals, and the CSV costs more than a compiled "
                   "sample's simulation)")
    s.add_argument("--engine", choices=("local", "dask"), default="local",
                   help="local process pool (default) or a Dask cluster")
    s.add_argument("--scheduler", metavar="ADDRESS",
                   help="Dask scheduler address (default with --engine dask: a LocalCluster)")
    s.add_argument("--workers", type=int, metavar="N",
                   help="worker processes (default: all cores)")
    s.set_defaults(func=cmd_sweep)

    d = sub.add_parser("config-docs", help="print the scenario reference (docs/config.md)",
                       description="Print (or write) the Markdown reference of every scenario "
                       "key, generated from the schema.")
    d.add_argument("--output", "-o", help="file to write")
    d.set_defaults(func=cmd_config_docs)

    g = sub.add_parser("signals-docs", help="print the recorded signals (docs/signals.md)",
                       description="Print (or write) the Markdown table of every signal a run "
                       "records: name, shape, unit, meaning.")
    g.add_argument("--output", "-o", help="file to write")
    g.set_defaults(func=cmd_signals_docs)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:  # `vicontrol [--debug]`: the default run, options kept
        given = sys.argv[1:] if argv is None else list(argv)
        top = [a for a in given if a == "--debug"]
        args = parser.parse_args([*top, "run", *(a for a in given if a != "--debug")])
    try:
        return args.func(args)
    except VicontrolError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except StopSignal as stop:  # SIGTERM or SIGHUP outside a run loop
        print(f"interrupted by {stop.name}", file=sys.stderr)
        return exit_code(stop.signum)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # an internal or environmental failure: one line, exit 4
        if getattr(args, "debug", False):
            raise
        what = "cannot write or read a file" if isinstance(exc, OSError) else "internal error"
        print(f"error: {what}: {type(exc).__name__}: {exc} (run `vicontrol --debug ...` for "
              "the traceback)", file=sys.stderr)
        return EXIT_FAILURE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
