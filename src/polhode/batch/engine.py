"""Run a :class:`~polhode.batch.spec.BatchSpec` (or a part of it) through the compiled batch
kernels of :mod:`polhode.integrators.batch`: one parallel call per part."""
from __future__ import annotations

import numba
import numpy as np

from .. import planning
from .._jit import call, call_threaded
from ..core import layout as L
from ..integrators import batch as K
from ..integrators import batch_rigid as BR
from ..integrators import batch_soa as SOA
from ..integrators import rk4_rigid as RIGID
from ..models import equations as E
from .result import fields_for

#: trajectories per SIMD block of the structure-of-arrays kernel (measured best on AVX2/512)
SOA_LANES = 64
#: smallest batch (or chunk) sent to the structure-of-arrays kernel: it is compiled once per model
#: shape and set of reductions (about 10 s cold), which a small batch would not earn back
SOA_MIN_RUNS = 256


def _soa_eligible(spec):
    """The structure-of-arrays fast path (:mod:`polhode.integrators.batch_soa`, vectorised across
    runs) serves RK4 batches without per-run samples, with one model for all runs, every reduction
    and ``until_settled`` included, from ``SOA_MIN_RUNS`` runs: bit-identical to the per-run
    kernel, 2.5-4x faster (``benchmarks/bench_batch_soa.py``, ``docs/batch.md``)."""
    return (spec.method == "rk4" and not spec.keep_samples and spec.n_runs >= SOA_MIN_RUNS
            and spec.fpar.ndim == 2 and spec.fpar.shape[0] > 0
            and bool(np.all(spec.fpar == spec.fpar[0])))


def _shares(n_runs):
    """Threads for a SoA batch of ``n_runs``: numba's thread count, at most one per block."""
    return min(numba.get_num_threads(), -(-n_runs // SOA_LANES))


def _run_rigid(spec, model, cos_tol, y_final, fred, ired, samples):
    """RK4 of a rigid body (``spec.rigid`` flags): :mod:`polhode.integrators.batch_rigid`, any
    number of runs, per-run parameters as lanes, samples included."""
    found = RIGID.plan_rows(model, spec.fpar, spec.y0)
    if found is None:
        raise RuntimeError("batch: the rigid-body kernel was planned for runs it cannot take")
    if spec.fpar.shape[1] != BR.fpar_rows(model.structure):
        raise RuntimeError("batch: parameter rows do not match the rigid-body kernel's block")
    par = np.ascontiguousarray(found[0])
    y_soa = np.ascontiguousarray(spec.y0.T)
    out_soa = np.empty_like(y_soa)
    call_threaded(BR.rk4_blocks_rigid, y_soa, par, np.ascontiguousarray(spec.fpar),
                  model.ipar, model.fns, model.structure, spec.rigid, spec.dt, spec.n_steps,
                  spec.last_dt, SOA_LANES, spec.axis, cos_tol, spec.flags,
                  spec.stride if spec.keep_samples else 0, out_soa, fred, ired, samples,
                  shares=_shares(spec.n_runs))
    y_final[:] = out_soa.T


def run_part(spec, threads=None):
    """Integrate every run of ``spec``; returns ``{field: (n, ...) array}`` (and ``samples``).

    ``threads``: numba threads for this call (default: numba's current setting). Results do not
    depend on it.
    """
    import numba

    old = None
    if threads is not None:
        old = numba.get_num_threads()
        numba.set_num_threads(int(threads))
    try:
        return _run(spec)
    finally:
        if old is not None:
            numba.set_num_threads(old)


def _run(spec):
    model = planning.pack(spec.spacecraft)
    model = model._replace(structure=E.with_diagonal_bits(model.structure, spec.fpar))
    n, ny = spec.y0.shape
    y_final = np.empty((n, ny))
    fred = np.empty((n, K.N_FRED))
    ired = np.empty((n, K.N_IRED), dtype=np.int64)
    m = spec.t_out.shape[0]
    samples = np.empty((n, m, ny) if spec.keep_samples else (1, 1, ny))
    cos_tol = float(np.cos(spec.settle_tol))
    if n and spec.rigid >= 0:
        _run_rigid(spec, model, cos_tol, y_final, fred, ired, samples)
    elif n and _soa_eligible(spec):
        y_soa = np.ascontiguousarray(spec.y0.T)
        if y_soa.shape[0] != L.structure_size(model.structure):      # the kernel trusts its sizes
            raise RuntimeError(f"batch: state size {y_soa.shape[0]} does not match the model "
                               f"shape ({L.structure_size(model.structure)})")
        out_soa = np.empty_like(y_soa)
        call_threaded(SOA.rk4_blocks_generic, y_soa, np.ascontiguousarray(spec.fpar[0]),
                      model.ipar, model.tab, model.fns, model.structure, spec.dt, spec.n_steps,
                      spec.last_dt, SOA_LANES, out_soa, spec.axis, cos_tol, spec.flags, fred, ired,
                      shares=_shares(n))
        y_final[:] = out_soa.T
    elif n:
        if spec.method == "rk4":
            call(K.rk4_batch, spec.y0, spec.fpar, model.ipar, model.tab, *model.fns,
                 model.structure, spec.dt, spec.n_steps, spec.last_dt, spec.axis, cos_tol,
                 spec.flags,
                 spec.stride, y_final, fred, ired, samples)
        else:
            call(K.dop853_batch, spec.y0, spec.fpar, model.ipar, model.tab, *model.fns,
                 model.structure, spec.t_final, spec.t_out, spec.rtol, spec.atol, spec.max_steps,
                 spec.axis, cos_tol, spec.flags, y_final, fred, ired, samples, spec.keep_samples)
    out = {}
    columns = {
        "final_state": y_final,
        "spin_axis": ired[:, K.IR_AXIS].astype(np.int8),
        "spin_axis_sign": ired[:, K.IR_AXIS_SIGN].astype(np.int8),
        "spin_sense": ired[:, K.IR_SENSE].astype(np.int8),
        "max_nutation": fred[:, K.FR_MAX_NUTATION],
        "final_nutation": fred[:, K.FR_FINAL_NUTATION],
        "settle_time": fred[:, K.FR_SETTLE],
        "flips": ired[:, K.IR_FLIPS],
        "energy_drift": fred[:, K.FR_ENERGY_DRIFT],
        "momentum_drift": fred[:, K.FR_MOMENTUM_DRIFT],
        "max_orbit_angle": fred[:, K.FR_ORBIT_ANGLE],
        "status": ired[:, K.IR_STATUS].astype(np.int8),
    }
    for name in fields_for(spec.reduce):
        out[name] = np.ascontiguousarray(columns[name])
    if spec.keep_samples:
        out["samples"] = samples
    return out
