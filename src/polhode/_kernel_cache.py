"""Where polhode's compiled kernels are cached, keyed so that the cache cannot be stale.

numba's own on-disk cache (``cache=True``) stamps each function's cache entry with the source
file that defines it, and nothing else. A kernel that calls a kernel of another module, or reads a
constant from one, is compiled with that code frozen in; when the other module changes (a
``git pull`` on an editable install), numba still loads the old machine code: wrong results and no
error. polhode therefore keys the whole cache on

* the package version, the numba version and
* a SHA-256 of every kernel source: the files of :data:`KERNEL_PACKAGES` and
  :data:`KERNEL_MODULES`, the only places where kernels may be defined (:func:`attach` refuses
  any other file; ``tests/test_kernel_cache.py`` checks that these files import no other polhode
  module, whose constants could otherwise be frozen in unseen),

and gives each key its own directory, ``<root>/<version>-numba<version>-<hash>``. An edit to
any kernel source gives a new key, hence an empty directory and a fresh compile; going back to
an earlier checkout finds that checkout's directory again. Within a key, numba's per-function
index still checks the bytecode, the signature and the target CPU (name and features), so one
directory serves several processors.

The root is the first writable one of ``$POLHODE_CACHE_DIR``, ``$NUMBA_CACHE_DIR/polhode``,
``$XDG_CACHE_HOME/polhode`` (default ``~/.cache/polhode``) and ``<tmp>/polhode-<user>``.
``polhode info`` prints the directory in use and the CPU features that numba compiles for.

**Devices of the model interface** (:mod:`polhode.models.interface`) live outside these sources,
in the user's own files. Their compiled functions are cached under ``<key directory>/devices/``,
one directory per *device key* (:func:`function_key`): a SHA-256 of the source file of each
function and, followed through the names its code reads, of every function and module it calls
or reads (the file of each, wherever it lives, but polhode's kernel sources, already in the key
above) and of the plain constants it reads (their values). An edit to the device's file, or to
a helper it calls in another file, gives a new directory; polhode's own sources and versions are
in the directory above. A function that cannot be keyed so (a closure, code without a source
file: typed at a prompt or made by ``exec``) is compiled in each process, as before.
"""
from __future__ import annotations

import getpass
import hashlib
import os
import sys
import tempfile
import types
import warnings
from functools import lru_cache
from pathlib import Path
from typing import cast

from numba.core.caching import CompileResultCacheImpl, FunctionCache, _CacheLocator
from numba.core.errors import NumbaWarning

#: sub-packages of polhode whose every module is a kernel source
KERNEL_PACKAGES = ("core", "models", "integrators")
#: single modules of polhode that are kernel sources (the numba policy, this cache, the version)
KERNEL_MODULES = ("_jit.py", "_kernel_cache.py", "_version.py", "_validate.py", "constants.py")

_PACKAGE = Path(__file__).resolve().parent


def kernel_sources() -> list[Path]:
    """Every file whose content goes into the cache key, sorted by its path in the package."""
    files = [_PACKAGE / m for m in KERNEL_MODULES]
    for pkg in KERNEL_PACKAGES:
        files.extend((_PACKAGE / pkg).glob("*.py"))
    return sorted((f for f in files if f.is_file()),
                  key=lambda f: f.relative_to(_PACKAGE).as_posix())


@lru_cache(maxsize=None)
def source_key() -> str:
    """``<polhode version>-numba<numba version>-<16 hex digits of the sources' SHA-256>``."""
    import numba

    from ._version import __version__

    h = hashlib.sha256()
    for f in kernel_sources():
        h.update(f.relative_to(_PACKAGE).as_posix().encode() + b"\0")
        h.update(f.read_bytes() + b"\0")
    return f"{__version__}-numba{numba.__version__}-{h.hexdigest()[:16]}"


def _candidate_roots() -> list[Path]:
    roots = []
    if os.environ.get("POLHODE_CACHE_DIR"):
        roots.append(Path(os.environ["POLHODE_CACHE_DIR"]))
    if os.environ.get("NUMBA_CACHE_DIR"):
        roots.append(Path(os.environ["NUMBA_CACHE_DIR"]) / "polhode")
    xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    roots.append(Path(xdg) / "polhode")
    try:
        user = getpass.getuser()
    except Exception:  # no user name (some containers): the uid will do
        user = str(os.getuid()) if hasattr(os, "getuid") else "user"
    roots.append(Path(tempfile.gettempdir()) / f"polhode-{user}")
    return roots


@lru_cache(maxsize=None)
def cache_dir() -> Path:
    """The directory of this source key under the first writable root (created if needed)."""
    key = source_key()
    for root in _candidate_roots():
        path = root / key
        try:
            path.mkdir(parents=True, exist_ok=True)
            tempfile.TemporaryFile(dir=path).close()
        except OSError:
            continue
        return path
    raise RuntimeError("polhode: no writable directory for the kernel cache among "
                       + ", ".join(str(r) for r in _candidate_roots())
                       + " (set POLHODE_CACHE_DIR)")


class _KeyedLocator(_CacheLocator):
    """numba cache locator: one directory per source key, the key as every file's stamp."""

    def __init__(self, py_func, py_file):
        self._lineno = py_func.__code__.co_firstlineno
        rel = Path(py_file).resolve().relative_to(_PACKAGE)
        self._cache_path = str(cache_dir() / rel.parent.as_posix().replace("/", "."))

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return source_key()

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        return cls(py_func, py_file)


class _KeyedImpl(CompileResultCacheImpl):
    _locator_classes = [_KeyedLocator]


class KernelCache(FunctionCache):
    """numba's function cache with :class:`_KeyedLocator` (see the module docstring)."""

    _impl_class = _KeyedImpl


def size_in_bytes() -> int:
    """Bytes of compiled code in this key's directory."""
    return sum(f.stat().st_size for f in cache_dir().rglob("*") if f.is_file())


def compile_target() -> tuple[str, list[str]]:
    """The CPU name and the enabled CPU features numba compiles for (``NUMBA_CPU_NAME`` and
    ``NUMBA_CPU_FEATURES`` where set, else the host's, as numba's code generator takes them)."""
    from llvmlite import binding as llvm
    from numba.core import config

    name = getattr(config, "CPU_NAME", None) or llvm.get_host_cpu_name()
    flat = getattr(config, "CPU_FEATURES", None)
    if flat is None:
        flat = llvm.get_host_cpu_features().flatten()
    return name, sorted(f[1:] for f in flat.split(",") if f.startswith("+"))


def is_kernel_source(py_file: str) -> bool:
    """Whether ``py_file`` is one of :func:`kernel_sources`."""
    try:
        rel = Path(py_file).resolve().relative_to(_PACKAGE)
    except ValueError:
        return False
    parts = rel.parts
    return (len(parts) == 1 and parts[0] in KERNEL_MODULES) or (
        len(parts) == 2 and parts[0] in KERNEL_PACKAGES and parts[1].endswith(".py"))


def attach(dispatcher):
    """Give a numba dispatcher (compiled with ``cache=False``) the keyed on-disk cache.

    Raises ``ValueError`` for a function defined outside the kernel sources: its code would not
    be in the key. With ``NUMBA_DISABLE_JIT=1`` (a plain function, no dispatcher) nothing is done.
    """
    py_func = getattr(dispatcher, "py_func", None)
    if py_func is None:
        return dispatcher
    py_file = sys.modules[py_func.__module__].__file__ if py_func.__module__ in sys.modules \
        else py_func.__code__.co_filename
    if not is_kernel_source(cast(str, py_file)):    # (cast: never None for a kernel's module)
        raise ValueError(f"kernel {py_func.__qualname__!r} is defined in {py_file}: polhode's "
                         f"kernels live in polhode.{{{','.join(KERNEL_PACKAGES)}}} or "
                         f"{', '.join(KERNEL_MODULES)} (the sources of the cache key)")
    dispatcher._cache = KernelCache(py_func)
    return dispatcher


# ------------------------------------------------------------------------------ devices
#: the plain values whose ``repr`` goes into a device key when the device's code reads them
_CONSTANTS = (bool, int, float, complex, str, bytes, type(None))


def _is_constant(v) -> bool:
    return isinstance(v, _CONSTANTS) or (isinstance(v, tuple) and all(map(_is_constant, v)))


def function_key(*functions) -> str | None:
    """32 hex digits of a SHA-256 over the sources that ``functions`` (plain Python functions,
    as a device of the model interface gives them) compile from, or None where they cannot be
    keyed: a closure (its cells are values, not source) or code without a source file.

    Followed through the global names each code object reads (nested code included): a
    function or numba dispatcher gives its source file and is followed in turn; a module gives
    its file (``helpers.f`` reads ``helpers``); a number, string or tuple of them gives its
    ``repr`` (a constant imported from elsewhere is frozen into the machine code). Files of
    polhode's kernel sources are left out: they are in :func:`source_key` already. Anything
    else (a numpy function, a class) is resolved by numba from its own version, which is in the
    key of the directory above."""
    h = hashlib.sha256()
    files: set = set()
    seen: set = set()

    def add_file(path) -> bool:
        if not path or not os.path.isfile(path):
            return False
        if path not in files and not is_kernel_source(path):
            files.add(path)
            h.update(Path(path).read_bytes() + b"\0")
        return True

    def visit_code(code, globs) -> bool:
        for name in code.co_names:
            if name in globs and not visit_value(name, globs[name]):
                return False
        return all(visit_code(c, globs) for c in code.co_consts if isinstance(c, types.CodeType))

    def visit_value(name, v) -> bool:
        if _is_constant(v):
            h.update(f"{name}={v!r}\0".encode())
            return True
        if isinstance(v, types.ModuleType):
            add_file(getattr(v, "__file__", None))      # a built-in module has none: its version
            return True
        f = getattr(v, "py_func", None) or getattr(v, "__wrapped__", None) or v
        if not isinstance(f, types.FunctionType) or id(f) in seen:
            return True
        seen.add(id(f))
        h.update(f"{f.__module__}.{f.__qualname__}\0".encode())
        if is_kernel_source(f.__code__.co_filename):
            return True                     # polhode's kernel: in the key above, with its callees
        if f.__closure__ is not None or not add_file(f.__code__.co_filename):
            return False
        return visit_code(f.__code__, f.__globals__)

    for f in functions:
        if not visit_value(getattr(f, "__name__", "?"), f):
            return None
    return h.hexdigest()[:32]


def device_dir(key: str) -> Path:
    """The directory of a device key (:func:`function_key`) in this source key's directory."""
    return cache_dir() / "devices" / key


_DEVICE_KEYS: dict = {}     # py_func -> (directory, key), read by _DeviceLocator


class _DeviceLocator(_CacheLocator):
    """numba cache locator of a device's function: the directory of its device key, the key as
    its stamp."""

    def __init__(self, py_func, py_file, path, key):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path, self._key = path, key

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return self._key

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        found = _DEVICE_KEYS.get(py_func)
        return None if found is None else cls(py_func, py_file, *found)


class _DeviceImpl(CompileResultCacheImpl):
    # (ignore: mypy infers numba's unannotated list as constructors (py_func, py_file); numba
    # makes each locator with its from_function)
    _locator_classes = [_DeviceLocator]  # type: ignore[list-item]

    def check_cachable(self, cres):
        # code numba cannot cache (a large global array): compiled in each process, as before,
        # without numba's warning (an error under pytest's -W error)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NumbaWarning)
            return super().check_cachable(cres)


class DeviceCache(FunctionCache):
    """numba's function cache in the directory of a device key (:func:`attach_device`)."""

    _impl_class = _DeviceImpl


def attach_device(compiled, key: str):
    """Give a numba dispatcher, or a C callback made with ``numba.core.ccallback.CFunc`` (before
    its ``compile()``), the on-disk cache of the device key ``key`` (:func:`function_key`)."""
    py_func = getattr(compiled, "py_func", None) or compiled.__wrapped__
    _DEVICE_KEYS[py_func] = (str(device_dir(key)), key)
    compiled._cache = DeviceCache(py_func)
    return compiled
