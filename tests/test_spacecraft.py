"""Spacecraft construction and input checks."""
import numpy as np
import pytest

import polhode


@pytest.mark.parametrize("inertia, match", [
    ([1, 2], "shape"),
    ([1, 2, -3], "positive definite"),
    ([1, 1, 3], "triangle"),
    ([[1, 0.5, 0], [0, 2, 0], [0, 0, 2]], "symmetric"),
    ([1, np.inf, 2], "finite"),
    ("abc", "numbers"),
])
def test_bad_inertia(inertia, match):
    with pytest.raises(ValueError, match=f"inertia.*{match}|{match}"):
        polhode.Spacecraft(inertia)


def test_planar_body_is_allowed():
    polhode.Spacecraft([1.0, 2.0, 3.0])   # I1 + I2 = I3: a flat plate


def test_wheel_checks():
    with pytest.raises(ValueError, match="wheel.axis"):
        polhode.Wheel([0, 0, 0], 1.0)
    with pytest.raises(ValueError, match="wheel.inertia"):
        polhode.Wheel([0, 0, 1], -1.0)
    with pytest.warns(UserWarning, match="normalised"):
        w = polhode.Wheel([0, 0, 2], 1.0)
    assert np.allclose(w.axis, [0, 0, 1])
    with pytest.raises(ValueError, match="wheel.law"):
        polhode.Wheel([0, 0, 1], 1.0, law="magic")
    with pytest.raises(ValueError, match="strictly increasing"):
        polhode.Wheel([0, 0, 1], 1.0, law="torque", torque=[[0, 1], [2, 1], [1, 0]])
    with pytest.raises(ValueError, match="friction"):
        polhode.Wheel([0, 0, 1], 1.0, law="viscous")
    with pytest.raises(ValueError, match="smaller than the vehicle"):
        polhode.Spacecraft([10, 30, 20], wheels=[polhode.Wheel([0, 0, 1], 25.0)])


def test_damper_and_orbit_checks():
    with pytest.raises(ValueError, match="fuel_ball.inertia.*smaller"):
        polhode.Spacecraft([10, 30, 20], damper=polhode.FuelBall(10.0, 0.5))
    with pytest.raises(ValueError, match="fuel_ball.viscosity"):
        polhode.FuelBall(1.0, -0.5)
    with pytest.raises(ValueError, match="orbit.radius.*surface"):
        polhode.CircularOrbit(radius=6.0e6)
    with pytest.raises(ValueError, match="perpendicular"):
        polhode.CMG([0, 0, 1], [0, 0.6, 0.8], 10.0)
    with pytest.raises(ValueError, match=r"torques\[0\]"):
        polhode.Spacecraft([1, 2, 2], torques=["gravity"])


def test_orbit_mean_motion():
    orb = polhode.CircularOrbit(radius=7.0e6)
    assert np.isclose(orb.mean_motion, np.sqrt(3.986004418e14 / 7.0e6**3), rtol=1e-15)
    assert np.isclose(orb.period * orb.mean_motion, 2 * np.pi)


def test_notebook_summaries():
    sc = polhode.Spacecraft([10, 30, 20], wheels=[polhode.Wheel([0, 0, 1], 2.0, speed=40.0)],
                            damper=polhode.FuelBall(1.0, 0.5), name="<b>sat</b>")
    assert "1 wheels" in repr(sc) and "fuel ball" in repr(sc)
    md = sc._repr_markdown_()
    assert "I_R = 2 kg m²" in md and "Δ = 0.5" in md
    assert "<b>" not in md and "&lt;b&gt;sat" in md
    tr = polhode.simulate(sc, [0, 0, 1.0], 1.0, sample_dt=0.5)
    md = tr._repr_markdown_()
    assert "| samples | 3 |" in md and "dop853" in md
    assert "Trajectory(" in repr(tr)


def test_effective_inertia_per_run_equals_each_runs_spacecraft_and_checks_its_input():
    """``effective_inertia(I_runs, J_runs)`` (batches) is, run by run, the effective inertia of
    the spacecraft built with that run's values (the same operations: bit for bit)."""
    wheel = polhode.Wheel([0.0, 0.6, 0.8], 1.5, law="free")
    sc = polhode.Spacecraft([10.0, 30.0, 20.0], wheels=[wheel], damper=polhode.FuelBall(2.0, 0.5))
    I_runs = np.array([np.diag([10.0, 30.0, 20.0]), np.diag([12.0, 28.0, 21.0])])
    J_runs = np.array([2.0, 1.25])
    A = sc.effective_inertia(I_runs, J_runs)
    for k in range(2):
        one = polhode.Spacecraft(I_runs[k], wheels=[wheel],
                                 damper=polhode.FuelBall(J_runs[k], 0.5))
        np.testing.assert_array_equal(A[k], one.effective_inertia())
    with pytest.raises(ValueError, match=r"inertia: expected shape \(N, 3, 3\)"):
        sc.effective_inertia(np.eye(3))
    with pytest.raises(ValueError, match="inertia: .*finite"):
        sc.effective_inertia(np.full((2, 3, 3), np.nan))
    with pytest.raises(ValueError, match="damper_inertia: 3 runs, but inertia has 2"):
        sc.effective_inertia(I_runs, [1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="damper_inertia: this spacecraft has no fuel ball"):
        polhode.Spacecraft([10.0, 30.0, 20.0]).effective_inertia(I_runs, J_runs)
