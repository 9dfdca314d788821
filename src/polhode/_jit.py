"""The one place where polhode's numba policy is set.

Every compiled kernel in :mod:`polhode.core` is decorated with :func:`kernel` (serial) or
:func:`parallel_kernel` (``prange`` loops). The policy:

* cached on disk, keyed on the package version and a hash of every kernel source
  (:mod:`polhode._kernel_cache`), so that a second process starts in well under a second and
  never runs machine code compiled from other sources;
* ``fastmath=False``: IEEE semantics, so results are bit-reproducible and NaN checks work (LLVM
  fuses no ``a * b + c`` by itself; a kernel that wants the fused operation writes it,
  :func:`polhode.core.fma.fma`, which rounds the same way on every machine);
* ``error_model="numpy"``: no Python exception machinery inside hot loops (inputs are
  validated at the public edge, never inside kernels);
* ``nogil=True``: kernels release the GIL so threads can run them side by side.

Set the environment variable ``NUMBA_DISABLE_JIT=1`` to run every kernel as plain Python
(for debugging with pdb and for line coverage); numba honours it for all decorators here.
"""
from __future__ import annotations

import contextlib
import signal
import threading
import warnings
from typing import Any

from numba import njit, prange  # noqa: F401  (prange re-exported for kernels)
from numba.core.errors import NumbaExperimentalFeatureWarning
from numba.extending import intrinsic as _numba_intrinsic

from . import _kernel_cache

# Commanded-torque callables travel into the kernels as numba first-class functions (see
# polhode.models.equations); numba flags that feature as experimental on every compile and load.
warnings.filterwarnings("ignore", message="First-class function type feature is experimental",
                        category=NumbaExperimentalFeatureWarning)

# numba's own cache stays off: _kernel_cache.attach gives each dispatcher the keyed one
#: the options of every kernel (also those of the implementations given to
#: :func:`numba.extending.overload`, :mod:`polhode.models.equations`)
KERNEL_OPTIONS: Any = dict(cache=False, fastmath=False, error_model="numpy", nogil=True)

#: :func:`numba.extending.intrinsic` (the same object), typed as ``Any`` like the kernels: numba's
#: stub types a call of an intrinsic as a Python call of its definition (the typing context
#: first, never returning), but kernels call it with the arguments after the typing context
intrinsic: Any = _numba_intrinsic


def _compile(func, opts):
    return _kernel_cache.attach(njit(**opts)(func))


def kernel(func=None, **overrides):
    """Compile ``func`` with polhode's serial policy (see module docstring)."""
    opts = {**KERNEL_OPTIONS, **overrides}
    if func is None:
        return lambda f: _compile(f, opts)
    return _compile(func, opts)


def parallel_kernel(func=None, **overrides):
    """Compile ``func`` with polhode's policy and ``parallel=True`` (for ``prange`` loops)."""
    opts = {**KERNEL_OPTIONS, "parallel": True, **overrides}
    if func is None:
        return lambda f: _compile(f, opts)
    return _compile(func, opts)


_ENTRY_POINTS: dict = {}


@contextlib.contextmanager
def interrupts_deferred():
    """Hold back Ctrl-C (SIGINT) until the block ends, then raise ``KeyboardInterrupt``.

    A compiled kernel cannot be interrupted anyway (Python handles signals between bytecodes,
    so Ctrl-C takes effect when the kernel returns); but numba's unboxing of the first-class
    torque functions calls back into Python, and a ``KeyboardInterrupt`` raised there came out
    as ``TypeError: _get_wrapper_address() missing 1 required positional argument`` (45 in
    about 2000 interrupts timed at random), which escaped the campaigns' resume message. Only
    in the main thread with Python's default SIGINT handler; elsewhere the block runs as is.
    """
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        yield
        return
    caught = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def call(dispatcher, *args, literal=None):
    """Call a compiled kernel with its literal arguments (those it passes to
    ``numba.literally``: the model's structure code, flags) typed as numba literals, without
    numba's per-call re-typing.

    Calling a kernel that uses ``numba.literally`` from Python makes numba type it afresh on
    every call (tens of milliseconds) before it finds the cached machine code. Here the
    signature is built once per (kernel, argument types) and the compiled entry point is called
    directly (microseconds). The literal positions are read from the kernel's source
    (:func:`literal_positions`); ``literal``, if given, must name the same positions. With
    ``NUMBA_DISABLE_JIT=1`` the plain Python function is called.
    """
    found = _entry(dispatcher, args, literal)
    if found is None:
        return dispatcher(*args)
    entry, callbacks = found
    if not callbacks:
        return entry(*args)
    with interrupts_deferred():
        return entry(*args)


def call_threaded(dispatcher, *args, shares):
    """:func:`call` of a kernel whose last two parameters are ``first, every`` (the share
    ``first`` of ``every`` equal shares of its work), with the ``shares`` shares on as many
    threads side by side: the kernels release the GIL (``nogil``), so this is the parallel
    loop of ``prange`` without its compilation (seconds for each kernel). The kernel is
    compiled (or loaded) once, in the calling thread; Ctrl-C takes effect when every share has
    returned, as for one kernel call (:func:`interrupts_deferred`)."""
    from concurrent.futures import ThreadPoolExecutor

    shares = max(1, int(shares))
    found = _entry(dispatcher, args + (0, shares), None)
    if found is None:
        for k in range(shares):
            dispatcher(*args, k, shares)
        return
    entry = found[0]
    with interrupts_deferred():
        if shares == 1:
            entry(*args, 0, 1)
            return
        with ThreadPoolExecutor(shares - 1, thread_name_prefix="polhode") as pool:
            futures = [pool.submit(entry, *args, k, shares) for k in range(1, shares)]
            entry(*args, 0, shares)
            for f in futures:
                f.result()


def _entry(dispatcher, args, literal):
    """``(entry point, whether unboxing calls back into Python)`` of ``dispatcher`` for
    ``args`` (compiled or loaded on the first call), or None without the JIT."""
    from numba import typeof, types
    from numba.core.registry import CPUDispatcher

    if not isinstance(dispatcher, CPUDispatcher):
        return None
    positions = literal_positions(dispatcher)
    if literal is not None and tuple(literal) != positions:
        raise ValueError(f"literal: {dispatcher.py_func.__name__} takes its literals at "
                         f"positions {positions}, not {tuple(literal)}")
    literal = positions
    key = (dispatcher,) + tuple(a if i in literal else _fast_key(a) for i, a in enumerate(args))
    found = _ENTRY_POINTS.get(key)
    if found is None:
        sig = tuple(types.literal(a) if i in literal else typeof(a) for i, a in enumerate(args))
        dispatcher.compile(sig)
        # a tuple argument is the torque functions, whose unboxing calls back into Python
        # (ignore: numba's CompileResult is a namedtuple of fields listed at run time, unseen
        # by mypy)
        found = _ENTRY_POINTS[key] = (dispatcher.overloads[sig].entry_point,  # type: ignore[attr-defined]
                                      any(isinstance(a, tuple) for a in args))
    return found


_LITERALS: dict = {}


def literal_positions(dispatcher):
    """Positions of the parameters that ``dispatcher``'s Python source passes to
    ``numba.literally(name)`` (read once with :mod:`ast`)."""
    found = _LITERALS.get(dispatcher)
    if found is None:
        import ast
        import inspect
        import textwrap

        func = getattr(dispatcher, "py_func", dispatcher)
        tree = ast.parse(textwrap.dedent(inspect.getsource(func)))
        names = {node.args[0].id for node in ast.walk(tree)
                 if isinstance(node, ast.Call) and getattr(node.func, "id", getattr(
                     node.func, "attr", None)) == "literally"
                 and node.args and isinstance(node.args[0], ast.Name)}
        params = list(inspect.signature(func).parameters)
        found = _LITERALS[dispatcher] = tuple(i for i, p in enumerate(params) if p in names)
    return found


def _fast_key(a):
    """What determines numba's type of ``a``, computed cheaply (numba.typeof costs ~30 us)."""
    import numpy as np

    if isinstance(a, np.ndarray):
        return (a.dtype.str, a.ndim, a.flags.c_contiguous, a.flags.f_contiguous,
                a.flags.writeable, a.flags.aligned)
    if isinstance(a, tuple):            # the torque callables and device entries: (fns, fns)
        return ("tuple",) + tuple(_fast_key(x) if isinstance(x, tuple) else type(x) for x in a)
    return type(a)
