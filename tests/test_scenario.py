"""Scenario files: every example runs; bad files get the key path (and line)."""
import json
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import polhode
from polhode import scenario as S
from polhode.units import rpm

EXAMPLES = sorted((pathlib.Path(__file__).parent.parent / "examples").glob("*.toml"))


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_every_example_loads_and_runs(path):
    scen = S.load(path)
    scen.t_final = min(scen.t_final, 5.0)
    scen.options.pop("sample_dt", None)
    tr = scen.run()
    assert tr.t[-1] == pytest.approx(scen.t_final)
    assert np.all(np.isfinite(tr.omega))


def test_default_is_the_lecture_satellite():
    scen = S.default()
    assert np.allclose(scen.spacecraft.inertia, np.diag([10.0, 30.0, 20.0]))
    assert scen.omega0[2] == pytest.approx(rpm(60))
    (w,) = scen.spacecraft.wheels
    assert w.inertia == 2.0 and w.speed == pytest.approx(rpm(400))


def test_units_and_euler_initial_attitude():
    scen = S.loads("""
[spacecraft]
inertia = [1, 2, 2.5]
[initial]
omega = ["60rpm", "90deg/s", 0.5]
euler = { seq = "313", angles = ["90deg", 0, 0] }
[simulation]
t_final = 1
""")
    assert np.allclose(scen.omega0, [2 * np.pi, np.pi / 2, 0.5])
    assert np.allclose(scen.q0, [np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])


BASE = """
[spacecraft]
inertia = [10, 30, 20]
{extra}
[initial]
omega = [0, 0, 1]
[simulation]
t_final = 10
{sim}
"""


@pytest.mark.parametrize("extra, sim, match", [
    ("inertai = 3", "", r"spacecraft.inertai: unknown key"),
    ("", "methd = 'rk4'", r"simulation.methd: unknown key"),
    ("", "method = 'euler'", r"simulation.method: unknown value"),
    ("", "dt = 'fast'", r"simulation.dt: expected a number, got a string"),
    ("", "rtol = 5", r"simulation.rtol: must be in"),
    ("[[spacecraft.wheels]]\naxis = [0, 0, 1]\ninertia = 2\nspeed = '40 rpn'", "",
     r"spacecraft.wheels\[0\].speed: cannot read '40 rpn'"),
    ("[[spacecraft.wheels]]\naxis = [0, 0]\ninertia = 2", "",
     r"spacecraft.wheels\[0\].axis: expected 3 values"),
    ("[[spacecraft.wheels]]\ninertia = 2", "", r"spacecraft.wheels\[0\].axis: missing"),
    ("[[spacecraft.wheels]]\naxis = [0, 0, 0]\ninertia = 2", "",
     r"^spacecraft.wheels\[0\].axis: .*nonzero length"),           # one key path, not two
    ("[spacecraft.fuel_ball]\ninertia = 50\nviscosity = 1", "",
     r"^spacecraft.fuel_ball.inertia: .* must be smaller"),
])
def test_bad_scenarios_name_the_key(extra, sim, match):
    with pytest.raises(S.ScenarioError, match=match):
        S.loads(BASE.format(extra=extra, sim=sim))


def test_missing_sections_and_values():
    with pytest.raises(S.ScenarioError, match=r"spacecraft: missing"):
        S.loads("[initial]\nomega = [0, 0, 1]\n[simulation]\nt_final = 1\n")
    with pytest.raises(S.ScenarioError, match=r"spacecraft.inertia: missing"):
        S.loads("[spacecraft]\nname = 'x'\n[initial]\nomega = [0, 0, 1]\n[simulation]\nt_final = 1")
    with pytest.raises(S.ScenarioError, match=r"simulation.t_final: missing"):
        S.loads("[spacecraft]\ninertia = [1, 1, 1]\n[initial]\nomega = [0, 0, 1]\n")
    with pytest.raises(S.ScenarioError, match=r"^orbt: unknown key"):
        S.loads("orbt = 3\n" + BASE.format(extra="", sim=""))
    with pytest.raises(S.ScenarioError, match=r"orbit.radius: .*not above the planet"):
        S.loads("[orbit]\nradius = '1000 m'\n" + BASE.format(extra="", sim=""))
    with pytest.raises(S.ScenarioError, match=r"orbit.radius: 1000.0 has no unit"):
        S.loads("[orbit]\nradius = 1000.0\n" + BASE.format(extra="", sim=""))


def test_toml_syntax_error_gives_the_line():
    text = BASE.format(extra="", sim="dt = = 3")
    line = text.splitlines().index("dt = = 3") + 1
    with pytest.raises(S.ScenarioError, match=rf"TOML syntax error.*line {line}"):
        S.loads(text, "bad.toml")


def test_unreadable_files(tmp_path):
    with pytest.raises(S.ScenarioError, match="cannot read"):
        S.load(tmp_path / "nope.toml")
    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(S.ScenarioError, match="UTF-8"):
        S.load(tmp_path / "bin.toml")


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "polhode", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


def test_cli_simulate_default_writes_outputs(tmp_path):
    r = _cli("simulate", "-o", str(tmp_path / "out"), "--t-final", "5", "--netcdf")
    assert r.returncode == 0, r.stderr
    out = tmp_path / "out"
    for name in ("trajectory.csv", "trajectory.npz", "trajectory.nc", "summary.json",
                 "rates.png", "euler.png", "invariants.png"):
        assert (out / name).stat().st_size > 0, name
    summ = json.loads((out / "summary.json").read_text())
    assert summ["t_final_s"] == 5.0
    assert summ["relative_drift"]["angular_momentum_norm"] < 1e-9
    assert summ["steps"] > 0 and summ["wall_time_s"] > 0
    assert len(summ["final"]["omega_rad_s"]) == 3


def test_cli_errors_and_exit_status(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(BASE.format(extra="inertai = 3", sim=""))
    r = _cli("simulate", str(bad), "-o", str(tmp_path / "o"))
    assert r.returncode == 2
    assert "spacecraft.inertai: unknown key" in r.stderr
    assert "Traceback" not in r.stderr
    r = _cli("--version")
    assert r.returncode == 0 and polhode.__version__ in r.stdout
    r = _cli("--help")
    assert r.returncode == 0 and "simulate" in r.stdout
    r = _cli("info")
    assert r.returncode == 0 and "numba" in r.stdout
    assert "compiles for: " in r.stdout and "kernel cache: " in r.stdout


def test_scenarios_and_spacecraft_descriptions_read_the_same_tables_alike():
    """One reader per table (polhode.spacecraft_tables): the parts, the fuel ball and the orbit
    of a scenario give what the same tables give in a spacecraft description, and the same
    mistakes the same messages."""
    from polhode.assessment import description as D

    parts = ('[[{t}.parts]]\ntype = "box"\nmass = 12.0\na = 0.2\nb = 0.3\nc = 0.4\n'
             '[[{t}.parts]]\ntype = "point_mass"\nmass = 1.0\ncenter = [0.3, 0.1, 0.0]\n')
    orbit = '[orbit]\naltitude = "700km"\n'
    tail = "[initial]\nomega = [0, 0, 0.1]\n[simulation]\nt_final = 1\n"
    scen = S.loads("[spacecraft]\n" + parts.format(t="spacecraft") + orbit + tail)
    desc = D.loads("[mass]\n" + parts.format(t="mass") + orbit
                   + "[damper]\ninertia = 0.01\nviscosity = 0.1\n")
    np.testing.assert_array_equal(scen.spacecraft.inertia, desc.inertia_B)
    assert scen.spacecraft.orbit.radius == desc.orbit["radius"] == 7_078_137.0
    for bad, key in (("a = 0.2", "a = -0.2"), ('altitude = "700km"', 'altitude = "7 parsecs"')):
        with pytest.raises(S.ScenarioError) as e1:
            S.loads(("[spacecraft]\n" + parts.format(t="spacecraft") + orbit + tail)
                    .replace(bad, key))
        with pytest.raises(S.ScenarioError) as e2:
            D.loads(("[mass]\n" + parts.format(t="mass") + orbit).replace(bad, key))
        assert str(e1.value).replace("spacecraft.", "") == str(e2.value).replace("mass.", "")
    with pytest.raises(S.ScenarioError, match=r"^spacecraft.fuel_ball.viscosity: must be > 0"):
        S.loads("[spacecraft]\ninertia = [1, 2, 3]\n[spacecraft.fuel_ball]\ninertia = 0.1\n"
                "viscosity = 0\n" + tail)
    with pytest.raises(S.ScenarioError, match=r"^damper.viscosity: must be > 0"):
        D.loads("[damper]\ninertia = 0.1\nviscosity = 0\n")


def test_pendulum_dampers_from_a_file_are_the_api_object():
    scen = S.loads("""
[spacecraft]
inertia = [120.0, 90.0, 60.0]
[[spacecraft.pendulum_dampers]]
hinge = [1.0, 0.0, 0.0]
axis = [0.0, 1.0, 0.0]
arm = [1.0, 0.0, 0.0]
length = 0.3
mass = 4.0
damping = 2.0
theta0 = "2deg"
spacecraft_mass = 500.0
[[spacecraft.pendulum_dampers]]
hinge = [0.0, 1.0, 0.0]
axis = [1.0, 0.0, 0.0]
arm = [0.0, 1.0, 0.0]
length = 0.2
mass = 1.0
spacecraft_mass = 500.0
[initial]
omega = [0.05, 0.0, 1.5]
[simulation]
t_final = 1.0
""")
    first, second = scen.spacecraft.devices
    assert first == polhode.PendulumDamper((1, 0, 0), (0, 1, 0), (1, 0, 0), 0.3, 4.0,
                                           damping=2.0, theta0=np.radians(2.0),
                                           spacecraft_mass=500.0)
    assert second.reduced_mass == pytest.approx(500.0 / 501.0)
    assert scen.run().device_states.shape[1] == 4


@pytest.mark.parametrize("table,message", [
    ("hinge = [1, 0, 0]\naxis = [0, 1, 0]\narm = [0, 3, 0]\nlength = 0.3\nmass = 4",
     r"^spacecraft.pendulum_dampers\[0\].arm: must not be parallel to the hinge axis"),
    ("hinge = [1, 0, 0]\naxis = [0, 1, 0]\narm = [1, 0, 0]\nlength = -0.3\nmass = 4",
     r"^spacecraft.pendulum_dampers\[0\].length: "),
    ("hinge = [1, 0, 0]\naxis = [0, 1, 0]\narm = [1, 0, 0]\nmass = 4",
     r"^spacecraft.pendulum_dampers\[0\].length: missing required value"),
    ("hinge = [1, 0, 0]\naxis = [0, 1, 0]\narm = [1, 0, 0]\nlength = 0.3\nmass = 4\nspring = 1",
     r"^spacecraft.pendulum_dampers\[0\].spring: unknown key"),
])
def test_bad_pendulum_damper_tables_are_named(table, message):
    with pytest.raises(S.ScenarioError, match=message):
        S.loads("[spacecraft]\ninertia = [120, 90, 60]\n[[spacecraft.pendulum_dampers]]\n"
                f"{table}\n[initial]\nomega = [0, 0, 1]\n[simulation]\nt_final = 1\n")


def test_spring_mass_dampers_from_a_file():
    scen = S.loads("""
[spacecraft]
inertia = [120.0, 110.0, 60.0]
[[spacecraft.spring_mass_dampers]]
axis = [1.0, 0.0, 0.0]
position = [0.0, 0.0, 1.0]
mass = 5.0
stiffness = 15.0
damping = 1.0
spacecraft_mass = 495.0
[initial]
omega = [0.05, 0.0, 1.5]
[simulation]
t_final = 1.0
""")
    (smd,) = scen.spacecraft.devices
    assert smd == polhode.SpringMassDamper((1, 0, 0), (0, 0, 1), 5.0, 15.0, 1.0,
                                           spacecraft_mass=495.0)
    assert smd.reduced_mass == pytest.approx(5.0 * 495.0 / 500.0)
    with pytest.raises(S.ScenarioError,
                       match=r"^spacecraft.spring_mass_dampers\[0\].mass: must be > 0"):
        S.loads("[spacecraft]\ninertia = [120, 90, 60]\n[[spacecraft.spring_mass_dampers]]\n"
                "axis = [1, 0, 0]\nposition = [0, 0, 1]\nmass = 0\n"
                "[initial]\nomega = [0, 0, 1]\n[simulation]\nt_final = 1\n")


def test_hinged_panels_from_a_file():
    scen = S.loads("""
[spacecraft]
inertia = [120.0, 90.0, 60.0]
[[spacecraft.hinged_panels]]
hinge = [0.0, 0.5, 0.0]
axis = [1.0, 0.0, 0.0]
arm = [0.0, 1.0, 0.0]
length = 1.2
mass = 10.0
inertia = [0.8, 3.3, 4.1]
stiffness = 8.0
theta0 = "1deg"
[initial]
omega = [0.05, 0.0, 1.5]
[simulation]
t_final = 1.0
""")
    (panel,) = scen.spacecraft.devices
    assert panel == polhode.HingedPanel((0, 0.5, 0), (1, 0, 0), (0, 1, 0), 1.2, 10.0,
                                        [0.8, 3.3, 4.1], 8.0, theta0=np.radians(1.0))
    with pytest.raises(S.ScenarioError, match=r"^spacecraft.hinged_panels\[0\].inertia: "):
        S.loads("[spacecraft]\ninertia = [120, 90, 60]\n[[spacecraft.hinged_panels]]\n"
                "hinge = [0, 0.5, 0]\naxis = [1, 0, 0]\narm = [0, 1, 0]\nlength = 1\nmass = 1\n"
                "inertia = [1, 1, 3]\n[initial]\nomega = [0, 0, 1]\n[simulation]\nt_final = 1\n")
