"""The stability report: content against the lecture and polhode.stability, escaping, skipped
sections, spacecraft-file errors with key paths, atomic output."""
from __future__ import annotations

import html.parser
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from polhode.assessment.description import DEFAULT
from polhode.report import SpacecraftFileError, build, default, load, loads, render, write
from polhode.report.assemble import _probe_speeds
from polhode.stability import (
    constant_torque,
    dual_spin,
    gravity_gradient,
    gravity_gradient_orientations,
    principal_spin,
)
from polhode.toml_fields import parse_length
from polhode.units import rpm

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "spacecraft"
PAYLOAD = '<script>document.title="pwned"</script>'


@pytest.fixture(scope="module")
def default_report():
    """The built-in report with its simulations (the expensive one, built once)."""
    return build()


@pytest.fixture(scope="module")
def analysis_only():
    return build(simulations=False)


# ------------------------------------------------------------------ the lecture's example
def test_default_report_has_the_lectures_interval_ends(analysis_only):
    """Examples I and II (slides 37-38): rigid stable for |w_R| > 300 rpm, with dissipation for
    w_R > 300 or w_R < -600 rpm (numbers printed in the lecture)."""
    d = analysis_only.sections["dual_spin"]
    assert d["status"] == "ok" and not d["hypothetical_rotor"]
    assert d["rotor_inertia"] == 2.0
    (lo0, hi0), (lo1, hi1) = d["result"]["rigid_ranges_rpm"]
    assert lo0 is None and hi1 is None
    assert hi0 == pytest.approx(-300.0, abs=1e-9) and lo1 == pytest.approx(300.0, abs=1e-9)
    (lo0, hi0), (lo1, hi1) = d["result"]["energy_sink_ranges_rpm"]
    assert hi0 == pytest.approx(-600.0, abs=1e-9) and lo1 == pytest.approx(300.0, abs=1e-9)
    assert d["rigid_text"] == "w_R < -300 rpm or w_R > 300 rpm"
    assert d["energy_sink_text"] == "w_R < -600 rpm or w_R > 300 rpm"
    page = render(analysis_only)
    assert "w_R &lt; -300 rpm or w_R &gt; 300 rpm" in page
    assert "w_R &lt; -600 rpm or w_R &gt; 300 rpm" in page
    assert "Example I" in page and "Example II" in page


def test_default_report_axes(analysis_only):
    """Slide 26-29 for diag(10, 30, 20): axis 3 intermediate (unstable), axis 2 major (the only
    energy-sink stable one), axis 1 minor (rigid stable, energy sink unstable)."""
    axes = {a["axis"]: a["result"] for a in analysis_only.sections["principal_axes"]["axes"]}
    assert [axes[a]["axis_kind"] for a in (1, 2, 3)] == ["minor", "major", "intermediate"]
    assert [axes[a]["rigid_verdict"] for a in (1, 2, 3)] == [
        "marginally stable", "marginally stable", "unstable"]
    assert [axes[a]["energy_sink_verdict"] for a in (1, 2, 3)] == ["unstable", "stable",
                                                                   "unstable"]
    # growth rate of the intermediate axis, closed form n sqrt((I3-I1)(I2-I3)/(I1 I2))
    n = 2.0 * math.pi
    assert axes[3]["growth_rate"] == pytest.approx(n * math.sqrt(10 * 10 / (10 * 30)), rel=1e-14)


def test_report_numbers_equal_the_stability_module(analysis_only):
    """Every analytic number in report.json is the stability module's own result."""
    m, n = [10.0, 30.0, 20.0], rpm(60)
    sec = analysis_only.sections
    for entry in sec["principal_axes"]["axes"]:
        assert entry["result"] == principal_spin(m, entry["axis"], n).to_dict()
    assert sec["dual_spin"]["result"] == dual_spin(m, 3, n, 2.0).to_dict()
    r = dual_spin(m, 3, n, 2.0)
    for probe in sec["dual_spin"]["probes"]:
        assert probe["point"] == r.at(probe["rotor_rate"]).to_dict()


def test_linearization_matches_the_closed_forms(analysis_only):
    """The numerical Jacobian of the full model (complex step) against slide 26's growth rate,
    and its verdict against every analytic one."""
    for entry in analysis_only.sections["principal_axes"]["axes"]:
        for model in ("rigid", "energy_sink"):
            assert entry["linearization"][model]["agrees"] is True
    lin3 = analysis_only.sections["principal_axes"]["axes"][2]["linearization"]["rigid"]
    assert lin3["growth_rate_relative_error"] < 1e-9
    for probe in analysis_only.sections["dual_spin"]["probes"]:
        for model in ("rigid", "energy_sink"):
            assert probe["linearization"][model]["agrees"] is True


def test_default_report_simulations_confirm_every_verdict(default_report):
    """Full nonlinear simulations: bounded / growing rigid runs and decaying / growing damped runs
    exactly where the analysis says, including the (-600, -300) rpm zone of slide 38."""
    sec = default_report.sections
    for entry in sec["principal_axes"]["axes"]:
        assert entry["simulation_rigid"]["confirms"] is True, entry["axis"]
        assert entry["simulation_energy_sink"]["confirms"] is True, entry["axis"]
        # the rigid runs are conservative: |H| and energy kept to the integrator's tolerance
        assert entry["simulation_rigid"]["drift"]["energy_balance"] < 1e-6
    probes = {p["label"]: p for p in sec["dual_spin"]["probes"]}
    zone = probes["rigid stable, energy sink unstable"]
    assert -600.0 < zone["rotor_rate_rpm"] < -300.0
    assert zone["simulation_rigid"]["outcome"] == "bounded"
    assert zone["simulation_energy_sink"]["outcome"] == "grows"
    for p in probes.values():
        assert p["simulation_rigid"]["confirms"] is True, p["label"]
        assert p["simulation_energy_sink"]["confirms"] is True, p["label"]
    assert set(default_report.figures) == {"operating_point", "principal_rigid",
                                           "principal_damped", "rotor_bands", "dual_spin_runs"}


def test_default_description_is_the_example_file():
    assert (EXAMPLES / "lecture_example.toml").read_text().endswith(DEFAULT)
    a, b = default(), load(EXAMPLES / "lecture_example.toml")
    assert a.moments.tolist() == b.moments.tolist() == [10.0, 30.0, 20.0]
    assert (a.spin_axis, a.spin_rate, a.rotor_inertia) == (3, rpm(60), 2.0)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(1.0, 100.0), min_size=3, max_size=3), st.sampled_from([1, 2, 3]),
       st.floats(0.1, 20.0) | st.floats(-20.0, -0.1), st.floats(0.02, 0.9))
def test_probe_speeds_are_what_they_claim(moments, axis, rate, frac):
    """For any body the probe speeds lie in the bands they are labelled with (both models)."""
    m = np.array(moments)
    assume(m.sum() - m.max() >= m.max())   # a real body (triangle inequality)
    r = dual_spin(m, axis, rate, frac * m[axis - 1])
    probes = dict(_probe_speeds(r))
    w = probes["stable (both models)"]
    assert r.is_stable(w, "rigid") and r.is_stable(w, "energy_sink")
    if "unstable (both models)" in probes:
        w = probes["unstable (both models)"]
        assert not r.is_stable(w, "rigid") and not r.is_stable(w, "energy_sink")
    if "rigid stable, energy sink unstable" in probes:
        w = probes["rigid stable, energy sink unstable"]
        assert r.is_stable(w, "rigid") and not r.is_stable(w, "energy_sink")


# ------------------------------------------------------------------ other examples
def test_gravity_gradient_section_equals_module_and_simulation_confirms():
    desc = load(EXAMPLES / "earth_observer.toml")
    rep = build(desc)
    g = rep.sections["gravity_gradient"]
    R = desc.orbit["radius"]
    assert R == pytest.approx(6.378137e6 + 700e3, rel=1e-15)       # exact: integers in metres
    assert g["as_described"]["result"] == gravity_gradient(desc.moments, orbit_radius=R).to_dict()
    ranked = gravity_gradient_orientations(desc.moments, orbit_radius=R)
    assert g["best"]["label"] == ranked.best.label
    assert [o["label"] for o in g["orientations"]] == [e.label for e in ranked]
    assert g["best"]["result"]["region"] == "Lagrange"
    for key in ("as_described", "best"):
        assert g[key]["linearization"]["agrees"] is True
        assert g[key]["simulation"]["confirms"] is True
    assert "k_plane" in rep.figures and "libration" in rep.figures
    # products of inertia: moments are the tensor's eigenvalues, C_BP a proper rotation
    assert not desc.principal_is_body
    assert sorted(desc.moments) == pytest.approx(np.linalg.eigvalsh(desc.inertia_B), rel=1e-12)
    C = desc.C_BP
    assert C.T @ C == pytest.approx(np.eye(3), abs=1e-12)
    assert np.linalg.det(C) == pytest.approx(1.0, abs=1e-12)
    assert C.T @ desc.inertia_B @ C == pytest.approx(np.diag(desc.moments), abs=1e-9)
    assert np.all(np.diag(C) > 0.9)   # principal axis k is the one closest to body axis k


def test_constant_torque_section_against_closed_form_and_simulation():
    desc = load(EXAMPLES / "spinner_burn.toml")
    rep = build(desc)
    c = rep.sections["constant_torque"]
    assert c["result"] == constant_torque([900, 900, 1300], rpm(50), [6.0, 0.0, 0.0]).to_dict()
    # slide 46: A_n = M1 / ((I - I3) n^2)
    assert c["result"]["nutation_amplitude"] == pytest.approx(6.0 / (-400.0 * rpm(50) ** 2),
                                                              rel=1e-14)
    sim = c["simulation"]
    assert sim["confirms"] is True and sim["t_final_s"] == 20.0
    # the small-angle solution differs from the full model by O(tilt^2)
    assert sim["max_error_rad"] < 10 * c["result"]["tilt_bound"] ** 2


def test_constant_torque_skipped_for_a_body_that_is_not_axisymmetric():
    desc = loads('[mass]\ninertia = [10, 30, 20]\n[spin]\naxis = 3\nrate = "60rpm"\n'
                 '[thruster]\ntorque = 1e-3\n')
    sec = build(desc, simulations=False).sections["constant_torque"]
    assert sec["status"] == "skipped" and "axisymmetric" in sec["reason"]


# ------------------------------------------------------------------ incomplete files
def test_incomplete_file_gives_a_report_with_skipped_sections(tmp_path):
    rep = build(load(EXAMPLES / "incomplete.toml"))
    sec = rep.sections
    assert sec["mass"]["status"] == "ok" and sec["principal_axes"]["status"] == "ok"
    assert sec["principal_axes"]["nominal_rate"] is True
    reasons = {s["section"]: s["reason"] for s in rep.data["skipped"]}
    assert "[spin]" in reasons["dual_spin"]
    assert "[orbit]" in reasons["gravity_gradient"]
    assert "[thruster]" in reasons["constant_torque"]
    assert sec["principal_axes"]["simulations"]["status"] == "skipped"
    html_path, _ = write(rep, tmp_path / "r.html")
    page = Path(html_path).read_text()
    assert page.count("Skipped:") >= 3 and "no [orbit] table" in page


def test_empty_file_skips_everything_but_still_renders(tmp_path):
    rep = build(loads(""))
    assert all(s["status"] == "skipped" for s in rep.sections.values())
    assert "[mass]" in rep.sections["mass"]["reason"]
    page = render(rep)
    assert page.count('class="reason"') == 6          # the design section too


# ------------------------------------------------------------------ malformed files
@pytest.mark.parametrize("text, path", [
    ("[mass]\ninertai = [1, 2, 2]", "mass.inertai: unknown key"),
    ("[mass]\ninertia = [1, 2, 2]\n[spin]\naxis = 3\nrate = true", "spin.rate:"),
    ("[mass]\ninertia = [1, 2, 2]\n[spin]\naxis = 4\nrate = 1", "spin.axis:"),
    ("[mass]\ninertia = [1, 2, 5]", "mass.inertia: principal moments"),
    ("[mass]\ninertia = [1, 2, 'x']", "mass.inertia[2]:"),
    ("[[mass.parts]]\ntype = 'box'\nmass = 1\na = 1\nb = 1\nc = 1\n"
     "[[mass.parts]]\ntype = 'sphere'\nmass = 2\nradius = -1", "mass.parts[1].radius:"),
    ("[[mass.parts]]\ntype = 'cube'\nmass = 1", "mass.parts[0].type: unknown part type"),
    ("[[mass.parts]]\ntype = 'box'\nmass = 1\na = 1\nb = 1", "mass.parts[0].c: missing"),
    ("[mass]\ninertia = [10, 30, 20]\n[spin]\naxis = 3\nrate = 1\n[rotor]\ninertia = 25",
     "rotor.inertia:"),
    ("[mass]\ninertia = [10, 30, 20]\n[damper]\ninertia = 11\nviscosity = 1", "damper.inertia:"),
    ("[orbit]\naltitude = '700km'\nradius = 7e6", "orbit: give exactly one"),
    ("[orbit]\naltitude = '700 miles'", "orbit.altitude: cannot read"),
    ("[orbit]\naltitude = -7e6", "orbit.altitude: the orbit radius"),
    ("[thruster]\ntorque = [1, 2]", "thruster.torque: expected 3 values"),
    ("[report]\nsimulations = 'yes'", "report.simulations: expected true or false"),
    ("nmae = 'x'", "nmae: unknown key"),
    ("name = 3", "name: expected a string"),
    ("[mass\ninertia = 1", "TOML syntax error"),
    ("[mass]\ninertia = [10, 10, 20]\n[spin]\naxis = 'minor'\nrate = 1", "spin.axis: 'minor' is "
                                                                          "ambiguous"),
])
def test_malformed_file_is_an_error_naming_the_key_path(text, path):
    with pytest.raises(SpacecraftFileError) as err:
        loads(text)
    assert path in str(err.value)
    assert isinstance(err.value, ValueError)


def test_spin_axis_by_role_and_lengths():
    d = loads('[mass]\ninertia = [10, 30, 20]\n[spin]\naxis = "intermediate"\nrate = 1')
    assert d.spin_axis == 3
    assert parse_length("7078.137 km", "x") == pytest.approx(7078137.0)
    d = loads("[orbit]\nmean_motion = 0.001")
    # the same expression but for n**2 against 1e-6 (an ulp apart, a third of it in the root)
    # and pow's rounding (libm, < 1 ulp) on each side: under 3 eps
    assert d.orbit["radius"] == pytest.approx((3.986004418e14 / 1e-6) ** (1 / 3), rel=1e-15)


def test_unreadable_file(tmp_path):
    with pytest.raises(SpacecraftFileError, match="cannot read"):
        load(tmp_path / "missing.toml")
    p = tmp_path / "bin.toml"
    p.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(SpacecraftFileError, match="UTF-8"):
        load(p)


# ------------------------------------------------------------------ HTML: escaping, self-contained
class _Tags(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.attrs, self.title, self._in_title = [], [], "", False

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.attrs += [a for a, _ in attrs]
        self._in_title = tag == "title"

    def handle_endtag(self, tag):
        self._in_title = False

    def handle_data(self, data):
        if self._in_title:
            self.title += data


ALLOWED_TAGS = {"html", "head", "meta", "title", "style", "body", "header", "h1", "h2", "h3", "p",
                "nav", "ul", "li", "a", "span", "section", "table", "thead", "tbody", "tr", "th",
                "td", "b", "br", "small", "code", "figure", "img", "figcaption", "footer"}


def test_script_payload_in_name_is_escaped(tmp_path):
    text = (f"name = '{PAYLOAD}'\nnotes = '<img src=x onerror=alert(1)>'\n"
            + DEFAULT.split("\n", 2)[2])
    rep = build(loads(text), simulations=False)
    page = render(rep)
    assert "<script" not in page.lower() and "onerror=" not in page.replace("onerror=alert", "")
    assert "&lt;script&gt;document.title=&quot;pwned&quot;&lt;/script&gt;" in page
    p = _Tags()
    p.feed(page)
    assert set(p.tags) <= ALLOWED_TAGS
    assert "onerror" not in p.attrs
    assert p.title == f"polhode stability report: {PAYLOAD}"
    assert rep.data["spacecraft"]["name"] == PAYLOAD   # the JSON keeps the text as given


@settings(max_examples=40, deadline=None)
@given(st.text(max_size=40), st.text(max_size=60))
def test_any_name_and_notes_render_as_text(analysis_only, name, notes):
    """Whatever the strings, the page has only the report's own tags and shows them verbatim."""
    rep = type(analysis_only)(data=json.loads(json.dumps(analysis_only.data)),
                              figures=analysis_only.figures)
    rep.data["spacecraft"].update(name=name, notes=notes)
    p = _Tags()
    p.feed(render(rep))
    assert set(p.tags) <= ALLOWED_TAGS
    assert p.title == f"polhode stability report: {name}"


def test_page_is_self_contained(default_report):
    page = render(default_report)
    assert "http://" not in page and "https://" not in page
    assert "<script" not in page and "<link" not in page
    assert page.count('<img src="data:image/png;base64,') == len(default_report.figures) == 5


# ------------------------------------------------------------------ output files
def test_write_html_and_json_atomically(tmp_path, analysis_only):
    out = tmp_path / "sub" / "report.html"
    html_path, json_path = write(analysis_only, out)
    assert json_path == str(tmp_path / "sub" / "report.json")
    data = json.loads(Path(json_path).read_text(),
                      parse_constant=lambda c: pytest.fail(f"non-finite number {c} in JSON"))
    assert data == analysis_only.data
    assert Path(html_path).read_text().startswith("<!DOCTYPE html>")
    write(analysis_only, out)  # overwriting works and leaves no temporary file
    assert sorted(os.listdir(tmp_path / "sub")) == ["report.html", "report.json"]
    with pytest.raises(ValueError, match="output: .* is a directory"):
        write(analysis_only, tmp_path)
    with pytest.raises(ValueError, match="overwritten by the JSON"):
        write(analysis_only, tmp_path / "r.json")


# ------------------------------------------------------------------ the command line
@pytest.fixture
def cli():
    """``polhode.cli.main``: the real parser, error handling and exit codes."""
    import polhode.cli

    def run(*argv):
        try:
            return polhode.cli.main(list(argv))
        except SystemExit as exc:
            return exc.code
    return run


def test_cli_report_default_and_file(cli, capsys, tmp_path):
    out = tmp_path / "r" / "lecture.html"
    assert cli("report", "--no-simulations", "-o", str(out)) == 0
    text = capsys.readouterr().out
    assert "lecture.html" in text and "lecture.json" in text
    assert "skipped gravity_gradient" in text and "skipped principal_axes (simulations)" in text
    data = json.loads((tmp_path / "r" / "lecture.json").read_text())
    assert data["schema"] == "polhode-report/1" and data["settings"]["simulations"] is False
    assert cli("report", str(EXAMPLES / "incomplete.toml"), "--no-simulations", "-q", "-o",
               str(tmp_path / "inc.html")) == 0
    assert capsys.readouterr().out == ""
    assert (tmp_path / "inc.json").exists()


def test_cli_report_malformed_file_exits_2_with_key_path(cli, capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[mass]\ninertia = [10, 30, 20]\n[spin]\naxis = 3\nrat = '60rpm'\n")
    assert cli("report", str(bad), "-o", str(tmp_path / "x.html")) == 2
    err = capsys.readouterr().err
    assert err.startswith("polhode: error: spin.rat: unknown key")
    assert not (tmp_path / "x.html").exists() and not (tmp_path / "x.json").exists()
    assert cli("report", str(tmp_path / "nope.toml")) == 2
    assert "cannot read spacecraft file" in capsys.readouterr().err


def test_locked_rotor_run_is_the_rigid_body():
    """A spin run without a rotor carries a locked one (h = 0): the same motion as polhode's
    rigid body, to the integrator's tolerance."""
    from polhode import Spacecraft, simulate
    from polhode.assessment import simulations as S

    m, n = np.array([10.0, 30.0, 20.0]), rpm(60)
    run = S.spin_run(m, 2, n, 5.0, perturbation=1e-2)
    assert run["locked_rotor"] is True
    rigid = simulate(Spacecraft(np.diag(m)), run["omega0_rad_s"], 5.0, rtol=S.RTOL, atol=S.ATOL,
                     sample_dt=5.0 / S.SAMPLES)
    assert np.max(np.abs(S.nutation_angle(rigid, 2) - run["angle"])) < 1e-5 * run["max"]


def test_report_links_an_interactive_view_per_simulation(tmp_path):
    import re

    from polhode import report as R
    rep = R.build()
    html_path, _ = R.write(rep, tmp_path / "r.html")
    page = (tmp_path / "r.html").read_text()
    hrefs = re.findall(r'href="(r_views/[^"]+\.html)"', page)
    assert len(hrefs) == len(rep.views) >= 6
    for h in hrefs:
        view = (tmp_path / h).read_text()
        assert "<canvas" in view and "application/json" in view
    data = json.loads((tmp_path / "r.json").read_text())
    in_json = re.findall(r'"view": "([^"]+)"', json.dumps(data))
    assert sorted(set(in_json)) == sorted(hrefs)   # the JSON names the pages written (a run
    # that confirms several verdicts is named by each)
    assert '"view_skipped"' not in json.dumps(data)


def test_report_json_says_when_a_view_was_not_written(tmp_path):
    from polhode import Spacecraft, simulate
    from polhode import report as R
    from polhode.report.assemble import Report
    sc = Spacecraft([10.0, 12.0, 15.0])                 # a tumble sampled too coarsely to show
    coarse = simulate(sc, [0.5, 3.0, 0.5], 20.0, method="exact", sample_dt=1.0)
    fine = simulate(sc, [0.5, 3.0, 0.5], 2.0, method="exact", sample_dt=0.01)
    rep = Report({"runs": [{"view": "a"}, {"view": "b"}]},
                 views={"a": ("coarse", coarse), "b": ("fine", fine)})
    links = R.write_views(rep, tmp_path / "r.html")
    assert set(links) == {"b"} and (tmp_path / links["b"][1]).is_file()
    a, b = R._with_view_links(rep.data, links)["runs"]
    assert "view" not in a and "too far apart" in a["view_skipped"]
    assert b == {"view": links["b"][1]}
