"""Resample a trajectory on a coarser (or finer) uniform time grid for the viewer."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.spatial.transform import Rotation

from .. import _validate

#: Largest disagreement (rad) between the two propagations of :func:`interpolate_attitude` at
#: the middle of a sample interval that the viewer accepts: beyond it the body rates change too
#: much between samples to tell the attitude there (a finer ``sample_dt`` is needed).
MAX_MISMATCH = math.radians(5.0)


def _bracket(t, new_t):
    i = np.clip(np.searchsorted(t, new_t, side="right") - 1, 0, len(t) - 2)
    u = np.clip((new_t - t[i]) / (t[i + 1] - t[i]), 0.0, 1.0)
    return i, u


def _propagations(t, q, omega, i, u):
    """``(qa, qb)``: q_NB propagated from sample ``i`` with its body rate over ``u dt`` and back
    from sample ``i + 1`` with its rate over ``(1 - u) dt`` (``dq/dt = q (x) [0, w_B] / 2``:
    for a constant body rate ``q(t + s) = q(t) (x) exp(w_B s / 2)``)."""
    dt = (t[i + 1] - t[i])[:, None]
    qa = (Rotation.from_quat(q[i], scalar_first=True)
          * Rotation.from_rotvec(omega[i] * (u[:, None] * dt)))
    qb = (Rotation.from_quat(q[i + 1], scalar_first=True)
          * Rotation.from_rotvec(-omega[i + 1] * ((1.0 - u)[:, None] * dt)))
    return qa, qb


def interpolate_attitude(t, q, omega, new_t):
    """The attitude q_NB at times ``new_t`` from samples ``(t, q, omega)``, reconstructed from
    the body rates, never by the shortest arc between samples.

    Between samples i and j = i + 1 the attitude is propagated forward from i with its body rate
    and backward from j with its rate (the kinematics ``dq/dt = q (x) [0, w_B] / 2`` at a
    constant rate), and the two are blended by spherical interpolation at the fraction ``u``
    of the interval (Shoemake 1985). Exact for a constant body rate however many turns lie
    between the samples, equal to the samples at both ends, and second order in the change of
    the rate over an interval otherwise. The shortest-arc slerp of the samples alone turns a
    spinner that advances more than half a turn per sample backwards. The same scheme runs in
    the page (``viewer.js``: ``attitudeBetween``).

    Returns a :class:`scipy.spatial.transform.Rotation` of ``len(new_t)`` rotations.
    """
    t = np.asarray(t, dtype=float)
    new_t = np.atleast_1d(np.asarray(new_t, dtype=float))
    if len(t) == 1:
        return Rotation.from_quat(np.repeat(np.asarray(q)[:1], len(new_t), 0), scalar_first=True)
    q = np.asarray(q, dtype=float)
    i, u = _bracket(t, new_t)
    qa, qb = _propagations(t, q, np.asarray(omega, float), i, u)
    out = (qa * Rotation.from_rotvec((qa.inv() * qb).as_rotvec() * u[:, None])).as_quat(
        scalar_first=True)
    out[u == 0.0] = q[i[u == 0.0]]            # on a sample: the sample itself
    out[u == 1.0] = q[i[u == 1.0] + 1]
    return Rotation.from_quat(out, scalar_first=True)


def reconstruction_mismatch(t, q, omega):
    """Per sample interval, the angle (rad) between the forward and backward propagations of
    :func:`interpolate_attitude` at its middle: how well the samples determine the attitude in
    between (0 for a constant body rate). ``(n - 1,)``."""
    t = np.asarray(t, dtype=float)
    if len(t) < 2:
        return np.zeros(0)
    i = np.arange(len(t) - 1)
    qa, qb = _propagations(t, np.asarray(q, float), np.asarray(omega, float), i,
                           np.full(len(i), 0.5))
    return (qa.inv() * qb).magnitude()


def resample(trajectory, sample_dt):
    """The trajectory sampled every ``sample_dt`` seconds from its first time, plus its last.

    The attitude is reconstructed from the body rates (:func:`interpolate_attitude`: exact for a
    uniform spin, whatever it turns between the old samples), every other state (rates, wheel
    speeds, gimbal angles, fuel rates, work) linearly. Where the new grid hits an old sample
    (``sample_dt`` a multiple of the old interval) the values are the old ones: resampling is
    then decimation. Each new quaternion takes the sign of the original sample opening its
    interval, so a continuous original (docs/conventions.md) stays continuous, however coarse
    the new grid.

    Parameters
    ----------
    trajectory : polhode.Trajectory
    sample_dt : float
        New sample interval (s), > 0.

    Returns
    -------
    polhode.Trajectory
        Same spacecraft, ``info`` with ``"resampled_dt"`` added.

    >>> import numpy as np, polhode
    >>> from polhode.viewer import resample
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> traj = polhode.Trajectory(polhode.Spacecraft([1, 2, 2.5]), t,
    ...     np.tile([1.0, 0, 0, 0], (11, 1)), np.zeros((11, 3)), np.zeros((11, 0)),
    ...     np.zeros((11, 0)), None, None)
    >>> resample(traj, 0.3).t.round(12).tolist()
    [0.0, 0.3, 0.6, 0.9, 1.0]
    """
    dt = _validate.scalar(sample_dt, "sample_dt", positive=True)
    t = np.asarray(trajectory.t, dtype=float)
    if len(t) == 1:
        return dataclasses.replace(trajectory, info=dict(trajectory.info, resampled_dt=dt))
    t0, t1 = float(t[0]), float(t[-1])
    k = np.arange(int(np.floor((t1 - t0) / dt * (1 + 1e-12))) + 1)
    new_t = t0 + k * dt
    new_t = new_t[new_t <= t1]
    if t1 - new_t[-1] > 1e-9 * dt:
        new_t = np.append(new_t, t1)
    else:
        new_t[-1] = t1
    q = interpolate_attitude(t, trajectory.q, trajectory.omega, new_t).as_quat(
        scalar_first=True, canonical=False)
    # the sign of the original sample that opens each interval (the original is continuous;
    # consecutive new samples may be more than a quarter turn apart, so not their own dots)
    left = np.clip(np.searchsorted(t, new_t, side="right") - 1, 0, len(t) - 1)
    q *= np.where(np.einsum("ni,ni->n", q, trajectory.q[left]) < 0, -1.0, 1.0)[:, None]

    def lin(a):
        if a is None:
            return None
        a = np.asarray(a, dtype=float)
        out = np.empty((len(new_t), a.shape[1]))
        for j in range(a.shape[1]):
            out[:, j] = np.interp(new_t, t, a[:, j])
        return out

    return dataclasses.replace(
        trajectory, t=new_t, q=q, omega=lin(trajectory.omega),
        wheel_speed=lin(trajectory.wheel_speed), gimbal_angle=lin(trajectory.gimbal_angle),
        damper_rate=lin(trajectory.damper_rate), work=lin(trajectory.work),
        info=dict(trajectory.info, resampled_dt=dt))
