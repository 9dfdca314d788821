"""Short simulations that confirm (or fail to confirm) each analytic verdict of the report.

Every run integrates the full nonlinear model with :func:`polhode.simulate` (DOP853,
``rtol = 1e-8``) from a slightly perturbed equilibrium and measures one angle:

* spins (principal axes, dual spin): the **nutation angle** between the spin axis ``b_a`` and the
  total angular momentum ``H`` (conserved without external torque), deg;
* gravity gradient: the largest **libration angle** of the body away from its equilibrium
  attitude in the orbit frame, deg;
* constant torque: the "123" angles ``(th1, th2)`` of the spin axis against the closed form.

The outcome is read off the angle history (:func:`classify`): *grows* (its maximum exceeds
``GROW`` times its initial value), *decays* (its last tenth stays below ``DECAY`` times the
initial value) or *bounded*. A verdict predicts one outcome (:func:`expected_outcome`); a run
that shows another is reported as not confirming it, or as inconclusive when it is only too short
to tell (see :func:`confirms`).
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..attitude import dcm_to_euler, euler_to_dcm, euler_to_quat
from ..simulation import simulate
from ..spacecraft import BodyTorque, CircularOrbit, FuelBall, GravityGradient, Spacecraft, Wheel
from ..trajectory import Trajectory
from . import margins as Mg
from .verdict import agrees

#: Integrator settings of every report run (fast and far below the effects measured).
RTOL = 1e-8
ATOL = 1e-10
#: Samples per run.
SAMPLES = 600
#: Inertia of the locked rotor of spin runs without a rotor, fraction of the spin-axis moment
#: (any value below 1 gives the same motion: a locked rotor carries no relative momentum).
LOCKED_ROTOR_FRACTION = 0.01
#: Samples of the constant-torque run (its epicycloid turns fast: drawn, not classified).
TORQUE_SAMPLES = 2000
#: Outcome thresholds (ratios to the initial angle).
GROW = 10.0
DECAY = 0.5
#: A confirming run of a growing mode lasts until that mode has multiplied the angle by this
#: factor, three times :data:`GROW` (the threshold of :func:`classify`), so that a mode that
#: starts with a third of the perturbation is still seen to grow (:func:`spin_run_length`).
GROWTH_FACTOR = 3.0 * GROW
#: Initial libration angle of the gravity-gradient runs (each Euler angle), rad.
GG_ANGLE = math.radians(1.0)
#: Orbits simulated for gravity-gradient libration.
GG_ORBITS = 4.0


def expected_outcome(model, verdict):
    """The outcome a verdict predicts: 'bounded', 'decays', 'grows' or None (degenerate).

    ``model`` 'rigid' (conservative: 'marginally stable' -> 'bounded') or 'energy_sink'
    ('stable' -> 'decays'); 'unstable' -> 'grows' in both.

    >>> expected_outcome("rigid", "marginally stable"), expected_outcome("energy_sink", "stable")
    ('bounded', 'decays')
    """
    if verdict == "unstable":
        return "grows"
    if model == "rigid" and verdict == "marginally stable":
        return "bounded"
    if model == "energy_sink" and verdict == "stable":
        return "decays"
    return None


def classify(angle):
    """Outcome and ratios of an angle history ``angle`` (n,) (any unit, initial value > 0).

    >>> classify(np.array([1.0, 2.0, 30.0]))["outcome"]
    'grows'
    """
    a = np.asarray(angle, dtype=float)
    a0 = float(a[0])
    tail = a[-max(1, len(a) // 10):]
    r_max = float(np.max(a)) / a0
    r_end = float(np.max(tail)) / a0
    if r_max > GROW:
        outcome = "grows"
    elif r_end < DECAY:
        outcome = "decays"
    else:
        outcome = "bounded"
    return {"initial": a0, "max": float(np.max(a)), "final_window_max": float(np.max(tail)),
            "ratio_max": r_max, "ratio_final": r_end, "outcome": outcome}


def confirms(expected, outcome):
    """True (confirmed), False (contradicted) or None (inconclusive or nothing predicted): the
    assessment's rule, :func:`polhode.assessment.verdict.agrees` (the report's per-axis runs
    and the verdicts' confirmations are judged alike).

    A bounded run does not contradict a predicted growth or decay that is merely slower than the
    run: that is inconclusive. A conservative model that decays or grows where the verdict says
    'bounded' is a contradiction.
    """
    return agrees(expected, outcome)


def spin_run_length(rate, time_constant=None, *, floor_periods=Mg.FLOOR_PERIODS):
    """``(t_final, capped)`` of a confirming spin run (s, bool): the one rule of every spin run
    of the assessment and of the report.

    ``floor_periods`` spin periods ``2 pi / |rate|`` at least (``rate`` in rad/s); for a
    nutation time constant ``time_constant`` (s, signed as a verdict's: negative grows, as
    :func:`polhode.stability.nutation_time_constant` with its kind), long enough to see it:
    ``ln(GROWTH_FACTOR) |tau|`` for a growth (the angle multiplied by :data:`GROWTH_FACTOR`),
    :data:`~polhode.assessment.margins.TIME_CONSTANTS` ``tau`` for a decay (the angle down to
    ``e^-5``); at most :data:`~polhode.assessment.margins.CAP_PERIODS` periods, ``capped``
    saying whether that bound (a run cut short is inconclusive, not a contradiction).

    >>> spin_run_length(2 * math.pi, 10.0), spin_run_length(2 * math.pi, -20.0)[0] > 60.0
    ((50.0, False), True)
    """
    period = 2.0 * math.pi / abs(rate)
    t = floor_periods * period
    if time_constant is not None and math.isfinite(time_constant) and time_constant != 0.0:
        if time_constant < 0.0:
            t = max(t, math.log(GROWTH_FACTOR) * abs(time_constant))
        else:
            t = max(t, Mg.TIME_CONSTANTS * time_constant)
    cap = Mg.CAP_PERIODS * period
    return min(t, cap), t > cap


def _run(sc, omega0, t_final, q0=(1.0, 0.0, 0.0, 0.0), samples=SAMPLES):
    return simulate(sc, omega0, t_final, q0=q0, rtol=RTOL, atol=ATOL,
                    sample_dt=t_final / samples)


def nutation_angle(traj, axis):
    """Angle (deg, (n,)) between the spin axis ``b_axis`` and the total angular momentum.

    Measured from the direction ``s H`` with ``s = sign(b_axis . H)`` at t = 0, so a spin whose
    total momentum points along ``-b_axis`` (a fast counter-rotating rotor) starts near 0 too.
    """
    H = traj.angular_momentum("inertial")
    H = H / np.linalg.norm(H, axis=1)[:, None]
    b = traj.rotation().as_matrix()[:, :, axis - 1]
    c = np.sum(b * H, axis=1)
    s = 1.0 if c[0] >= 0 else -1.0
    return np.degrees(np.arccos(np.clip(s * c, -1.0, 1.0)))


def spin_run(moments, axis, rate, t_final, *, perturbation, rotor=None, damper=None,
             devices=()):
    """Spin ``rate`` (rad/s) about principal axis ``axis``, transverse rates ``perturbation * |n|``.

    ``rotor`` ``(I_R, w_R)`` adds a constant-speed rotor on the spin axis (slides 31-32);
    ``damper`` ``(J, Delta)`` the fuel ball of slide 30; ``devices`` devices of the model
    interface (principal axes; ``moments`` then the hub's). Returns a dict with ``t`` and
    ``angle`` (deg) arrays (not JSON) and the run's numbers.

    Without ``rotor`` the run carries a *locked* rotor (``w_R = 0``, so ``h = I_R w_R = 0``: the
    equations are exactly Euler's for the rigid vehicle, whose inertia includes the rotor). All
    spin runs then share two compiled model structures (rotor, rotor + fuel ball), and a fresh
    machine compiles two kernels instead of four (``locked_rotor`` in the result says so).
    """
    e = np.eye(3)[axis - 1]
    locked = rotor is None
    if locked:
        rotor = (LOCKED_ROTOR_FRACTION * float(moments[axis - 1]), 0.0)
    wheels = [Wheel(e, rotor[0], rotor[1], "constant_speed")]
    fb = None if damper is None else FuelBall(damper[0], damper[1])
    sc = Spacecraft(np.diag(moments), wheels=wheels, damper=fb, devices=devices)
    omega0 = rate * e + perturbation * abs(rate) * (np.ones(3) - e)
    t0 = time.perf_counter()
    traj = _run(sc, omega0, t_final)
    angle = nutation_angle(traj, axis)
    return {"t": traj.t, "angle": angle, "t_final_s": float(t_final), "samples": len(traj),
            "trajectory": traj,
            "omega0_rad_s": omega0.tolist(), "locked_rotor": locked, "drift": traj.drift(),
            "wall_time_s": time.perf_counter() - t0, **classify(angle)}


def gravity_gradient_run(moments, orbit, C_BA_eq, t_final, *, wheels=(), devices=(),
                         damper=None):
    """Libration about the orbit-frame equilibrium ``C_BA_eq`` (principal axes along ``a_k``).

    Starts ``GG_ANGLE`` off in each "321" angle, at the equilibrium rate
    ``w_BN_B = C_BA (0, -n, 0)``; N is the orbit frame at t = 0 (``docs/conventions.md``). The
    angle is the largest "321" deviation angle of ``C_BA(t) C_BA_eq^T`` (deg). ``wheels``,
    ``devices`` and ``damper`` (a FuelBall) are the design's own (principal axes), on the
    circular orbit of ``orbit``'s radius.
    """
    orb = CircularOrbit(orbit["radius"], orbit["mu"], orbit["planet_radius"])
    sc = Spacecraft(np.diag(moments), torques=[GravityGradient(orb)], wheels=list(wheels),
                    devices=list(devices), damper=damper)
    C_eq = np.asarray(C_BA_eq, dtype=float)
    dev0 = euler_to_dcm([GG_ANGLE] * 3, "321")
    C_BA0 = dev0 @ C_eq
    q0 = euler_to_quat(dcm_to_euler(C_BA0, "321"), "321")   # q_NB with N = A(0)
    n = orb.mean_motion
    omega0 = C_BA0 @ np.array([0.0, -n, 0.0])
    t0 = time.perf_counter()
    traj = _run(sc, omega0, t_final, q0=q0)
    dev = traj.dcm("orbit") @ C_eq.T
    ang = np.degrees(np.unwrap(dcm_to_euler(dev, "321"), axis=0))
    angle = np.max(np.abs(ang), axis=1)
    return {"t": traj.t, "angles": ang, "angle": angle, "t_final_s": float(t_final),
            "trajectory": traj,
            "orbits": float(t_final * n / (2.0 * math.pi)), "samples": len(traj),
            "drift": traj.drift(), "wall_time_s": time.perf_counter() - t0, **classify(angle)}


def constant_torque_run(result, t_final):
    """Simulate the axisymmetric spinner of a :class:`~polhode.stability.ConstantTorqueResult`.

    Body ``diag(I, I, I3)`` spinning at ``n`` about axis 3 with the constant body torque
    ``|M| (cos phi, sin phi, 0)``; the "123" angles ``(th1, th2)`` of the simulation are
    compared with ``result.angles(t)`` (slide 46). ``max_error`` is the largest distance in the
    ``(th1, th2)`` plane, rad.
    """
    i, i3, n = result.transverse_inertia, result.axial_inertia, result.rate
    m = result.torque * np.array([math.cos(result.torque_phase), math.sin(result.torque_phase),
                                  0.0])
    sc = Spacecraft(np.diag([i, i, i3]), torques=[BodyTorque(m)])
    t0 = time.perf_counter()
    traj = _run(sc, [0.0, 0.0, n], t_final, samples=TORQUE_SAMPLES)
    th = traj.euler("123")
    closed = result.angles(traj.t)
    err = np.hypot(th[:, 0] - closed[:, 0], th[:, 1] - closed[:, 1])
    return {"t": traj.t, "th_sim": th[:, :2], "th_closed": closed[:, :2], "trajectory": traj,
            "t_final_s": float(t_final), "samples": len(traj), "max_error_rad": float(err.max()),
            "max_tilt_rad": float(np.max(np.hypot(th[:, 0], th[:, 1]))),
            "drift": traj.drift(), "wall_time_s": time.perf_counter() - t0}


def public(run):
    """The JSON part of a run dict (arrays and the trajectory dropped)."""
    return {k: v for k, v in run.items() if not isinstance(v, (np.ndarray, Trajectory))}


#: Orbits of the confirming run of the elliptic-orbit pitch libration, and its thresholds: a
#: perturbation of PITCH_KICK rad that stays below PITCH_BOUNDED x is bounded, above
#: PITCH_DEPARTED x it departed (between: inconclusive).
PITCH_ORBITS = 20
PITCH_KICK = 1e-6
PITCH_BOUNDED = 50.0
PITCH_DEPARTED = 1e3


def pitch_periodic_run(moments, orbit, slope, periods=PITCH_ORBITS):
    """The full nonlinear model on the elliptic ``orbit`` (a parsed orbit table, started at
    perigee), from the periodic pitch libration ``theta(0) = 0``, ``theta'(0) = slope``
    (principal axes along the orbit frame), kicked by ``PITCH_KICK`` rad in roll, pitch and
    yaw. Returns the growth of the kick: the largest distance from the periodic motion at the
    perigee passages, in ``(theta, theta', roll, yaw, w1 / n, w3 / n)``, over ``PITCH_KICK``,
    and the outcome."""
    from ..models.kepler import KeplerOrbit
    orb = KeplerOrbit(orbit["radius"], orbit["eccentricity"], 0.0, orbit["mu"],
                      orbit["planet_radius"])
    n = orb.mean_motion
    sc = Spacecraft(np.diag(moments), torques=[GravityGradient(orb)])
    q0 = np.array([1.0, PITCH_KICK / 2, PITCH_KICK / 2, PITCH_KICK / 2])
    t0 = time.perf_counter()
    traj = simulate(sc, [0.0, (slope - 1.0) * orb.peak_rate, 0.0], periods * orb.period,
                    q0=q0 / np.linalg.norm(q0), rtol=1e-11, atol=1e-15, sample_dt=orb.period)
    C = traj.dcm("orbit")
    theta = np.arctan2(C[:, 2, 0], C[:, 0, 0])
    rate = traj.omega[:, 1] / orb.peak_rate + 1.0
    dev = np.sqrt(theta ** 2 + (rate - slope) ** 2 + C[:, 1, 2] ** 2 + C[:, 0, 1] ** 2
                  + (traj.omega[:, 0] / n) ** 2 + (traj.omega[:, 2] / n) ** 2)
    growth = float(np.max(dev) / PITCH_KICK)
    outcome = ("bounded" if growth < PITCH_BOUNDED else "departed" if growth > PITCH_DEPARTED
               else "inconclusive")
    return {"orbits": periods, "kick_rad": PITCH_KICK, "growth": growth, "outcome": outcome,
            "slope": float(slope), "wall_time_s": time.perf_counter() - t0}


def spin_in_orbit_run(moments, orbit, axis, rate, t_final, *, rotor=None, tilt=GG_ANGLE):
    """A satellite spinning at ``rate`` (rad/s, inertial, body axes: ``w = rate b_axis``)
    about principal axis ``axis`` on the circular orbit of ``orbit``'s radius, under the full
    gravity-gradient torque (slide 53), its principal axes along the orbit frame at t = 0 but
    for a tilt ``tilt`` (rad) of the spin axis about the next axis; ``rotor`` ``(I_R, w_R)``
    on the spin axis. The angle is that of the spin axis from the inertial direction of orbit
    axis ``a_axis`` at t = 0 (deg; for axis 2 the orbit normal), classified as
    :func:`classify` does."""
    orb = CircularOrbit(orbit["radius"], orbit["mu"], orbit["planet_radius"])
    e = np.eye(3)[axis - 1]
    wheels = [] if rotor is None else [Wheel(e, rotor[0], rotor[1], "constant_speed")]
    sc = Spacecraft(np.diag(moments), torques=[GravityGradient(orb)], wheels=wheels)
    about = np.eye(3)[axis % 3]
    q0 = np.concatenate([[math.cos(tilt / 2)], math.sin(tilt / 2) * about])
    t0 = time.perf_counter()
    traj = _run(sc, rate * e, t_final, q0=q0)
    b = traj.rotation().as_matrix()[:, :, axis - 1]                   # b_axis in N
    angle = np.degrees(np.arccos(np.clip(b[:, axis - 1], -1.0, 1.0)))
    return {"t": traj.t, "angle": angle, "t_final_s": float(t_final), "trajectory": traj,
            "orbits": float(t_final * orb.mean_motion / (2.0 * math.pi)), "samples": len(traj),
            "drift": traj.drift(), "wall_time_s": time.perf_counter() - t0, **classify(angle)}


#: Orbits of the full-model aligned release on an elliptic orbit when it does not tumble, and
#: the pitch angle that is a tumble (as :func:`polhode.stability.aligned_release`'s).
RELEASE_ORBITS = 20
TUMBLE_DEG = 90.0
#: The full-model release's errors in roll, pitch and yaw, rad (a real release has some: an
#: exactly planar one never excites roll and yaw).
RELEASE_KICK = 1e-3


def aligned_release_run(moments, orbit, periods=RELEASE_ORBITS, kick=0.0):
    """The design's own initial state on an elliptic orbit: principal axes along the orbit
    frame at perigee, at the orbit frame's rate there (``w = (0, -nu', 0)``, ``nu'`` the peak
    rate of the true anomaly), the full nonlinear 3-D model (roll and yaw free: the check of
    the planar :func:`polhode.stability.aligned_release`); ``kick`` (rad) tilts it in roll,
    pitch and yaw. ``outcome`` "departed" when the pitch angle from the orbit frame (unwrapped)
    first exceeds :data:`TUMBLE_DEG` (a tumble; ``tumble_orbit`` says when), else "bounded"."""
    from ..models.kepler import KeplerOrbit
    orb = KeplerOrbit(orbit["radius"], orbit["eccentricity"], 0.0, orbit["mu"],
                      orbit["planet_radius"])
    sc = Spacecraft(np.diag(moments), torques=[GravityGradient(orb)])
    q0 = np.array([1.0, kick / 2, kick / 2, kick / 2])
    t0 = time.perf_counter()
    traj = simulate(sc, [0.0, -orb.peak_rate, 0.0], periods * orb.period,
                    q0=q0 / np.linalg.norm(q0), rtol=1e-10, atol=1e-13,
                    sample_dt=orb.period / 50)
    C = traj.dcm("orbit")
    theta = np.degrees(np.unwrap(np.arctan2(C[:, 2, 0], C[:, 0, 0])))
    over = np.nonzero(np.abs(theta) > TUMBLE_DEG)[0]
    tumble = None if not over.size else float(traj.t[over[0]] / orb.period)
    amp = float(np.max(np.abs(theta[: over[0]] if over.size else theta)))
    outcome = "bounded" if tumble is None else "departed"
    detail = (f"pitch stays within {amp:.3g}° for {periods} orbits" if tumble is None else
              f"tumbles after {tumble:.3g} orbits (|pitch| > {TUMBLE_DEG:g}°)")
    return {"outcome": outcome, "detail": detail, "tumble_orbit": tumble,
            "numbers": {"tumble_orbit": tumble, "orbits": periods, "max_pitch_deg": amp},
            "wall_time_s": time.perf_counter() - t0}
