"""Running extremes for the accumulators of the compiled reductions: ``acc = running_min(x, acc)``.

``running_min(x, old)`` is ``x if x < old else old`` (a NaN ``x`` leaves ``old``) and
``running_max`` its mirror, each plus ``0.0``. The addition is the point: a store of
``x if x < acc[k] else acc[k]`` into ``acc[k]`` is a store of a select of the stored value,
which LLVM (22, llvmlite 0.50) folds into a masked store (``vmaskmovpd``) when it vectorises a
loop over the lanes of a batch; on AMD processors that instruction takes tens of cycles per
vector, more than the rest of a reduction step. ``+ 0.0`` is not an identity in IEEE arithmetic
(``-0.0 + 0.0 = +0.0``), so LLVM keeps it (polhode compiles without fast-math), the stored value
is no longer a select of the load, and the update is one ``vminpd`` (``vmaxpd``) and an add
(``docs/performance-notes.md``). The only value it changes is a ``-0.0`` result, to ``+0.0``.

LLVM's own ``minnum`` (C99 ``fmin``) does not help: its NaN handling is lowered to a select of
the stored value, folded the same way.
"""
from __future__ import annotations

from .._jit import kernel


@kernel(forceinline=True)
def running_min(x, old):
    """``x`` where ``x < old``, else ``old`` (also for a NaN ``x``); ``-0.0`` comes back as
    ``+0.0``. float64."""
    return (x if x < old else old) + 0.0


@kernel(forceinline=True)
def running_max(x, old):
    """``x`` where ``x > old``, else ``old`` (also for a NaN ``x``); ``-0.0`` comes back as
    ``+0.0``. float64."""
    return (x if x > old else old) + 0.0
