"""Batch runs, Monte Carlo campaigns and distributed, resumable execution.

* :func:`simulate`: N runs of one spacecraft shape (dispersed rates, attitudes, inertias, wheel
  speeds, damper parameters) in one compiled parallel call per chunk, reduced on the fly to
  per-run numbers (final state, spin axis and sense, nutation, settle time, flips, drift).
* :func:`monte_carlo`: seeded dispersions (:class:`Normal`, :class:`Uniform`, :class:`Table`),
  invalid inertias rejected or resampled, summary statistics and worst cases.
* Both take ``client=`` (a ``dask.distributed.Client``) or ``scheduler=`` (an address) and
  ``store=`` (a directory that makes the campaign resumable). See ``docs/batch.md``.

Without a client nothing from Dask is imported.
"""
from __future__ import annotations

from .api import simulate
from .montecarlo import MonteCarloResult, Normal, Table, Uniform, monte_carlo
from .result import DEFAULT_REDUCE, FIELDS, REDUCTIONS, BatchResult

__all__ = ["simulate", "monte_carlo", "BatchResult", "MonteCarloResult", "Normal", "Uniform",
           "Table", "REDUCTIONS", "DEFAULT_REDUCE", "FIELDS"]
