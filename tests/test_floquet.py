"""Floquet analysis of periodic motions (:mod:`polhode.stability.floquet`).

Independent checks: at an equilibrium the exponents are the eigenvalues of
:func:`polhode.stability.linearize` (complex step there, the flow's differences here) and, for a
rigid body, the closed form of slide 26; a damper on a dual spinner's rotor, which has no
equilibrium, against the energy-sink estimate (Likins 1967) in both directions.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import polhode
from polhode.models import on_rotor
from polhode.stability import energy_sink_time_constant, floquet, linearize

IT, IA, IR, N = 30.0, 20.0, 5.0, 0.5


def _pendulum():
    return polhode.PendulumDamper(hinge=(0.5, 0.0, 0.0), axis=(0, 1, 0), arm=(1, 0, 0),
                                  length=0.2, mass=0.5, damping=0.05)


def _vehicle(om, devices):
    return polhode.Spacecraft(np.diag([IT, IT, IA]), wheels=[polhode.Wheel((0, 0, 1), IR, om)],
                              devices=devices)


def test_rigid_intermediate_axis_growth_is_the_closed_form():
    """Slide 26: spin n about the intermediate axis of diag(10, 30, 20) grows at
    n sqrt((I3 - I1)(I2 - I3) / (I1 I2))."""
    n = 0.7
    f = floquet(polhode.Spacecraft([10.0, 30.0, 20.0]), [0.0, 0.0, n], 2.0)
    assert f.verdict == "unstable"
    assert f.max_growth_rate == pytest.approx(n * math.sqrt(10.0 * 10.0 / 300.0), rel=1e-7)


def test_at_an_equilibrium_the_exponents_are_linearize_eigenvalues():
    """A pendulum on the platform: the equilibrium's slow modes (the nutation, the pendulum's
    slower real mode) to 1e-5; faster modes decay below the differences' resolution."""
    sc = _vehicle(6.0, [_pendulum()])
    f = floquet(sc, [0.0, 0.0, N], 1.0, periods=20)
    ev = linearize(sc, [0.0, 0.0, N]).eigenvalues
    for s in ev[(ev.real < -1e-6) & (ev.real > -1.0)]:
        # imaginary parts are defined modulo 2 pi / T: compare the real parts of the nearest
        near = f.exponents[np.argmin(np.abs(f.exponents.real - s.real))]
        assert near.real == pytest.approx(s.real, rel=1e-5)
    assert f.max_growth_rate <= f.tol and f.verdict == "marginally stable"


@pytest.mark.slow
@pytest.mark.parametrize("om", [6.0, -6.0, 3.0])
def test_rotor_damper_growth_against_the_energy_sink(om):
    sc = _vehicle(om, [on_rotor(_pendulum(), (0, 0, 1), om)])
    f = floquet(sc, [0.0, 0.0, N], 2.0 * math.pi / abs(om), periods=50)
    r = energy_sink_time_constant(sc, 3, N)
    assert f.verdict == "unstable" and r.kind == "growth"
    # the quasi-rigid estimate's own error for this 0.5 kg pendulum: 0.7 % (+6), 3.5 % (-6)
    assert f.max_growth_rate == pytest.approx(-1.0 / r.time_constant, rel=0.05)
    assert f.residual < 1e-9


def test_rotor_damper_growth_is_the_nonlinear_simulations():
    om = -6.0
    sc = _vehicle(om, [on_rotor(_pendulum(), (0, 0, 1), om)])
    f = floquet(sc, [0.0, 0.0, N], 2.0 * math.pi / abs(om), periods=50)
    traj = polhode.simulate(sc, [2e-3, 0.0, N], 1500.0, rtol=1e-10, atol=1e-12, sample_dt=3.75)
    H = traj.angular_momentum("body")
    theta = np.arccos(np.abs(H[:, 2]) / np.linalg.norm(H, axis=1))
    k = np.arange(20, len(theta) - 20, 20)
    env = [np.max(theta[j:j + 20]) for j in k]
    rate = np.polyfit(traj.t[k + 10], np.log(env), 1)[0]
    assert rate == pytest.approx(f.max_growth_rate, rel=0.01)


@pytest.mark.slow
def test_platform_rings_outweigh_the_rotor_damper():
    rings = [polhode.RingDamper((1, 0, 0), 0.2, 0.06), polhode.RingDamper((0, 1, 0), 0.2, 0.06)]
    sc = _vehicle(6.0, rings + [on_rotor(_pendulum(), (0, 0, 1), 6.0)])
    f = floquet(sc, [0.0, 0.0, N], 2.0 * math.pi / 6.0, periods=50)
    r = energy_sink_time_constant(sc, 3, N)
    assert r.kind == "decay" and f.max_growth_rate <= f.tol
    slow = f.exponents[np.argmin(np.abs(f.exponents.real + 1.0 / r.time_constant))]
    assert slow.real == pytest.approx(-1.0 / r.time_constant, rel=0.05)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="period: the motion does not come back"):
        floquet(polhode.Spacecraft([10.0, 30.0, 20.0]), [0.1, 0.0, 1.0], 1.0)
    with pytest.raises(ValueError, match="period: must be > 0|period"):
        floquet(polhode.Spacecraft([10.0, 30.0, 20.0]), [0.0, 0.0, 1.0], 0.0)
    with pytest.raises(ValueError, match="periods: at least 1"):
        floquet(polhode.Spacecraft([10.0, 30.0, 20.0]), [0.0, 0.0, 1.0], 1.0, periods=0)
    with pytest.raises(ValueError, match="periods: at least 1"):
        floquet(polhode.Spacecraft([10.0, 30.0, 20.0]), [0.0, 0.0, 1.0], 1.0, periods=2.5)
    with pytest.raises(ValueError, match="rtol"):
        floquet(polhode.Spacecraft([10.0, 30.0, 20.0]), [0.0, 0.0, 1.0], 1.0, rtol=0.0)
    with pytest.raises(ValueError, match="step: a small relative step"):
        floquet(polhode.Spacecraft([10.0, 30.0, 20.0]), [0.0, 0.0, 1.0], 1.0, step=0.5)
    with pytest.raises(ValueError, match="omega"):
        floquet(polhode.Spacecraft([10.0, 30.0, 20.0]), [0.0, np.nan, 1.0], 1.0)
    with pytest.raises(ValueError, match="spacecraft.torques: a constant body torque"):
        floquet(polhode.Spacecraft([10.0, 30.0, 20.0], torques=[polhode.BodyTorque(
            [0.0, 0.0, 1e-3])]), [0.0, 0.0, 1.0], 1.0)
