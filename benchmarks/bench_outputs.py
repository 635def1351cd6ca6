"""Time each stage of one run and its run folder: simulate, metrics, CSV, figures, replay, page.

    python benchmarks/bench_outputs.py [--scenario configs/paper/example2_fbavic.yaml]
                                       [--duration 20] [--repeat 3]

Every stage runs on the same result, in this one process, ``--repeat`` times (the median is
printed, wall and CPU time of this process, the latter less sensitive to other load on the
machine): ``simulate`` (``Simulator.run``), ``metrics`` (``compute_metrics``), ``npz``
(``signals.npz``), ``csv`` (the text of ``signals.csv`` and its write), ``figures``
(``plot_run``: every figure ``vicontrol run`` writes), ``replay`` (``replay.html``, the meshcat
animation; skipped with a line when meshcat cannot start) and ``report`` (``index.html``
without the replay). The figures' first call also pays matplotlib's font cache and imports:
it is shown on its own line.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "configs" / "paper" / "example2_fbavic.yaml"


CPU: dict[str, float] = {}  # stage -> median CPU time of this process [s]


def _timed(fn, repeat: int, name: str = "") -> tuple[float, list[float]]:
    walls, cpus = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    CPU[name] = statistics.median(cpus)
    return statistics.median(walls), walls


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(SCENARIO))
    ap.add_argument("--duration", type=float, default=None,
                    help="simulated seconds (default: the scenario's)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    t0 = time.perf_counter()
    import vicontrol as vc
    from vicontrol.io import write_npz_atomic, write_text_atomic
    from vicontrol.report import write_replay, write_run_report
    from vicontrol.simulation.result import compute_metrics
    t_import = time.perf_counter() - t0

    sc = vc.load_scenario(args.scenario)
    if args.duration is not None:
        sc.config["simulation"]["duration"] = args.duration
    t0 = time.perf_counter()
    sim = sc.build()
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    result = sim.run()
    t_sim = time.perf_counter() - t0
    result.meta["scenario_name"] = sc.name
    print(f"scenario: {sc.name}, {float(result.t[-1]):g} s simulated, {result.n_samples} "
          f"samples, {sum(v.size for v in result.signals.values())} values")
    rows = [("import vicontrol", t_import, None), ("build", t_build, None),
            ("simulate", t_sim, None)]

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        rows.append(("metrics", *_timed(lambda: compute_metrics(result), args.repeat,
                                        "metrics")))
        result.metrics  # noqa: B018 - computed once, as the run does
        rows.append(("npz", *_timed(lambda: write_npz_atomic(out / "signals.npz",
                                                              result.signals), args.repeat,
                                    "npz")))
        rows.append(("csv", *_timed(lambda: write_text_atomic(out / "signals.csv",
                                                               result._csv_text()), args.repeat,
                                    "csv")))
        from vicontrol.plots import plot_run

        t0 = time.perf_counter()
        plot_run(result, out / "figures", label=sc.name)
        rows.append(("figures (first call)", time.perf_counter() - t0, None))
        rows.append(("figures", *_timed(lambda: plot_run(result, out / "figures",
                                                          label=sc.name), args.repeat,
                                        "figures")))
        import yaml

        (out / "scenario.yaml").write_text(yaml.safe_dump(sc.config, sort_keys=False))
        result.save(out)  # the digests of run.json cover scenario.yaml
        try:
            rows.append(("replay", *_timed(lambda: write_replay(out), args.repeat, "replay")))
        except Exception as exc:  # noqa: BLE001 - no meshcat here: say so and go on
            print(f"replay skipped: {type(exc).__name__}: {exc}")
        rows.append(("report", *_timed(lambda: write_run_report(out, replay=False),
                                       args.repeat, "report")))
        n_figs = len(list((out / "figures").glob("*.png")))

    print(f"{'stage':24s} {'wall [s]':>9s} {'cpu [s]':>8s}   wall of each run [s]")
    for name, med, walls in rows:
        runs = "" if walls is None else " ".join(f"{w:.3f}" for w in walls)
        cpu = f"{CPU[name]:8.3f}" if name in CPU else " " * 8
        print(f"{name:24s} {med:9.3f} {cpu}   {runs}")
    outputs = sum(med for name, med, _ in rows
                  if name in ("metrics", "npz", "csv", "figures", "replay", "report"))
    print(f"outputs after the simulation (metrics .. report): {outputs:.3f} s; "
          f"{n_figs} figures")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
