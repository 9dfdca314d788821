"""The slosh pendulum (:mod:`polhode.models.slosh`).

Independent checks: inertial H conserved and the energy balance closed (physics, not built in);
a second formulation (the body's equation from the definition of H, the angles' from Lagrange's
equations with the q-derivatives by complex step, the coupled 5x5 system solved by numpy and
integrated by scipy); the planar limit against the pendulum damper; the spherical centrifugal
pendulum's two frequencies ``Omega sqrt(R / L)`` and ``Omega sqrt(1 + R / L)`` (Den Hartog,
*Mechanical Vibrations*, 1956, sec. 5.8, and the same argument out of the plane); the major-axis
rule (lecture slides 27-29).
"""
from __future__ import annotations

import numpy as np
import pytest
from numerics import check_dissipative_run, integrate_hub_and_coordinate

import polhode
from polhode import batch
from polhode.models.slosh import SloshPendulum

# a minor-axis spinner (spin about z) with a tank 1 m off the spin axis: the sloshing mass hangs
# outwards (+x), held there by the centrifugal force
HUB = [120.0, 90.0, 60.0]
SLOSH = SloshPendulum(hinge=(1.0, 0.0, 0.0), rest=(1.0, 0.0, 0.0), length=0.3, mass=4.0,
                      damping=2.0, theta0=0.05, phi0=-0.03)
W0 = [0.05, 0.0, 1.5]


def _rho(p, q):
    """The bob's position at the angles q = (theta, phi), real or complex, from the definition."""
    hinge, u, a, L = p[0:3], p[3:6], p[6:9], p[9]
    v = np.cross(a, u)
    th, ph = q
    return hinge + L * (np.cos(ph) * (np.cos(th) * u + np.sin(th) * v) + np.sin(ph) * a)


def _jacobian(p, q, eps=1e-30):
    """d rho / d q (3x2) by complex step."""
    q = np.asarray(q, dtype=complex)
    return np.array([(_rho(p, q + 1j * eps * np.eye(2)[j])).imag / eps for j in range(2)]).T


def _reference(sc, dev, w0, t_final, t_eval):
    I = np.asarray(sc.inertia)
    p = dev.parameter_values()
    L, mu, c = p[9], p[10], p[11]
    eps = 1e-30

    def parts(q, qd, w, T):
        rho = _rho(p, q)
        Jp = mu * (rho @ rho * np.eye(3) - np.outer(rho, rho))
        vel = T @ qd + np.cross(w, rho)
        h = mu * np.cross(rho, vel)
        return h, 0.5 * mu * vel @ vel, mu * T.T @ vel, Jp         # H share, T, dT/dq'

    def coupled(w, q, qd):
        T = _jacobian(p, q)
        h, _, _, Jp = parts(q, qd, w, T)
        dh, dT, dpq = np.zeros((3, 2)), np.zeros(2), np.zeros((2, 2))
        for j in range(2):                      # d/dq_j by complex step (T's too, in closed form)
            qc = q + 1j * eps * np.eye(2)[j]
            Tc = _jacobian_c(p, qc)
            hc, Ec, pc, _ = parts(qc, qd, w, Tc)
            dh[:, j], dT[j], dpq[:, j] = hc.imag / eps, Ec.imag / eps, pc.imag / eps
        N = np.array([np.cross(_rho(p, q), T[:, i]) for i in range(2)]).T
        M = np.zeros((5, 5))
        M[:3, :3] = I + Jp
        M[:3, 3:] = mu * N
        M[3:, :3] = mu * N.T
        M[3:, 3:] = mu * T.T @ T
        rhs_w = -np.cross(w, I @ w + h) - dh @ qd           # (dH/dt)_N = 0 in body axes
        rhs_q = dT - dpq @ qd - (c / (L * L)) * T.T @ T @ qd   # Lagrange, dashpot on rho'
        return M, np.concatenate([rhs_w, rhs_q])

    return integrate_hub_and_coordinate(coupled, w0, dev.initial_state(), t_final, t_eval)


def _jacobian_c(p, qc):
    """d rho / d q at complex q, written out (complex step cannot be nested)."""
    u, a, L = p[3:6], p[6:9], p[9]
    v = np.cross(a, u)
    th, ph = qc
    e = np.cos(th) * u + np.sin(th) * v
    de = -np.sin(th) * u + np.cos(th) * v
    return L * np.array([np.cos(ph) * de, -np.sin(ph) * e + np.cos(ph) * a]).T


def test_jacobian_written_out_is_the_derivative():
    p = SLOSH.parameter_values()
    q = np.array([0.4, -0.7])
    assert np.max(np.abs(_jacobian_c(p, q.astype(complex)).real - _jacobian(p, q))) < 1e-15


@pytest.fixture(scope="module")
def sc():
    return polhode.Spacecraft(HUB, devices=[SLOSH])


def test_momentum_is_conserved_and_the_energy_balance_closes(sc):
    traj = polhode.simulate(sc, W0, 1500.0, rtol=1e-12, atol=1e-14, sample_dt=5.0)
    check_dissipative_run(traj, 0.2)           # the body has turned over


def test_against_a_second_formulation(sc):
    t_eval = np.linspace(0.0, 60.0, 31)
    ref = _reference(sc, SLOSH, W0, 60.0, t_eval)
    traj = polhode.simulate(sc, W0, 60.0, rtol=1e-12, atol=1e-14, sample_dt=2.0)
    assert np.max(np.abs(traj.omega - ref.y[4:7].T)) < 1e-8
    assert np.max(np.abs(traj.device_states - ref.y[7:11].T)) < 1e-8
    assert np.max(np.abs(np.abs(np.sum(traj.q * ref.y[0:4].T, axis=1)) - 1.0)) < 1e-10


def test_planar_limit_is_the_pendulum_damper():
    """Spin about the pole (a principal axis) with the hinge in the plane through the centre of
    mass perpendicular to it: the arm stays in that plane (phi = 0) and swings as the pendulum
    damper with the hinge axis along the pole."""
    slosh = SloshPendulum(hinge=(0.7, 0.2, 0.0), rest=(1.0, 0.0, 0.0), pole=(0.0, 0.0, 1.0),
                          length=0.25, mass=3.0, damping=0.4, theta0=0.3, theta_rate0=-0.2)
    pend = polhode.PendulumDamper(hinge=(0.7, 0.2, 0.0), axis=(0.0, 0.0, 1.0),
                                  arm=(1.0, 0.0, 0.0), length=0.25, mass=3.0, damping=0.4,
                                  theta0=0.3, rate0=-0.2)
    w0 = [0.0, 0.0, 0.8]
    a = polhode.simulate(polhode.Spacecraft(HUB, devices=[slosh]), w0, 50.0, rtol=1e-12,
                         atol=1e-14, sample_dt=1.0)
    b = polhode.simulate(polhode.Spacecraft(HUB, devices=[pend]), w0, 50.0, rtol=1e-12,
                         atol=1e-14, sample_dt=1.0)
    # exactly 0 on any CPU: with w along the pole, every vector of the motion lies in the
    # plane, so the pole components that drive phi are sums of products with exact zeros
    assert np.max(np.abs(a.device_states[:, [1, 3]])) == 0.0
    assert np.max(np.abs(a.device_states[:, [0, 2]] - b.device_states)) < 1e-10
    assert np.max(np.abs(a.omega - b.omega)) < 1e-12
    assert np.max(np.abs(a.dissipated() - b.dissipated())) < 1e-10 * a.energy()[0]


def test_spherical_centrifugal_pendulum_frequencies():
    """Hinge at R from the spin axis, arm pointing outwards, a body whose inertia dwarfs the
    bob's spinning at Omega: the bob swings in the spin plane at ``Omega sqrt(R / L)`` (Den
    Hartog) and across it at ``Omega sqrt(1 + R / L)`` (the centrifugal field ``Omega^2 (R +
    L)`` tilted by the swing; Coriolis has no component along the spin axis)."""
    R, L, m, Om = 1.0, 0.25, 1.0, 2.0
    dev = SloshPendulum(hinge=(R, 0.0, 0.0), rest=(1.0, 0.0, 0.0), length=L, mass=m)
    lin = polhode.stability.linearize(polhode.Spacecraft([1e9, 1e9, 1.2e9], devices=[dev]),
                                      [0.0, 0.0, Om])
    freqs = np.abs(lin.eigenvalues.imag)
    for expected in (Om * np.sqrt(R / L), Om * np.sqrt(1.0 + R / L)):
        assert np.min(np.abs(freqs - expected)) < 1e-6 * expected


def test_major_axis_rule(sc):
    """Slides 27-29: the spin about the minor axis z ends about the major axis x, the energy at
    the floor ``|H|^2 / (2 I_1)`` of the composite body with the mass at rest."""
    traj = polhode.simulate(sc, W0, 2000.0, method="rk4", dt=0.01, sample_dt=10.0)
    H_B = traj.angular_momentum("body")
    h = np.linalg.norm(H_B[-1])
    rho = _rho(SLOSH.parameter_values(), traj.device_states[-1, :2])
    mu = SLOSH.reduced_mass
    I_eff = np.diag(HUB) + mu * (rho @ rho * np.eye(3) - np.outer(rho, rho))
    moments, axes = np.linalg.eigh(I_eff)
    assert abs(H_B[-1] @ axes[:, 2]) > 0.99 * h
    floor = h * h / (2.0 * moments[2])
    T = traj.energy()
    assert 0.0 <= T[-1] - floor < 0.01 * (T[0] - floor)
    rates = np.abs(traj.device_states[:, 2:])
    assert np.max(rates[-10:]) < 0.05 * np.max(rates)


@pytest.mark.slow      # compiles both batch engines for this device class (20-40 s)
def test_every_integrator_and_the_batch_engines(sc):
    rk4 = polhode.simulate(sc, W0, 20.0, method="rk4", dt=1e-3, sample_dt=20.0)
    W = np.tile(W0, (70, 1)) * (1.0 + 0.002 * np.arange(70))[:, None]
    soa = batch.simulate(sc, W, 20.0, dt=1e-3, reduce=("final",))
    one = batch.simulate(sc, W[:1], 20.0, dt=1e-3, reduce=("final",))
    assert np.array_equal(soa.final_omega[0], one.final_omega[0])
    assert np.array_equal(one.final_omega[0], rk4.omega[-1])
    dop = polhode.simulate(sc, W0, 20.0, rtol=1e-11, atol=1e-13, sample_dt=20.0)
    assert np.max(np.abs(dop.omega[-1] - rk4.omega[-1])) < 1e-8


def test_linearisation_verdicts():
    """Major-axis spin: the slosh mode decays (asymptotically stable apart from the conserved
    quantities); minor-axis spin: unstable, with a real rate the damper sets."""
    def dev():
        return SloshPendulum(hinge=(0.6, 0.0, 0.0), rest=(1.0, 0.0, 0.0), length=0.3,
                             mass=4.0, damping=1.0)
    major = polhode.stability.linearize(polhode.Spacecraft([60.0, 70.0, 120.0], devices=[dev()]),
                                        [0.0, 0.0, 1.0])
    assert major.state_names[-4:] == ("device1_theta", "device1_phi", "device1_theta_rate",
                                      "device1_phi_rate")
    ev = major.eigenvalues
    # without the conserved |H| and attitude about H (0) and the inertial attitude (+-i Omega)
    rest = ev[(np.abs(ev) > 1e-6) & (np.abs(np.abs(ev) - 1.0) > 1e-6)]
    assert len(rest) == 6 and np.all(rest.real < -1e-5)
    minor = polhode.stability.linearize(polhode.Spacecraft([120.0, 90.0, 60.0], devices=[dev()]),
                                        [0.0, 0.0, 1.5])
    assert minor.verdict == "unstable"


@pytest.mark.parametrize("field, value, match", [
    ("length", 0.0, "slosh_pendulum.length"), ("mass", -1.0, "slosh_pendulum.mass"),
    ("damping", -0.1, "slosh_pendulum.damping"), ("rest", (0.0, 0.0, 0.0), "slosh_pendulum.rest"),
    ("pole", (1.0, 0.0, 0.0), "slosh_pendulum.pole: must not be parallel to rest"),
    ("phi0", np.pi / 2, "slosh_pendulum.phi0"), ("theta0", np.nan, "slosh_pendulum.theta0")])
def test_bad_parameters_name_the_field(field, value, match):
    kw = dict(hinge=(1.0, 0.0, 0.0), rest=(1.0, 0.0, 0.0), length=0.3, mass=4.0)
    kw[field] = value
    with pytest.raises(ValueError, match=match):
        SloshPendulum(**kw)


def test_scenario_file_table():
    from polhode import scenario as S
    text = """
[spacecraft]
inertia = [120, 90, 60]
[[spacecraft.slosh_pendulums]]
hinge = [1.0, 0.0, 0.0]
rest = [1.0, 0.0, 0.0]
length = 0.3
mass = 4.0
damping = 2.0
theta0 = "2.8647889756541deg"
phi0 = -0.03
[initial]
omega = [0.05, 0.0, 1.5]
[simulation]
t_final = 10.0
"""
    dev = S.loads(text).spacecraft.devices[0]
    assert dev == SloshPendulum(SLOSH.hinge, SLOSH.rest, 0.3, 4.0, 2.0,
                                theta0=dev.theta0, phi0=-0.03)
    assert dev.theta0 == pytest.approx(0.05, rel=1e-12)
    with pytest.raises(S.ScenarioError, match=r"^spacecraft.slosh_pendulums\[0\].length: "):
        S.loads(text.replace("length = 0.3", "length = -0.3"))
    with pytest.raises(S.ScenarioError,
                       match=r"^spacecraft.slosh_pendulums\[0\].mass: missing required value"):
        S.loads(text.replace("mass = 4.0\n", ""))
