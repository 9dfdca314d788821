"""Resample a trajectory on a coarser (or finer) uniform time grid for the viewer."""
from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from .. import _validate


def resample(trajectory, sample_dt):
    """The trajectory sampled every ``sample_dt`` seconds from its first time, plus its last.

    The attitude is interpolated by spherical linear interpolation of q_NB
    (:class:`scipy.spatial.transform.Slerp`: a rotation at constant rate about a fixed axis
    between samples, exact for a uniform spin), every other state (rates, wheel speeds, gimbal
    angles, fuel rates, work) linearly. Where the new grid hits an old sample (``sample_dt`` a
    multiple of the old interval) the values are the old ones: resampling is then decimation.
    Each new quaternion takes the sign of the original sample opening its interval, so a
    continuous original (docs/conventions.md) stays continuous, however coarse the new grid.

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
    q = Slerp(t, Rotation.from_quat(trajectory.q, scalar_first=True))(new_t).as_quat(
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
