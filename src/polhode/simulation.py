"""``polhode.simulate``: validate, plan the kernel call (:mod:`polhode.planning`), call one compiled
integrator, wrap the result."""
from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from . import _validate as V
from . import planning
from ._jit import call
from .integrators import dop853 as _dop
from .integrators.splitting import splitting4 as _splitting4
from .mass.principal_axes import eigenframe
from .spacecraft import Spacecraft
from .trajectory import Trajectory

METHODS = ("dop853", "rk4", "splitting", "exact")
_STATUS = {_dop.OK: "ok", _dop.TOO_SMALL_STEP: "step size fell below round-off",
           _dop.MAX_STEPS: "max_steps reached"}


class IntegrationError(RuntimeError):
    """The integrator could not reach ``t_final`` (step size underflow or ``max_steps``)."""


def fixed_step_schedule(t_final, dt, sample_dt, dt_given):
    """Fixed-step schedule ``(dt, n_steps, last_dt, stride)`` with samples every ``stride``
    steps (``stride`` 0 when ``sample_dt`` is None: no samples). When ``sample_dt`` is not a whole
    number of steps, a given ``dt`` is an error and a default one is shortened to fit."""
    stride = 0
    if sample_dt is not None:
        if dt > sample_dt:
            if dt_given:
                raise ValueError(f"sample_dt: {sample_dt:g} s is smaller than dt = {dt:g} s")
            dt = sample_dt
        ratio = sample_dt / dt
        stride = int(round(ratio))
        if abs(ratio - stride) > 1e-9 * ratio:
            if dt_given:
                raise ValueError(f"sample_dt: must be a whole multiple of dt ({sample_dt:g} s is "
                                 f"{ratio:.6g} steps of {dt:g} s)")
            stride = int(math.ceil(ratio))
            dt = sample_dt / stride
    n_full = int(math.floor(t_final / dt * (1.0 + 1e-12)))
    rem = t_final - n_full * dt
    if rem > 1e-9 * dt:
        return dt, n_full + 1, rem, stride
    return dt, max(n_full, 1), dt if n_full else t_final, stride


def simulate(spacecraft: Spacecraft | ArrayLike, omega0: ArrayLike, t_final: float, *,
             q0: ArrayLike = (1.0, 0.0, 0.0, 0.0), method: str = "dop853",
             dt: float | None = None, rtol: float = 1e-10, atol: float = 1e-12,
             sample_dt: float | None = None, torques: Sequence = (), max_steps: int = 10**9,
             axes: str = "principal") -> Trajectory:
    """Integrate the attitude dynamics of ``spacecraft`` from t = 0 to ``t_final``.

    Parameters
    ----------
    spacecraft : Spacecraft or array_like
        The model; an inertia (3 moments or 3x3) is taken as a rigid torque-free body.
    omega0 : (3,) array_like
        Initial body rate omega_BN_B (rad/s).
    t_final : float
        End time (s), > 0.
    q0 : (4,) array_like
        Initial attitude q_NB, scalar first (default identity; normalised if slightly off).
    method : {"dop853", "rk4", "splitting", "exact"}
        ``dop853``: adaptive Dormand-Prince 8(5,3) with dense output (``rtol``, ``atol``);
        ``rk4``: fixed-step classical RK4 (``dt``); ``splitting``: 4th-order geometric integrator of
        the torque-free rigid body (``dt``), |H| exact to round-off; ``exact``: closed-form
        torque-free solution (:mod:`polhode.free`), any time in O(1).
    dt : float, optional
        Fixed step (s) for rk4 / splitting. Default: 0.02 / (the models' fastest rate,
        :func:`polhode.planning.default_step`), rounded so
        that ``sample_dt`` is a whole number of steps.
    rtol, atol : float
        Tolerances of dop853 (0 < rtol < 1, atol > 0).
    sample_dt : float, optional
        Output interval (s); default ``t_final / 1000``. Output is sampled: memory is
        O(t_final / sample_dt), independent of the number of steps.
    torques : sequence
        Extra torque models appended to the spacecraft's own.
    max_steps : int
        dop853 gives up after this many accepted steps (raises :class:`IntegrationError`).
    axes : {"principal", "body"}
        The variables rk4 integrates (results are always in body axes B). ``"principal"``:
        rates in the principal axes of ``I - sum_free I_R e e^T`` and each free wheel (no
        motor torque, no friction) by its constant absolute axial rate ``e . w + Omega``
        instead of Omega (without gravity gradient; with it, the principal axes of I). This is
        a constant linear change of variables, which RK4 commutes with (Runge-Kutta methods are
        affine-covariant; Hairer, Norsett & Wanner, *Solving ODEs I*, II.1), so both give the
        same trajectory to round-off; it is faster (diagonal products, and a free wheel leaves
        the chain of dependent operations). A rigid body, a gyrostat whose wheels all keep
        a constant state (free, or held by their motors), or a body with the viscous fuel ball,
        with at most a body torque and gravity gradient (not with the fuel ball), then takes
        the per-axis Euler equations of :mod:`polhode.integrators.rk4_rigid` (fewer operations,
        the same RK4 to round-off). ``"body"`` repeats the arithmetic of
        :func:`polhode.batch.simulate` bit for bit. Other methods ignore it (dop853's error
        norm is not invariant under the change, so it stays in B).

    Returns
    -------
    Trajectory
        Its ``info`` records the method, the number of steps and the wall time; for rk4 also
        ``dt``, ``axes`` and ``kernel`` (``"rigid"`` or ``"general"``).

    Examples
    --------
    >>> import polhode
    >>> sc = polhode.Spacecraft([10.0, 30.0, 20.0])
    >>> traj = polhode.simulate(sc, [0.0, 0.0, 6.283], 10.0, sample_dt=1.0)
    >>> traj.t.shape, traj.q.shape, traj.omega.shape
    ((11,), (11, 4), (11, 3))
    """
    if not isinstance(spacecraft, Spacecraft):
        spacecraft = Spacecraft(spacecraft)
    if torques:
        spacecraft = spacecraft.with_torques(torques)
    omega0 = V.vector3(omega0, "omega0")
    q0 = V.quaternion(q0, "q0")
    t_final = V.scalar(t_final, "t_final", positive=True)
    V.choice(method, "method", METHODS)
    V.choice(axes, "axes", ("principal", "body"))
    if sample_dt is not None:
        sample_dt = V.scalar(sample_dt, "sample_dt", positive=True)
        if sample_dt > t_final:
            raise ValueError(f"sample_dt: {sample_dt:g} s is longer than t_final = {t_final:g} s")
    if dt is not None:
        dt = V.scalar(dt, "dt", positive=True)
        if dt > t_final:
            raise ValueError(f"dt: {dt:g} s is longer than t_final = {t_final:g} s")
    rtol, atol, max_steps = V.integrator_tolerances(rtol, atol, max_steps)

    if method in ("splitting", "exact") and not spacecraft.is_rigid:
        raise ValueError(f"method: {method!r} solves the torque-free rigid body only; this "
                         "spacecraft has wheels, CMGs, a damper or torques (use 'dop853' or 'rk4')")
    info: dict[str, Any] = {"method": method}
    t0 = time.perf_counter()
    if method == "exact":
        traj = _simulate_exact(spacecraft, omega0, q0, t_final, sample_dt, info)
    elif method == "dop853":
        traj = _simulate_dop853(spacecraft, omega0, q0, t_final, sample_dt, rtol, atol,
                                max_steps, info)
    else:
        dt_given = dt is not None
        if method == "rk4" or not dt_given:
            rules = planning.step_rules(spacecraft, omega0)
            if dt is None:
                dt = planning.default_step(rules, t_final)
            elif method == "rk4":
                planning.check_step(rules, dt)
        dt, n_steps, last_dt, stride = fixed_step_schedule(
            t_final, dt, t_final / 1000.0 if sample_dt is None else sample_dt, dt_given)
        info.update(dt=dt, steps=n_steps)
        if method == "rk4":
            traj = _simulate_rk4(spacecraft, omega0, q0, dt, n_steps, last_dt, stride, info,
                                 principal=axes == "principal")
        else:
            traj = _simulate_splitting(spacecraft, omega0, q0, dt, n_steps, last_dt, stride, info)
    traj.info["wall_time_s"] = time.perf_counter() - t0
    _check_finite(traj, method)
    return traj


def _check_finite(traj, method):
    """Never hand back a silent NaN: a state that blew up is an error naming where and why."""
    arrays = [a for a in (traj.omega, traj.q, traj.wheel_speed, traj.gimbal_angle,
                          traj.damper_rate, traj.work) if a is not None and a.size]
    if all(np.isfinite(a).all() for a in arrays):          # the common case: one pass each
        return
    bad = np.zeros(len(traj.t), dtype=bool)
    for arr in arrays:
        bad |= ~np.all(np.isfinite(arr), axis=1)
    if np.any(bad):
        k = int(np.argmax(bad))
        hint = (f"the fixed step dt = {traj.info.get('dt'):g} s is too large for this model "
                "(a stiff damper or fast wheels): use a smaller dt or method='dop853'"
                if method in ("rk4", "splitting") else
                "the model's rates overflow; check the inputs' magnitudes")
        raise IntegrationError(f"{method}: the state became non-finite by t = {traj.t[k]:g} s; "
                               + hint)


def sample_times(t_final: float, sample_dt: float | None = None) -> np.ndarray:
    """Output times 0, sample_dt, ..., t_final (default ``sample_dt``: ``t_final / 1000``)."""
    if sample_dt is None:
        sample_dt = t_final / 1000.0
    n = int(math.floor(t_final / sample_dt * (1.0 + 1e-12)))
    t = np.arange(n + 1) * sample_dt
    if t_final - t[-1] > 1e-9 * sample_dt:
        t = np.append(t, t_final)
    else:
        t[-1] = min(t[-1], t_final)
    return t


def _simulate_dop853(sc, omega0, q0, t_final, sample_dt, rtol, atol, max_steps, info):
    plan = planning.dop853(sc, q0, omega0)
    t_out = sample_times(t_final, sample_dt)
    out = np.empty((t_out.shape[0], plan.y0.shape[0]))
    stats = np.zeros(4, dtype=np.int64)
    k = call(plan.kernel, plan.y0, t_final, t_out, rtol, atol, np.inf, max_steps, *plan.params,
             out, stats, *_dop.NO_STOP)
    status = int(stats[3])
    if status != _dop.OK:
        reached = t_out[k - 1] if k else 0.0
        raise IntegrationError(f"dop853 stopped after {int(stats[0])} steps near "
                               f"t = {reached:g} s: "
                               f"{_STATUS[status]} (rtol={rtol:g}, atol={atol:g})")
    info.update(steps=int(stats[0]), rejected=int(stats[1]), rhs_evaluations=int(stats[2]),
                rtol=rtol, atol=atol)
    return Trajectory.from_states(sc, t_out, out, info)


def _simulate_rk4(sc, omega0, q0, dt, n_steps, last_dt, stride, info, principal=True):
    plan = planning.rk4(sc, q0, omega0, principal)
    n_out = (n_steps - 1) // stride + 2
    out_t = np.empty(n_out)
    out_y = np.empty((n_out, plan.y0.shape[0]))
    rows = call(plan.kernel, plan.y0, dt, n_steps, last_dt, stride, *plan.params, out_t, out_y)
    info["kernel"] = plan.name
    info["axes"] = plan.axes
    return Trajectory.from_states(sc, out_t[:rows], plan.to_body(out_y[:rows]), info)


def _simulate_splitting(sc, omega0, q0, dt, n_steps, last_dt, stride, info):
    from scipy.spatial.transform import Rotation

    moments, C_BP = eigenframe(sc.inertia)
    r_BP = Rotation.from_matrix(C_BP)            # active: P axes -> B axes
    r_NB = Rotation.from_quat(q0, scalar_first=True)
    q_NP = (r_NB * r_BP).as_quat(scalar_first=True)
    H_P = C_BP.T @ (sc.inertia @ omega0)
    n_out = (n_steps - 1) // stride + 2
    out_t = np.empty(n_out)
    out_q = np.empty((n_out, 4))
    out_H = np.empty((n_out, 3))
    rows = _splitting4(q_NP, H_P, moments, dt, n_steps, last_dt, stride, out_t, out_q, out_H)
    out_t, out_q, out_H = out_t[:rows], out_q[:rows], out_H[:rows]
    q_NB = (Rotation.from_quat(out_q, scalar_first=True) * r_BP.inv()).as_quat(scalar_first=True)
    q_NB = _continuous(q_NB)
    omega_B = (out_H / moments) @ C_BP.T
    y = np.column_stack([q_NB, omega_B])
    return Trajectory.from_states(sc, out_t, y, info)


def _continuous(q):
    """Flip signs so consecutive quaternions have a non-negative dot product."""
    q = q.copy()
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    flips = np.cumsum(dots < 0) % 2 == 1
    q[1:][flips] *= -1.0
    return q


def _simulate_exact(sc, omega0, q0, t_final, sample_dt, info):
    from . import free

    sol = free.exact(sc.inertia, omega0, q0=q0)
    t = sample_times(t_final, sample_dt)
    y = np.column_stack([_continuous(sol.attitude(t)), sol.omega(t)])
    info.update(steps=0)
    return Trajectory.from_states(sc, t, y, info)
