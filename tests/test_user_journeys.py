"""The journeys of new users (issue "the report answers the engineer's question"), replayed
through the CLI and the API, asserting on what the user reads: verdicts, axis numbers, messages.

Each test names the trap it would have caught.
"""
from __future__ import annotations

import json
import os
import re

import numpy as np
import pytest

import polhode.cli
from polhode import mass
from polhode.report import load
from polhode.stability import dual_spin, principal_spin
from polhode.units import rpm

EXAMPLES = os.path.join(os.path.dirname(__file__), os.pardir, "examples", "spacecraft")
CUBESAT = os.path.join(EXAMPLES, "cubesat_12u.toml")


@pytest.fixture
def cli(capsys):
    """``polhode.cli.main`` with the real parser: ``(exit status, stdout, stderr)``."""
    def run(*argv):
        try:
            code = polhode.cli.main([str(a) for a in argv])
        except SystemExit as exc:          # argparse errors
            code = exc.code
        out, err = capsys.readouterr()
        return code, out, err
    return run


def _cubesat_body():
    d = load(CUBESAT)
    return d, mass.Body(list(d.parts))


# ------------------------------------------------------------------ one axis numbering (item 3)
def test_cubesat_axis_3_is_body_z_everywhere(cli):
    """Trap: ``principal_spin(body.principal().moments, 3, ...)`` said "major, stable" (moments
    sorted ascending) while spin about body z, the intermediate axis, is unstable."""
    desc, body = _cubesat_body()
    p = body.principal()
    # body z is the intermediate axis, and principal axis 3 is the one nearest it
    assert p.nearest([0.0, 0.0, 1.0]) == 2 and p.roles[2] == "intermediate"
    assert np.degrees(np.arccos(p.C_BP[2, 2])) < 5.0
    api = [principal_spin(p.moments, 3, rpm(5)),
           principal_spin(body, 3, rpm(5)),
           principal_spin(body.inertia, [0.0, 0.0, 1.0], rpm(5))]
    for r in api:
        assert (r.axis, r.axis_kind, r.rigid_verdict) == (3, "intermediate", "unstable")
    assert api[0].growth_rate == pytest.approx(api[2].growth_rate, rel=1e-12)

    code, out, _ = cli("stability", "spin", "--spacecraft", CUBESAT, "--json")
    assert code == 0
    res = json.loads(out)["results"]
    assert [r["axis"] for r in res] == [3]             # the file's [spin] axis
    assert (res[0]["axis_kind"], res[0]["rigid_verdict"]) == ("intermediate", "unstable")
    assert res[0]["growth_rate"] == pytest.approx(api[0].growth_rate, rel=1e-12)
    code, out, _ = cli("stability", "spin", "--inertia",
                       ",".join(repr(float(x)) for x in body.inertia.ravel()), "--axis", "3",
                       "--rate", "5rpm", "--json")
    assert code == 0
    assert json.loads(out)["results"][0]["axis_kind"] == "intermediate"

    from polhode.report import build
    rep = build(desc, simulations=False)
    entry = rep.data["sections"]["principal_axes"]["axes"][2]
    assert entry["axis"] == 3
    assert (entry["result"]["axis_kind"], entry["result"]["rigid_verdict"]) == (
        "intermediate", "unstable")
    np.testing.assert_allclose(rep.data["sections"]["mass"]["moments"], p.moments, rtol=1e-12)


def test_cubesat_wheel_verdict_from_the_file_matches_the_api(cli):
    desc, body = _cubesat_body()
    r = dual_spin(body, [0.0, 0.0, 1.0], rpm(5), 1e-4)
    assert r.is_stable(rpm(8000), "rigid") and r.is_stable(rpm(8000), "energy_sink")
    code, out, _ = cli("stability", "dual-spin", "--spacecraft", CUBESAT, "--json")
    assert code == 0
    at = json.loads(out)["at"]
    assert at == r.at(rpm(8000)).to_dict()


# ------------------------------------------------------------------ negative values (item 6)
@pytest.mark.parametrize("argv", [
    ("stability", "dual-spin", "--inertia", "10,30,20", "--axis", "3", "--rate", "60rpm",
     "--rotor-inertia", "2", "--rotor-speed", "-450rpm"),
    ("stability", "spin", "--inertia", "10,30,20", "--axis", "3", "--rate", "-60rpm"),
    ("stability", "constant-torque", "--inertia", "10,10,15", "--rate", "-5",
     "--torque", "-1e-3"),
])
def test_negative_values_are_typed_as_they_read(cli, argv):
    """Trap: ``--rotor-speed -3000rpm`` failed with "expected one argument"."""
    code, out, err = cli(*argv, "--json")
    assert code == 0, err
    data = json.loads(out)
    assert any(v < 0 for v in data["input"].values() if isinstance(v, float))


def test_map_takes_a_negative_range_as_typed(cli, tmp_path):
    code, _, err = cli("map", "dual-spin", "--rotor-rpm", "-1000,1000", "--spin-rpm", "20,40",
                       "--resolution", "2", "--no-simulate", "--no-plot", "-q",
                       "-o", tmp_path)
    assert code == 0, err
    m = np.load(tmp_path / "dual_spin.npz")
    assert float(np.min(m["coord_rotor_speed_rpm"])) == -1000.0


# ------------------------------------------------------------------ one orbit validation (item 5)
def test_orbit_radius_below_the_surface_is_refused_alike_by_cli_file_and_api(cli, tmp_path):
    """Trap: ``--radius 500km`` was accepted (a 111 s orbit) while a file with the same radius
    was refused."""
    from polhode import CircularOrbit
    from polhode.stability import gravity_gradient
    code, _, err = cli("stability", "gravity-gradient", "--inertia", "300,400,200",
                       "--radius", "500km")
    assert code == 2 and "--radius: the orbit radius 500000 m is not above" in err
    assert "altitude" in err                      # the likely meaning is said
    f = tmp_path / "sc.toml"
    f.write_text('[mass]\ninertia = [300, 400, 200]\n[orbit]\nradius = "500km"\n')
    with pytest.raises(ValueError, match="orbit.radius: the orbit radius 500000 m is not above"):
        load(f)
    with pytest.raises(ValueError, match="orbit_radius: the orbit radius 500000 m is not above"):
        gravity_gradient([300, 400, 200], orbit_radius=500e3)
    with pytest.raises(ValueError, match="orbit.radius: the orbit radius 7078 m .*'7078km'"):
        CircularOrbit(7078.0)


@pytest.mark.parametrize("option", ["--altitude", "--radius"])
def test_a_bare_orbit_length_under_100_km_names_the_unit(cli, option):
    """Trap: ``--altitude 500`` silently meant 500 m."""
    code, _, err = cli("stability", "gravity-gradient", "--inertia", "300,400,200", option, "500")
    assert code == 2 and "no unit" in err and "'500km'" in err
    code, out, err = cli("stability", "gravity-gradient", "--inertia", "300,400,200",
                         "--altitude", "500 m", "--json")
    assert code == 0, err                          # metres said explicitly: accepted


def test_a_bare_orbit_length_in_a_file_names_the_unit(tmp_path):
    f = tmp_path / "sc.toml"
    f.write_text("[mass]\ninertia = [300, 400, 200]\n[orbit]\naltitude = 700\n")
    with pytest.raises(ValueError, match=r"orbit.altitude: 700 has no unit .* '700km'"):
        load(f)


# ------------------------------------------------------------------ what is written (item 9)
def test_report_lists_every_file_it_writes(cli, tmp_path):
    """Trap: the docs and --help said two files and no script; a ``_views`` folder of
    JavaScript pages appeared beside them."""
    out_html = tmp_path / "r.html"
    code, out, err = cli("report", "-o", out_html)
    assert code == 0, err
    written = {p.name for p in tmp_path.iterdir()}
    assert written == {"r.html", "r.json", "r_views"}
    for name in written:
        assert str(tmp_path / name) in out
    views = sorted(os.listdir(tmp_path / "r_views"))
    assert views and f"{len(views)} interactive 3-D pages" in out
    page = out_html.read_text()
    for v in views:
        assert f"r_views/{v}" in page


# ------------------------------------------------------------------ Monte Carlo (item 7)
def _dual_spinner():
    from polhode import FuelBall, Spacecraft, Wheel
    rotor = Wheel([0.0, 0.0, 1.0], 2.0, rpm(1000.0), law="constant_speed")
    return Spacecraft([10.0, 30.0, 25.0], wheels=[rotor], damper=FuelBall(1.0, 2.0))


def test_dual_spin_monte_carlo_measures_nutation_from_the_spin():
    """Traps: without ``axis=`` the reference was the major axis (a z-spinning dual spinner
    showed ~89 deg of nutation); no relative dispersion; no fraction stable; the inertia came
    back (N, 3, 3) for a (3,) dispersion."""
    from polhode.batch import Normal, monte_carlo
    sc = _dual_spinner()
    w0 = [0.01, 0.01, rpm(60.0)]
    mc = monte_carlo(sc, w0, 30.0, n=48, seed=3, dt=0.01,
                     dispersions={"inertia": Normal(rel=0.02)})
    assert mc.inputs["inertia"].shape == (48, 3)
    rel = mc.inputs["inertia"] / np.array([10.0, 30.0, 25.0]) - 1.0
    assert 0.01 < np.std(rel) < 0.03                     # 2 % one sigma
    H = sc.inertia @ w0 + np.array([0.0, 0.0, 2.0 * rpm(1000.0)])
    np.testing.assert_allclose(mc.info["axis"], H / np.linalg.norm(H), rtol=1e-12)
    # nutation from the spin: the transverse rate is ~0.2 % of H, not the 90 deg to the major
    # axis y
    assert mc.summary["max_nutation"]["max"] < np.radians(2.0)
    assert mc.fraction_stable == 1.0 and mc.stable.shape == (48,)
    lo, hi = mc.fraction_stable_interval
    assert hi == 1.0 and 0.9 < lo < 1.0
    assert "stable (max nutation <= 10 deg): 48 of 48" in repr(mc)


def test_unstable_campaign_is_counted_unstable():
    from polhode import FuelBall, Spacecraft
    from polhode.batch import Uniform, monte_carlo
    sc = Spacecraft([10.0, 30.0, 25.0], damper=FuelBall(1.0, 2.0))   # spin about intermediate z
    mc = monte_carlo(sc, [0.01, 0.01, 2.0], 40.0, n=16, seed=5, dt=0.01,
                     dispersions={"omega0": Uniform(rel=[0.5, 0.5, 0.05])})
    assert mc.fraction_stable == 0.0 and mc.fraction_stable_interval[0] == 0.0


def test_wilson_interval_against_scipy_and_the_closed_form():
    from scipy.stats import binomtest

    from polhode.batch.montecarlo import wilson_interval
    for k, n in ((0, 10), (3, 10), (48, 48), (517, 1000)):
        ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        assert wilson_interval(k, n) == pytest.approx((ci.low, ci.high), abs=1e-12)
    z2 = 1.959963984540054 ** 2
    assert wilson_interval(0, 10)[1] == pytest.approx(z2 / (10 + z2), rel=1e-12)


# ------------------------------------------------------------------ the report's verdict (1, 2)
@pytest.fixture(scope="module")
def cubesat_report():
    from polhode.report import build
    return build(load(CUBESAT))


def test_report_leads_with_the_verdict_of_the_design_as_specified(cubesat_report):
    """Trap: with the rotor at 8000 rpm (stable) the Summary led with "spin about axis 3
    (intermediate): rigid unstable", and the operating speed was never simulated."""
    from polhode.report import render
    rep = cubesat_report
    design = rep.sections["design"]
    assert list(rep.sections)[0] == "design" and design["status"] == "ok"
    a = design["assessment"]
    assert a["mode"] == "dual_spin"
    by_key = {v["key"]: v for v in a["verdicts"]}
    top = a["verdict"]
    assert top["key"] == "spin.full_model" and "rotor at its speed" in top["model"]
    assert top["verdict"] == "marginally stable"          # the design has no damper: rigid
    rigid, sink = by_key["spin.rigid_closed_form"], by_key["spin.energy_sink_rule"]
    assert (rigid["verdict"], sink["verdict"]) == ("marginally stable", "stable")
    # the margins: rpm from 8000 to the band edges of dual_spin, independently computed
    desc, body = _cubesat_body()
    r = dual_spin(desc.moments, 3, rpm(5), 1e-4)
    for v, model in ((rigid, "rigid"), (sink, "energy_sink")):
        edges = [x for band in r.ranges_rpm(model) for x in band if np.isfinite(x)]
        assert "rpm" in v["margin_text"]
        assert v["margin"] == pytest.approx(min(abs(8000.0 - x) for x in edges), rel=1e-9)
    hyp = by_key["spin.hypothetical_damper"]
    assert hyp["hypothetical"] and hyp is a["verdicts"][-1]          # ranked last
    assert hyp["verdict"] == "asymptotically stable" and hyp["time_constant_s"] > 0
    run = hyp["confirmations"][0]
    assert run["outcome"] == "decays" and run["confirms"] is True
    assert run["numbers"]["t_final_s"] >= 4.0 * hyp["time_constant_s"]
    assert top["confirmations"][0]["outcome"] == "bounded" and top["confirms"] is True
    page = render(rep)
    summary = page[page.index('id="summary"'):page.index('id="design"')]
    first_row = summary[summary.index("<tbody>"):].split("</tr>")[0]
    assert "<b>verdict</b>" in first_row and "<b>marginally stable</b>" in first_row
    assert "rotor at its speed" in first_row
    assert page.index('id="design"') < page.index('id="mass"')
    assert "8000 rpm" in page[page.index('id="design"'):page.index('id="mass"')]


MINOR_SPINNER = os.path.join(EXAMPLES, "minor_axis_spinner.toml")


def test_minor_axis_spinner_report_does_not_contradict_itself(tmp_path):
    """Traps: the damped minor-axis run stopped at a 150-period cap before the growth it had to
    confirm ("inconclusive"); the captions were fixed text contradicting the plots."""
    from polhode.report import build
    rep = build(load(MINOR_SPINNER))
    axes = rep.sections["principal_axes"]["axes"]
    minor = axes[2]
    assert minor["result"]["axis_kind"] == "minor"
    sim = minor["simulation_energy_sink"]
    assert sim["expected"] == "grows" and sim["confirms"] is True and not sim["capped"]
    # the run covered the growth: ln 30 e-folding times of the linearised growth rate
    g = minor["linearization"]["energy_sink"]["max_real"]
    assert sim["t_final_s"] >= np.log(30.0) / g * 0.999
    for fig in rep.figures.values():
        assert "only the major axis settles" not in fig["caption"]
        assert "growing on the intermediate axis" not in fig["caption"]
    damped = rep.figures["principal_damped"]["caption"]
    assert f"axis 3 (minor) {'grows'}" in damped
    a = rep.sections["design"]["assessment"]
    by_key = {v["key"]: v["verdict"] for v in a["verdicts"]}
    assert by_key["spin.rigid_closed_form"] == "marginally stable"
    assert by_key["spin.full_model"] == by_key["spin.energy_sink_rule"] == "unstable"
    assert a["verdict"]["key"] == "spin.full_model"
    assert not any(v["hypothetical"] for v in a["verdicts"])
    assert a["verdict"]["confirmations"][0]["outcome"] == "grows"
    assert a["verdict"]["confirms"] is True
    from polhode.report import render
    page = render(rep)
    summary = page[page.index('id="summary"'):page.index('id="design"')]
    assert "degenerate" not in summary
    assert "rotor speeds that stabilise the spin, rigid (hypothetical rotor I_R" in summary


# ------------------------------------------------------------------ small gaps (item 8)
def test_trajectory_nutation_is_the_closed_form_cone():
    """Axisymmetric torque-free body: the symmetry axis keeps the angle theta to H with
    tan theta = I w_t / (I3 w3) (slides 13-15)."""
    import polhode
    I, I3 = 10.0, 15.0
    w = np.array([0.3, 0.0, 2.0])
    traj = polhode.simulate([I, I, I3], w, 20.0, sample_dt=0.1)
    theta = np.arctan2(I * 0.3, I3 * 2.0)
    np.testing.assert_allclose(traj.nutation(3), theta, atol=1e-9)
    np.testing.assert_allclose(traj.nutation(), theta, atol=1e-9)     # default: nearest H
    np.testing.assert_allclose(traj.nutation([0.0, 0.0, 2.0]), theta, atol=1e-9)


def test_flip_times_match_the_closed_form_flip_time():
    import polhode
    from polhode.free import flip_time
    inertia, w0 = [1.0, 2.0, 3.0], [1e-3, 1.0, 1e-3]
    traj = polhode.simulate(inertia, w0, 150.0, sample_dt=0.01)
    flips = traj.flip_times(2)
    assert len(flips) >= 4
    np.testing.assert_allclose(np.diff(flips), flip_time(inertia, w0), rtol=1e-4)


def test_load_npz_needs_no_spacecraft_for_a_rigid_run(tmp_path):
    import polhode
    traj = polhode.simulate(polhode.Spacecraft([10.0, 30.0, 20.0], name="rigid"),
                            [0.1, 0.2, 1.0], 5.0, sample_dt=0.5)
    traj.to_npz(tmp_path / "t.npz")
    back = polhode.Trajectory.load_npz(tmp_path / "t.npz")
    np.testing.assert_array_equal(back.q, traj.q)
    np.testing.assert_array_equal(back.spacecraft.inertia, traj.spacecraft.inertia)
    assert back.spacecraft.name == "rigid"
    np.testing.assert_allclose(back.energy(), traj.energy(), rtol=1e-15)
    dual = polhode.simulate(_dual_spinner(), [0.01, 0.0, 1.0], 2.0, sample_dt=0.5)
    dual.to_npz(tmp_path / "d.npz")
    with pytest.raises(ValueError, match="spacecraft: .* holds wheel_speed"):
        polhode.Trajectory.load_npz(tmp_path / "d.npz")


def test_euler_angles_that_look_like_degrees_are_warned_about(tmp_path):
    from polhode.scenario import loads
    text = ('[spacecraft]\ninertia = [10, 30, 20]\n[initial]\nomega = [0, 0, 1]\n'
            '[initial.euler]\nseq = "321"\nangles = [30, 0, 1]\n[simulation]\nt_final = 1\n')
    with pytest.warns(UserWarning, match=r"initial.euler.angles\[0\]: 30 has no unit .* '30deg'"):
        loads(text)


def test_error_key_paths_are_not_doubled():
    """Trap: ``spacecraft.wheels[0]: wheel.axis: ...``."""
    from polhode.scenario import loads
    base = ("[spacecraft]\ninertia = [10, 30, 20]\n{extra}[initial]\nomega = [0, 0, 1]\n"
            "[simulation]\nt_final = 1\n")
    cases = [("[[spacecraft.wheels]]\naxis = [0, 0, 0]\ninertia = 1\n",
              r"^spacecraft\.wheels\[0\]\.axis: a direction must have nonzero length"),
             ("[[spacecraft.wheels]]\naxis = [0, 0, 1]\ninertia = 100\n",
              r"^spacecraft\.wheels\[0\]\.inertia: I_R = 100"),
             ("[orbit]\nradius = \"7000 m\"\n", r"^orbit\.radius: the orbit radius 7000 m")]
    for extra, match in cases:
        with pytest.raises(ValueError, match=match) as info:
            loads(base.format(extra=extra))
        assert not re.match(r"^[\w.\[\]]+: [\w.\[\]]+: ", str(info.value))   # one key path


def test_report_explains_marginal_linearisation_next_to_a_stable_energy_sink():
    from polhode.report import build, render
    rep = build(simulations=False)
    page = render(rep)
    assert "conserved angular momentum leaves eigenvalues at zero" in page
    # the lecture's example gives a rotor without a speed: judged at rest, and said so
    design = rep.sections["design"]
    assert any("[rotor] gives no speed" in n for n in design["notes"])
    a = design["assessment"]
    by_key = {v["key"]: v for v in a["verdicts"]}
    assert {k: by_key[k]["verdict"] for k in ("spin.rigid_closed_form",
                                              "spin.energy_sink_rule")} == {
        "spin.rigid_closed_form": "unstable", "spin.energy_sink_rule": "unstable"}
    assert all(v["margin"] < 0 for v in a["verdicts"])           # an intermediate axis


def test_new_options_refuse_bad_input_by_name():
    import polhode
    from polhode.batch import Normal, Uniform, monte_carlo
    with pytest.raises(ValueError, match="Normal: give exactly one of std"):
        Normal()
    with pytest.raises(ValueError, match="Normal: give exactly one of std"):
        Normal(std=0.1, rel=0.1)
    sc = polhode.Spacecraft([10.0, 30.0, 25.0])
    w0 = [0.01, 0.01, 1.0]
    with pytest.raises(ValueError, match="only one"):
        monte_carlo(sc, w0, 1.0, n=4, dt=0.1, dispersions={"omega0": Uniform(rel=0.1,
                                                                            half_width=0.1)})
    with pytest.raises(ValueError, match="rel: must be >= 0"):
        monte_carlo(sc, w0, 1.0, n=4, dt=0.1, dispersions={"omega0": Normal(rel=-0.1)})
    with pytest.raises(ValueError, match="confidence: must be in"):
        monte_carlo(sc, w0, 1.0, n=4, dt=0.1, dispersions={"omega0": Normal(rel=0.1)},
                    confidence=1.0)
    with pytest.raises(ValueError, match="stable_nutation: must be > 0"):
        monte_carlo(sc, w0, 1.0, n=4, dt=0.1, dispersions={"omega0": Normal(rel=0.1)},
                    stable_nutation=-1.0)
    traj = polhode.simulate(sc, w0, 1.0, sample_dt=0.5)
    with pytest.raises(ValueError, match="axis: expected a principal axis 1, 2 or 3"):
        traj.nutation(4)
    with pytest.raises(ValueError, match="axis: a direction must have nonzero length"):
        traj.nutation([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="axis: values must be finite"):
        principal_spin([10, 30, 25], [0.0, np.nan, 0.0], 1.0)
