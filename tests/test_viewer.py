"""polhode.viewer without a browser: the embedded data, the page's safety and the ``view`` command.

Truth used: the uniform box's moments (polhode.mass.box), the spectral theorem (a principal frame
diagonalises the tensor), conservation of |H| for torque-free runs (lecture slides 19-20), the
rotor momentum I_R Omega of the dual-spin example (slide 33), the closed-form uniform spin
q(t) = [cos(wt/2), 0, 0, sin(wt/2)] (which slerp reproduces exactly), scipy's Rotation, and
SHA-256 from hashlib.
"""
from __future__ import annotations

import argparse
import base64
import hashlib
import html as html_lib
import json
import os
import re
import shutil

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import polhode
from polhode import cli as polhode_cli
from polhode import viewer
from polhode.cli import view as viewer_cli
from polhode.mass import box as uniform_box

SETTINGS = settings(max_examples=40, deadline=None)
EXAMPLES = os.path.join(os.path.dirname(__file__), os.pardir, "examples")
PAYLOAD = ('</script><script>window.__pwned = 1</script><img src=x '
           'onerror="window.__pwned = 2"><!-- & "quoted" \u2028')


# ----- helpers -----------------------------------------------------------------------------------
def uniform_spin(n, rate=2.0, t_final=10.0, name="uniform spin", inertia=(10.0, 12.0, 15.0)):
    """Spin about body axis 3 at ``rate`` rad/s: q(t) = [cos(rate t/2), 0, 0, sin(rate t/2)]."""
    t = np.linspace(0.0, t_final, n)
    q = np.column_stack([np.cos(rate * t / 2), np.zeros(n), np.zeros(n), np.sin(rate * t / 2)])
    omega = np.tile([0.0, 0.0, rate], (n, 1))
    return polhode.Trajectory(polhode.Spacecraft(inertia, name=name), t, q, omega,
                              np.zeros((n, 0)), np.zeros((n, 0)), None, None, {"method": "exact"})


def data_block(page):
    """The parsed JSON of the page's data block."""
    m = re.search(r'<script type="application/json" id="polhode-data">(.*?)</script>', page,
                  re.DOTALL)
    assert m, "no data block"
    return json.loads(m.group(1))


@pytest.fixture(scope="module")
def flip():
    """The Dzhanibekov example (torque-free, splitting integrator: |H| exact to round-off)."""
    from polhode import scenario

    scen = scenario.load(os.path.join(EXAMPLES, "rigid_tumbling.toml"))
    scen.t_final = 30.0
    return scen.run()


@pytest.fixture(scope="module")
def dual_run(tmp_path_factory):
    """``polhode simulate`` of the built-in dual-spin example (a wheel at +400 rpm), 5 s."""
    out = tmp_path_factory.mktemp("dual") / "run"
    assert polhode_cli.main(["simulate", "-o", str(out), "--t-final", "5", "--no-plots",
                             "-q"]) == 0
    return out


def view(*argv):
    """Run ``polhode view`` through a parser built by :func:`polhode.cli.view.register`."""
    parser = argparse.ArgumentParser(prog="polhode")
    register_sub = parser.add_subparsers(dest="command")
    viewer_cli.register(register_sub)
    args = parser.parse_args(["view", *map(str, argv)])
    return args.func(args)


# ----- geometry ----------------------------------------------------------------------------------
# edges: zero (a plate or rod) or at least 1 um; below ~1e-150 m the moments ~ m a^2 underflow
# into subnormals and lose their digits (hypothesis found a = 6e-160), which no body has
EDGE = st.one_of(st.just(0.0), st.floats(1e-6, 5.0))


@SETTINGS
@given(st.floats(0.1, 100.0), EDGE, EDGE, EDGE)
def test_equivalent_box_reproduces_the_moments_of_a_uniform_box(mass, a, b, c):
    edges = np.array([a, b, c])
    if edges.max() == 0:
        edges[0] = 1.0
    moments = uniform_box(mass, *edges).inertia.diagonal()
    if np.sum(moments > 0) < 3:      # a rod (two zero edges): not a positive-definite body
        return
    got = viewer.equivalent_box(moments, mass)
    # a_i^2 is a difference of moments: round-off eps * I / M, so sqrt(eps) relative on tiny edges
    np.testing.assert_allclose(got, edges, rtol=1e-9, atol=1e-6 * edges.max())


def test_equivalent_box_of_the_lecture_satellite_is_a_plate():
    # diag(10, 30, 20): I_2 = I_1 + I_3, the triangle inequality's equality, a planar body
    edges = viewer.equivalent_box([10.0, 30.0, 20.0])
    # exact: sums of small integers, one correctly rounded sqrt of the same number on each side
    assert edges[1] == 0.0
    np.testing.assert_allclose(edges[[0, 2]], np.sqrt(6.0 * np.array([40.0, 20.0])), rtol=1e-15)


@pytest.mark.parametrize("moments, mass, match", [
    ([1.0, 2.0], 1.0, "moments: expected shape"),
    ([1.0, -2.0, 2.0], 1.0, "moments: principal moments must be > 0"),
    ([1.0, 1.0, 3.0], 1.0, "moments: violate the triangle inequality"),
    ([1.0, 1.0, 1.0], 0.0, "mass: must be > 0"),
    ([1.0, np.nan, 1.0], 1.0, "moments: values must be finite"),
])
def test_equivalent_box_rejects_bad_input(moments, mass, match):
    with pytest.raises(ValueError, match=match):
        viewer.equivalent_box(moments, mass)


def test_principal_frame_keeps_the_body_numbering_of_a_diagonal_tensor():
    moments, C_BP, roles = viewer.principal_frame([10.0, 30.0, 20.0])   # exact: no eigh
    assert moments.tolist() == [10.0, 30.0, 20.0]
    assert C_BP.tolist() == np.eye(3).tolist()
    assert roles == ("minor", "major", "intermediate")


@SETTINGS
@given(st.lists(st.floats(1.0, 10.0), min_size=3, max_size=3),
       st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4))
def test_principal_frame_diagonalises_any_tensor(moments, quat):
    m = np.sort(moments)
    if m[0] + m[1] < m[2]:
        m[2] = m[0] + m[1]
    quat = np.asarray(quat)
    if np.linalg.norm(quat) < 1e-3:
        quat = np.array([1.0, 0, 0, 0])
    R = Rotation.from_quat(quat, scalar_first=True).as_matrix()
    inertia = R @ np.diag(m) @ R.T
    got, C_BP, _ = viewer.principal_frame(inertia)
    np.testing.assert_allclose(C_BP.T @ C_BP, np.eye(3), atol=1e-12)
    assert np.linalg.det(C_BP) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(C_BP.T @ inertia @ C_BP, np.diag(got), atol=1e-12 * m.max())
    np.testing.assert_allclose(np.sort(got), m, rtol=1e-12)


# ----- the embedded data -------------------------------------------------------------------------
def test_data_block_carries_the_trajectory(flip):
    page = viewer.html(flip)
    d = data_block(page)
    n = len(flip)
    assert d["format"] == "polhode-viewer" and d["version"] == 1 and d["samples"] == n
    assert d["name"] == "intermediate-axis flip" and d["info"]["method"] == "splitting"
    np.testing.assert_allclose(d["t"], flip.t, rtol=1e-14, atol=0)
    # 10 significant digits: |q_k| <= 1, so at most 5e-11 off
    np.testing.assert_allclose(np.reshape(d["q"], (n, 4)), flip.q, rtol=0, atol=6e-11)
    np.testing.assert_allclose(np.reshape(d["omega"], (n, 3)), flip.omega, rtol=6e-10, atol=0)
    assert d["h"] is None                              # a rigid body carries no device momentum
    assert d["colors"]["axes"] == list(polhode.plotting.style.AXIS_COLORS)
    assert d["spin_axis"] == 2                         # H lies along body axis 3 at t = 0
    assert d["box"] == pytest.approx((np.maximum(viewer.equivalent_box([10, 30, 20]), 0)
                                      / np.sqrt(240.0)).clip(viewer.scene.MIN_EDGE_FRACTION))


def test_embedded_rates_lie_on_the_momentum_ellipsoid(flip):
    # slides 19-20: I_1^2 w_1^2 + I_2^2 w_2^2 + I_3^2 w_3^2 = |H|^2, the page's ellipsoid with
    # semi-axes |H| / I_k; |H| is conserved to round-off by the splitting integrator and the
    # rates are embedded to 10 digits, so the surface holds to ~1e-9 relative
    d = data_block(viewer.html(flip))
    w_P = np.reshape(d["omega"], (-1, 3)) @ np.asarray(d["C_BP"])
    H = np.linalg.norm(flip.angular_momentum("inertial")[0])
    surface = np.sum((w_P / (H / np.asarray(d["moments"]))) ** 2, axis=1)
    np.testing.assert_allclose(surface, 1.0, atol=5e-9)
    # and the run visits both lobes: omega_3 changes sign (the flip)
    assert w_P[:, 2].min() < 0 < w_P[:, 2].max()


def test_device_momentum_of_the_dual_spin_example(dual_run):
    run = viewer.load_run(dual_run)
    assert run.notes == [] and len(run.trajectory.spacecraft.wheels) == 1
    d = data_block(viewer.html(run.trajectory))
    h = np.reshape(d["h"], (-1, 3))
    # the rotor: I_R = 2 kg m^2 held at +400 rpm on axis 3 (slide 33: h = I_R Omega e_3)
    np.testing.assert_allclose(h, np.tile([0.0, 0.0, 2.0 * 400 * 2 * np.pi / 60], (len(h), 1)),
                               rtol=1e-9, atol=1e-12)
    w = np.reshape(d["omega"], (-1, 3))
    H = np.linalg.norm(w @ np.asarray(d["inertia"]).T + h, axis=1)
    summary = json.loads((dual_run / "summary.json").read_text())
    H0 = np.linalg.norm(summary["angular_momentum_N_Nms"]["initial"])
    np.testing.assert_allclose(H, H0, rtol=1e-8)   # torque-free: |I w + h| = |H| throughout


def test_spin_axis_choice_and_validation(flip):
    assert data_block(viewer.html(flip, spin_axis=1))["spin_axis"] == 0
    for bad in (0, 4, "x", 2.5, True):
        with pytest.raises(ValueError, match="spin_axis"):
            viewer.html(flip, spin_axis=bad)


def test_single_sample_trajectory_embeds():
    d = data_block(viewer.html(uniform_spin(1)))
    assert d["samples"] == 1 and len(d["q"]) == 4


def test_bad_trajectories_are_rejected():
    traj = uniform_spin(5)
    traj.t[2] = traj.t[1]
    with pytest.raises(ValueError, match="trajectory.t: sample times must be strictly"):
        viewer.html(traj)
    with pytest.raises(ValueError, match="notes: expected a sequence of strings"):
        viewer.html(uniform_spin(5), notes="one note")
    traj = uniform_spin(5)
    traj.omega[3, 0] = np.nan
    with pytest.raises(ValueError, match="trajectory.omega: values must be finite"):
        viewer.html(traj)


# ----- page safety -------------------------------------------------------------------------------
def test_script_payload_in_the_name_stays_text():
    page = viewer.html(uniform_spin(20, name=PAYLOAD), notes=[PAYLOAD])
    # exactly our two script elements (data block and viewer) open and close
    assert len(re.findall(r"<script", page, re.IGNORECASE)) == 2
    assert len(re.findall(r"</script", page, re.IGNORECASE)) == 2
    assert "<img" not in page and "<!--" not in page
    d = data_block(page)
    assert d["name"] == PAYLOAD and d["title"] == PAYLOAD and d["notes"] == [PAYLOAD]
    escaped = html_lib.escape(PAYLOAD, quote=True)
    assert f"<title>{escaped} - polhode viewer</title>" in page
    assert f'<h1 id="name">{escaped}</h1>' in page


def test_page_is_self_contained_and_runs_only_its_own_script():
    page = viewer.html(uniform_spin(20))
    csp = re.search(r'http-equiv="Content-Security-Policy" content="([^"]*)"', page).group(1)
    assert "default-src 'none'" in csp
    scripts = re.findall(r"<script>(.*?)</script>", page, re.DOTALL)
    styles = re.findall(r"<style>(.*?)</style>", page, re.DOTALL)
    assert len(scripts) == 1 and len(styles) == 1
    for text, directive in ((scripts[0], "script-src"), (styles[0], "style-src")):
        digest = base64.b64encode(hashlib.sha256(text.encode()).digest()).decode()
        assert f"{directive} 'sha256-{digest}'" in csp
    # the package's static files are inlined verbatim; nothing refers to another resource
    static = os.path.join(os.path.dirname(viewer.__file__), "static")
    with open(os.path.join(static, "viewer.js"), encoding="utf-8") as f:
        assert scripts[0] == f.read()
    refs = re.findall(r'(?:src|href)\s*=\s*"([^"]*)"', page)
    assert refs == ["data:,"]                          # the empty favicon only
    assert not re.search(r"https?://", page)


# ----- size limits and resampling ----------------------------------------------------------------
def test_too_long_trajectory_says_so_and_suggests_a_sample_dt():
    traj = uniform_spin(viewer.MAX_SAMPLES + 1, t_final=100.0)
    with pytest.raises(viewer.TrajectoryTooLong, match="sample_dt") as info:
        viewer.html(traj)
    assert isinstance(info.value, ValueError)
    dt = info.value.suggested_sample_dt
    d = data_block(viewer.html(traj, sample_dt=dt))
    assert d["samples"] <= viewer.MAX_SAMPLES
    # by bytes: the suggestion fits too
    with pytest.raises(viewer.TrajectoryTooLong, match="MB") as info:
        viewer.html(uniform_spin(2000), max_bytes=50_000)
    page = viewer.html(uniform_spin(2000), max_bytes=50_000,
                       sample_dt=info.value.suggested_sample_dt)
    assert len(data_block(page)["t"]) > 2


def test_resample_by_a_multiple_is_decimation(flip):
    dt = flip.t[1] - flip.t[0]
    r = viewer.resample(flip, 4 * dt)
    np.testing.assert_allclose(r.t, flip.t[::4], rtol=1e-12)
    np.testing.assert_allclose(r.q, flip.q[::4], atol=1e-14)
    np.testing.assert_allclose(r.omega, flip.omega[::4], rtol=1e-13)
    assert r.info["resampled_dt"] == pytest.approx(4 * dt)


@SETTINGS
@given(st.floats(0.013, 3.0))
def test_resample_of_a_uniform_spin_is_exact(dt):
    traj = uniform_spin(41, rate=3.0, t_final=8.0)      # 0.6 rad between samples
    r = viewer.resample(traj, dt)
    assert r.t[0] == 0.0 and r.t[-1] == 8.0
    assert np.all(np.diff(r.t) > 0) and np.all(np.diff(r.t)[:-1] == pytest.approx(dt))
    exact = np.column_stack([np.cos(1.5 * r.t), 0 * r.t, 0 * r.t, np.sin(1.5 * r.t)])
    np.testing.assert_allclose(r.q, exact, atol=1e-12)
    np.testing.assert_allclose(r.omega, np.tile([0, 0, 3.0], (len(r.t), 1)), rtol=1e-15)


@SETTINGS
@given(st.floats(0.5, 40.0), st.floats(0.01, 0.2))
def test_fast_spin_between_samples_is_rebuilt_from_the_rate(turns_per_sample, frac):
    """Trap: a 0.08 s spin period sampled every 0.05 s turned 135 deg backwards per sample
    (shortest-arc slerp). Rebuilt from the body rate, a uniform spin is exact whatever it turns
    between samples (even whole turns, which no interpolation of the samples alone can see)."""
    rate = 2.0 * np.pi * turns_per_sample / 0.05
    traj = uniform_spin(21, rate=rate, t_final=1.0)
    t = np.array([0.0, frac * 0.05, 0.5 + frac * 0.05, 1.0])
    R = viewer.interpolate_attitude(traj.t, traj.q, traj.omega, t)
    exact = Rotation.from_rotvec(np.outer(rate * t, [0.0, 0.0, 1.0]))
    assert np.max((R * exact.inv()).magnitude()) < 1e-9 * max(1.0, rate)
    np.testing.assert_array_equal(R.as_quat(scalar_first=True)[[0, -1]],
                                  Rotation.from_quat(traj.q[[0, -1]], scalar_first=True)
                                  .as_quat(scalar_first=True))     # the samples themselves


def test_undersampled_tumble_is_refused_with_a_step_that_works():
    """A tumbling body sampled too coarsely for its rates to be rebuilt: refused, never drawn
    wrong; the step the message asks for is accepted."""
    sc = polhode.Spacecraft([10.0, 12.0, 15.0])
    w0 = [0.5, 3.0, 0.5]
    coarse = polhode.simulate(sc, w0, 20.0, method="exact", sample_dt=1.0)
    with pytest.raises(viewer.TrajectoryUndersampled, match="sample step of at most") as info:
        viewer.html(coarse)
    need = info.value.needed_sample_dt
    assert 0 < need < 1.0
    fine = polhode.simulate(sc, w0, 20.0, method="exact", sample_dt=need)
    assert data_block(viewer.html(fine))["samples"] == len(fine)


def test_long_undersampled_run_asks_for_a_shorter_stretch():
    # more samples than a page holds, and at the step that would fit the rates change too fast
    sc = polhode.Spacecraft([10.0, 12.0, 15.0])
    traj = polhode.simulate(sc, [0.5, 3.0, 0.5], 4000.0, method="exact", sample_dt=0.1)
    with pytest.raises(viewer.TrajectoryUndersampled, match="shorter stretch"):
        viewer.html(traj, max_samples=2000)


def test_resample_validates_sample_dt():
    for bad in (0.0, -1.0, np.inf, "x"):
        with pytest.raises(ValueError, match="sample_dt"):
            viewer.resample(uniform_spin(10), bad)


# ----- run directories ---------------------------------------------------------------------------
def test_load_run_rebuilds_the_devices_or_says_it_could_not(dual_run, tmp_path):
    run = viewer.load_run(dual_run)
    H0 = run.summary["angular_momentum_N_Nms"]["initial"]
    np.testing.assert_allclose(run.trajectory.angular_momentum("inertial")[0], H0, rtol=1e-12)
    # the same run whose scenario can no longer be found: rigid hub, and a note says so
    moved = tmp_path / "moved"
    shutil.copytree(dual_run, moved)
    summary = json.loads((moved / "summary.json").read_text())
    summary["scenario"] = "no/such/scenario.toml"
    (moved / "summary.json").write_text(json.dumps(summary))
    run = viewer.load_run(moved)
    assert len(run.trajectory.spacecraft.wheels) == 0
    assert len(run.notes) == 1 and "no/such/scenario.toml" in run.notes[0]
    page = viewer.html(run.trajectory, notes=run.notes)
    assert data_block(page)["notes"] == run.notes


def test_load_run_of_a_rigid_example_needs_no_scenario(tmp_path):
    out = tmp_path / "flip"
    assert polhode_cli.main(["simulate", os.path.join(EXAMPLES, "rigid_tumbling.toml"), "-o",
                             str(out), "--t-final", "2", "--no-plots", "-q"]) == 0
    os.remove(out / "summary.json")
    run = viewer.load_run(out)
    assert run.notes == [] and run.trajectory.spacecraft.name == "intermediate-axis flip"


def test_view_command_writes_the_page(dual_run, tmp_path, capsys):
    assert view(dual_run, "-q") == 0
    page = (dual_run / "view.html").read_text(encoding="utf-8")
    assert data_block(page)["name"].startswith("lecture example satellite")
    out = tmp_path / "elsewhere" / "page.html"
    assert view(dual_run, "--html", out, "--spin-axis", "1", "--sample-dt", "0.5") == 0
    d = data_block(out.read_text(encoding="utf-8"))
    assert d["spin_axis"] == 0 and np.allclose(np.diff(d["t"]), 0.5)
    assert f"wrote {out}" in capsys.readouterr().out


def test_view_command_open_hands_the_file_to_the_browser(dual_run, tmp_path, monkeypatch):
    opened = []
    monkeypatch.setattr("webbrowser.open", lambda url, *a, **k: opened.append(url) or True)
    out = tmp_path / "v.html"
    assert view(dual_run, "--html", out, "--open", "-q") == 0
    assert opened == [out.resolve().as_uri()]


def test_view_command_errors_exit_2(tmp_path, capsys):
    assert view(tmp_path / "missing") == 2
    assert "is not a directory" in capsys.readouterr().err
    assert view(tmp_path) == 2
    assert "holds no trajectory" in capsys.readouterr().err
    (tmp_path / "trajectory.npz").write_bytes(b"not a zip file")
    assert view(tmp_path) == 2
    assert "not a readable trajectory" in capsys.readouterr().err
    uniform_spin(viewer.MAX_SAMPLES + 5, t_final=50.0).to_npz(tmp_path / "trajectory.npz")
    assert view(tmp_path) == 2
    err = capsys.readouterr().err
    assert "20005 samples" in err and "--sample-dt" in err
    suggested = re.search(r"try: polhode view \S+ --sample-dt (\S+)", err).group(1)
    assert view(tmp_path, "--sample-dt", suggested, "-q") == 0
    assert view(tmp_path, "--sample-dt", "-1") == 2
    assert "sample_dt: must be > 0" in capsys.readouterr().err


def test_view_is_wired_into_the_polhode_command(dual_run, tmp_path):
    parser = polhode_cli.build_parser()
    choices = next(a.choices for a in parser._actions
                   if isinstance(a, argparse._SubParsersAction))
    if "view" not in choices:
        pytest.skip("polhode.cli.build_parser does not register 'view' yet (the lead wires it)")
    assert polhode_cli.main(["view", str(dual_run), "--html", str(tmp_path / "w.html"),
                             "-q"]) == 0
    assert polhode_cli.main(["view", str(tmp_path / "none")]) == 2
