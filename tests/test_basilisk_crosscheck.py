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
