"""Maps: the fuel-ball basin (slides 30-32), the gravity-gradient k1-k3 plane (slides 47-59)
and the dual-spin chart (slides 31-38), their files, figures and command line.

Independent truths: per-point single simulations (:func:`polhode.simulate`) run to the end;
the symmetry of the body (a half turn about the minor axis maps a motion onto a motion with the
opposite final sense); the analytic k1-k3 conditions and the dual-spin criteria written out here;
the lecture's Example II numbers (slide 38).
"""
from __future__ import annotations

import argparse
import json
import math

import numpy as np
import pytest
from scipy.io import netcdf_file

import polhode
from polhode import batch
from polhode.maps import MapResult, basin_map, dual_spin_map, gravity_gradient_map
from polhode.plotting.maps import plot_basin, plot_dual_spin, plot_gravity_gradient
from polhode.units import rpm


@pytest.fixture(scope="module")
def basin():
    return basin_map(resolution=8)


@pytest.fixture(scope="module")
def gg():
    return gravity_gradient_map(resolution=8)


@pytest.fixture(scope="module")
def ds():
    # rotor speeds chosen off every critical speed of the three spin rates
    return dual_spin_map(spin_rpm=(20, 100), rotor_rpm=(-1150, 1050), resolution=(12, 3),
                         t_final=120.0)


# ------------------------------------------------------------------ basin
def test_basin_has_both_senses_in_both_windows_and_everything_is_captured(basin):
    for key in ("sense", "zoom_sense"):
        s = basin[key]
        assert s.shape == (8, 8)
        assert set(np.unique(s)) == {-1, 1}
        assert np.all(np.isfinite(basin[key.replace("sense", "capture_time")]))
    assert basin.params["major_axis"] == "2" and basin.params["minor_axis"] == "1"


def test_basin_points_equal_single_simulations_run_to_the_end(basin):
    p = basin.params
    sc = polhode.Spacecraft(p["inertia"], damper=polhode.FuelBall(p["damper_inertia"],
                                                                    p["damper_viscosity"]))
    xs, ys = basin.coords["omega_major_rad_s"], basin.coords["omega_intermediate_rad_s"]
    for j, i in [(0, 0), (3, 5), (7, 2), (4, 4)]:
        w0 = [p["spin_rate"], xs[i], ys[j]]
        # pinned: a diagonal body stays in body axes, where simulate and the map take the same
        # kernel, rk4_rigid's (the sense of a fractal basin needs the same bits, not round-off)
        traj = polhode.simulate(sc, w0, p["t_final"], method="rk4", dt=p["dt"])
        H = traj.angular_momentum("body")[-1]
        assert np.degrees(np.arccos(abs(H[1]) / np.linalg.norm(H))) < 0.1    # on the major axis
        assert basin["sense"][j, i] == np.sign(H[1])


def test_basin_sense_flips_under_a_half_turn_about_the_minor_axis():
    """A half turn about axis 1 maps the body onto itself and (w1, w2, w3) onto (w1, -w2, -w3):
    the final sense about axis 2 must be opposite (exactly: IEEE negation is exact)."""
    sc = polhode.Spacecraft([10.0, 30.0, 20.0], damper=polhode.FuelBall(2.0, 0.5))
    rng = np.random.default_rng(2)
    xy = rng.uniform(-0.5, 0.5, size=(12, 2))
    w = np.column_stack([np.ones(24), np.concatenate([xy[:, 0], -xy[:, 0]]),
                         np.concatenate([xy[:, 1], -xy[:, 1]])])
    res = batch.simulate(sc, w, 1200.0, dt=0.05, axis=2, settle_tol=math.radians(2),
                         reduce=("spin_sense", "settle_time"), until_settled=True)
    # pinned: one kernel, and IEEE rounding is odd (fl(-x) = -fl(x)) on every machine
    assert np.array_equal(res.spin_sense[:12], -res.spin_sense[12:])
    assert np.array_equal(res.settle_time[:12], res.settle_time[12:])
    assert set(res.spin_sense) == {-1, 1}


def test_basin_fine_structure_survives_the_zoom():
    m = basin_map(resolution=16)

    def changes(a):
        return int(np.count_nonzero(a[1:] != a[:-1]))

    # five times closer to the unstable minor-axis spin the rings repeat (module docstring)
    for key in ("sense", "zoom_sense"):
        assert changes(m[key][8]) >= 4 and changes(m[key][:, 8]) >= 4


def test_basin_files_and_figure(basin, tmp_path):
    basin.to_npz(tmp_path / "b.npz")
    back = MapResult.load_npz(tmp_path / "b.npz")
    assert back.kind == "basin" and back.params == basin.params
    for k in basin.data:
        assert np.array_equal(back[k], basin[k])
    basin.to_netcdf(tmp_path / "b.nc")
    with netcdf_file(tmp_path / "b.nc", mmap=False) as f:
        assert f.variables["sense"].dimensions == ("omega_intermediate_rad_s", "omega_major_rad_s")
        assert np.array_equal(f.variables["sense"][:], basin["sense"])
        assert np.array_equal(f.variables["omega_major_rad_s"][:],
                              basin.coords["omega_major_rad_s"])
    fig = plot_basin(basin)
    axes = fig.get_axes()
    assert len(axes) == 2 and axes[1].get_title() == "zoom"
    mesh = axes[0].collections[0]
    assert np.array_equal(np.asarray(mesh.get_array()).reshape(8, 8), basin["sense"])
    assert len(axes[0].patches) == 1                     # the zoom window drawn on the full map
    fig.savefig(tmp_path / "b.png")


@pytest.mark.parametrize("kwargs, match", [
    (dict(spin_rate=0.0), "spin_rate: must be nonzero"),
    (dict(inertia=[10.0, 20.0, 20.0]), "needs three distinct moments"),
    (dict(extent=[0.1, -0.1, 0.0, 1.0]), "extent: need x1 > x0"),
    (dict(zoom=[0.1, 0.2]), r"zoom: expected a half-width or \(x0, x1, y0, y1\)"),
    (dict(resolution=1), "resolution: each side needs at least 2 points"),
    (dict(damper_inertia=12.0), "fuel_ball.inertia"),
])
def test_basin_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        basin_map(**kwargs)


# ------------------------------------------------------------------ gravity gradient
def test_gravity_gradient_regions_against_the_conditions_written_here(gg):
    K1, K3 = np.meshgrid(gg.coords["k1"], gg.coords["k3"])
    b = 1 + 3 * K1 + K1 * K3
    stable = (K1 > K3) & (b > 0) & (K1 * K3 > 0) & (b * b > 16 * K1 * K3)
    assert np.array_equal(gg["region"] > 0, stable)
    assert np.array_equal(gg["region"] == 1, stable & (K1 > 0))
    assert np.any(gg["region"] == 1) and np.any(gg["region"] == 2)
    assert not np.any(np.isclose(K1, K3)) and not np.any(K1 == 0) and not np.any(K3 == 0)


def test_gravity_gradient_linearisation_and_simulation_agree_with_the_regions(gg):
    stable = gg["region"] > 0
    assert np.array_equal(gg["linear_stable"] == 1, stable)
    T = gg.params["orbits"] * gg.params["orbit_period"]
    assert np.all(gg["bounded"][stable] == 1)
    fast = ~stable & (gg["growth_rate"] * T > 10)          # e^10: far past the departure angle
    assert fast.sum() > 40 and np.all(gg["bounded"][fast] == 0)
    assert np.all(gg["growth_rate"][stable] == 0)


def test_gravity_gradient_simulated_point_equals_a_single_run(gg):
    from polhode.stability import moments_from_k

    p = gg.params
    j, i = 4, 5                                             # a Lagrange point
    assert gg["region"][j, i] == 1
    orbit = polhode.CircularOrbit(p["orbit_radius"])
    sc = polhode.Spacecraft(moments_from_k(gg.coords["k1"][i], gg.coords["k3"][j]),
                            torques=[polhode.GravityGradient(orbit)])
    h = 0.5 * p["amplitude"]
    q0 = [math.cos(h), *(math.sin(h) * np.ones(3) / math.sqrt(3))]
    dt = orbit.period / p["steps_per_orbit"]
    traj = polhode.simulate(sc, [0, -orbit.mean_motion, 0], p["orbits"] * orbit.period, q0=q0,
                            method="rk4", dt=dt, sample_dt=dt)
    C = traj.dcm("orbit")
    angle = np.arccos(np.clip((np.trace(C, axis1=1, axis2=2) - 1) / 2, -1, 1))
    assert gg["max_angle"][j, i] == pytest.approx(angle.max(), abs=1e-9)


def test_gravity_gradient_figure_and_bad_input(gg, tmp_path):
    fig = plot_gravity_gradient(gg)
    ax = fig.get_axes()[0]
    assert np.array_equal(np.asarray(ax.collections[0].get_array()).reshape(8, 8), gg["region"])
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "linearisation disagrees (0)" in labels
    fig.savefig(tmp_path / "gg.png")
    with pytest.raises(ValueError, match="departure: must exceed the initial amplitude"):
        gravity_gradient_map(resolution=4, amplitude=0.5, departure=0.1)
    with pytest.raises(ValueError, match="steps_per_orbit"):
        gravity_gradient_map(resolution=4, steps_per_orbit=2)


# ------------------------------------------------------------------ dual spin
def test_dual_spin_criteria_written_out(ds):
    I = np.array([10.0, 30.0, 20.0])
    W, N = np.meshgrid(rpm(ds.coords["rotor_speed_rpm"]), rpm(ds.coords["spin_rate_rpm"]))
    h = 2.0 * W
    fa, fb = N * (I[2] - I[0]) + h, N * (I[2] - I[1]) + h          # slide 32
    assert np.array_equal(ds["rigid_stable"] == 1, fa * fb > 0)
    gamma = I[2] * N + h                                             # slides 33-36
    assert np.array_equal(ds["energy_sink_stable"] == 1, (fa / gamma > 0) & (fb / gamma > 0))


def test_dual_spin_simulation_with_fuel_ball_follows_the_energy_sink(ds):
    assert np.array_equal(ds["simulated_stable"], ds["energy_sink_stable"])
    only_rigid = (ds["rigid_stable"] == 1) & (ds["energy_sink_stable"] == 0)
    assert only_rigid.sum() >= 3                   # the band the rigid model gets wrong
    assert np.all(ds["final_nutation"][only_rigid] > ds["initial_nutation"][only_rigid])


def test_dual_spin_lecture_example_II():
    m = dual_spin_map(spin_rpm=(60, 61), rotor_rpm=(-750, 450), resolution=(5, 2),
                      t_final=100.0)
    # rotor speeds -750, -450, -150, 150, 450 rpm at 60 rpm (slide 38)
    assert m["rigid_stable"][0].tolist() == [1, 1, 0, 0, 1]
    assert m["energy_sink_stable"][0].tolist() == [1, 0, 0, 0, 1]
    assert m["simulated_stable"][0].tolist() == [1, 0, 0, 0, 1]


def test_dual_spin_files_figure_and_bad_input(ds, tmp_path):
    ds.to_netcdf(tmp_path / "d.nc")
    with netcdf_file(tmp_path / "d.nc", mmap=False) as f:
        assert np.array_equal(f.variables["simulated_stable"][:], ds["simulated_stable"])
    fig = plot_dual_spin(ds)
    ax = fig.get_axes()[0]
    level = np.asarray(ax.collections[0].get_array()).reshape(3, 12)
    assert np.array_equal(level, ds["rigid_stable"] + ds["energy_sink_stable"])
    fig.savefig(tmp_path / "d.png")
    with pytest.raises(ValueError, match="axis: expected 1, 2 or 3"):
        dual_spin_map(axis=4, simulate=False)
    with pytest.raises(ValueError, match="rotor_rpm: the high end must exceed"):
        dual_spin_map(rotor_rpm=(100, -100), simulate=False)
    with pytest.raises(ValueError, match="rotor_inertia"):
        dual_spin_map(rotor_inertia=25.0, simulate=False)


# ------------------------------------------------------------------ command line
def cli():
    from polhode.cli.map import register

    parser = argparse.ArgumentParser(prog="polhode")
    register(parser.add_subparsers(dest="command"))
    return parser


@pytest.mark.parametrize("argv, stem", [
    (["basin", "--resolution", "4", "--zoom", "0.05", "--t-final", "800"], "basin"),
    (["gravity-gradient", "--resolution", "4", "--orbits", "2"], "gravity_gradient"),
    (["dual-spin", "--resolution", "5,2", "--t-final", "10", "--spin-rpm", "60,61"],
     "dual_spin"),
])
def test_cli_writes_data_and_figure(argv, stem, tmp_path, capsys):
    out = tmp_path / "out"
    args = cli().parse_args(["map", *argv, "-o", str(out), "--netcdf"])
    assert args.func(args) == 0
    for ext in ("npz", "nc", "png"):
        assert (out / f"{stem}.{ext}").stat().st_size > 0
    captured = capsys.readouterr()
    assert "wrote" in captured.out and captured.err == ""       # no progress: not a terminal
    back = MapResult.load_npz(out / f"{stem}.npz")
    assert back.kind == stem
    args = cli().parse_args(["map", *argv, "-o", str(out), "--no-plot", "-q"])
    assert args.func(args) == 0 and capsys.readouterr().out == ""


def test_cli_store_resumes_and_bad_values(tmp_path):
    argv = ["map", "dual-spin", "--resolution", "4,2", "--t-final", "5", "--no-plot", "-q",
            "-o", str(tmp_path / "o"), "--store", str(tmp_path / "s"), "--chunk-size", "3"]
    args = cli().parse_args(argv)
    assert args.func(args) == 0
    first = MapResult.load_npz(tmp_path / "o" / "dual_spin.npz")
    assert first.info["batch"]["chunks_loaded"] == 0
    assert args.func(cli().parse_args(argv)) == 0
    again = MapResult.load_npz(tmp_path / "o" / "dual_spin.npz")
    assert again.info["batch"]["chunks_loaded"] == first.info["batch"]["chunks"] == 3
    assert np.array_equal(again["final_nutation"], first["final_nutation"])
    for bad, match in ((["basin", "--resolution", "x"], "--resolution"),
                       (["basin", "--inertia", "1,2"], "--inertia: expected 3 numbers"),
                       (["basin", "--spin-rate", "fast"], "--spin-rate"),
                       (["dual-spin", "--rotor-rpm", "1"], "--rotor-rpm: expected 2 numbers")):
        args = cli().parse_args(["map", *bad, "-o", str(tmp_path / "x")])
        with pytest.raises(ValueError, match=match):
            args.func(args)


def test_basin_as_xarray_dataset(basin, tmp_path):
    xr = pytest.importorskip("xarray")
    ds = basin.to_xarray()
    assert ds["sense"].dims == ("omega_intermediate_rad_s", "omega_major_rad_s")
    assert np.array_equal(ds["sense"].values, basin["sense"])
    assert ds["omega_major_rad_s"].attrs["units"] == "rad/s"
    assert ds.attrs["kind"] == "basin"
    assert json.loads(ds.attrs["params_json"]) == json.loads(json.dumps(basin.params))
    ds.to_netcdf(tmp_path / "b.nc", engine="scipy")       # NetCDF through xarray
    with xr.open_dataset(tmp_path / "b.nc", engine="scipy") as back:
        assert np.array_equal(back["sense"].values, basin["sense"])
        assert np.array_equal(back["omega_major_rad_s"].values,
                              basin.coords["omega_major_rad_s"])


# ------------------------------------------------------------------ Floquet charts
def _cell_colours(ax):
    """The RGBA colour of each cell of the chart's mesh, (rows, columns, 4)."""
    mesh = ax.collections[0]
    return mesh.cmap(mesh.norm(np.asarray(mesh.get_array())))


def test_floquet_chart_code_0_is_drawn_and_named_parabolic_unstable():
    """Chart code 0 is a parabolic monodromy (|tr M| = 2 with a Jordan block, linear growth:
    unstable; :func:`polhode.stability.elliptic_pitch.trace_verdicts`), not a "marginal" one:
    both Floquet charts give it its own shade of the unstable grey, never the stable colour,
    and say so in the legend."""
    from matplotlib.colors import to_rgba

    from polhode.plotting.maps import CHART_COLOURS, plot_pitch_chart, plot_roll_yaw_chart
    from polhode.stability import roll_yaw_chart
    from polhode.stability.elliptic_pitch import _CODES, PitchChart, monodromy_verdict

    c, s = math.cos(0.3), math.sin(0.3)
    # the codes as the charts make them: elliptic, parabolic (Jordan), hyperbolic, none
    codes = [_CODES[monodromy_verdict(M, 1e-9)[1]] for M in
             ([[c, s], [-s, c]], [[1.0, 0.5], [0.0, 1.0]], [[2.0, 0.0], [0.0, 0.5]])] + [-2]
    assert codes == [1, 0, -1, -2]
    verdict = np.array([codes, codes[::-1]], dtype=np.int8)
    e, K = np.array([0.0, 0.1]), np.linspace(0.1, 0.4, 4)
    nan = np.full(verdict.shape, np.nan)
    stable, unstable = to_rgba(CHART_COLOURS[3]), to_rgba(CHART_COLOURS[1])
    ry = roll_yaw_chart(0.0, [0.3, 0.5, 0.7, 0.9], [0.1, 0.2])
    ry = type(ry)(ry.e, ry.k1, ry.k3, ry.max_multiplier, ry.pitch_trace, verdict)
    for fig in (plot_pitch_chart(PitchChart(e, K, nan, nan, nan, verdict)),
                plot_roll_yaw_chart(ry)):
        ax = fig.get_axes()[0]
        cells = _cell_colours(ax)
        parabolic = cells[verdict == 0]
        assert len(parabolic) == 2 and not any(np.allclose(p, stable) for p in parabolic)
        assert not np.allclose(parabolic[0], unstable)            # its own shade
        assert all(np.allclose(p, cells[verdict == 0][0]) for p in parabolic)
        assert all(np.allclose(p, stable) for p in cells[verdict == 1])
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert any("parabolic" in t and "unstable" in t for t in labels), labels
        assert not any("marginal" in t for t in labels)
    # a chart without parabolic points does not list them; an unknown code is refused
    ry_plain = type(ry)(ry.e, ry.k1, ry.k3, ry.max_multiplier, ry.pitch_trace,
                        np.where(verdict == 0, -1, verdict).astype(np.int8))
    labels = [t.get_text() for t in
              plot_roll_yaw_chart(ry_plain).get_axes()[0].get_legend().get_texts()]
    assert not any("parabolic" in t for t in labels)
    with pytest.raises(ValueError, match=r"chart.verdict: codes \[2\] have no colour"):
        plot_pitch_chart(PitchChart(e, K, nan, nan, nan, np.where(verdict == 0, 2, verdict)))
