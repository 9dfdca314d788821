"""Cross-checks against Basilisk (AVS Lab; ``pip install bsk``, the ``[bench]`` extra): the same
device simulated by code no one here wrote. Skipped when Basilisk is absent.

* Spring-mass damper: Basilisk's ``LinearSpringMassDamper`` on a hub of mass M integrates the
  hub's and the particle's translation with its RK4; polhode integrates the reduced two-body
  equations (:mod:`polhode.models.spring_mass_damper`, ``spacecraft_mass=M``). At the same RK4
  step the body rates agree to round-off, and both differ from a DOP853 reference at 1e-12 by
  the same RK4 truncation error.
* Hinged panel: Basilisk's ``HingedRigidBodyStateEffector`` (the panel turns about its frame's
  h2 axis with its centre of mass at ``-d s1``) against :class:`polhode.HingedPanel` with the
  hinge axis ``h2``, the arm ``-h1`` and the inertia ``[HB]^T I_S [HB]``: the same agreement.
* Slosh pendulum: Basilisk's ``SphericalPendulum`` (hinge ``d``, frame ``pHat_01..03``, angles
  phi about ``pHat_03`` and theta towards ``-pHat_03``) against :class:`polhode.SloshPendulum`
  with ``rest = pHat_01``, ``pole = pHat_03``, ``theta = phi_B``, ``phi = -theta_B``: undamped,
  the same agreement to round-off. Damped (``D = c Id``, a torque ``-c nu`` on the arm), the
  energy balance: polhode's energy falls by exactly what its damping dissipates (1e-10); the
  energy Basilisk 2.12 logs falls by a tenth of what its own states dissipate (``c |nu|^2``
  integrated along its run), so the two runs part: the energy bookkeeping of Basilisk's
  spherical pendulum damping is wrong (its issue #1484), while its spring-mass damper's closes.
"""
from __future__ import annotations

import numpy as np
import pytest

import polhode

pytest.importorskip("Basilisk")


def _hub(I, M, w0, dt):
    """A Basilisk simulation with one task and a hub of inertia I about its centre of mass
    (at B) and mass M: ``(sim, spacecraft)``."""
    from Basilisk.architecture import bskLogging
    from Basilisk.simulation import spacecraft
    from Basilisk.utilities import SimulationBaseClass, macros

    bskLogging.setDefaultLogLevel(bskLogging.BSK_WARNING)
    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess("proc")
    proc.addTask(sim.CreateNewTask("task", macros.sec2nano(dt)))
    sc = spacecraft.Spacecraft()
    sc.ModelTag = "sc"
    sc.hub.mHub = M
    sc.hub.r_BcB_B = [[0.0], [0.0], [0.0]]
    sc.hub.IHubPntBc_B = np.asarray(I).tolist()
    sc.hub.omega_BN_BInit = [[w] for w in w0]
    return sim, sc


def _run(sim, sc, effector, state_name, t_final):
    """Run with ``effector`` on the hub; the body rates each second and the final value of the
    effector's state ``state_name``."""
    from Basilisk.utilities import macros

    sc.addStateEffector(effector)
    sim.AddModelToTask("task", sc)
    sim.AddModelToTask("task", effector)
    rec = sc.scStateOutMsg.recorder(macros.sec2nano(1.0))
    sim.AddModelToTask("task", rec)
    sim.InitializeSimulation()
    sim.ConfigureStopTime(macros.sec2nano(t_final))
    sim.ExecuteSimulation()
    return np.asarray(rec.omega_BN_B), sc.dynManager.getStateObject(state_name).getState()[0][0]


def _compare(sc, w0, t_final, dt, w_b, x_b):
    """polhode's RK4 at Basilisk's step against Basilisk, and both against DOP853 at 1e-12."""
    rk4 = polhode.simulate(sc, w0, t_final, method="rk4", dt=dt, sample_dt=1.0)
    ref = polhode.simulate(sc, w0, t_final, rtol=1e-12, atol=1e-14, sample_dt=1.0)
    assert w_b.shape == rk4.omega.shape
    assert np.max(np.abs(w_b - rk4.omega)) < 1e-13 * np.max(np.abs(w_b))   # round-off
    assert abs(x_b - rk4.device_states[-1, 0]) < 1e-12
    err_b = np.max(np.abs(w_b - ref.omega))
    err_p = np.max(np.abs(rk4.omega - ref.omega))
    assert 0 < err_p < 1e-8 and abs(err_b - err_p) < 1e-3 * err_p       # the same RK4 error


def _basilisk_smd(I, M, m, k, c, r0, e, w0, rho0, dt, t_final):
    from Basilisk.simulation import linearSpringMassDamper

    sim, sc = _hub(I, M, w0, dt)
    smd = linearSpringMassDamper.LinearSpringMassDamper()
    smd.k, smd.c, smd.massInit = k, c, m
    smd.r_PB_B = [[v] for v in r0]
    smd.pHat_B = [[v] for v in e]
    smd.rhoInit, smd.rhoDotInit = rho0, 0.0
    return _run(sim, sc, smd, smd.nameOfRhoState, t_final)


def test_spring_mass_damper_agrees_with_basilisk_to_round_off():
    I, M = np.diag([120.0, 110.0, 60.0]), 500.0
    m, k, c = 5.0, 15.0, 1.0
    r0, e = (0.0, 0.0, 1.0), (1.0, 0.0, 0.0)
    w0, rho0, dt, t_final = [0.05, 0.0, 1.5], 0.01, 0.01, 100.0
    w_b, rho_b = _basilisk_smd(I, M, m, k, c, r0, e, w0, rho0, dt, t_final)
    sc = polhode.Spacecraft(I, devices=[polhode.SpringMassDamper(
        e, r0, m, k, c, x0=rho0, spacecraft_mass=M)])
    _compare(sc, w0, t_final, dt, w_b, rho_b)


def test_hinged_panel_agrees_with_basilisk_to_round_off():
    from Basilisk.simulation import hingedRigidBodyStateEffector

    I, M = np.diag([120.0, 110.0, 60.0]), 500.0
    m, k, c, d = 10.0, 8.0, 0.5, 1.2
    I_S = np.diag([0.8, 3.3, 4.1])
    dcm_HB = np.array([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])
    r_HB = (0.5, 0.0, 0.2)
    w0, th0, dt, t_final = [0.05, 0.02, 1.5], 0.05, 0.01, 100.0
    sim, bsk_sc = _hub(I, M, w0, dt)
    panel = hingedRigidBodyStateEffector.HingedRigidBodyStateEffector()
    panel.mass, panel.d, panel.k, panel.c = m, d, k, c
    panel.IPntS_S = I_S.tolist()
    panel.dcm_HB = dcm_HB.tolist()
    panel.r_HB_B = [[v] for v in r_HB]
    panel.thetaInit, panel.thetaDotInit = th0, 0.0
    w_b, th_b = _run(sim, bsk_sc, panel, panel.nameOfThetaState, t_final)
    sc = polhode.Spacecraft(I, devices=[polhode.HingedPanel(
        r_HB, tuple(dcm_HB[1]), tuple(-dcm_HB[0]), d, m, dcm_HB.T @ I_S @ dcm_HB, k, c,
        spacecraft_mass=M, theta0=th0)])
    _compare(sc, w0, t_final, dt, w_b, th_b)


def _sphere(c, dt, t_final, stepwise=False):
    """Basilisk's SphericalPendulum (L = 0.3 m, 4 kg, hinge 1 m out along b1, the frame P = B)
    on the hub of the other checks: body rates each second, the final states, the logged energy
    and, ``stepwise``, the power ``c |nu|^2`` of its own states at every step."""
    from Basilisk.simulation import sphericalPendulum
    from Basilisk.utilities import macros

    sim, sc = _hub(np.diag([120.0, 110.0, 60.0]), 500.0, [0.05, 0.0, 1.5], dt)
    sp = sphericalPendulum.SphericalPendulum()
    sp.pendulumRadius, sp.massInit = 0.3, 4.0
    sp.d = [[1.0], [0.0], [0.0]]
    sp.pHat_01, sp.pHat_02, sp.pHat_03 = [[1.0], [0.0], [0.0]], [[0.0], [1.0], [0.0]], \
        [[0.0], [0.0], [1.0]]
    sp.D = (c * np.eye(3)).tolist()
    sp.phiDotInit, sp.thetaDotInit = 0.01, 0.02
    sc.addStateEffector(sp)
    sim.AddModelToTask("task", sc)
    sim.AddModelToTask("task", sp)
    rec = sc.scStateOutMsg.recorder(macros.sec2nano(1.0))
    log = sc.logger(["totRotEnergy"], macros.sec2nano(dt))
    sim.AddModelToTask("task", rec)
    sim.AddModelToTask("task", log)
    sim.InitializeSimulation()

    def state(name):
        return sc.dynManager.getStateObject(name).getState()[0][0]

    power = []
    n = int(round(t_final / dt))
    for k in range(n + 1 if stepwise else 1):
        if stepwise:
            th, phd, thd = (state(sp.nameOfThetaState), state(sp.nameOfPhiDotState),
                            state(sp.nameOfThetaDotState))
            power.append(c * (np.cos(th) ** 2 * phd ** 2 + thd ** 2))
        if not stepwise or k < n:
            sim.ConfigureStopTime(macros.sec2nano(((k + 1) if stepwise else n) * dt))
            sim.ExecuteSimulation()
    names = (sp.nameOfPhiState, sp.nameOfThetaState, sp.nameOfPhiDotState,
             sp.nameOfThetaDotState)
    return (np.asarray(rec.omega_BN_B), [state(nm) for nm in names],
            np.asarray(log.totRotEnergy), np.asarray(power))


def _polhode_sphere(c):
    return polhode.Spacecraft(np.diag([120.0, 110.0, 60.0]), devices=[polhode.SloshPendulum(
        hinge=(1.0, 0.0, 0.0), rest=(1.0, 0.0, 0.0), pole=(0.0, 0.0, 1.0), length=0.3, mass=4.0,
        damping=c, spacecraft_mass=500.0, theta_rate0=0.01, phi_rate0=-0.02)])


def test_slosh_pendulum_agrees_with_basilisk_to_round_off():
    dt, t_final = 0.01, 100.0
    w_b, (phi, theta, phid, thetad), _, _ = _sphere(0.0, dt, t_final)
    rk4 = polhode.simulate(_polhode_sphere(0.0), [0.05, 0.0, 1.5], t_final, method="rk4", dt=dt,
                           sample_dt=1.0)
    assert np.max(np.abs(w_b - rk4.omega)) < 1e-13 * np.max(np.abs(w_b))
    assert np.max(np.abs(np.array([phi, -theta, phid, -thetad]) - rk4.device_states[-1])) < 1e-12


def test_slosh_damping_energy_balance_closes_in_polhode():
    import Basilisk

    c, dt, t_final = 0.5, 0.01, 20.0
    _, _, E_b, P_b = _sphere(c, dt, t_final, stepwise=True)
    traj = polhode.simulate(_polhode_sphere(c), [0.05, 0.0, 1.5], t_final, method="rk4", dt=dt,
                            sample_dt=dt)
    E = traj.energy()
    assert abs(E[-1] - E[0] + traj.dissipated()[-1]) < 1e-10 * E[0]
    # Basilisk's logged energy against the dissipation of its own states (trapezoid at dt: its
    # error is ~1e-6 of the integral, as its spring-mass damper's balance closes to 6e-7 so)
    lost_b = E_b[0] - E_b[-1]
    dissipated_b = float(np.sum(0.5 * (P_b[1:] + P_b[:-1])) * dt)
    assert dissipated_b > 0.0 and lost_b > 0.0
    if Basilisk.__version__.startswith("2.12"):   # the figures of bsk 2.12.1 (issue #1484)
        assert lost_b < 0.2 * dissipated_b
