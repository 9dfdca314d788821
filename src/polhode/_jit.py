"""The one place where polhode's numba policy is set.

Every compiled kernel in :mod:`polhode.core` is decorated with :func:`kernel` (serial) or
:func:`parallel_kernel` (``prange`` loops). The policy:

* ``cache=True``: compiled machine code is written next to the sources (``__pycache__``) so
  that a second process starts in well under a second;
* ``fastmath=False``: IEEE semantics, so results are bit-reproducible and NaN checks work;
* ``error_model="numpy"``: no Python exception machinery inside hot loops (inputs are
  validated at the public edge, never inside kernels);
* ``nogil=True``: kernels release the GIL so threads can run them side by side.

Set the environment variable ``NUMBA_DISABLE_JIT=1`` to run every kernel as plain Python
(for debugging with pdb and for line coverage); numba honours it for all decorators here.
"""
from __future__ import annotations

import warnings

from numba import njit, prange  # noqa: F401  (prange re-exported for kernels)
from numba.core.errors import NumbaExperimentalFeatureWarning

# Commanded-torque callables travel into the kernels as numba first-class functions (see
# polhode.core.dynamics); numba flags that feature as experimental on every compile and load.
warnings.filterwarnings("ignore", message="First-class function type feature is experimental",
                        category=NumbaExperimentalFeatureWarning)

_OPTIONS = dict(cache=True, fastmath=False, error_model="numpy", nogil=True)


def kernel(func=None, **overrides):
    """Compile ``func`` with polhode's serial policy (see module docstring)."""
    opts = {**_OPTIONS, **overrides}
    if func is None:
        return lambda f: njit(**opts)(f)
    return njit(**opts)(func)


def parallel_kernel(func=None, **overrides):
    """Compile ``func`` with polhode's policy and ``parallel=True`` (for ``prange`` loops)."""
    opts = {**_OPTIONS, "parallel": True, **overrides}
    if func is None:
        return lambda f: njit(**opts)(f)
    return njit(**opts)(func)
