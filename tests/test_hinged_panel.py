"""The hinged rigid panel, the first mode of a flexible appendage
(:mod:`polhode.models.hinged_panel`).

Independent checks: inertial H conserved and the energy balance closed (physics, not built in);
a second formulation in which every theta- and theta'-derivative of H and T is taken by complex
step from their definitions (Lagrange's equation for the hinge, dH/dt = 0 for the body) and
integrated by scipy; the point-bob limit against :class:`polhode.PendulumDamper`; the torsional
pendulum's frequency ``sqrt(k / (J_a + mu L^2))`` and decay on a heavy, still hub; the
centrifugal stiffening of a spinning hub.
"""
from __future__ import annotations

import numpy as np
import pytest
from numerics import check_dissipative_run, integrate_hub_and_coordinate, zero_crossing_frequency

import polhode
from polhode.models.hinged_panel import HingedPanel
from polhode.models.pendulum_damper import PendulumDamper

# a 10 kg solar-array panel, 2 m x 1 m, its centre 1.2 m out along y from a hinge at 0.5 m on y,
# hinged about z (bending in the spin plane would be about x; this one flaps about the body z)
PLATE = np.diag([10.0 * 1.0 / 12, 10.0 * 4.0 / 12, 10.0 * 5.0 / 12])   # in the panel's (x, y, z)
HUB = [120.0, 90.0, 60.0]
PANEL = HingedPanel(hinge=(0.0, 0.5, 0.0), axis=(1.0, 0.0, 0.0), arm=(0.0, 1.0, 0.0),
                    length=1.2, mass=10.0, inertia=PLATE, stiffness=8.0, damping=0.5)
W0 = [0.05, 0.0, 1.5]


def _rotation(a, th):
    """Rodrigues' rotation about the unit ``a`` by ``th`` (real or complex)."""
    A = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.cos(th) * np.eye(3) + np.sin(th) * A + (1.0 - np.cos(th)) * np.outer(a, a)


def _reference(sc, dev, w0, t_final, t_eval):
    I = np.asarray(sc.inertia)
    a, u, hinge = np.asarray(dev.axis), np.asarray(dev.arm), np.asarray(dev.hinge)
    J0, L, mu = np.asarray(dev.inertia), dev.length, dev.reduced_mass
    k, c = dev.stiffness, dev.damping
    eps = 1e-30

    def H_T(th, thd, w):
        R = _rotation(a, th)
        rho = hinge + L * R @ u
        vel = thd * np.cross(a, rho - hinge) + np.cross(w, rho)
        wp = w + thd * a
        J = R @ J0 @ R.T
        H = I @ w + mu * np.cross(rho, vel) + J @ wp
        T = 0.5 * w @ I @ w + 0.5 * mu * vel @ vel + 0.5 * wp @ J @ wp
        return H, T, rho, J

    def coupled(w, th, thd):
        """Every coefficient from H and T, never from the hand-derived terms: H and T are
        linear and quadratic in the velocities (w, theta'), so the mass matrix is read off
        them at unit velocities, and the theta-derivatives are complex steps."""
        H, _, _, _ = H_T(th, thd, w)
        H_th, T_th = (v.imag / eps for v in H_T(th + 1j * eps, thd, w)[:2])
        zero = np.zeros(3)
        m_v = H_T(th, 1.0, zero)[0].real                       # dH/dtheta' = d^2T/dw dtheta'
        dm_v = H_T(th + 1j * eps, 1.0, zero)[0].imag / eps
        j_th = 2.0 * H_T(th, 1.0, zero)[1].real                # d^2T/dtheta'^2
        dj_th = 2.0 * H_T(th + 1j * eps, 1.0, zero)[1].imag / eps
        M = np.zeros((4, 4))
        M[:3, :3] = np.column_stack([H_T(th, 0.0, e)[0].real for e in np.eye(3)])
        M[:3, 3] = M[3, :3] = m_v
        M[3, 3] = j_th
        rhs_w = -np.cross(w, H) - H_th * thd                   # (dH/dt)_N = 0 in body axes
        # Lagrange: d/dt (m_v . w + J_th theta') - dT/dtheta = -k theta - c theta'
        rhs_th = T_th - (dm_v @ w + dj_th * thd) * thd - k * th - c * thd
        return M, np.concatenate([rhs_w, [rhs_th]])

    return integrate_hub_and_coordinate(coupled, w0, dev.initial_state(), t_final, t_eval)


@pytest.fixture(scope="module")
def sc():
    return polhode.Spacecraft(HUB, devices=[PANEL])


def test_momentum_is_conserved_and_the_energy_balance_closes(sc):
    traj = polhode.simulate(sc, W0, 600.0, rtol=1e-12, atol=1e-14, sample_dt=5.0)
    check_dissipative_run(traj, 1e-3)


def test_against_a_second_formulation(sc):
    t_eval = np.linspace(0.0, 30.0, 16)
    ref = _reference(sc, PANEL, W0, 30.0, t_eval)
    traj = polhode.simulate(sc, W0, 30.0, rtol=1e-12, atol=1e-14, sample_dt=2.0)
    assert np.max(np.abs(traj.omega - ref.y[4:7].T)) < 1e-7
    assert np.max(np.abs(traj.device_states - ref.y[7:9].T)) < 1e-7


def test_point_bob_limit_is_the_pendulum_damper():
    kw = dict(hinge=(0.0, 0.5, 0.0), axis=(1.0, 0.0, 0.0), arm=(0.0, 1.0, 0.0), length=1.2,
              mass=10.0, stiffness=8.0, damping=0.5, theta0=0.1)
    panel = HingedPanel(inertia=np.eye(3) * 1e-12, **kw)
    bob = PendulumDamper(**kw)
    a = polhode.simulate(polhode.Spacecraft(HUB, devices=[panel]), W0, 50.0, rtol=1e-12,
                         atol=1e-14, sample_dt=5.0)
    b = polhode.simulate(polhode.Spacecraft(HUB, devices=[bob]), W0, 50.0, rtol=1e-12,
                         atol=1e-14, sample_dt=5.0)
    assert np.max(np.abs(a.omega - b.omega)) < 1e-9
    assert np.max(np.abs(a.device_states - b.device_states)) < 1e-9


def test_torsional_frequency_on_a_still_heavy_hub():
    """``sqrt(k / J_theta)``, ``J_theta = a . J0 a + mu L^2`` (the panel's inertia about the
    hinge), linearised about rest."""
    big = polhode.Spacecraft([1e9, 1e9, 1.2e9], devices=[PANEL])
    expected = np.sqrt(PANEL.stiffness / PANEL.hinge_inertia)
    assert PANEL.hinge_inertia == pytest.approx(PLATE[0, 0] + 10.0 * 1.2 ** 2)
    lin = polhode.stability.linearize(big, [0.0, 0.0, 0.0])
    ev = lin.eigenvalues[np.abs(lin.eigenvalues) > 1e-3]          # the panel's pair
    assert len(ev) == 2
    assert np.all(np.abs(np.abs(ev) - expected) < 1e-6 * expected)      # natural frequency
    # and its decay, -c / (2 J_theta), the damped oscillator's
    assert np.all(np.abs(ev.real + PANEL.damping / (2 * PANEL.hinge_inertia)) < 1e-6 * expected)


def test_spin_stiffens_the_panel_as_the_centrifugal_field_says():
    """Spin Omega about z (a heavy hub), hinge axis x at y_h on y, the panel out along y: the
    centrifugal potential ``-Omega^2 (mu |rho_xy|^2 + z . J z) / 2`` stiffens the hinge by
    ``k_c = Omega^2 (mu L (y_h + L) + J_zz - J_yy)`` (its second derivative in theta), so a
    small swing has the frequency ``sqrt((k + k_c) / J_theta)``."""
    spin = 0.8
    sc = polhode.Spacecraft([1e9, 1e9, 1.2e9], devices=[HingedPanel(
        PANEL.hinge, PANEL.axis, PANEL.arm, PANEL.length, PANEL.mass, PLATE, PANEL.stiffness,
        0.0, theta0=1e-4)])
    traj = polhode.simulate(sc, [0.0, 0.0, spin], 40.0, rtol=1e-12, atol=1e-14, sample_dt=1e-3)
    freq = zero_crossing_frequency(traj.t, traj.device_states[:, 0])
    k_c = spin ** 2 * (10.0 * 1.2 * 0.5 + 10.0 * 1.2 ** 2 + PLATE[2, 2] - PLATE[1, 1])
    expected = np.sqrt((PANEL.stiffness + k_c) / PANEL.hinge_inertia)
    assert freq == pytest.approx(expected, rel=1e-4)


@pytest.mark.parametrize("kwargs,message", [
    ({"length": -0.1}, "hinged_panel.length"),
    ({"mass": 0.0}, "hinged_panel.mass"),
    ({"inertia": [1.0, 1.0, 3.0]}, "hinged_panel.inertia"),
    ({"arm": (1.0, 0.0, 0.0)}, "hinged_panel.arm: must not be parallel"),
    ({"damping": -1.0}, "hinged_panel.damping"),
])
def test_bad_parameters_are_named(kwargs, message):
    args = dict(hinge=(0.0, 0.5, 0.0), axis=(1.0, 0.0, 0.0), arm=(0.0, 1.0, 0.0), length=1.2,
                mass=10.0, inertia=PLATE)
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        HingedPanel(**args)


def test_spin_criteria_see_the_panel_held_in_place():
    """A panel changes which axis is which: a hub of moments (100, 97, 99) kg m^2 spins stably
    about its minor axis y (slide 26), but a 10 kg panel 1.7 m out on z adds mu L^2 = 28.9 kg m^2
    about x and y and makes y the intermediate axis. The spin criteria analyse
    ``Spacecraft.locked_inertia`` (the panel welded at rest), and the linearisation of the
    full, hinged model with a stiff hinge agrees."""
    panel = HingedPanel(hinge=(0.0, 0.0, 0.0), axis=(1.0, 0.0, 0.0), arm=(0.0, 0.0, 1.0),
                        length=1.7, mass=10.0, inertia=[0.1, 0.1, 0.02], stiffness=5e4)
    sc = polhode.Spacecraft([100.0, 97.0, 99.0], devices=[panel])
    expected = np.diag([100.0 + 28.9 + 0.1, 97.0 + 28.9 + 0.1, 99.0 + 0.02])
    assert np.allclose(sc.locked_inertia, expected, rtol=1e-12)
    assert polhode.stability.principal_spin([100.0, 97.0, 99.0], 2, 1.0).rigid_verdict == \
        "marginally stable"
    assert polhode.stability.principal_spin(sc, 2, 1.0).rigid_verdict == "unstable"
    assert polhode.stability.linearize(sc, [0.0, 1.0, 0.0]).verdict == "unstable"
