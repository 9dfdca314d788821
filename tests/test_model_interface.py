"""The model interface, proven from outside: a model in one file, in every integrator.

The model is the spring-mass damper of :mod:`polhode.models.spring_mass_damper` (the
translational nutation damper; Hughes, *Spacecraft Attitude Dynamics*, 2nd ed., 2004, ch. 8;
Basilisk's ``LinearSpringMassDamper`` has the same physics), written with the documented
interface alone (:mod:`polhode.models.interface`) in that one file; its equations are in its
docstring.

Independent checks: the total angular momentum in N and the energy balance (conserved /
closed by the physics, not by construction), a second formulation of the same system (the
coupled 4x4 mass matrix of body rate and damper, never eliminated, integrated by scipy), the
major-axis rule (a minor-axis spinner with this damper ends spinning about its major axis;
lecture slides 27-29) and the linearisation's verdicts.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from numerics import check_dissipative_run, integrate_hub_and_coordinate

import polhode
from polhode import batch
from polhode.models.interface import Model
from polhode.models.spring_mass_damper import SIZE, SpringMassDamper

# a minor-axis spinner (hub I3 < I1, I2) with the damper at 1 m on the spin axis, moving
# radially: its spring is softer than the centrifugal stiffness mu Omega^2 of the spin (a strong
# damper: the mass swings out and the body turns over within minutes); STIFF holds the mass
# (k > mu Omega^2 for the spins of the linearisation test)
HUB = [120.0, 110.0, 60.0]
DAMPER = SpringMassDamper(axis=(1.0, 0.0, 0.0), position=(0.0, 0.0, 1.0), mass=5.0,
                          stiffness=1.0, damping=1.0)
STIFF = SpringMassDamper(axis=(1.0, 0.0, 0.0), position=(0.0, 0.0, 1.0), mass=5.0,
                         stiffness=15.0, damping=1.0)
W0 = [0.05, 0.0, 1.5]


def _reference(sc, dev, w0, t_final, t_eval):
    """The same system without the interface's elimination: the coupled mass matrix of
    (w', v'), ``[[I + J_p, mu n], [mu n^T, mu]]``, solved by numpy at every step; the right
    sides from the angular momentum theorem and Newton's law, written afresh; the attitude by
    the quaternion rate. Integrated by scipy's DOP853."""
    I = np.asarray(sc.inertia)
    p = dev.parameter_values()
    e, r0, mu, k, c = p[0:3], p[3:6], p[6], p[7], p[8]

    def coupled(w, X, V):
        rho = r0 + X * e
        n = np.cross(rho, e)
        Jp = mu * (rho @ rho * np.eye(3) - np.outer(rho, rho))
        Jp_dot = mu * V * (2.0 * (rho @ e) * np.eye(3) - np.outer(e, rho) - np.outer(rho, e))
        H = I @ w + Jp @ w + mu * V * n
        M = np.zeros((4, 4))
        M[:3, :3] = I + Jp
        M[:3, 3] = M[3, :3] = mu * n
        M[3, 3] = mu
        rhs_w = -np.cross(w, H) - Jp_dot @ w
        rhs_v = -k * X - c * V - mu * e @ np.cross(w, np.cross(w, rho))
        return M, np.concatenate([rhs_w, [rhs_v]])

    return integrate_hub_and_coordinate(coupled, w0, dev.initial_state(), t_final, t_eval)


@pytest.fixture(scope="module")
def sc():
    return polhode.Spacecraft(HUB, devices=[DAMPER])


def test_layout_and_state_names(sc):
    lay = sc.layout
    assert lay.device_states == slice(7, 9) and lay.work == slice(9, 12)
    traj = polhode.simulate(sc, W0, 1.0, method="rk4", dt=1e-3, sample_dt=0.5)
    assert traj.device_states.shape == (3, 2)
    assert "device1_x" in traj.columns() and "device1_v" in traj.columns()


def test_momentum_is_conserved_and_the_energy_balance_closes(sc):
    """H_N conserved and T(t) - T(0) = -E_diss to 1e-10 of the energy over 400 s (the nutation
    grows and the body turns over), DOP853 at tight tolerance."""
    traj = polhode.simulate(sc, W0, 400.0, rtol=1e-12, atol=1e-14, sample_dt=2.0)
    check_dissipative_run(traj, 0.2)           # the body has turned over


def test_against_the_coupled_formulation(sc):
    """The interface's eliminated equations agree with the coupled 4x4 system, integrated by
    another integrator (scipy), to the integrators' tolerance."""
    t_eval = np.linspace(0.0, 60.0, 31)
    ref = _reference(sc, DAMPER, W0, 60.0, t_eval)
    traj = polhode.simulate(sc, W0, 60.0, rtol=1e-12, atol=1e-14, sample_dt=2.0)
    assert np.allclose(traj.t, ref.t)
    assert np.max(np.abs(traj.omega - ref.y[4:7].T)) < 1e-8
    assert np.max(np.abs(traj.device_states - ref.y[7:9].T)) < 1e-8
    assert np.max(np.abs(np.abs(np.sum(traj.q * ref.y[0:4].T, axis=1)) - 1.0)) < 1e-10


def test_major_axis_rule_with_this_damper(sc):
    """Slides 27-29: spin about the minor axis (z) decays into spin about the major axis, x,
    whose moment is then I1 + mu d^2 = 125 kg m^2 (the damper, at d = 1 m on z, at rest): the
    final energy is |H|^2 / (2 * 125), so 1 - I_z / 125 of the initial energy (spin about z,
    I_z = 60, with W0's small nutation) is dissipated."""
    traj = polhode.simulate(sc, W0, 1500.0, method="rk4", dt=0.01, sample_dt=10.0)
    H_B = traj.angular_momentum("body")
    h = np.linalg.norm(H_B[-1])
    assert abs(H_B[-1, 0]) > (1.0 - 1e-6) * h          # H along the major axis
    assert abs(traj.energy()[-1] - h * h / (2.0 * 125.0)) < 1e-5 * traj.energy()[-1]
    assert np.max(np.abs(traj.device_states[-10:])) < 0.01 * np.max(np.abs(traj.device_states))


def test_every_integrator_runs_it_and_the_batch_engines_agree_bit_for_bit(sc):
    rk4 = polhode.simulate(sc, W0, 20.0, method="rk4", dt=1e-3, sample_dt=20.0)
    assert rk4.info["kernel"] == "general"
    W = np.tile(W0, (70, 1)) * (1.0 + 0.002 * np.arange(70))[:, None]
    res = batch.simulate(sc, W, 20.0, dt=1e-3, reduce=("final",))     # SoA engine (70 runs)
    one = batch.simulate(sc, W[:1], 20.0, dt=1e-3, reduce=("final",))  # per-run engine
    # same IEEE operations in the same order in the three RK4 kernels (pinned: one process)
    assert np.array_equal(res.final_omega[0], one.final_omega[0])
    assert np.array_equal(one.final_omega[0], rk4.omega[-1])
    dop = polhode.simulate(sc, W0, 20.0, rtol=1e-11, atol=1e-13, sample_dt=20.0)
    assert np.max(np.abs(dop.omega[-1] - rk4.omega[-1])) < 1e-8          # RK4 h^4 error
    bd = batch.simulate(sc, W[:2], 20.0, method="dop853", rtol=1e-11, atol=1e-13)
    assert np.max(np.abs(bd.final_omega[0] - dop.omega[-1])) < 1e-9
    assert np.all(np.isfinite(res.final_omega))


def test_linearization_verdicts():
    """Spin about the major axis with the damper: asymptotically stable but for the zero
    eigenvalues of the conserved quantities and the +-i Omega of the attitude about the spin
    axis; about the minor axis: unstable (slides 27-29). Undamped, the major-axis spin is
    marginally stable. A spring too soft for the spin, k < mu Omega^2 (the mass at r0 on the
    spin axis moves radially), cannot hold the mass: unstable even about the major axis."""
    big = polhode.Spacecraft([60.0, 70.0, 120.0], devices=[STIFF])
    lin = polhode.stability.linearize(big, [0.0, 0.0, 1.0])
    assert lin.state_names[-2:] == ("device1_x", "device1_v")
    ev = lin.eigenvalues
    rest = ev[(np.abs(ev) > 1e-6) & (np.abs(np.abs(ev) - 1.0) > 1e-6)]
    assert len(rest) == 4 and np.all(rest.real < -1e-6)
    small = polhode.Spacecraft(HUB, devices=[STIFF])
    assert polhode.stability.linearize(small, [0.0, 0.0, 1.0]).verdict == "unstable"
    undamped = SpringMassDamper(STIFF.axis, STIFF.position, STIFF.mass, STIFF.stiffness, 0.0)
    lin0 = polhode.stability.linearize(polhode.Spacecraft([60.0, 70.0, 120.0],
                                                          devices=[undamped]), [0.0, 0.0, 1.0])
    assert lin0.verdict == "marginally stable"
    soft = SpringMassDamper(STIFF.axis, STIFF.position, STIFF.mass, 0.8 * STIFF.mass, 1.0)
    lin_soft = polhode.stability.linearize(polhode.Spacecraft([60.0, 70.0, 120.0],
                                                              devices=[soft]), [0.0, 0.0, 1.0])
    assert lin_soft.verdict == "unstable"


@pytest.mark.parametrize("field, value", [("mass", 0.0), ("stiffness", -1.0),
                                          ("damping", -0.1), ("axis", (0.0, 0.0, 0.0))])
def test_bad_parameters_name_the_field(field, value):
    kw = dict(axis=(1.0, 0.0, 0.0), position=(0.0, 0.0, 0.8), mass=2.0, stiffness=40.0,
              damping=1.5)
    kw[field] = value
    with pytest.raises(ValueError, match=f"spring_mass_damper.{field}"):
        SpringMassDamper(**kw)


def test_a_device_that_numba_cannot_compile_is_refused():
    @dataclass(frozen=True)
    class Broken(Model):
        states = ("x",)
        parameter_size = 1

        def parameter_values(self):
            return np.zeros(1)

        def initial_state(self):
            return np.zeros(1)

        @staticmethod
        def forces(t, x, p, w, out):
            out[0] = {"not": "numba"}["not"]

        @staticmethod
        def rates(t, x, p, w, wd, dx, power):
            dx[0] = 0.0

    with pytest.raises(ValueError, match="Broken: numba cannot compile"):
        polhode.Spacecraft(HUB, devices=[Broken()])


@pytest.mark.parametrize("params, state, match", [
    (np.zeros(SIZE - 1), [0.0, 0.0], r"devices\[0\]: parameter_values\(\) must give 9 finite"),
    (np.full(SIZE, np.nan), [0.0, 0.0], r"devices\[0\]: parameter_values\(\) must give 9 finite"),
    (None, [0.0], r"devices\[0\]: initial_state\(\) must give 2 finite"),
    (None, [0.0, np.inf], r"devices\[0\]: initial_state\(\) must give 2 finite"),
])
def test_a_device_with_bad_values_is_refused_by_the_spacecraft(params, state, match):
    @dataclass(frozen=True)
    class Odd(SpringMassDamper):
        def parameter_values(self):
            return DAMPER.parameter_values() if params is None else params

        def initial_state(self):
            return np.array(state)

    odd = Odd(DAMPER.axis, DAMPER.position, DAMPER.mass, DAMPER.stiffness, DAMPER.damping)
    with pytest.raises(ValueError, match=match):
        polhode.Spacecraft(HUB, devices=[odd])
    with pytest.raises(ValueError, match=r"devices\[0\]: expected a polhode.models.interface"):
        polhode.Spacecraft(HUB, devices=[object()])


def test_reduced_mass_and_named_position():
    with pytest.warns(UserWarning, match="spring_mass_damper.axis: axis of length 2 was "
                                         "normalised"):
        d = SpringMassDamper((2.0, 0.0, 0.0), (0.0, 0.0, 1.0), 5.0, 15.0, 1.0,
                             spacecraft_mass=495.0)
    assert d.axis == (1.0, 0.0, 0.0)
    assert d.parameter_values()[6] == pytest.approx(5.0 * 495.0 / 500.0)
    with pytest.raises(ValueError, match="spring_mass_damper.position"):
        SpringMassDamper((1.0, 0.0, 0.0), (0.0, np.inf, 1.0), 5.0)
    with pytest.raises(ValueError, match="spring_mass_damper.spacecraft_mass"):
        SpringMassDamper((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), 5.0, spacecraft_mass=-1.0)


@dataclass(frozen=True)
class _ConstantBodyTorque(Model):
    """A device without states: a constant body torque M_B (N m) through ``b_d`` (the shape of
    an environment torque); its power goes to the external work."""

    torque: tuple = (0.0, 0.0, 0.0)
    parameter_size = 3

    def parameter_values(self):
        return np.array(self.torque, dtype=float)

    def initial_state(self):
        return np.zeros(0)

    @staticmethod
    def forces(t, x, p, w, out):
        for j in range(10):
            out[j] = 0.0
        out[10], out[11], out[12] = p[0], p[1], p[2]

    @staticmethod
    def rates(t, x, p, w, wd, dx, power):
        power[0] = 0.0
        power[1] = p[0] * w[0] + p[1] * w[1] + p[2] * w[2]
        power[2] = 0.0


def test_a_device_without_states_runs_and_its_samples_give_momentum_and_energy():
    # dH_B/dt + w x H_B = M_B, so H_N changes at C_NB M_B; here M_B along a pure spin about
    # principal axis 3 keeps the spin axis and H_N grows linearly: H_N(t) = (I3 w0 + M t) e3
    M = 0.01
    sc = polhode.Spacecraft(HUB, devices=[_ConstantBodyTorque((0.0, 0.0, M))])
    tr = polhode.simulate(sc, [0.0, 0.0, 1.0], 10.0, sample_dt=1.0)
    assert tr.device_states is None or tr.device_states.shape[1] == 0
    H = tr.angular_momentum("inertial")
    assert np.allclose(H[:, 2], HUB[2] * 1.0 + M * tr.t, rtol=1e-10)
    assert np.allclose(H[:, :2], 0.0, atol=1e-12)
    # T(t) - T(0) = W_ext
    T = tr.energy()
    assert np.allclose(T - T[0], tr.work[:, 1], rtol=1e-9, atol=1e-12)
