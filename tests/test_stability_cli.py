"""``polhode stability ...``: outputs against polhode.stability and the lecture, exit codes."""
from __future__ import annotations

import json
import math

import pytest

import polhode.cli
from polhode.stability import (
    constant_torque,
    dual_spin,
    gravity_gradient,
    gravity_gradient_orientations,
    principal_spin,
)
from polhode.units import rpm


@pytest.fixture
def cli():
    """``polhode.cli.main``: the real parser, error handling and exit codes."""
    def run(*argv):
        try:
            return polhode.cli.main(list(argv))
        except SystemExit as exc:          # argparse errors
            return exc.code
    return run


def _json(cli, capsys, *argv):
    assert cli(*argv, "--json") == 0
    return json.loads(capsys.readouterr().out)


def test_spin_json_is_the_module_result(cli, capsys):
    out = _json(cli, capsys, "stability", "spin", "--inertia", "10,30,20", "--axis", "3",
                "--rate", "60rpm")
    assert out["schema"] == "polhode-stability/1" and out["command"] == "spin"
    assert out["input"] == {"inertia": [10.0, 30.0, 20.0], "axes": [3], "rate": rpm(60)}
    assert out["results"] == [principal_spin([10, 30, 20], 3, rpm(60)).to_dict()]
    # slide 26 closed form: growth rate n sqrt((I3 - I1)(I2 - I3) / (I1 I2))
    assert out["results"][0]["growth_rate"] == pytest.approx(
        2 * math.pi * math.sqrt(10 * 10 / (10 * 30)), rel=1e-14)


def test_spin_all_axes_and_human_output(cli, capsys):
    assert cli("stability", "spin", "--inertia", "10,30,20", "--rate", "2") == 0
    text = capsys.readouterr().out
    assert text.count("PrincipalSpin:") == 3
    assert "axis 3 (intermediate)" in text and "unstable, growth rate" in text
    assert "rad/s" in text and "rpm" in text
    out = _json(cli, capsys, "stability", "spin", "--inertia", "10 30 20", "--rate", "2")
    assert [r["axis"] for r in out["results"]] == [1, 2, 3]
    assert [r["energy_sink_verdict"] for r in out["results"]] == ["unstable", "stable",
                                                                  "unstable"]


def test_dual_spin_lecture_examples(cli, capsys):
    """Examples I and II (slides 37-38): -300 / 300 rpm rigid, -600 / 300 rpm with dissipation."""
    out = _json(cli, capsys, "stability", "dual-spin", "--inertia", "10,30,20", "--axis", "3",
                "--rate", "60rpm", "--rotor-inertia", "2", "--rotor-speed=-450rpm")
    assert out["result"] == dual_spin([10, 30, 20], 3, rpm(60), 2.0).to_dict()
    (a, b), (c, d) = out["result"]["rigid_ranges_rpm"]
    assert (a, d) == (None, None)
    assert b == pytest.approx(-300.0, abs=1e-9) and c == pytest.approx(300.0, abs=1e-9)
    (a, b), (c, d) = out["result"]["energy_sink_ranges_rpm"]
    assert b == pytest.approx(-600.0, abs=1e-9) and c == pytest.approx(300.0, abs=1e-9)
    assert out["at"]["rigid_verdict"] == "marginally stable"
    assert out["at"]["energy_sink_verdict"] == "unstable"
    assert cli("stability", "dual-spin", "--inertia", "10,30,20", "--axis", "3", "--rate",
               "60rpm", "--rotor-inertia", "2") == 0
    text = capsys.readouterr().out
    assert "(-inf, -300) U (300, +inf) rpm" in text and "(-inf, -600) U (300, +inf) rpm" in text


def test_gravity_gradient_altitude_radius_mean_motion_agree(cli, capsys):
    r = 6.378137e6 + 700e3
    expected = gravity_gradient([300, 400, 200], orbit_radius=r).to_dict()
    by_alt = _json(cli, capsys, "stability", "gravity-gradient", "--inertia", "300,400,200",
                   "--altitude", "700km")
    assert by_alt["result"] == expected
    by_radius = _json(cli, capsys, "stability", "gravity-gradient", "--inertia", "300,400,200",
                      "--radius", f"{r / 1e3}km")
    assert by_radius["result"]["mean_motion"] == pytest.approx(expected["mean_motion"], rel=1e-14)
    n = math.sqrt(3.986004418e14 / r**3)
    by_n = _json(cli, capsys, "stability", "gravity-gradient", "--inertia", "300,400,200",
                 "--mean-motion", repr(n), "--orientations")
    assert by_n["result"]["orbit_radius"] == pytest.approx(r, rel=1e-12)
    assert by_n["result"]["region"] == "Lagrange"    # I2 > I1 > I3 (slide 58)
    ranked = gravity_gradient_orientations([300, 400, 200], mean_motion=n)
    assert by_n["best_orientation"]["label"] == ranked.best.label
    assert len(by_n["orientations"]) == 24
    assert cli("stability", "gravity-gradient", "--inertia", "300,400,200", "--altitude",
               "700km") == 0
    assert "best orientation (slide 59)" in capsys.readouterr().out


def test_gravity_gradient_with_a_wheel_and_an_elliptic_orbit(cli, capsys):
    from polhode.stability import minimum_bias, momentum_bias, roll_yaw_elliptic
    out = _json(cli, capsys, "stability", "gravity-gradient", "--inertia", "400,300,200",
                "--mean-motion", "0.001", "--wheel-momentum", "-5")
    assert out["momentum_bias"] == momentum_bias([400, 300, 200], -5.0,
                                                 mean_motion=1e-3).to_dict()
    assert out["minimum_bias"]["along_orbit_normal"] == pytest.approx(
        minimum_bias([400, 300, 200], mean_motion=1e-3).along_orbit_normal)
    out = _json(cli, capsys, "stability", "gravity-gradient", "--inertia", "100,110,20",
                "--perigee-altitude", "700km", "--eccentricity", "0.1")
    ref = roll_yaw_elliptic(0.1, 0.9, 0.5)
    assert out["elliptic"]["verdict"] == ref.verdict == "stable"
    assert out["elliptic"]["pitch"]["slope"] == pytest.approx(ref.pitch.slope, rel=1e-12)


def test_constant_torque(cli, capsys):
    out = _json(cli, capsys, "stability", "constant-torque", "--inertia", "10,10,15", "--rate",
                "5", "--torque", "1e-3")
    assert out["result"] == constant_torque([10, 10, 15], 5.0, 1e-3).to_dict()
    # slide 46: A_n = M1 / ((I - I3) n^2)
    assert out["result"]["nutation_amplitude"] == pytest.approx(1e-3 / (-5 * 25), rel=1e-14)
    vec = _json(cli, capsys, "stability", "constant-torque", "--inertia", "10,10,15", "--rate",
                "5", "--torque", "0,1e-3,0")
    assert vec["result"]["torque_phase"] == pytest.approx(math.pi / 2, rel=1e-15)


def test_json_is_strict(cli, capsys):
    """Unbounded interval ends are null, never Infinity."""
    assert cli("stability", "dual-spin", "--inertia", "10,30,20", "--axis", "3", "--rate", "1",
               "--rotor-inertia", "2", "--json") == 0
    text = capsys.readouterr().out
    json.loads(text, parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
    assert "Infinity" not in text and "NaN" not in text


@pytest.mark.parametrize("argv, option", [
    (["spin", "--inertia", "10,30,20", "--axis", "4", "--rate", "1"], "--axis"),
    (["spin", "--inertia", "10,30,20", "--axis", "x", "--rate", "1"], "--axis"),
    (["spin", "--inertia", "10,30", "--rate", "1"], "--inertia"),
    (["spin", "--inertia", "10,3O,20", "--rate", "1"], "--inertia"),
    (["spin", "--inertia", "10,30,20", "--rate", "60rpn"], "--rate"),
    (["spin", "--inertia", "10,30,20"], "--rate"),
    (["spin", "--inertia", "10,30,50", "--rate", "1"], "--inertia"),
    (["dual-spin", "--inertia", "10,30,20", "--axis", "3", "--rate", "1", "--rotor-inertia",
      "25"], "--rotor-inertia"),
    (["dual-spin", "--inertia", "10,30,20", "--axis", "3", "--rate", "1", "--rotor-inertia",
      "-2"], "--rotor-inertia"),
    (["gravity-gradient", "--inertia", "3,4,2"], "--altitude"),
    (["gravity-gradient", "--inertia", "3,4,2", "--altitude", "700 miles"], "--altitude"),
    (["gravity-gradient", "--inertia", "3,4,2", "--altitude", "1km", "--radius", "7e6"],
     "--radius"),
    (["constant-torque", "--inertia", "10,12,15", "--rate", "5", "--torque", "1"], "--inertia"),
    (["constant-torque", "--inertia", "10,10,15", "--rate", "0", "--torque", "1"], "--rate"),
    (["constant-torque", "--inertia", "10,10,15", "--rate", "5", "--torque", "1,2"],
     "--torque"),
    (["constant-torque", "--inertia", "10,10,15", "--rate", "5", "--torque", "0,0,1"],
     "--torque"),
    (["gravity-gradient", "--inertia", "3,4,2", "--altitude", "700km", "--eccentricity", "1.5"],
     "--eccentricity"),
    (["gravity-gradient", "--inertia", "3,4,2", "--altitude", "700km", "--wheel-momentum",
      "nan"], "--wheel-momentum"),
])
def test_bad_input_exits_2_naming_the_option(cli, capsys, argv, option):
    assert cli("stability", *argv) == 2
    err = capsys.readouterr().err
    assert option in err
    assert "Traceback" not in err


def test_missing_problem_is_a_usage_error(cli, capsys):
    assert cli("stability") == 2
    assert "PROBLEM" in capsys.readouterr().err
