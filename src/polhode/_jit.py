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


_ENTRY_POINTS = {}


def call(dispatcher, *args, literal=()):
    """Call a compiled kernel with the arguments at positions ``literal`` typed as numba
    literals (the model shape code), without numba's per-call re-typing.

    Calling a kernel that uses ``numba.literally`` from Python makes numba type it afresh on
    every call (tens of milliseconds) before it finds the cached machine code. Here the
    signature is built once per (kernel, argument types) and the compiled entry point is called
    directly (microseconds). With ``NUMBA_DISABLE_JIT=1`` the plain Python function is called.
    """
    from numba import typeof, types
    from numba.core.registry import CPUDispatcher

    if not isinstance(dispatcher, CPUDispatcher):
        return dispatcher(*args)
    key = (dispatcher,) + tuple(a if i in literal else _fast_key(a) for i, a in enumerate(args))
    entry = _ENTRY_POINTS.get(key)
    if entry is None:
        sig = tuple(types.literal(a) if i in literal else typeof(a) for i, a in enumerate(args))
        dispatcher.compile(sig)
        entry = _ENTRY_POINTS[key] = dispatcher.overloads[sig].entry_point
    return entry(*args)


def _fast_key(a):
    """What determines numba's type of ``a``, computed cheaply (numba.typeof costs ~30 us)."""
    import numpy as np

    if isinstance(a, np.ndarray):
        return (a.dtype.str, a.ndim, a.flags.c_contiguous, a.flags.f_contiguous,
                a.flags.writeable, a.flags.aligned)
    if isinstance(a, tuple):
        return ("tuple",) + tuple(type(x) for x in a)
    return type(a)
