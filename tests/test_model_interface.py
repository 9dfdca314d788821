"""The model interface, proven from outside: a new model in one file, in every integrator.

The model is a linear spring-mass damper (the translational nutation damper; Hughes,
*Spacecraft Attitude Dynamics*, 2nd ed., 2004, ch. 8; Basilisk's ``LinearSpringMassDamper`` has
the same physics): a point mass on a spring and a dashpot that moves along a body-fixed unit
direction ``e`` through the point ``r0`` (B components, m, from the hub's centre of mass):
``rho = r0 + x e``. For a hub of mass M and a damper mass m the motion about the centre of mass
of the system is exactly that of the hub (inertia ``I`` about its own centre of mass) and a
particle of the reduced mass ``mu = m M / (m + M)`` at ``rho`` (the two-body problem), so:

* momentum ``h = mu rho x u`` with ``u = v e + w x rho`` (N m s), so ``h = J_p w + mu v n``
  with ``J_p = mu (|rho|^2 Id - rho rho^T)`` and ``n = rho x e``;
* energy ``E = 1/2 mu |u|^2 + 1/2 k x^2`` (J);
* along ``e`` (Newton): ``mu (v' + n . w' + e . (w x (w x rho))) = -k x - c v``, so
  ``v' = f - n . w'`` with ``f = (-k x - c v) / mu - e . (w x (w x rho))``;
* ``(dh/dt)_B = (J_p - mu n n^T) w' + J_p' w + mu f n`` with ``J_p' = mu (2 v (rho . e) Id -
  v (e rho^T + rho e^T))``, which gives the interface's ``A_d = -(J_p - mu n n^T)`` and
  ``b_d = -(w x h) - J_p' w - mu f n``; dissipated power ``c v^2``.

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
from scipy.integrate import solve_ivp

import polhode
from polhode import batch
from polhode.models.interface import Model, block

AXIS, POSITION, MASS, STIFFNESS, DAMPING, SIZE = block(axis=3, position=3, mass=1, stiffness=1,
                                                        damping=1)


@dataclass(frozen=True)
class SpringMassDamper(Model):
    """A point mass (reduced mass ``mass``, kg) on a spring (``stiffness``, N/m) and dashpot
    (``damping``, N s/m) along the unit body direction ``axis`` through ``position`` (m);
    states: displacement ``x`` (m) and its rate ``v`` (m/s)."""

    axis: tuple
    position: tuple
    mass: float
    stiffness: float
    damping: float
    x0: float = 0.0
    v0: float = 0.0

    states = ("x", "v")
    parameter_size = SIZE

    def __post_init__(self):
        e = np.asarray(self.axis, dtype=float)
        if e.shape != (3,) or not np.all(np.isfinite(e)) or not np.linalg.norm(e) > 0:
            raise ValueError(f"spring_mass_damper.axis: a nonzero finite 3-vector, got {self.axis}")
        if not self.mass > 0:
            raise ValueError(f"spring_mass_damper.mass: must be > 0 kg, got {self.mass}")
        if not self.stiffness >= 0:
            raise ValueError(f"spring_mass_damper.stiffness: must be >= 0 N/m, got "
                             f"{self.stiffness}")
        if not self.damping >= 0:
            raise ValueError(f"spring_mass_damper.damping: must be >= 0 N s/m, got "
                             f"{self.damping}")

    def parameter_values(self):
        e = np.asarray(self.axis, dtype=float)
        return np.concatenate([e / np.linalg.norm(e), np.asarray(self.position, dtype=float),
                               [self.mass, self.stiffness, self.damping]])

    def initial_state(self):
        return np.array([self.x0, self.v0])

    def rotated(self, R):
        return SpringMassDamper(tuple(R @ np.asarray(self.axis, float)),
                                tuple(R @ np.asarray(self.position, float)), self.mass,
                                self.stiffness, self.damping, self.x0, self.v0)

    @staticmethod
    def forces(t, x, p, w, out):
        e1, e2, e3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
        mu, k, c = p[MASS], p[STIFFNESS], p[DAMPING]
        X, V = x[0], x[1]
        r1, r2, r3 = p[POSITION] + X * e1, p[POSITION + 1] + X * e2, p[POSITION + 2] + X * e3
        n1, n2, n3 = r2 * e3 - r3 * e2, r3 * e1 - r1 * e3, r1 * e2 - r2 * e1      # rho x e
        wr1, wr2, wr3 = w[1] * r3 - w[2] * r2, w[2] * r1 - w[0] * r3, w[0] * r2 - w[1] * r1
        u1, u2, u3 = V * e1 + wr1, V * e2 + wr2, V * e3 + wr3
        h1, h2, h3 = mu * (r2 * u3 - r3 * u2), mu * (r3 * u1 - r1 * u3), mu * (r1 * u2 - r2 * u1)
        out[0], out[1], out[2] = h1, h2, h3
        out[3] = 0.5 * mu * (u1 * u1 + u2 * u2 + u3 * u3) + 0.5 * k * X * X
        rr = r1 * r1 + r2 * r2 + r3 * r3
        # A_d = -(J_p - mu n n^T), J_p = mu (|rho|^2 Id - rho rho^T): (xx, yy, zz, xy, xz, yz)
        out[4] = -mu * (rr - r1 * r1 - n1 * n1)
        out[5] = -mu * (rr - r2 * r2 - n2 * n2)
        out[6] = -mu * (rr - r3 * r3 - n3 * n3)
        out[7] = -mu * (-r1 * r2 - n1 * n2)
        out[8] = -mu * (-r1 * r3 - n1 * n3)
        out[9] = -mu * (-r2 * r3 - n2 * n3)
        # f = (-k x - c v) / mu - e . (w x (w x rho))
        wwr1, wwr2, wwr3 = w[1] * wr3 - w[2] * wr2, w[2] * wr1 - w[0] * wr3, w[0] * wr2 - w[1] * wr1
        f = (-k * X - c * V) / mu - (e1 * wwr1 + e2 * wwr2 + e3 * wwr3)
        # J_p' w = mu v (2 (rho . e) w - e (rho . w) - rho (e . w))
        re, rw, ew = r1 * e1 + r2 * e2 + r3 * e3, r1 * w[0] + r2 * w[1] + r3 * w[2], \
            e1 * w[0] + e2 * w[1] + e3 * w[2]
        g1 = mu * V * (2.0 * re * w[0] - e1 * rw - r1 * ew) + mu * f * n1
        g2 = mu * V * (2.0 * re * w[1] - e2 * rw - r2 * ew) + mu * f * n2
        g3 = mu * V * (2.0 * re * w[2] - e3 * rw - r3 * ew) + mu * f * n3
        out[10] = -(w[1] * h3 - w[2] * h2) - g1
        out[11] = -(w[2] * h1 - w[0] * h3) - g2
        out[12] = -(w[0] * h2 - w[1] * h1) - g3

    @staticmethod
    def rates(t, x, p, w, wd, dx, power):
        e1, e2, e3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
        mu, k, c = p[MASS], p[STIFFNESS], p[DAMPING]
        X, V = x[0], x[1]
        r1, r2, r3 = p[POSITION] + X * e1, p[POSITION + 1] + X * e2, p[POSITION + 2] + X * e3
        n1, n2, n3 = r2 * e3 - r3 * e2, r3 * e1 - r1 * e3, r1 * e2 - r2 * e1
        wr1, wr2, wr3 = w[1] * r3 - w[2] * r2, w[2] * r1 - w[0] * r3, w[0] * r2 - w[1] * r1
        wwr1, wwr2, wwr3 = w[1] * wr3 - w[2] * wr2, w[2] * wr1 - w[0] * wr3, w[0] * wr2 - w[1] * wr1
        f = (-k * X - c * V) / mu - (e1 * wwr1 + e2 * wwr2 + e3 * wwr3)
        dx[0] = V
        dx[1] = f - (n1 * wd[0] + n2 * wd[1] + n3 * wd[2])
        power[0] = 0.0
        power[1] = 0.0
        power[2] = c * V * V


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

    def f(t, s):
        q, w, X, V = s[0:4], s[4:7], s[7], s[8]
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
        acc = np.linalg.solve(M, np.concatenate([rhs_w, [rhs_v]]))
        q0, qv = q[0], q[1:]
        dq = 0.5 * np.concatenate([[-qv @ w], q0 * w + np.cross(qv, w)])
        return np.concatenate([dq, acc[:3], [V, acc[3]]])

    s0 = np.concatenate([[1.0, 0, 0, 0], w0, dev.initial_state()])
    return solve_ivp(f, (0.0, t_final), s0, method="DOP853", rtol=1e-12, atol=1e-14,
                     t_eval=t_eval)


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
    H = traj.angular_momentum("inertial")
    assert np.max(np.linalg.norm(H - H[0], axis=1)) < 1e-10 * np.linalg.norm(H[0])
    T = traj.energy()
    balance = T - T[0] + traj.dissipated()
    assert traj.dissipated()[-1] > 0.2 * T[0]          # most of the excess energy is gone
    assert np.max(np.abs(balance)) < 1e-10 * T[0]
    assert np.all(np.diff(T) < 1e-9 * T[0])            # energy only decreases (slide 27)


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
