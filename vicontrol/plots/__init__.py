"""Figures of runs, laid out like the paper's (force, position per axis, impedance, FLS, torque).

:func:`plot_run` draws one run (:mod:`.run`), :func:`plot_compare` overlays several, one colour
per label (:mod:`.compare`); :mod:`.style` holds how every figure looks and is written
(:data:`~vicontrol.plots.style.RC`, :func:`~vicontrol.plots.style.save`), :mod:`.series` what
the figures read from a run. Figures are built on an Agg canvas, so the global pyplot state and
the interactive backend (if any) are left alone, and nothing stays registered after a call.
"""

from vicontrol.plots.compare import plot_compare
from vicontrol.plots.run import plot_run

__all__ = ["plot_compare", "plot_run"]
