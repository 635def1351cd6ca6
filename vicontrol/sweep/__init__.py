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
rerun with the same ``--out``. A folder holding another plan's sweep (another scenario, grid,
Monte Carlo distributions, seed or a smaller sample count) is refused before anything in it
changes (:class:`~vicontrol.sweep.plan.SweepFolderError`, naming what differs), unless
``overwrite=True`` replaces it; a plan that only adds samples at the end (a larger Monte Carlo
count) extends it.

Engines: ``local`` (a :class:`concurrent.futures.ProcessPoolExecutor` with the ``spawn``
context, one process per core by default; ``workers=1`` runs in this process) and ``dask`` (a
``distributed`` cluster given by its scheduler address, or a ``LocalCluster`` started for the
sweep). Workers receive the sample's document (a plain dict) and build everything themselves.

Modules: :mod:`.params` (grid axes, Monte Carlo draws, overrides), :mod:`.plan` (the samples,
fingerprints, finished samples), :mod:`.engines` (:func:`run_sample` and the local and Dask
engines), :mod:`.summary` (records, statistics, tables), :mod:`.figures` (summary figures) and
:mod:`.run` (:func:`run_sweep`).
"""

from vicontrol.sweep.engines import DASK_HINT, ENGINES, run_sample
from vicontrol.sweep.figures import plot_summary
from vicontrol.sweep.params import apply_overrides, draw_monte_carlo, parse_grid
from vicontrol.sweep.plan import DONE, OVERRIDES, PLAN, SweepFolderError
from vicontrol.sweep.run import run_sweep
from vicontrol.sweep.summary import MAIN_METRICS, SampleRecord, SweepResult

__all__ = [
    "DASK_HINT",
    "DONE",
    "ENGINES",
    "MAIN_METRICS",
    "OVERRIDES",
    "PLAN",
    "SampleRecord",
    "SweepFolderError",
    "SweepResult",
    "apply_overrides",
    "draw_monte_carlo",
    "parse_grid",
    "plot_summary",
    "run_sample",
    "run_sweep",
]
