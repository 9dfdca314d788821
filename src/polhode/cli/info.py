"""``polhode info``: versions, JIT status, the CPU numba compiles for and the kernel cache."""
from __future__ import annotations


def cmd_info(args):
    import platform

    import numba
    import numpy
    import scipy
    from numba.core import config

    from .. import _kernel_cache
    from .._version import __version__

    cpu, features = _kernel_cache.compile_target()
    simd = [f for f in features if f.startswith(("avx", "fma", "sse4"))]
    lines = [f"polhode {__version__}", f"python {platform.python_version()}",
             f"numpy {numpy.__version__}", f"scipy {scipy.__version__}",
             f"numba {numba.__version__}",
             # (ignores: numba.config sets its options at import, by name, unseen by mypy)
             f"JIT: {'disabled (NUMBA_DISABLE_JIT=1)' if config.DISABLE_JIT else 'enabled'}",  # type: ignore[attr-defined]
             f"compiles for: {cpu} ({', '.join(simd) or 'no SIMD extensions'}; "
             f"{len(features)} CPU features in all)",
             f"kernel cache: {_kernel_cache.cache_dir()} "
             f"({_kernel_cache.size_in_bytes() / 2**20:.1f} MiB; key = version + hash of "
             f"{len(_kernel_cache.kernel_sources())} kernel sources)",
             f"threads: {numba.config.NUMBA_NUM_THREADS}"]  # type: ignore[attr-defined]
    print("\n".join(lines))
    return 0


def register(subparsers):
    """Add ``info`` to an ``argparse`` sub-parser collection; returns the new parser."""
    i = subparsers.add_parser("info", help="versions, JIT status and cache")
    i.set_defaults(func=cmd_info)
    return i
