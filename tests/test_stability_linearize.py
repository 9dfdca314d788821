"""Numerical linearisation of the full model confirms every analytic verdict (slides 26-59)."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import polhode
from polhode.stability import (
    dual_spin,
    gravity_gradient,
    linearize,
    moments_from_k,
    principal_spin,
    roll_yaw_matrix,
    roll_yaw_roots,
)
from polhode.units import rpm

moments = st.tuples(*[st.floats(1.0, 100.0)] * 3).filter(
    lambda m: all(m[i] + m[j] > 1.001 * m[k] for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)))
    and min(abs(m[0] - m[1]), abs(m[1] - m[2]), abs(m[0] - m[2])) > 1e-3 * max(m))


@settings(max_examples=40, deadline=None)
@given(m=moments, axis=st.integers(1, 3), rate=st.floats(0.1, 10.0))
def test_principal_spin_rigid_verdict(m, axis, rate):
    w = np.zeros(3)
    w[axis - 1] = rate
    lin = linearize(list(m), w)
    ref = principal_spin(list(m), axis, rate)
    if ref.growth_rate:
        assert lin.verdict == "unstable"
        assert np.isclose(lin.max_real, ref.growth_rate, rtol=1e-9)
    else:
        assert lin.verdict == "marginally stable"
        # the nutation mode, beside the attitude mode that turns at the spin rate itself
        assert any(np.isclose(f, ref.nutation_frequency, rtol=1e-9)
                   for f in lin.oscillation_frequencies())


@pytest.mark.parametrize("w_R_rpm", [-1000, -700, -450, -300.5, 0, 200, 299, 301, 400, 1200])
def test_dual_spin_rigid_verdict_and_frequency(w_R_rpm):
    I, n, IR = [10.0, 30.0, 20.0], rpm(60), 2.0
    wheel = polhode.Wheel([0, 0, 1], IR, speed=rpm(w_R_rpm))
    lin = linearize(polhode.Spacecraft(I, wheels=[wheel]), [0, 0, n])
    pt = dual_spin(I, 3, n, IR).at(rpm(w_R_rpm))
    if pt.growth_rate:
        assert lin.verdict == "unstable"
        assert np.isclose(lin.max_real, pt.growth_rate, rtol=1e-9)
    else:
        assert lin.verdict == "marginally stable"
        assert any(np.isclose(f, pt.nutation_frequency, rtol=1e-9)
                   for f in lin.oscillation_frequencies())


@pytest.mark.parametrize("axis", [1, 2, 3])
def test_energy_sink_verdict_with_fuel_ball(axis):
    # major-axis rule (slides 27-29): with the fuel ball only the major axis (2) has no growing mode
    I = [10.0, 30.0, 20.0]
    w = np.zeros(3)
    w[axis - 1] = 2.0
    sc = polhode.Spacecraft(I, damper=polhode.FuelBall(2.0, 2.0))
    lin = linearize(sc, w)
    assert principal_spin(I, axis, 2.0).energy_sink_verdict == ("stable" if axis == 2
                                                                else "unstable")
    if axis == 2:
        assert lin.max_real <= lin.tol
        assert np.sum(lin.eigenvalues.real < -1e-6) >= 4       # nutation and fuel modes decay
    else:
        assert lin.verdict == "unstable"


@pytest.mark.parametrize("w_R_rpm", [-900, -700, -610, -590, -450, -310, 290, 310, 400, 1000])
def test_dual_spin_energy_sink_band_of_example_II(w_R_rpm):
    I, n = [10.0, 30.0, 20.0], rpm(60)
    sc = polhode.Spacecraft(I, wheels=[polhode.Wheel([0, 0, 1], 2.0, speed=rpm(w_R_rpm))],
                            damper=polhode.FuelBall(2.0, 2.0))
    lin = linearize(sc, [0, 0, n])
    expect = dual_spin(I, 3, n, 2.0).is_stable(rpm(w_R_rpm), model="energy_sink")
    assert (lin.max_real <= lin.tol) == expect


admissible_k = st.tuples(st.floats(-0.95, 0.95), st.floats(-0.95, 0.95))


@settings(max_examples=40, deadline=None)
@given(k=admissible_k)
def test_gravity_gradient_full_model_matches_roll_yaw_matrix_and_pitch(k):
    k1, k3 = k
    I1, I2, I3 = (float(x) for x in moments_from_k(k1, k3, 100.0))
    inertia = [I1, I2, I3]
    try:
        orbit = polhode.CircularOrbit(radius=7.0e6)
        sc = polhode.Spacecraft(inertia, torques=[polhode.GravityGradient(orbit)])
    except ValueError:
        return
    n = orbit.mean_motion
    lin = linearize(sc, [0, -n, 0])
    # 6x6 characteristic polynomial = roll-yaw quartic (slide 57) x pitch quadratic (slide 56)
    pitch = np.array([1.0, 0.0, 3 * n**2 * (I1 - I3) / I2])
    expected = np.polymul(np.poly(roll_yaw_matrix(k1, k3, n)), pitch)
    got = np.poly(lin.jacobian).real
    scale = n ** np.arange(7)                  # coefficient k carries units of n^k
    assert np.allclose(got / scale, expected / scale, rtol=1e-7, atol=1e-9)
    ev = np.sort_complex(np.concatenate([roll_yaw_roots(k1, k3, n),
                                          np.roots(pitch)]))
    # repeated roots (e.g. I1 = I3) are found only to ~sqrt(eps): compare at that level
    assert np.allclose(np.sort(np.abs(lin.eigenvalues)), np.sort(np.abs(ev)), rtol=1e-6,
                       atol=1e-7 * n)
    analytic = gravity_gradient(inertia, orbit_radius=7.0e6)
    linear_stable = lin.max_real <= 1e-6 * n
    # near the region boundaries the verdict is a knife edge: compare away from them
    margin = np.min(np.abs(np.real(np.roots([1, n**2 * (1 + 3 * k1 + k1 * k3),
                                             4 * n**4 * k1 * k3]))))
    if margin > 1e-3 * n**2 and abs(I1 - I3) > 1e-3 * I1:
        assert linear_stable == (analytic.verdict != "unstable")


def test_not_an_equilibrium_is_refused():
    with pytest.raises(ValueError, match="not an equilibrium"):
        linearize([10.0, 30.0, 20.0], [1.0, 1.0, 0.0])
    with pytest.raises(ValueError, match="wheel_speed: this spacecraft has no such device"):
        linearize([10.0, 30.0, 20.0], [0, 0, 1.0], wheel_speed=[1.0])
    with pytest.raises(ValueError, match="omega"):
        linearize([10.0, 30.0, 20.0], [0, 0, np.nan])


def test_to_dict_is_json():
    import json
    d = linearize([10.0, 30.0, 20.0], [0.0, 0.0, 1.0]).to_dict()
    back = json.loads(json.dumps(d, allow_nan=False))
    assert back["verdict"] == "unstable" and len(back["eigenvalues"]) == 6
