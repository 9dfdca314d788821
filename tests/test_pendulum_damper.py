"""The pendulum nutation damper (:mod:`polhode.models.pendulum_damper`).

Independent checks: inertial H conserved and the energy balance closed (physics, not built in);
a second formulation (the body's equation from the definition of H and the hinge's from
Lagrange's equation, the theta-derivatives by complex step, the coupled 4x4 system solved by
numpy and integrated by scipy); the centrifugal pendulum's natural frequency ``Omega sqrt(R/L)``
(Den Hartog, *Mechanical Vibrations*, 1956, sec. 5.8) and with a spring ``+ k / (mu L^2)``;
the major-axis rule (lecture slides 27-29).
"""
from __future__ import annotations

import numpy as np
import pytest
from numerics import check_dissipative_run, integrate_hub_and_coordinate, zero_crossing_frequency

import polhode
from polhode import batch
from polhode.models.pendulum_damper import PendulumDamper

# a minor-axis spinner (spin about z) with a wobble damper: hinged 1 m from the spin axis, the
# arm pointing outwards (held there by the spin's centrifugal force, no spring), the bob
# swinging out of the spin plane, driven by the nutation
HUB = [120.0, 90.0, 60.0]
DAMPER = PendulumDamper(hinge=(1.0, 0.0, 0.0), axis=(0.0, 1.0, 0.0), arm=(1.0, 0.0, 0.0),
                        length=0.3, mass=4.0, damping=2.0)
W0 = [0.05, 0.0, 1.5]


def _geometry(p, th):
    """rho and t = a x r of the bob at angle th (real or complex), straight from the definition."""
    hinge, a, u, L = p[0:3], p[3:6], p[6:9], p[9]
    v = np.cross(a, u)
    r = L * (np.cos(th) * u + np.sin(th) * v)
    return hinge + r, np.cross(a, r)


def _reference(sc, dev, w0, t_final, t_eval):
    I = np.asarray(sc.inertia)
    p = dev.parameter_values()
    L, mu, k, c = p[9], p[10], p[11], p[12]
    eps = 1e-30

    def parts(th, thd, w):
        rho, t = _geometry(p, th)
        Jp = mu * (rho @ rho * np.eye(3) - np.outer(rho, rho))
        h = Jp @ w + mu * thd * np.cross(rho, t)                    # J_p w + mu theta' n
        vel = thd * t + np.cross(w, rho)
        T = 0.5 * mu * vel @ vel
        p_th = mu * (thd * L * L + w @ np.cross(rho, t))          # dT / d theta'
        return rho, t, Jp, h, T, p_th

    def coupled(w, th, thd):
        rho, t, Jp, h, _T, _p = parts(th, thd, w)
        _, _, _, h_c, T_c, p_c = parts(th + 1j * eps, thd, w)      # d/d theta by complex step
        dh_dth, dT_dth, dp_dth = h_c.imag / eps, T_c.imag / eps, p_c.imag / eps
        n = np.cross(rho, t)
        M = np.zeros((4, 4))
        M[:3, :3] = I + Jp
        M[:3, 3] = M[3, :3] = mu * n
        M[3, 3] = mu * L * L
        rhs_w = -np.cross(w, I @ w + h) - dh_dth * thd       # (dH/dt)_N = 0 in body axes
        rhs_th = dT_dth - dp_dth * thd - k * th - c * thd     # Lagrange's equation for theta
        return M, np.concatenate([rhs_w, [rhs_th]])

    return integrate_hub_and_coordinate(coupled, w0, dev.initial_state(), t_final, t_eval)


@pytest.fixture(scope="module")
def sc():
    return polhode.Spacecraft(HUB, devices=[DAMPER])


def test_momentum_is_conserved_and_the_energy_balance_closes(sc):
    traj = polhode.simulate(sc, W0, 1500.0, rtol=1e-12, atol=1e-14, sample_dt=5.0)
    check_dissipative_run(traj, 0.2)           # the body has turned over


def test_against_a_second_formulation(sc):
    t_eval = np.linspace(0.0, 60.0, 31)
    ref = _reference(sc, DAMPER, W0, 60.0, t_eval)
    traj = polhode.simulate(sc, W0, 60.0, rtol=1e-12, atol=1e-14, sample_dt=2.0)
    assert np.max(np.abs(traj.omega - ref.y[4:7].T)) < 1e-8
    assert np.max(np.abs(traj.device_states - ref.y[7:9].T)) < 1e-8
    assert np.max(np.abs(np.abs(np.sum(traj.q * ref.y[0:4].T, axis=1)) - 1.0)) < 1e-10


@pytest.mark.parametrize("k", [0.0, 3.0])
def test_centrifugal_pendulum_frequency(k):
    """Hinge at R from the spin axis and parallel to it, the arm pointing outwards: on a body
    spinning at Omega whose inertia dwarfs the bob's, the bob swings at
    ``sqrt(Omega^2 R / L + k / (mu L^2))`` (Den Hartog's centrifugal pendulum)."""
    R, L, m, Om = 1.0, 0.25, 1.0, 2.0
    dev = PendulumDamper(hinge=(R, 0.0, 0.0), axis=(0.0, 0.0, 1.0), arm=(1.0, 0.0, 0.0),
                         length=L, mass=m, stiffness=k)
    big = polhode.Spacecraft([1e9, 1e9, 1.2e9], devices=[dev])
    lin = polhode.stability.linearize(big, [0.0, 0.0, Om])
    expected = np.sqrt(Om * Om * R / L + k / (m * L * L))
    freqs = np.abs(lin.eigenvalues.imag)
    assert np.min(np.abs(freqs - expected)) < 1e-6 * expected
    # and in the time domain: the period of a small swing
    traj = polhode.simulate(polhode.Spacecraft([1e9, 1e9, 1.2e9], devices=[
        PendulumDamper(dev.hinge, dev.axis, dev.arm, L, m, k, theta0=1e-4)]), [0.0, 0.0, Om],
        20.0, rtol=1e-12, atol=1e-14, sample_dt=1e-3)
    assert zero_crossing_frequency(traj.t, traj.device_states[:, 0]) == pytest.approx(
        expected, rel=1e-5)


def test_major_axis_rule(sc):
    """Slides 27-29: the spin about the minor axis z ends about the major axis x, with the
    energy at the floor ``|H|^2 / (2 I_1)`` of the composite body as the bob has come to rest
    (``I + J_p`` at the final angle: the new spin's centrifugal force has swung the bob round
    to lie along the arm's new equilibrium)."""
    traj = polhode.simulate(sc, W0, 2000.0, method="rk4", dt=0.01, sample_dt=10.0)
    H_B = traj.angular_momentum("body")
    h = np.linalg.norm(H_B[-1])
    rho, _ = _geometry(DAMPER.parameter_values(), traj.device_states[-1, 0])
    mu = DAMPER.reduced_mass
    I_eff = np.diag(HUB) + mu * (rho @ rho * np.eye(3) - np.outer(rho, rho))
    moments, axes = np.linalg.eigh(I_eff)
    assert abs(H_B[-1] @ axes[:, 2]) > 0.99 * h                # H along the major axis
    floor = h * h / (2.0 * moments[2])
    T = traj.energy()
    assert 0.0 <= T[-1] - floor < 0.01 * (T[0] - floor)       # 99 % of the excess dissipated
    rates = np.abs(traj.device_states[:, 1])
    assert np.max(rates[-10:]) < 0.05 * np.max(rates)          # the pendulum is nearly at rest


def test_every_integrator_and_the_batch_engines(sc):
    rk4 = polhode.simulate(sc, W0, 20.0, method="rk4", dt=1e-3, sample_dt=20.0)
    W = np.tile(W0, (70, 1)) * (1.0 + 0.002 * np.arange(70))[:, None]
    soa = batch.simulate(sc, W, 20.0, dt=1e-3, reduce=("final",))
    one = batch.simulate(sc, W[:1], 20.0, dt=1e-3, reduce=("final",))
    assert np.array_equal(soa.final_omega[0], one.final_omega[0])      # same operations
    assert np.array_equal(one.final_omega[0], rk4.omega[-1])
    dop = polhode.simulate(sc, W0, 20.0, rtol=1e-11, atol=1e-13, sample_dt=20.0)
    assert np.max(np.abs(dop.omega[-1] - rk4.omega[-1])) < 1e-8


def test_linearisation_verdicts():
    """Major-axis spin with the damper: asymptotically stable apart from the conserved
    quantities and the attitude about the spin axis; minor-axis spin: unstable."""
    stiff = PendulumDamper(hinge=(0.0, 0.0, 0.5), axis=(0.0, 1.0, 0.0), arm=(0.0, 0.0, 1.0),
                           length=0.3, mass=4.0, stiffness=20.0, damping=0.6)
    major = polhode.Spacecraft([60.0, 70.0, 120.0], devices=[stiff])
    lin = polhode.stability.linearize(major, [0.0, 0.0, 1.0])
    assert lin.state_names[-2:] == ("device1_theta", "device1_rate")
    ev = lin.eigenvalues
    rest = ev[(np.abs(ev) > 1e-6) & (np.abs(np.abs(ev) - 1.0) > 1e-6)]
    assert len(rest) == 4 and np.all(rest.real < -1e-6)
    minor = polhode.Spacecraft(HUB, devices=[stiff])
    assert polhode.stability.linearize(minor, [0.0, 0.0, 1.0]).verdict == "unstable"


def test_reduced_mass_and_rotation():
    d = PendulumDamper((0, 0, 1), (0, 1, 0), (1, 0.5, 0), 0.2, 2.0, spacecraft_mass=98.0)
    assert d.reduced_mass == pytest.approx(2.0 * 98.0 / 100.0)
    assert np.allclose(d.arm, (1.0, 0.0, 0.0))            # the part perpendicular to the axis
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    r = d.rotated(R)
    assert np.allclose(r.axis, R @ np.asarray(d.axis)) and np.allclose(r.hinge, d.hinge)


@pytest.mark.parametrize("field,kwargs,message", [
    ("length", {"length": 0.0}, "pendulum_damper.length"),
    ("mass", {"mass": -1.0}, "pendulum_damper.mass"),
    ("stiffness", {"stiffness": -1.0}, "pendulum_damper.stiffness"),
    ("damping", {"damping": -0.1}, "pendulum_damper.damping"),
    ("arm", {"arm": (0.0, 2.0, 0.0)}, "pendulum_damper.arm: must not be parallel"),
    ("axis", {"axis": (0.0, 0.0, 0.0)}, "pendulum_damper.axis"),
    ("hinge", {"hinge": (0.0, np.nan, 0.0)}, "pendulum_damper.hinge"),
    ("spacecraft_mass", {"spacecraft_mass": 0.0}, "pendulum_damper.spacecraft_mass"),
])
def test_bad_parameters_are_named(field, kwargs, message):
    args = dict(hinge=(0.0, 0.0, 1.0), axis=(0.0, 1.0, 0.0), arm=(1.0, 0.0, 0.0), length=0.2,
                mass=1.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        PendulumDamper(**args)
