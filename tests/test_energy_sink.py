"""The quasi-rigid energy-sink method (:mod:`polhode.stability.energy_sink`).

Independent checks: the closed forms of the ring damper and the fuel ball (derived by hand in
the module docstring) against the general method; the eigenvalues of the full model
(:func:`polhode.stability.linearize`, which keeps the dampers' reaction the method neglects) in
the small-damper limit, and the stated failure for large dampers; the nutation growth of a
nonlinear simulation; for a dual spinner with a damper on its platform, the lecture's Example II
bands (slide 38) and :func:`polhode.stability.dual_spin` on a grid of rotor speeds, and the
nonlinear simulation at three of them.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import polhode
from polhode.stability import energy_sink_time_constant
from polhode.stability.energy_sink import AGREEMENT, fuel_ball_power, ring_damper_power

IT, IS, N = 100.0, 20.0, 10.0                # a minor-axis spinner (lam = -8 rad/s)
LAM = N * (IS - IT) / IT


@pytest.mark.parametrize("axis", [(1.0, 0.0, 0.0), (0.6, 0.0, 0.8)])
def test_ring_damper_closed_form(axis):
    J, c = 0.01, 0.04
    sc = polhode.Spacecraft([IT, IT, IS], devices=[polhode.RingDamper(axis, J, c)])
    r = energy_sink_time_constant(sc, 3, N)
    transverse = 1.0 - (np.asarray(axis) @ [0, 0, 1]) ** 2
    assert r.nutation_frequency == pytest.approx(abs(LAM), rel=1e-12)
    assert r.powers[0] == pytest.approx(ring_damper_power(J, c, LAM, transverse), rel=1e-7)
    kappa = 0.5 * IT * (IS - IT) / IS
    assert r.time_constant == pytest.approx(2 * kappa / r.powers[0], rel=1e-12)
    assert r.kind == "growth"                                 # minor axis: the nutation grows


@pytest.mark.parametrize("moments, rate", [([IT, IT, IS], N), ([IT, IT, 180.0], N),
                                           ([IT, IT, IS], -N)])
def test_fuel_ball_closed_form(moments, rate):
    J, D = 0.01, 0.03
    sc = polhode.Spacecraft(moments, damper=polhode.FuelBall(J, D))
    r = energy_sink_time_constant(sc, 3, rate)
    lam = rate * (moments[2] - moments[0]) / moments[0]
    assert r.powers[0] == pytest.approx(fuel_ball_power(J, D, lam, rate), rel=1e-7)
    assert r.kind == ("growth" if moments[2] < moments[0] else "decay")


@pytest.mark.parametrize("make", [
    lambda m: polhode.RingDamper((1.0, 0.0, 0.0), 0.01 * m, 0.05 * m),
    lambda m: polhode.FuelBall(0.01 * m, 0.03 * m),
    lambda m: polhode.PendulumDamper(hinge=(1.0, 0, 0), axis=(0, 1, 0), arm=(1, 0, 0),
                                     length=0.3, mass=m, damping=0.2 * m),
    lambda m: polhode.SpringMassDamper(axis=(0, 0, 1), position=(1.0, 0, 0), mass=m,
                                       stiffness=20 * m, damping=0.5 * m),
    lambda m: polhode.SloshPendulum(hinge=(1.0, 0, 0), rest=(1, 0, 0), length=0.3, mass=m,
                                    damping=0.2 * m),
    lambda m: polhode.HingedPanel(hinge=(0.5, 0, 0), axis=(0, 1, 0), arm=(1, 0, 0), length=0.6,
                                  mass=m, inertia=(0.01 * m, 0.03 * m, 0.03 * m),
                                  stiffness=30 * m, damping=0.5 * m)],
    ids=["ring", "fuel_ball", "pendulum", "spring_mass", "slosh", "panel"])
def test_small_damper_limit_agrees_with_the_linearisation(make):
    """The relative difference shrinks in proportion to the damper's size: below 1e-3 at a
    hundredth of a kilogram-scale damper on a 100 kg m^2 body, ten times smaller again at a
    tenth of that size; an asymmetric body (120, 90, 60) spinning about its minor axis."""
    diffs = []
    for m in (0.1, 0.01):
        sc = polhode.Spacecraft([120.0, 90.0, 60.0], devices=[make(m)])
        r = energy_sink_time_constant(sc, 3, 1.5)
        assert r.kind == "growth" and r.linearized_time_constant < 0
        diffs.append(abs(r.ratio - 1.0))
    assert diffs[1] < 1e-3
    assert diffs[1] < 0.2 * diffs[0]


def test_major_axis_spin_decays_at_the_same_rate():
    sc = polhode.Spacecraft([60.0, 90.0, 120.0], devices=[polhode.PendulumDamper(
        hinge=(0.0, 0.0, 0.8), axis=(0, 1, 0), arm=(0, 0, 1), length=0.3, mass=0.05,
        stiffness=2.0, damping=0.02)])
    r = energy_sink_time_constant(sc, 3, 1.0)
    assert r.kind == "decay" and r.linearized_time_constant > 0
    assert abs(r.ratio - 1.0) < 1e-2


def test_large_dampers_are_said_to_break_the_approximation():
    sc = polhode.Spacecraft([IT, IT, IS], devices=[polhode.RingDamper((1, 0, 0), 15.0, 60.0)])
    r = energy_sink_time_constant(sc, 3, N)
    assert abs(r.ratio - 1.0) > AGREEMENT
    assert any("too large for the approximation" in n for n in r.notes)
    small = energy_sink_time_constant(polhode.Spacecraft(
        [IT, IT, IS], devices=[polhode.RingDamper((1, 0, 0), 0.01, 0.04)]), 3, N)
    assert small.notes == ()


@pytest.mark.slow
def test_against_the_nonlinear_simulation():
    """A ring damper on the minor-axis spinner: the nutation angle of a simulation started at
    1 mrad grows as exp(t / |tau|) to 1 %."""
    J, c = 0.1, 0.4
    sc = polhode.Spacecraft([IT, IT, IS], devices=[polhode.RingDamper((1, 0, 0), J, c)])
    r = energy_sink_time_constant(sc, 3, N)
    th0 = 1e-3
    w0 = [N * IS / IT * math.tan(th0), 0.0, N]
    t_final = 1.5 * abs(r.time_constant)
    traj = polhode.simulate(sc, w0, t_final, rtol=1e-10, atol=1e-12, sample_dt=t_final / 200)
    theta = traj.nutation(3)
    rate = np.polyfit(traj.t[20:], np.log(theta[20:]), 1)[0]    # after the damper's transient
    assert rate == pytest.approx(-1.0 / r.time_constant, rel=1e-2)
    assert theta[-1] < 0.05                                      # still small: linear regime


LECTURE = np.diag([10.0, 30.0, 20.0])       # Examples I and II: n = 60 rpm about axis 3, I_R = 2


def _dual(w_r_rpm, damper):
    from polhode.units import rpm
    return polhode.Spacecraft(LECTURE, wheels=[polhode.Wheel((0, 0, 1), 2.0, rpm(w_r_rpm))],
                              devices=[damper])


@pytest.mark.parametrize("w_r", [-1500, -1000, -700, -620, -580, -500, -400, -320, 320, 450,
                                 600, 900, 1500])
def test_dual_spin_platform_damper_gives_example_II(w_r):
    """A damper on the platform of the lecture's dual spinner: the energy-sink estimate decays
    exactly in Example II's bands (w_R > 300 rpm or w_R < -600 rpm, slide 38) and grows in
    (-600, -300) rpm, where the rigid body is stable; the linearised full model agrees in sign
    and to 2 % in the time constant on the whole grid."""
    from polhode.units import rpm
    r = energy_sink_time_constant(_dual(w_r, polhode.RingDamper((1, 0, 0), 0.05, 0.1)), 3,
                                  rpm(60.0))
    stable = w_r > 300 or w_r < -600
    assert r.kind == ("decay" if stable else "growth")
    pt = polhode.stability.dual_spin([10.0, 30.0, 20.0], 3, rpm(60.0), 2.0).at(rpm(w_r))
    assert pt.energy_sink_verdict == ("stable" if stable else "unstable")
    assert abs(r.ratio - 1.0) < 0.02


def test_dual_spin_rigid_unstable_band_is_refused():
    from polhode.units import rpm
    with pytest.raises(ValueError, match="unstable rigid already"):
        energy_sink_time_constant(_dual(0.0, polhode.RingDamper((1, 0, 0), 0.05, 0.1)), 3,
                                  rpm(60.0))


@pytest.mark.slow
@pytest.mark.parametrize("w_r", [-900.0, -450.0, 600.0])
def test_dual_spin_simulation_follows_the_estimate(w_r):
    """The nonlinear dual spinner with a pendulum on its platform: the nutation angle of a
    simulation grows or decays at the energy-sink rate (to 5 %: the estimate neglects the
    damper's reaction, and the amplitude is measured through the elliptic nutation)."""
    from polhode.units import rpm
    pend = polhode.PendulumDamper(hinge=(0.0, 0.0, 0.5), axis=(0, 1, 0), arm=(0, 0, 1),
                                  length=0.2, mass=0.2, stiffness=2.0, damping=0.05)
    sc = _dual(w_r, pend)
    r = energy_sink_time_constant(sc, 3, rpm(60.0))
    t_final = 2.0 * abs(r.time_constant)
    w0 = [1e-3, 0.0, rpm(60.0)]
    traj = polhode.simulate(sc, w0, t_final, rtol=1e-10, atol=1e-12, sample_dt=t_final / 400)
    H = traj.angular_momentum("body")
    theta = np.arccos(np.abs(H[:, 2]) / np.linalg.norm(H, axis=1))
    env = [np.max(theta[k:k + 20]) for k in range(20, len(theta) - 20, 20)]   # envelope
    t_env = [traj.t[k + 10] for k in range(20, len(theta) - 20, 20)]
    rate = np.polyfit(t_env, np.log(env), 1)[0]
    assert rate == pytest.approx(-1.0 / r.time_constant, rel=0.05)


def test_bad_input_is_named():
    ring = polhode.RingDamper((1, 0, 0), 0.01, 0.04)
    with pytest.raises(ValueError, match="spacecraft: the energy-sink method"):
        energy_sink_time_constant(polhode.Spacecraft([IT, IT, IS], devices=[ring], wheels=[
            polhode.Wheel((0, 0, 1), 1.0, 10.0, law="free")]), 3, N)
    with pytest.raises(ValueError, match="the rotor must lie along the spin axis"):
        energy_sink_time_constant(polhode.Spacecraft([IT, IT, IS], devices=[ring], wheels=[
            polhode.Wheel((1, 0, 0), 1.0, 10.0)]), 3, N)
    with pytest.raises(ValueError, match="axis: this spin is unstable rigid already"):
        energy_sink_time_constant(polhode.Spacecraft([120.0, 90.0, 60.0], devices=[ring]), 2, 1.0)
    with pytest.raises(ValueError, match="is not a principal axis"):
        energy_sink_time_constant(polhode.Spacecraft([120.0, 90.0, 60.0], devices=[ring]),
                                  (1.0, 1.0, 0.0), 1.0)
    with pytest.raises(ValueError, match="rate: a nonzero"):
        energy_sink_time_constant(polhode.Spacecraft([IT, IT, IS], devices=[ring]), 3, 0.0)
    moving = polhode.RingDamper((1, 0, 0), 0.01, 0.04, rate0=0.5)
    with pytest.raises(ValueError, match="RingDamper is not at rest at this spin"):
        energy_sink_time_constant(polhode.Spacecraft([IT, IT, IS], devices=[moving]), 3, N)


def test_a_tuned_damper_whose_spin_grows_is_reported_growing():
    """A spring-mass damper tuned near the nutation of a minor-axis spinner splits it into two
    modes at about the same frequency: the damper's decays (Re -0.036 1/s), the spin's grows
    (+0.0126 1/s). The linearised time constant is the growth (the largest real part of all
    modes), not the nearer decaying mode that the rule "largest |Re| near i lam" took (+27 s,
    "decays"); a nonlinear simulation from a 0.1 mrad nutation grows at the same rate (within
    1 %: the two modes beat, the fit is over 400 s after the damper's mode has died out)."""
    sc = polhode.Spacecraft([100.0, 100.0, 26.7], devices=[polhode.SpringMassDamper(
        axis=(1, 0, 0), position=(0, 0, 1.8), mass=3.0, stiffness=4.2, damping=0.13)])
    r = energy_sink_time_constant(sc, 3, 1.0)
    lin = polhode.stability.linearize(sc, [0.0, 0.0, 1.0])
    growth = float(np.max(lin.eigenvalues.real))
    assert growth > 0.01
    assert r.linearized_time_constant == pytest.approx(-1.0 / growth, rel=1e-12)
    assert r.kind == "growth"
    assert "grows" in str(r)
    w0 = [26.7 / 100.0 * math.tan(1e-4), 0.0, 1.0]
    traj = polhode.simulate(sc, w0, 600.0, rtol=1e-10, atol=1e-12, sample_dt=1.0)
    theta = traj.nutation(3)
    late = traj.t > 200.0
    rate = np.polyfit(traj.t[late], np.log(theta[late]), 1)[0]
    assert rate == pytest.approx(growth, rel=1e-2)


def _two_dampers(hub_mass):
    """Two spring-mass dampers moving along the spin axis z at different azimuths of a 12 kg
    hub: the nutation drives them a quarter period apart, so the hub's centre of mass moves
    and the cross terms ``-m_i m_j u_i . u_j / M`` of the kinetic energy matter (m / M ~ 0.17);
    stiff enough (3 lam) and small enough (m rho^2 / I < 1e-3) for the quasi-rigid method."""
    lam = 2.0 * math.sqrt(300.0 * 400.0 / (800.0 * 900.0))
    kw = dict(axis=(0, 0, 1), mass=3.0, stiffness=3.0 * (3 * lam) ** 2, damping=2.0,
              spacecraft_mass=hub_mass)
    return polhode.Spacecraft([800.0, 900.0, 1200.0], devices=[
        polhode.SpringMassDamper(position=(0.8, 0, 0), **kw),
        polhode.SpringMassDamper(position=(0, 0.6, 0), **kw)])


def test_coupled_rates_are_the_kernels_with_the_body_rate_given():
    """:func:`coupled_rates` with the kernel's own w' gives the kernel's device derivatives (the
    kernel solves w' and the hub's acceleration together, :mod:`polhode.models.coupling`)."""
    from polhode import planning
    from polhode.models import coupling
    from polhode.models.equations import rhs
    from polhode.stability.energy_sink import coupled_rates

    sc = _two_dampers(12.0)
    lay = sc.layout
    rng = np.random.default_rng(3)
    y = sc.initial_state([1.0, 0.0, 0.0, 0.0], [0.3, -0.2, 2.0])
    y[lay.device_states] = rng.normal(scale=0.05, size=4)
    dy = np.empty_like(y)
    rhs(0.0, y, *planning.pack(sc), dy)
    rates = coupled_rates(list(sc.devices), coupling.kernel_masses(sc.devices))
    dx, diss = rates(y[lay.device_states], y[lay.omega], dy[lay.omega])
    np.testing.assert_allclose(dx, dy[lay.device_states], rtol=1e-12, atol=1e-14)
    assert np.allclose(diss, [2.0 * y[lay.device_states][1] ** 2,
                              2.0 * y[lay.device_states][3] ** 2], rtol=1e-14)
    # without the coupling forces the derivatives differ (the test can tell)
    alone = np.concatenate([d.evaluate_rates(y[lay.device_states][2 * i:2 * i + 2],
                                             y[lay.omega], dy[lay.omega])[0]
                            for i, d in enumerate(sc.devices)])
    assert np.max(np.abs(alone - dy[lay.device_states])) > 1e-3 * np.max(np.abs(alone))


def test_two_translating_devices_on_a_light_hub_agree_with_the_linearisation():
    """Driven together through the vehicle's centre of mass, the two dampers give the
    linearised full model's time constant to 0.2 %; each driven alone with its reduced mass
    (what the method did before: the cross terms left out) it is 16 % off."""
    from polhode.stability.energy_sink import _steady_power

    sc = _two_dampers(12.0)
    r = energy_sink_time_constant(sc, 3, 2.0)
    assert r.kind == "decay"
    assert r.ratio == pytest.approx(1.0, abs=2e-3)
    assert r.notes == ()
    w_hat = np.array([1.0, 0.0, 0.0]) - 1j * (r.nutation_frequency * r.moments[1]
                                              / (2.0 * (r.moments[0] - r.moments[2]))) * \
        np.array([0.0, 1.0, 0.0])
    alone = sum(_steady_power(d, np.array([0.0, 0.0, 2.0]), w_hat, r.nutation_frequency)
                for d in sc.devices)
    assert 2.0 * r.kappa / alone / r.linearized_time_constant > 1.1
    # a heavy hub: no coupling, and the same answer as the devices alone
    heavy = energy_sink_time_constant(_two_dampers(None), 3, 2.0)
    assert heavy.ratio == pytest.approx(1.0, abs=2e-3)


def test_coupled_devices_on_a_rotor_are_said_to_be_approximated():
    """A translating device on the rotor and one on the platform, one hub: the rotor's device
    sees another frequency, so the coupling through the centre of mass is left out, and the
    note says so with its size, sum_(j != i) m_j / M = 0.5 / 21."""
    from polhode.models.on_rotor import on_rotor

    kw = dict(axis=(0, 0, 1), mass=0.5, stiffness=20.0, damping=0.5, spacecraft_mass=20.0)
    sc = polhode.Spacecraft([100.0, 100.0, 120.0], wheels=[polhode.Wheel((0, 0, 1), 5.0, 3.0)],
                            devices=[on_rotor(polhode.SpringMassDamper(position=(0.8, 0, 0),
                                                                       **kw), (0, 0, 1), 3.0),
                                     polhode.SpringMassDamper(position=(0, 0.6, 0), **kw)])
    r = energy_sink_time_constant(sc, 3, 1.0)
    assert any("without the coupling through the vehicle's centre of mass" in n
               and f"{0.5 / 21:.3g}" in n for n in r.notes), r.notes
