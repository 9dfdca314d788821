"""Devices carried by the rotor of a dual spinner (:mod:`polhode.models.on_rotor`) and the
energy-sink criterion with dissipation on both bodies (Iorillo 1965; Likins 1967, J. Spacecraft
Rockets 4(12)).

Independent checks: inertial H conserved and the energy balance closed with the motor's work
(the motor drives the device round); a rotor at rest carries the device as the platform does;
the energy-sink estimate (each body's dissipation weighted by the nutation frequency it sees)
against the nutation growth or decay of nonlinear simulations on a grid of rotor speeds, with
dampers on the rotor, on the platform and on both.
"""
from __future__ import annotations

import numpy as np
import pytest

import polhode
from polhode.models import on_rotor
from polhode.stability import energy_sink_time_constant

IT, IA, IR, N = 30.0, 20.0, 5.0, 0.5         # a prolate dual spinner: platform at 0.5 rad/s


def _pendulum(mass=0.5, damping=0.05):
    return polhode.PendulumDamper(hinge=(0.5, 0.0, 0.0), axis=(0, 1, 0), arm=(1, 0, 0),
                                  length=0.2, mass=mass, damping=damping)


def _vehicle(om, devices):
    return polhode.Spacecraft(np.diag([IT, IT, IA]), wheels=[polhode.Wheel((0, 0, 1), IR, om)],
                              devices=devices)


def _growth_rate(sc, t_final):
    """Nutation growth rate (1/s): the log slope of the nutation angle's envelope."""
    traj = polhode.simulate(sc, [2e-3, 0.0, N], t_final, rtol=1e-10, atol=1e-12,
                            sample_dt=t_final / 400)
    H = traj.angular_momentum("body")
    theta = np.arccos(np.abs(H[:, 2]) / np.linalg.norm(H, axis=1))
    k = np.arange(20, len(theta) - 20, 20)
    env = [np.max(theta[j:j + 20]) for j in k]
    return np.polyfit(traj.t[k + 10], np.log(env), 1)[0]


def test_energy_balance_with_the_motor_and_momentum():
    sc = _vehicle(6.0, [on_rotor(_pendulum(), (0, 0, 1), 6.0)])
    traj = polhode.simulate(sc, [0.02, 0.0, N], 150.0, rtol=1e-12, atol=1e-14, sample_dt=2.0)
    H = traj.angular_momentum("inertial")
    assert np.max(np.linalg.norm(H - H[0], axis=1)) < 1e-12 * np.linalg.norm(H[0])
    E = traj.energy()
    balance = E - E[0] - traj.motor_work() + traj.dissipated()
    assert traj.dissipated()[-1] > 1e-5 * E[0] and abs(traj.motor_work()[-1]) > 1e-5 * E[0]
    assert np.max(np.abs(balance)) < 1e-10 * E[0]
    assert np.allclose(traj.device_states[:, -1], 6.0 * traj.t, rtol=1e-12)   # rotor angle


def test_a_rotor_at_rest_carries_the_device_as_the_platform():
    a = polhode.simulate(_vehicle(0.0, [on_rotor(_pendulum(), (0, 0, 1), 0.0)]),
                         [0.02, 0.0, N], 50.0, rtol=1e-12, atol=1e-14, sample_dt=1.0)
    b = polhode.simulate(_vehicle(0.0, [_pendulum()]), [0.02, 0.0, N], 50.0, rtol=1e-12,
                         atol=1e-14, sample_dt=1.0)
    assert np.max(np.abs(a.omega - b.omega)) < 1e-10
    assert np.max(np.abs(a.device_states[:, :2] - b.device_states)) < 1e-9


@pytest.mark.parametrize("om", [6.0, -6.0, 3.0])
def test_rotor_damper_rate_against_simulation(om):
    """The rotor's dissipation weighted by ``lam / (lam - Omega)`` (Likins 1967): here it
    destabilises the prolate spinner, at the simulated rate to 5 % (the quasi-rigid method's
    error for this 0.5 kg pendulum, against the Floquet exponents: 0.7 % at +6 rad/s, 0.3 % at
    3 rad/s, 3.5 % at -6 rad/s; it shrinks with the damper)."""
    sc = _vehicle(om, [on_rotor(_pendulum(), (0, 0, 1), om)])
    r = energy_sink_time_constant(sc, 3, N)
    assert r.kind == "growth" and r.weights[0] < 0.0
    assert abs(r.ratio - 1.0) < 0.05            # the Floquet exponents of one rotor turn
    rate = _growth_rate(sc, min(2.0 * abs(r.time_constant), 1000.0))
    assert rate == pytest.approx(-1.0 / r.time_constant, rel=0.05)


@pytest.mark.parametrize("ring_damping, kind", [(0.005, "growth"), (0.06, "decay")])
def test_dampers_on_both_bodies_the_weighted_sum_decides(ring_damping, kind):
    """Ring dampers on the platform (stabilising: weight 1) against a pendulum on the rotor
    (weight < 0): the sign of the weighted sum decides, as the simulation shows."""
    rings = [polhode.RingDamper((1, 0, 0), 0.2, ring_damping),
             polhode.RingDamper((0, 1, 0), 0.2, ring_damping)]
    sc = _vehicle(6.0, rings + [on_rotor(_pendulum(), (0, 0, 1), 6.0)])
    r = energy_sink_time_constant(sc, 3, N)
    assert r.kind == kind
    assert r.weights == (1.0, 1.0, pytest.approx(r.weights[2])) and r.weights[2] < 0.0
    rate = _growth_rate(sc, min(2.0 * abs(r.time_constant), 1000.0))
    assert np.sign(rate) == (1.0 if kind == "growth" else -1.0)
    assert rate == pytest.approx(-1.0 / r.time_constant, rel=0.05)


def test_checks_and_refusals():
    dev = on_rotor(_pendulum(), (0, 0, 1), 6.0)
    with pytest.raises(ValueError, match=r"devices\[0\]: on_rotor: no constant-speed wheel"):
        polhode.Spacecraft(np.diag([IT, IT, IA]), devices=[dev])
    with pytest.raises(ValueError, match="periodic in time"):
        polhode.stability.linearize(_vehicle(6.0, [dev]), [0.0, 0.0, N])
    with pytest.raises(ValueError, match="on_rotor.device"):
        on_rotor("pendulum", (0, 0, 1), 6.0)
    with pytest.raises(ValueError, match="on_rotor.axis"):
        on_rotor(_pendulum(), (0, 0, 0), 6.0)
    with pytest.raises(ValueError, match="on_rotor.speed: must be finite"):
        on_rotor(_pendulum(), (0, 0, 1), float("nan"))
    with pytest.raises(ValueError, match="on_rotor.angle0"):
        on_rotor(_pendulum(), (0, 0, 1), 6.0, angle0=float("inf"))
    lop = polhode.Spacecraft(np.diag([IT, 25.0, IA]), wheels=[polhode.Wheel((0, 0, 1), IR, 6.0)],
                             devices=[dev])
    with pytest.raises(ValueError, match="nearly axisymmetric vehicle only"):
        energy_sink_time_constant(lop, 3, N)
