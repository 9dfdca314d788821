"""The report on an elliptic orbit: the [orbit] table's elliptic keys (named errors), and the
gravity-gradient section's pitch libration on the actual orbit, which must be the analysis of
polhode.stability.pitch_libration and be confirmed by its full-model run."""
from __future__ import annotations

import math

import pytest

from polhode import KeplerOrbit, scenario
from polhode.assessment.description import SpacecraftFileError, loads
from polhode.report import render
from polhode.report.assemble import build
from polhode.stability import moments_from_k, pitch_chart, pitch_libration, roll_yaw_elliptic

UNSTABLE = """
name = "elliptic, unstable pitch libration"
[mass]
inertia = [8.0, 10.0, 6.0]
[orbit]
semi_major_axis = "10000km"
eccentricity = 0.3
"""


def test_report_gives_the_elliptic_pitch_verdict_and_confirms_it():
    rep = build(loads(UNSTABLE), simulations=True)
    g = rep.data["sections"]["gravity_gradient"]
    ell = g["elliptic"]
    assert ell["e"] == 0.3 and ell["K"] == pytest.approx(0.2)
    sol = pitch_libration(0.3, 0.2, slope=ell["slope"])
    assert ell["pitch_verdict"] == sol.verdict == ell["verdict"] == "unstable"
    ry = roll_yaw_elliptic(0.3, ell["k1"], ell["k3"])
    assert ell["roll_yaw_verdict"] == ry.roll_yaw_verdict
    assert ell["trace"] == pytest.approx(sol.trace, rel=1e-12)
    assert ell["simulation"]["outcome"] == "departed" and ell["simulation"]["confirms"] is True
    assert any("elliptic" in n for n in g["notes"])
    page = render(rep)
    assert "On the elliptic orbit" in page
    assert "pitch_chart" in rep.figures and "elliptic_k_plane" in rep.figures


def test_report_stable_on_an_elliptic_orbit():
    """k1 = 0.9, k3 = 0.5 at e = 0.1: stable in pitch and roll-yaw (roll_yaw_elliptic), and
    the full model's run from the periodic motion stays bounded."""
    m = [float(x) for x in moments_from_k(0.9, 0.5) * 100]
    text = (f"[mass]\ninertia = [{m[0]!r}, {m[1]!r}, {m[2]!r}]\n[orbit]\n"
            f"semi_major_axis = \"20000km\"\neccentricity = 0.1\n")
    ell = build(loads(text), simulations=True).data["sections"]["gravity_gradient"]["elliptic"]
    assert ell["verdict"] == "stable" == roll_yaw_elliptic(0.1, 0.9, 0.5).verdict
    assert ell["simulation"]["outcome"] == "bounded" and ell["simulation"]["confirms"] is True


@pytest.mark.slow
def test_report_says_when_the_family_does_not_reach_the_orbit():
    text = UNSTABLE.replace("[8.0, 10.0, 6.0]", "[9.0, 10.0, 4.0]").replace("0.3", "0.13")
    rep = build(loads(text), simulations=False)
    ell = rep.data["sections"]["gravity_gradient"]["elliptic"]
    # the family from theta = 0 ends before e = 0.13; the libration judged is another one about
    # the aligned attitude, and the report says so (issue #32, 4)
    assert ell["status"] == "ok" and "did not converge" in ell["note"]
    assert "libration about the aligned attitude" in ell["motion"]
    chart = pitch_chart([0.0, 0.05, 0.1, 0.13], [0.5])         # the family ends before 0.13
    assert not math.isfinite(chart.slope[-1, 0])


def test_orbit_table_elliptic_keys():
    desc = loads(UNSTABLE.replace('semi_major_axis = "10000km"\neccentricity = 0.3',
                                  'perigee_altitude = "500km"\napogee_altitude = "2500km"\n'
                                  'true_anomaly = "30deg"'))
    o = desc.orbit
    ref = KeplerOrbit.from_altitudes(500e3, 2500e3)
    assert o["radius"] == pytest.approx(ref.semi_major_axis)
    assert o["eccentricity"] == pytest.approx(ref.eccentricity)
    assert o["true_anomaly"] == pytest.approx(math.radians(30))
    bad = {
        'semi_major_axis = "7000km"\neccentricity = 0.3': "orbit.eccentricity: .*perigee",
        'semi_major_axis = "10000km"\neccentricity = 1.2': "orbit.eccentricity",
        'altitude = "700km"\neccentricity = 0.1': "orbit.altitude",
        'perigee_altitude = "500km"': "apogee_altitude",
        'perigee_altitude = "900km"\napogee_altitude = "500km"': "orbit.apogee_altitude",
    }
    _assert_refused(bad)


def _assert_refused(tables):
    """Each ``[orbit]`` body of ``tables`` (body -> message) in UNSTABLE's place is refused."""
    for table, message in tables.items():
        with pytest.raises(SpacecraftFileError, match=message):
            loads(UNSTABLE.replace('semi_major_axis = "10000km"\neccentricity = 0.3', table))


def test_orbit_table_j2_keys(tmp_path):
    from polhode.constants import J2_EARTH
    path = tmp_path / "sso.toml"
    path.write_text('[spacecraft]\ninertia = [300.0, 400.0, 200.0]\n[orbit]\naltitude = "700km"'
                    '\ninclination = "98.19deg"\nraan = "30deg"\nj2 = true\n[initial]\n'
                    'omega = [0.0, -0.001, 0.0]\n[simulation]\nt_final = 60.0\n')
    orbit = scenario.load(str(path)).spacecraft.orbit
    assert isinstance(orbit, KeplerOrbit) and orbit.eccentricity == 0.0
    assert orbit.j2 == J2_EARTH and orbit.inclination == pytest.approx(math.radians(98.19))
    assert orbit.raan == pytest.approx(math.radians(30.0))
    _assert_refused({'altitude = "700km"\ninclination = "200deg"': "orbit.inclination",
                     'altitude = "700km"\nj2 = -1.0': "orbit.j2"})


def test_scenario_file_builds_a_kepler_orbit(tmp_path):
    path = tmp_path / "ell.toml"
    path.write_text('[spacecraft]\ninertia = [9.0, 10.0, 4.0]\n[orbit]\nperigee_altitude = '
                    '"500km"\napogee_altitude = "2000km"\n[initial]\nomega = [0.0, -0.001, 0.0]\n'
                    '[simulation]\nt_final = 600.0\n')
    sc = scenario.load(str(path)).spacecraft
    assert isinstance(sc.orbit, KeplerOrbit) and sc.orbit.eccentricity > 0.09


MOMENTUM_BIAS = """
name = "momentum-bias Earth pointer"
[mass]
inertia = [400.0, 300.0, 200.0]
[spin]
axis = 2
rate = "0.0572958deg/s"
[rotor]
inertia = 0.01
speed = "-5000rpm"
[orbit]
mean_motion = 0.001
"""


def test_report_with_a_pitch_wheel():
    """The rotor on axis 2 is a momentum wheel: the section's verdicts are momentum_bias's, and
    without the wheel the same body is unstable (I1 > I2)."""
    from polhode.stability import gravity_gradient, minimum_bias, momentum_bias
    from polhode.units import rpm
    rep = build(loads(MOMENTUM_BIAS), simulations=False)
    g = rep.data["sections"]["gravity_gradient"]
    mb = g["momentum_bias"]
    h = 0.01 * rpm(-5000)
    assert mb["h"] == pytest.approx(h)
    ref = momentum_bias([400.0, 300.0, 200.0], h, mean_motion=1e-3)
    assert mb["as_described"]["result"]["verdict"] == ref.verdict == "marginally stable"
    assert gravity_gradient([400.0, 300.0, 200.0], mean_motion=1e-3).verdict == "unstable"
    assert mb["minimum_bias"]["along_orbit_normal"] == pytest.approx(
        minimum_bias([400.0, 300.0, 200.0], mean_motion=1e-3).along_orbit_normal)
    assert "With the rotor as a momentum wheel" in render(rep)
    # on axis 1 the wheel lies in the orbit plane as described: said, not analysed
    other = build(loads(MOMENTUM_BIAS.replace("axis = 2", "axis = 1")), simulations=False)
    part = other.data["sections"]["gravity_gradient"]["momentum_bias"]["as_described"]
    assert part["result"] is None and "orbit plane" in part["note"]
    assert part["verdict"] in ("unstable", "marginally stable", "no equilibrium near this "
                                                                 "alignment")
