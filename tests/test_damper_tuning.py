"""Damper tuning (:func:`polhode.stability.tune_damper`): the nutation time constant against a
damper parameter, its minimum, and the decay that a simulation of the tuned spacecraft shows.

Independent checks: the time constant of the tuned damper against the decay rate of the
nutation in a nonlinear simulation (a fit of the logarithm of the nutation angle); the shape of
the curve (too little and too much damping both slow the decay: the tuned damper); clear errors.
"""
from __future__ import annotations

import numpy as np
import pytest

import polhode
from polhode.stability import nutation_time_constant, tune_damper

# a major-axis spinner with a spring-mass damper at 1 m on the spin axis, moving radially
SMD = polhode.SpringMassDamper(axis=(1.0, 0.0, 0.0), position=(0.0, 0.0, 1.0), mass=5.0,
                               stiffness=15.0, damping=1.0)
SC = polhode.Spacecraft([60.0, 70.0, 120.0], devices=[SMD])
SPIN = [0.0, 0.0, 1.0]


@pytest.fixture(scope="module")
def tuned():
    return tune_damper(SC, SPIN, bounds=(0.01, 100.0), num=21)


def test_the_curve_has_an_interior_minimum(tuned):
    t = tuned.time_constants
    assert np.all(np.isfinite(t)) and set(tuned.kinds) == {"decay"}
    assert tuned.best_time_constant <= np.min(t) * (1 + 1e-12)
    assert 0.01 < tuned.best_value < 100.0 and not tuned.notes
    # too little damping dissipates little, too much locks the mass to the body
    assert t[0] > 100 * tuned.best_time_constant and t[-1] > 3 * tuned.best_time_constant


def test_the_tuned_decay_is_what_a_simulation_shows(tuned):
    sc = polhode.Spacecraft(SC.inertia, devices=[polhode.SpringMassDamper(
        SMD.axis, SMD.position, SMD.mass, SMD.stiffness, tuned.best_value)])
    tau = tuned.best_time_constant
    traj = polhode.simulate(sc, [0.01, 0.0, 1.0], 8 * tau, rtol=1e-11, atol=1e-13,
                            sample_dt=tau / 50)
    nut = traj.nutation(3)
    late = traj.t > 3 * tau
    # the envelope: the local maxima of the nutation angle
    peaks = np.flatnonzero((nut[1:-1] > nut[:-2]) & (nut[1:-1] >= nut[2:])) + 1
    peaks = peaks[late[peaks]]
    slope = np.polyfit(traj.t[peaks], np.log(nut[peaks]), 1)[0]
    assert -1.0 / slope == pytest.approx(tau, rel=0.05)


def test_default_range_and_bad_arguments():
    res = tune_damper(SC, SPIN, num=7)                  # 1/100 .. 100 x the current damping
    assert res.values[0] == pytest.approx(0.01) and res.values[-1] == pytest.approx(100.0)
    assert res.to_dict()["parameter"] == "damping"
    with pytest.raises(ValueError, match="device: index 3 out of range"):
        tune_damper(SC, SPIN, device=3)
    with pytest.raises(ValueError, match="parameter: SpringMassDamper has no float field 'axis'"):
        tune_damper(SC, SPIN, parameter="axis")
    with pytest.raises(ValueError, match="spacecraft: a polhode.Spacecraft with devices"):
        tune_damper(polhode.Spacecraft([60.0, 70.0, 120.0]), SPIN)
    with pytest.raises(ValueError, match="bounds: need 0 < lo < hi"):
        tune_damper(SC, SPIN, bounds=(1.0, 0.5))
    minor = polhode.Spacecraft([120.0, 110.0, 60.0], devices=[SMD])
    with pytest.raises(ValueError, match="bounds: no damping in .* makes the nutation decay"):
        tune_damper(minor, SPIN, bounds=(0.1, 10.0), num=5)


def test_time_constant_of_eigenvalues():
    assert nutation_time_constant([0.0, -0.5 + 1j, -0.5 - 1j, -2.0], 1e-9) == ("decay", 2.0)
    assert nutation_time_constant([0.0, 0.25 + 1j, 0.25 - 1j], 1e-9) == ("growth", 4.0)
    assert nutation_time_constant([0.0, 1j, -1j], 1e-9) == ("none", None)
