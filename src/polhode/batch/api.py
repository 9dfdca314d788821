"""``polhode.batch.simulate``: many runs of one spacecraft shape, reduced on the fly."""
from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from ..spacecraft import Spacecraft
    from .result import BatchResult

from . import campaign
from . import spec as S
from .result import DEFAULT_REDUCE


def simulate(spacecraft: Spacecraft | ArrayLike, omega0: ArrayLike, t_final: float, *,
             q0: ArrayLike | None = None, method: str = "rk4", dt: float | None = None,
             rtol: float = 1e-10, atol: float = 1e-12, max_steps: int = 10**8,
             vary: dict | None = None, reduce: str | Sequence[str] = DEFAULT_REDUCE,
             axis: ArrayLike | int | None = None, settle_tol: float = math.radians(1.0),
             sample_dt: float | None = None, reduce_dt: float | None = None,
             until_settled: bool = False, chunk_size: int | None = None, client=None,
             scheduler: str | None = None, store: str | os.PathLike | None = None,
             progress: bool | None = None, on_chunk=None,
             threads: int | None = None) -> BatchResult:
    """Integrate N runs of ``spacecraft`` in one compiled parallel call per chunk.

    Every run integrates the full model of :func:`polhode.simulate` (same right-hand side, same
    integrator arithmetic: with the same ``dt`` an RK4 run is bit-identical to the single run)
    and is folded into per-run numbers as it goes, so memory is O(N), not O(N x steps).

    Parameters
    ----------
    spacecraft : Spacecraft or array_like
        The nominal model (an inertia alone is a torque-free rigid body).
    omega0 : (N, 3) or (3,) array_like
        Initial body rates omega_BN_B, rad/s; a (3,) vector is shared by all runs.
    t_final : float
        End time, s.
    q0 : (N, 4) or (4,) array_like, optional
        Initial attitudes q_NB, scalar first (default identity).
    method : {"rk4", "dop853"}
        Fixed-step RK4 (``dt``; reductions after every step) or adaptive DOP853 (``rtol``,
        ``atol``; reductions at the output times, every ``reduce_dt``, default
        ``t_final / 1000``).
    dt : float, optional
        RK4 step, s. Default ``0.02 / r`` with ``r`` the fastest rate of the models over the runs,
        and a given step is refused when it would make a decaying mode grow: the rules of
        :func:`polhode.simulate` (:func:`polhode.planning.default_step`,
        :func:`~polhode.planning.check_step`).
    vary : dict, optional
        Per-run values, each with N rows: ``"inertia"`` (N, 3) principal moments or (N, 3, 3)
        tensors, kg m^2; ``"wheel_speed"`` (N, nw) rad/s; ``"gimbal_angle"`` (N, nc) rad;
        ``"damper_rate"`` (N, 3) rad/s; ``"damper_inertia"``, ``"damper_viscosity"`` (N,) in
        kg m^2 and N m s; ``"devices[i].<field>"`` (N,) or (N, ...) a field of the spacecraft's
        device ``i`` (its units; e.g. ``"devices[0].damping"``), each run's device made by
        ``dataclasses.replace`` and checked by the device itself. Each run must be physical
        (positive-definite inertia, triangle inequality, fuel and wheel inertias below the
        moments, the devices' own rules): else ``ValueError`` naming the run.
    reduce : sequence of str
        What to compute per run (see :data:`polhode.batch.REDUCTIONS`): ``"final"`` (final
        state), ``"spin_axis"``, ``"spin_sense"``, ``"max_nutation"``, ``"nutation"`` (final),
        ``"settle_time"``, ``"flips"``, ``"drift"``, ``"orbit_angle"`` (gravity gradient only).
    axis : {1, 2, 3} or (3,) array_like, optional
        Reference body axis of the nutation, flip and sense reductions; default the major
        principal axis of the nominal inertia.
    settle_tol : float
        Angle (rad) between H and the axis line within which a run counts as settled.
    sample_dt : float, optional
        Also keep every run's state every ``sample_dt`` s (``samples`` (N, M, ny), ``t`` (M,)):
        memory O(N x M). RK4 needs it to be a whole number of steps.
    until_settled : bool
        End each run at the first RK4 step, or the first DOP853 output time (the ``reduce_dt``
        grid), where H is within ``settle_tol`` of the axis line (its final state and
        ``settle_time`` are then those of that moment; a decaying
        nutation may dip inside the tolerance before it stays there). For
        dissipative models whose nutation then only decays, e.g. the capture of the final spin
        sense by the major axis (slides 27-30), this saves the rest of the run.
    chunk_size : int, optional
        Runs per compiled call / Dask task / stored chunk.
    client : distributed.Client, optional
        Run the chunks on this Dask cluster. ``scheduler``: the address of one to connect to
        (fails within seconds if nothing answers). Neither: run here; Dask is not imported.
    store : path, optional
        Directory of a resumable campaign: each finished chunk is written at once (atomically)
        with a manifest of the inputs' hash; rerunning the same call resumes, and a store made by
        other inputs is refused with a ``ValueError``.
    progress : bool, optional
        Progress bar on stderr; default only when stderr is a terminal.
    on_chunk : callable, optional
        ``on_chunk(index, start, stop)`` after each chunk is finished and stored.
    threads : int, optional
        numba threads for the compiled loop (results do not depend on it).

    Returns
    -------
    BatchResult
        Per-run fields (``result.max_nutation``, ``result["flips"]``...), ``final_q``,
        ``final_omega``; ``info`` records how the runs were made.

    Examples
    --------
    Spins about the intermediate axis of diag(10, 30, 20) flip over and over (slide 26), the
    more often the further they start from it:

    >>> import numpy as np
    >>> from polhode import Spacecraft, batch
    >>> w0 = [[0.01, 0.0, 1.0], [0.001, 0.0, 1.0]]
    >>> res = batch.simulate(Spacecraft([10.0, 30.0, 20.0]), w0, 60.0, dt=0.01, axis=3,
    ...                      reduce=("flips", "drift"))
    >>> bool(res.flips[0] > res.flips[1] > 0), bool(np.all(res.energy_drift < 1e-9))
    (True, True)
    """
    spec = S.build(spacecraft, omega0, t_final, q0=q0, method=method, dt=dt, rtol=rtol, atol=atol,
                   max_steps=max_steps, vary=vary, reduce=reduce, axis=axis,
                   settle_tol=settle_tol, sample_dt=sample_dt, reduce_dt=reduce_dt,
                   until_settled=until_settled)
    return campaign.run(spec, chunk_size=chunk_size, client=client, scheduler=scheduler,
                        store=store, progress=progress, on_chunk=on_chunk, threads=threads)
