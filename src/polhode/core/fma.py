"""Fused multiply-add for the compiled kernels: ``fma(a, b, c) = a * b + c`` with one rounding.

polhode compiles with ``fastmath=False`` (:mod:`polhode._jit`), so LLVM never fuses ``a * b + c``
on its own and every kernel's arithmetic is fixed by its source. Where a kernel wants the fused
operation, it says so with this intrinsic, which lowers to LLVM's ``llvm.fma.f64``: IEEE 754-2008
``fusedMultiplyAdd``, the exact ``a * b + c`` rounded once to nearest (one ``vfmadd`` instruction on
x86-64 with FMA3, a correctly rounded library call elsewhere). Results are therefore the same on
every machine, and the C references reproduce them bit for bit with C99's ``fma()``.

With ``NUMBA_DISABLE_JIT=1`` the pure-Python twin computes the same correctly rounded value
(``math.fma`` where Python has it, 3.13+; else exactly in rationals, for finite arguments).
"""
from __future__ import annotations

import math
from fractions import Fraction

from llvmlite import ir
from numba import config, types

from .._jit import intrinsic


@intrinsic
def fma(typingctx, a, b, c):
    """``a * b + c`` rounded once (float64 arguments; integers are converted)."""
    if not all(isinstance(x, (types.Float, types.Integer)) for x in (a, b, c)):
        return None
    sig = types.float64(a, b, c)

    def codegen(context, builder, signature, args):
        vals = [context.cast(builder, v, t, types.float64)
                for v, t in zip(args, signature.args, strict=True)]
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, vals)

    return sig, codegen


def fma_python(a, b, c):
    """The correctly rounded ``a * b + c`` in plain Python (the twin of :func:`fma`)."""
    a, b, c = float(a), float(b), float(c)
    if hasattr(math, "fma"):                    # Python 3.13+
        return math.fma(a, b, c)
    if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(c)):
        return a * b + c                        # inf / nan: the fused and plain results agree
    exact = Fraction(a) * Fraction(b) + Fraction(c)
    if exact == 0:                              # the sign of an exact zero, as IEEE rounds it
        return a * b + c
    try:
        return float(exact)                     # int / int: rounded to nearest, once
    except OverflowError:                       # beyond the float range: IEEE gives +-inf
        return math.inf if exact > 0 else -math.inf


# (ignore: numba.config sets its options at import, by name, unseen by mypy)
if config.DISABLE_JIT:  # type: ignore[attr-defined]  # NUMBA_DISABLE_JIT=1: plain Python kernels
    fma = fma_python                            # noqa: F811
