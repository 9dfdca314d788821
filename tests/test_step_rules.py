"""The one step chooser and stiffness check (polhode.planning.step_rules / default_step /
check_step), from the models' own time scales (polhode.models.time_scales)."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import polhode
from polhode import planning
from polhode.batch import simulate as batch_simulate
from polhode.models import SpringMassDamper
from polhode.models.kepler import KeplerOrbit
from polhode.models.time_scales import (
    device_modes,
    largest_stable_step,
    rk4_amplification,
    rk4_unstable_modes,
)


def test_rk4_stability_region_ends_where_hairer_and_wanner_put_it():
    # negative real axis: R(-2.785...) = 1 (Hairer & Wanner IV.2, Fig. 2.1)
    x = -2.785293563405282
    assert abs(abs(rk4_amplification(x)) - 1.0) < 1e-12
    assert abs(rk4_amplification(x + 0.01)) < 1.0 < abs(rk4_amplification(x - 0.01))
    # imaginary axis: |R(iy)| = 1 at y = 2 sqrt 2, below 1 inside
    y = 2.0 * math.sqrt(2.0)
    assert abs(abs(rk4_amplification(1j * y)) - 1.0) < 1e-12
    assert abs(rk4_amplification(1j * (y - 0.01))) < 1.0 < abs(rk4_amplification(1j * (y + 0.01)))
    assert largest_stable_step([-1.0]) == pytest.approx(-x, rel=1e-12)
    assert largest_stable_step([2j, -2j]) == pytest.approx(y / 2.0, rel=1e-9)
    assert largest_stable_step([]) == math.inf
    # a mode that grows by itself is physics, never the step's fault
    assert rk4_unstable_modes(100.0, [0.5 + 1j]).size == 0


@settings(max_examples=30, deadline=None)
@given(st.floats(1.0, 1e4), st.floats(0.0, 0.9), st.floats(0.1, 10.0))
def test_the_modes_of_a_spring_mass_damper_on_a_heavy_still_hub_are_the_oscillator(k, zeta, m):
    # a heavy hub at rest: m x'' + c x' + k x = 0 exactly (Den Hartog ch. 2)
    c = 2.0 * zeta * math.sqrt(k * m)
    d = SpringMassDamper(axis=(1, 0, 0), position=(0, 0, 0.5), mass=m, stiffness=k, damping=c)
    hub = np.diag([1e9, 1e9, 1e9])
    lam = sorted(device_modes(d, np.zeros(3), hub), key=lambda v: v.imag)
    wn = math.sqrt(k / m)
    expected = [complex(-zeta * wn, -wn * math.sqrt(1 - zeta ** 2)),
                complex(-zeta * wn, wn * math.sqrt(1 - zeta ** 2))]
    assert np.allclose(lam, expected, rtol=1e-6, atol=1e-6 * wn)


def _stiff_damper_design():
    smd = SpringMassDamper(axis=(1, 0, 0), position=(0, 0, 1.0), mass=1.0, stiffness=2000.0,
                           damping=0.5, spacecraft_mass=100.0)
    return polhode.Spacecraft([100.0, 100.0, 50.0], devices=[smd])


def test_a_stiff_spring_gets_a_stable_default_step_and_a_refusal_beyond_the_limit():
    sc = _stiff_damper_design()
    w0 = [0.01, 0.0, 1.0]
    rules = planning.step_rules(sc, w0)
    wn = math.sqrt(2000.0 / 1.0)
    assert rules.rate >= wn                           # the spring is faster than the spin
    a = polhode.simulate(sc, w0, 5.0, method="rk4", sample_dt=0.05)
    assert a.info["dt"] <= 0.02 / wn * (1 + 1e-12)
    b = polhode.simulate(sc, w0, 5.0, sample_dt=0.05, rtol=1e-11, atol=1e-13)
    assert np.allclose(a.omega, b.omega, rtol=0, atol=1e-9)
    limit = largest_stable_step(rules.modes)
    assert 2.7 / wn < limit < 2.9 / wn                # near 2 sqrt 2 / omega_n, hub-coupled
    for run in (lambda dt: polhode.simulate(sc, w0, 5.0, method="rk4", dt=dt),
                lambda dt: batch_simulate(sc, w0, 5.0, method="rk4", dt=dt)):
        with pytest.raises(ValueError, match=r"dt: 0\.1 s is beyond RK4's stability limit.*"
                                             r"period .*use dt <= .*dop853"):
            run(0.1)
    # just inside the limit the step is accepted and stays bounded
    c = polhode.simulate(sc, w0, 5.0, method="rk4", dt=0.9 * limit, sample_dt=0.9 * limit)
    assert np.all(np.isfinite(c.omega))


def test_simulate_and_the_batch_choose_the_same_default_step_on_an_elliptic_orbit():
    # e = 0.6: the step follows the orbit frame's rate at perigee in both (it did not)
    orb = KeplerOrbit.from_perigee_altitude(700e3, 0.6)
    sc = polhode.Spacecraft([0.30, 0.32, 0.021], torques=[polhode.GravityGradient(orb)])
    w0 = [0.0, -orb.peak_rate, 0.0]
    t = 2.0 * orb.period
    one = polhode.simulate(sc, w0, t, method="rk4", sample_dt=orb.period / 50)
    many = batch_simulate(sc, w0, t, method="rk4", sample_dt=orb.period / 50)
    assert one.info["dt"] == many.info["dt"]
    assert planning.default_step(planning.step_rules(sc, w0), t) == pytest.approx(
        0.02 / (orb.peak_rate + orb.peak_rate), rel=1e-12)


def test_the_batch_takes_the_fastest_run_for_its_step():
    sc = polhode.Spacecraft([10.0, 30.0, 20.0], damper=polhode.FuelBall(2.0, 3.0))
    w0 = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 4.0]])
    res = batch_simulate(sc, w0, 10.0, method="rk4")
    fastest = planning.default_step(planning.step_rules(sc, w0[1]), 10.0)
    assert res.info["dt"] == fastest
    assert fastest == pytest.approx(0.02 / (4.0 + 3.0 / 2.0), rel=1e-12)  # |w| + Delta / J
