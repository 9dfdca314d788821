"""Benchmark 4: composed models, polhode DOP853 vs ``solve_ivp(method="DOP853")`` with a Python
right-hand side (:mod:`scipy_rhs`, written from the documented equations), at equal accuracy.

Cases:

* ``dual_spin_fuel_ball``: the lecture's dual-spin satellite, I = diag(10, 30, 20) kg m^2, spin
  n = 60 rpm about axis 3 (the intermediate axis), rotor I_R = 2 kg m^2 on axis 3 held at
  +400 rpm (slides 35-36), with a viscous fuel ball J = 1 kg m^2, Delta = 0.5 N m s (slide 30);
  a small transverse rate starts a nutation that the fuel damps.
* ``three_wheels_gravity_gradient``: a hub with three wheels on the body axes (one held at
  constant speed, one viscous, one free) on a 7000 km circular orbit under the nonlinear
  gravity-gradient torque (slide 53), released near the orbit-frame equilibrium.
* ``pendulum_damper``: a minor-axis spinner, I = diag(120, 90, 60) kg m^2 at 1.5 rad/s, with a
  pendulum nutation damper (:class:`polhode.PendulumDamper`, a device of the model interface:
  its compiled entry is called through a function pointer) that turns it over to the major
  axis.
* ``spring_mass_damper``: I = diag(120, 110, 60) kg m^2 at 1.5 rad/s about its minor axis with
  the spring-mass damper of the Basilisk cross-check (5 kg at 1 m on the spin axis moving along
  body x, k = 15 N/m, c = 1 N s/m, hub 500 kg: :class:`polhode.SpringMassDamper`).

Reference: polhode DOP853 at rtol 1e-13; the scipy solution at rtol 1e-13 with the independent
Python right-hand side is compared with it (``rhs_agreement``): that validates that both
integrate the same equations, and bounds the reference's own error.
"""
from __future__ import annotations

import numpy as np
import scipy_rhs
from _harness import dop853_machine_code, interleaved, median, spread, state_error
from scipy.integrate import solve_ivp

import polhode
from polhode.units import rpm

RTOL = 1e-10
ATOL = 1e-12
ORBIT_RADIUS_M = 7.0e6


def dual_spin_case():
    I = np.diag([10.0, 30.0, 20.0])
    axis = np.array([0.0, 0.0, 1.0])
    rotor = polhode.Wheel(axis, 2.0, rpm(400.0), law="constant_speed")
    fuel = polhode.FuelBall(inertia=1.0, viscosity=0.5)
    sc = polhode.Spacecraft(I, wheels=[rotor], damper=fuel, name="dual spin + fuel ball")
    omega0 = np.array([0.05, 0.05, rpm(60.0)])
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    args = scipy_rhs.dual_spin_fuel_params(I, axis, 2.0, 1.0, 0.5)
    # physical states beyond q and w: rotor speed (index 7) and fuel rate (8:11)
    return sc, omega0, q0, scipy_rhs.dual_spin_fuel, args, slice(7, 11)


def wheels_gg_case():
    I = np.diag([120.0, 100.0, 80.0])
    orbit = polhode.CircularOrbit(radius=ORBIT_RADIUS_M)
    n = orbit.mean_motion
    specs = [  # axis, I_R (kg m^2), speed (rad/s), law, friction (N m s)
        ([1.0, 0.0, 0.0], 0.05, rpm(1000.0), "constant_speed", 0.0),
        ([0.0, 1.0, 0.0], 0.05, rpm(500.0), "viscous", 1e-4),
        ([0.0, 0.0, 1.0], 0.05, rpm(300.0), "free", 0.0),
    ]
    wheels = [polhode.Wheel(a, ir, sp, law=law, friction=c) for a, ir, sp, law, c in specs]
    sc = polhode.Spacecraft(I, wheels=wheels, torques=[polhode.GravityGradient(orbit)],
                            name="three wheels + gravity gradient")
    omega0 = np.array([1e-3, -n + 5e-4, 2e-4])
    half = np.deg2rad(5.0) / 2.0
    axis = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    q0 = np.concatenate([[np.cos(half)], np.sin(half) * axis])
    args = scipy_rhs.wheels_gg_params(
        I, [(a, ir, law == "constant_speed", c) for a, ir, _, law, c in specs], n)
    return sc, omega0, q0, scipy_rhs.wheels_gg, args, slice(7, 10)


def pendulum_damper_case():
    I = np.diag([120.0, 90.0, 60.0])
    damper = polhode.PendulumDamper(hinge=(1.0, 0.0, 0.0), axis=(0.0, 1.0, 0.0),
                                    arm=(1.0, 0.0, 0.0), length=0.3, mass=4.0, damping=2.0)
    sc = polhode.Spacecraft(I, devices=[damper], name="pendulum nutation damper")
    omega0 = np.array([0.05, 0.0, 1.5])
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    return (sc, omega0, q0, scipy_rhs.pendulum_damper, scipy_rhs.pendulum_damper_params(I, damper),
            slice(7, 9))


def spring_mass_damper_case():
    I = np.diag([120.0, 110.0, 60.0])
    damper = polhode.SpringMassDamper(axis=(1.0, 0.0, 0.0), position=(0.0, 0.0, 1.0), mass=5.0,
                                      stiffness=15.0, damping=1.0, x0=0.01, spacecraft_mass=500.0)
    sc = polhode.Spacecraft(I, devices=[damper], name="spring-mass nutation damper")
    omega0 = np.array([0.05, 0.0, 1.5])
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    return (sc, omega0, q0, scipy_rhs.spring_mass_damper,
            scipy_rhs.spring_mass_damper_params(I, damper), slice(7, 9))


CASES = {"dual_spin_fuel_ball": dual_spin_case, "three_wheels_gravity_gradient": wheels_gg_case,
         "pendulum_damper": pendulum_damper_case, "spring_mass_damper": spring_mass_damper_case}


def _scipy(fun, t_final, y0, t_eval, args, rtol, atol):
    sol = solve_ivp(fun, (0.0, t_final), y0, method="DOP853", t_eval=t_eval, args=args,
                    rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return sol


def _extra(traj):
    """The physical non-attitude states of a Trajectory: wheel speeds, fuel rate, devices."""
    parts = [traj.wheel_speed]
    if traj.damper_rate is not None:
        parts.append(traj.damper_rate)
    if traj.device_states is not None:
        parts.append(traj.device_states)
    return np.hstack(parts)


def run_case(name, t_final, sample_dt, repeats):
    sc, omega0, q0, fun, args, extra_sl = CASES[name]()
    y0 = sc.initial_state(q0, omega0)

    def p_dop(rtol=RTOL, atol=ATOL):
        return polhode.simulate(sc, omega0, t_final, q0=q0, method="dop853", rtol=rtol,
                                atol=atol, sample_dt=sample_dt)

    ref = p_dop(1e-13, 1e-15)
    t_eval = ref.t
    ref_x = _extra(ref)

    def s_dop(rtol=RTOL, atol=ATOL):
        return _scipy(fun, t_final, y0, t_eval, args, rtol, atol)

    def s_err(sol):
        return state_error(sol.y[0:4].T, sol.y[4:7].T, ref.q, ref.omega,
                           sol.y[extra_sl].T, ref_x)

    s_tight = s_dop(1e-13, 1e-15)
    tp, ss = p_dop(), s_dop()
    res = {"model": sc.name, "states": int(y0.shape[0]), "t_final_s": t_final,
           "sample_dt_s": sample_dt, "rtol": RTOL, "atol": ATOL, "repeats": repeats,
           "reference": "polhode dop853 rtol 1e-13, atol 1e-15",
           "rhs_agreement": s_err(s_tight)["error"],
           "polhode_dop853": {"error": state_error(tp.q, tp.omega, ref.q, ref.omega,
                                                   _extra(tp), ref_x),
                              "steps": tp.info["steps"],
                              "rhs_evaluations": tp.info["rhs_evaluations"]},
           "scipy_dop853": {"error": s_err(ss), "rhs_evaluations": int(ss.nfev)}}
    contenders = {"scipy_dop853": s_dop, "polhode_dop853": p_dop}
    mc = dop853_machine_code(sc, omega0, q0, t_eval, RTOL, ATOL)
    if mc is not None:       # diagnostic: numba's per-call re-typing excluded
        contenders["polhode_dop853_machine_code"] = mc
        res["polhode_dop853_machine_code"] = {}
    times = interleaved(contenders, repeats)
    for k, ts in times.items():
        res[k].update(median_s=median(ts), min_max_s=spread(ts), times_s=ts)
    res["speedup"] = res["scipy_dop853"]["median_s"] / res["polhode_dop853"]["median_s"]
    if mc is not None:
        res["speedup_machine_code"] = (res["scipy_dop853"]["median_s"]
                                       / res["polhode_dop853_machine_code"]["median_s"])
    ep = res["polhode_dop853"]["error"]["error"]
    es = res["scipy_dop853"]["error"]["error"]
    # same method, same tolerances: errors within a factor 3 of each other is "equal accuracy";
    # the reference must be far more accurate than either (the tight scipy run bounds it)
    res["equal_accuracy"] = bool(max(ep, es) <= 3.0 * min(ep, es))
    res["agree"] = bool(res["rhs_agreement"] < 0.01 * min(ep, es))
    res["target"] = "polhode >= 50 x faster than solve_ivp at equal achieved error"
    return res


def run(cfg, repeats):
    """``cfg``: case name -> (t_final, sample_dt)."""
    return {name: run_case(name, *cfg[name], repeats) for name in CASES}
