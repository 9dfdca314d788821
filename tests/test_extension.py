"""A device from outside polhode, as its user would write and install it: a package of its own,
built in a temporary directory, installed with pip, found by polhode through its entry point
(group ``polhode.devices``) when a scenario file names its table, and run by RK4, DOP853 and
the batch with ``vary`` over its parameters.

The device is a torsional spring-damper: a disc of axial inertia J on the body axis e, held to
the body by a torsional spring k (N m/rad) and a dashpot c (N m s/rad); its states are the
disc's angle and rate relative to the body. The hub's inertia includes the disc locked (as a
wheel's does), so the device's share of H is the relative part, ``h = J nu e``.

Independent truth: the total angular momentum in N (conserved, torque-free) and the energy
balance ``T(t) - T(0) = -E_diss`` (closed by the physics, not by construction); for a spin
about e, the closed form of the two-disc torsional oscillator (Den Hartog, *Mechanical
Vibrations*, 4th ed., 1956, sec. 2.4 and 2.7): ``J_r theta'' + c theta' + k theta = 0`` with the
reduced inertia ``J_r = J (I_e - J) / I_e`` (kg m^2; ``I_e`` the vehicle's moment about e, disc
included), so ``omega_n = sqrt(k / J_r)`` (rad/s) and ``zeta = c / (2 sqrt(k J_r))``.
"""
from __future__ import annotations

import importlib
import json
import math
import os
import subprocess
import sys
import textwrap
from dataclasses import replace

import numpy as np
import pytest
from numerics import check_dissipative_run

import polhode
import polhode.scenario as S  # imported before the device: the order must not matter
from polhode import batch
from polhode import spacecraft_tables as T
from polhode._kernel_cache import function_key
from polhode.models import interface

DEVICE = '''\
"""A torsional spring-damper (tests/test_extension.py has the equations)."""
from dataclasses import dataclass, replace

import numpy as np

from polhode.models.interface import Model, block
from polhode.validate import check_fields

AXIS, INERTIA, STIFFNESS, DAMPING, SIZE = block(axis=3, inertia=1, stiffness=1, damping=1)


@dataclass(frozen=True)
class TorsionDamper(Model):
    """Disc of axial inertia J (kg m^2) on the body axis e, spring k (N m/rad), dashpot c
    (N m s/rad); states: its angle (rad) and rate (rad/s) relative to the body."""

    axis: tuple
    inertia: float
    stiffness: float
    damping: float = 0.0
    angle0: float = 0.0
    rate0: float = 0.0

    states = ("angle", "rate")
    parameter_size = SIZE
    file_table = "torsion_dampers"
    file_fields = {"axis": "vector", "inertia": "number", "stiffness": "number",
                   "damping": "number", "angle0": "angle", "rate0": "rate"}

    def __post_init__(self):
        check_fields(self, "torsion_damper", axis="axis", inertia="positive",
                     stiffness="nonnegative", damping="nonnegative", angle0="finite",
                     rate0="finite")

    def parameter_values(self):
        return np.array([*self.axis, self.inertia, self.stiffness, self.damping])

    def initial_state(self):
        return np.array([self.angle0, self.rate0])

    def rotated(self, R):
        return replace(self, axis=tuple(np.asarray(R, dtype=float) @ self.axis))

    @staticmethod
    def forces(t, x, p, w, out):
        e1, e2, e3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
        J, k, c = p[INERTIA], p[STIFFNESS], p[DAMPING]
        th, nu = x[0], x[1]
        ew = e1 * w[0] + e2 * w[1] + e3 * w[2]
        out[0], out[1], out[2] = J * nu * e1, J * nu * e2, J * nu * e3          # h = J nu e
        out[3] = J * nu * ew + 0.5 * J * nu * nu + 0.5 * k * th * th            # E
        out[4], out[5], out[6] = J * e1 * e1, J * e2 * e2, J * e3 * e3          # A_d = J e e^T
        out[7], out[8], out[9] = J * e1 * e2, J * e1 * e3, J * e2 * e3
        tau = k * th + c * nu               # b = -J nu w x e + (k theta + c nu) e
        out[10] = -J * nu * (w[1] * e3 - w[2] * e2) + tau * e1
        out[11] = -J * nu * (w[2] * e1 - w[0] * e3) + tau * e2
        out[12] = -J * nu * (w[0] * e2 - w[1] * e1) + tau * e3

    @staticmethod
    def rates(t, x, p, w, wd, dx, power):
        e1, e2, e3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
        J, k, c = p[INERTIA], p[STIFFNESS], p[DAMPING]
        dx[0] = x[1]
        dx[1] = (-k * x[0] - c * x[1]) / J - (e1 * wd[0] + e2 * wd[1] + e3 * wd[2])
        power[0] = 0.0
        power[1] = 0.0
        power[2] = c * x[1] * x[1]


def not_a_device():
    """What a wrong entry point gives."""
'''

PYPROJECT = '''\
[build-system]
requires = []
build-backend = "backend"
backend-path = ["."]

[project]
name = "torsion-damper"
version = "0.1"

[project.entry-points."polhode.devices"]
torsion_dampers = "torsion_damper:TorsionDamper"
broken_dampers = "torsion_damper.missing:Damper"
wrong_dampers = "torsion_damper:not_a_device"
'''

# A PEP 517 backend of a few lines (in the package, ``backend-path``): the test needs neither
# setuptools nor wheel in the environment. It writes the wheel and its entry points from the
# [project] table of pyproject.toml.
BACKEND = '''\
import base64, hashlib, tomllib, zipfile
from pathlib import Path


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    project = tomllib.loads(Path("pyproject.toml").read_text())["project"]
    name, version = project["name"].replace("-", "_"), project["version"]
    info = f"{name}-{version}.dist-info"
    groups = project.get("entry-points", {})
    files = {f"torsion_damper/{f.name}": f.read_bytes()
             for f in Path("torsion_damper").glob("*.py")}
    files[f"{info}/METADATA"] = (f"Metadata-Version: 2.1\\nName: {project['name']}\\n"
                                 f"Version: {version}\\n").encode()
    files[f"{info}/WHEEL"] = (b"Wheel-Version: 1.0\\nGenerator: test\\nRoot-Is-Purelib: true\\n"
                              b"Tag: py3-none-any\\n")
    files[f"{info}/entry_points.txt"] = "".join(
        f"[{g}]\\n" + "".join(f"{k} = {v}\\n" for k, v in eps.items())
        for g, eps in groups.items()).encode()
    record = []
    for path, data in files.items():
        digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
        record.append(f"{path},sha256={digest},{len(data)}")
    record.append(f"{info}/RECORD,,")
    files[f"{info}/RECORD"] = ("\\n".join(record) + "\\n").encode()
    wheel = f"{name}-{version}-py3-none-any.whl"
    with zipfile.ZipFile(Path(wheel_directory) / wheel, "w") as z:
        for path, data in files.items():
            z.writestr(path, data)
    return wheel
'''

HUB = [40.0, 50.0, 60.0]        # kg m^2, the disc locked in
J, K, C = 2.0, 50.0, 0.8        # kg m^2, N m/rad, N m s/rad
W0 = [0.3, 0.1, 1.0]            # rad/s

SCENARIO = '''\
name = "torsion damper"

[spacecraft]
inertia = [40.0, 50.0, 60.0]

[[spacecraft.torsion_dampers]]
axis = [0.0, 0.0, 1.0]
inertia = 2.0
stiffness = 50.0
damping = {damping}
angle0 = "{angle0}"

[initial]
omega = {omega}

[simulation]
t_final = {t_final}
method = "rk4"
dt = 2e-3
sample_dt = 0.5
'''


def scenario(tmp_path, damping=C, angle0="5deg", omega=W0, t_final=30.0, name="s.toml"):
    path = tmp_path / name
    path.write_text(SCENARIO.format(damping=damping, angle0=angle0, omega=list(omega),
                                    t_final=t_final))
    return path


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """The package built and installed by pip into a directory of its own, put on ``sys.path``
    (as a user's environment would have it); removed afterwards, with what polhode recorded of
    it. Yields that directory."""
    pytest.importorskip("pip")
    root = tmp_path_factory.mktemp("extension")
    pkg = root / "torsion-damper"
    (pkg / "torsion_damper").mkdir(parents=True)
    (pkg / "torsion_damper" / "__init__.py").write_text(DEVICE)
    (pkg / "pyproject.toml").write_text(PYPROJECT)
    (pkg / "backend.py").write_text(BACKEND)
    site = root / "site"
    run = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps",
                          "--no-build-isolation", "--no-index", "--quiet",
                          "--disable-pip-version-check", "--target", str(site), str(pkg)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, f"pip install failed:\n{run.stdout}\n{run.stderr}"
    assert (site / "torsion_damper" / "__init__.py").is_file()
    sys.path.insert(0, str(site))
    importlib.invalidate_caches()
    try:
        yield site
    finally:
        sys.path.remove(str(site))
        cls = interface._FILE_DEVICES.pop("torsion_dampers", None)
        interface._COMPILED.pop(cls, None)
        for name in [m for m in sys.modules if m.split(".")[0] == "torsion_damper"]:
            del sys.modules[name]
        importlib.invalidate_caches()


@pytest.fixture(scope="module")
def device_class(installed):
    """The device class, as the scenario file loads it (through its entry point)."""
    return T.device_class("torsion_dampers", "spacecraft.torsion_dampers")


def test_a_scenario_file_names_a_device_of_an_installed_package(installed, tmp_path):
    """polhode.scenario was imported before the package (and the package is not imported until
    a file names its table): the table is found through the entry point, when the file is
    read."""
    if "torsion_damper" in sys.modules:        # another test ran first: as before its import
        del sys.modules["torsion_damper"]
        interface._FILE_DEVICES.pop("torsion_dampers")
    assert "torsion_dampers" not in T.file_devices()
    assert "torsion_dampers" in T.device_tables()            # advertised, not imported
    assert "torsion_damper" not in sys.modules
    scen = S.load(scenario(tmp_path))
    (dev,) = scen.spacecraft.devices
    assert type(dev).__module__ == "torsion_damper" and "torsion_dampers" in T.file_devices()
    assert dev.axis == (0.0, 0.0, 1.0) and dev.angle0 == pytest.approx(math.radians(5.0))
    traj = scen.run()
    assert traj.info["method"] == "rk4" and traj.device_states.shape == (61, 2)
    assert "device1_angle" in traj.columns()


def test_file_errors_name_the_key_path(device_class, tmp_path):
    bad = scenario(tmp_path, damping=-1.0)
    with pytest.raises(S.ScenarioError,
                       match=r"^spacecraft\.torsion_dampers\[0\]\.damping: must be >= 0"):
        S.load(bad)
    text = scenario(tmp_path).read_text().replace("torsion_dampers", "torsion_damperz")
    with pytest.raises(S.ScenarioError, match=r"^spacecraft\.torsion_damperz: unknown key; "
                       r"expected one of \[.*'torsion_dampers'.*\]"):
        S.loads(text)
    text = scenario(tmp_path).read_text().replace("stiffness", "stifness")
    with pytest.raises(S.ScenarioError,
                       match=r"^spacecraft\.torsion_dampers\[0\]\.stifness: unknown key"):
        S.loads(text)


@pytest.mark.parametrize("table, match", [
    ("broken_dampers", r"^spacecraft\.broken_dampers: the entry point 'torsion_damper\.missing:"
                       r"Damper' \(torsion-damper\) of group 'polhode\.devices' cannot be "
                       r"loaded: ModuleNotFoundError"),
    ("wrong_dampers", r"^spacecraft\.wrong_dampers: the entry point .* gives <function "
                      r"not_a_device.*, not a subclass of polhode\.models\.interface\.Model "
                      r"with file_table = 'wrong_dampers'"),
])
def test_a_bad_entry_point_is_named(device_class, tmp_path, table, match):
    text = scenario(tmp_path).read_text().replace("torsion_dampers", table)
    with pytest.raises(S.ScenarioError, match=match):
        S.loads(text)


def test_momentum_is_conserved_and_the_energy_balance_closes(device_class, tmp_path):
    """DOP853 at tight tolerance, from the file: damped, H_N conserved and T(t) - T(0) =
    -E_diss to 1e-10 of the energy; undamped, H_N and T conserved to 1e-10."""
    scen = S.load(scenario(tmp_path, t_final=60.0))
    scen.options.update(method="dop853", rtol=1e-12, atol=1e-14)
    scen.options.pop("dt")
    traj = scen.run()
    check_dissipative_run(traj, 1e-4)
    free = S.load(scenario(tmp_path, damping=0.0, t_final=60.0, name="free.toml"))
    free.options.update(method="dop853", rtol=1e-12, atol=1e-14)
    free.options.pop("dt")
    traj = free.run()
    H = traj.angular_momentum("inertial")
    assert np.max(np.linalg.norm(H - H[0], axis=1)) < 1e-10 * np.linalg.norm(H[0])
    E = traj.energy()
    assert np.max(np.abs(E - E[0])) < 1e-10 * E[0]
    assert traj.dissipated()[-1] == 0.0
    assert np.ptp(traj.device_states[:, 1]) > 0.1         # the disc does move


@pytest.mark.parametrize("method, options, tol", [
    # RK4's phase error on an oscillator, omega_n t (omega_n dt)^4 / 120 = 4.6e-9 here
    ("rk4", dict(dt=2e-3), 5e-9),
    ("dop853", dict(rtol=1e-12, atol=1e-14), 1e-10)])
def test_a_spin_about_the_disc_axis_is_the_two_disc_oscillator(device_class, method, options,
                                                               tol):
    """Body and disc turning about e alone: theta(t) of the damped oscillator with the reduced
    inertia J_r = J (I_e - J) / I_e (module docstring), to ``tol`` of theta0, and H = I_e w +
    J nu conserved to round-off (a Runge-Kutta method keeps linear invariants)."""
    theta0, spin = math.radians(5.0), 1.0
    dev = device_class(axis=(0.0, 0.0, 1.0), inertia=J, stiffness=K, damping=C, angle0=theta0)
    sc = polhode.Spacecraft(HUB, devices=[dev])
    traj = polhode.simulate(sc, [0.0, 0.0, spin], 10.0, method=method, sample_dt=0.1,
                            **options)
    Ie = HUB[2]
    Jr = J * (Ie - J) / Ie
    wn, zeta = math.sqrt(K / Jr), C / (2.0 * math.sqrt(K * Jr))
    wd = wn * math.sqrt(1.0 - zeta * zeta)
    t = traj.t
    exact = theta0 * np.exp(-zeta * wn * t) * (np.cos(wd * t)
                                               + zeta / math.sqrt(1.0 - zeta ** 2)
                                               * np.sin(wd * t))
    assert np.max(np.abs(traj.device_states[:, 0] - exact)) < tol * theta0
    assert np.max(np.abs(traj.omega[:, :2])) == 0.0                # stays about e
    Hz = Ie * traj.omega[:, 2] + J * traj.device_states[:, 1]
    assert np.max(np.abs(Hz - Ie * spin)) < 1e-13 * Ie * spin


@pytest.mark.parametrize("method, options", [("rk4", dict(dt=2e-3)),
                                             ("dop853", dict(rtol=1e-11, atol=1e-13))])
def test_the_batch_varies_its_parameters_bit_for_bit(device_class, tmp_path, method, options):
    """``vary={"devices[0].damping": ..., "devices[0].angle0": ...}``: each run equals the
    single run of a device with those values, to the last bit (same right-hand side and
    integrator arithmetic)."""
    sc = S.load(scenario(tmp_path)).spacecraft
    dampings, angles = [0.0, 0.8, 3.0], [0.02, 0.08, 0.05]
    res = batch.simulate(sc, W0, 6.0, method=method, sample_dt=1.0, reduce=("final",),
                         vary={"devices[0].damping": dampings, "devices[0].angle0": angles},
                         **options)
    lay = sc.layout
    for i, (c, a) in enumerate(zip(dampings, angles, strict=True)):
        dev = replace(sc.devices[0], damping=c, angle0=a)
        one = polhode.simulate(polhode.Spacecraft(HUB, devices=[dev]), W0, 6.0, method=method,
                               sample_dt=1.0, **options)
        y = res.samples[i]
        assert np.array_equal(y[:, lay.omega], one.omega)
        assert np.array_equal(y[:, lay.device_states], one.device_states)
        q = y[:, lay.q] / np.linalg.norm(y[:, lay.q], axis=1, keepdims=True)   # as Trajectory
        assert np.array_equal(q, one.q)
    # the damping does act: more damping, less of the disc's swing left
    swing = np.abs(res.samples[:, -1, lay.device_states.start])
    assert swing[2] < swing[0]


def test_the_batch_checks_each_run_with_the_devices_own_rules(device_class, tmp_path):
    sc = S.load(scenario(tmp_path)).spacecraft
    with pytest.raises(ValueError, match=r"vary\['devices\[0\]\.damping'\]: run 1: "
                                         r"torsion_damper\.damping: must be >= 0"):
        batch.simulate(sc, W0, 1.0, dt=1e-2, vary={"devices[0].damping": [0.1, -0.1]})
    # J beyond the hub's moment about e: the spacecraft's rule (A - A_d positive definite)
    with pytest.raises(ValueError, match=r"vary: run 0 is not physical: devices: .*not "
                                         r"positive definite"):
        batch.simulate(sc, W0, 1.0, dt=1e-2, vary={"devices[0].inertia": [61.0, 1.0]})
    # the same rule for a varied hub inertia: its moment about e below the disc's J
    with pytest.raises(ValueError, match=r"vary: run 1 is not physical: devices: .*not "
                                         r"positive definite"):
        batch.simulate(sc, W0, 1.0, dt=1e-2, vary={"inertia": [HUB, [30.0, 30.0, 1.9]]})
    with pytest.raises(ValueError, match=r"vary\['devices\[0\]\.dampin'\]: TorsionDamper has "
                                         r"no field 'dampin'"):
        batch.simulate(sc, W0, 1.0, dt=1e-2, vary={"devices[0].dampin": [0.1]})
    with pytest.raises(ValueError, match=r"vary\['devices\[1\]\.damping'\]: this spacecraft "
                                         r"has 1 device"):
        batch.simulate(sc, W0, 1.0, dt=1e-2, vary={"devices[1].damping": [0.1]})
    with pytest.raises(ValueError, match=r"vary\['devices\[0\]\.axis'\]: expected shape "
                                         r"\(N, 3\)"):
        batch.simulate(sc, W0, 1.0, dt=1e-2, vary={"devices[0].axis": [0.1, 0.2]})


def test_polhode_simulate_reads_it_in_a_new_process_from_the_disk_cache(installed,
                                                                         device_class,
                                                                         tmp_path):
    """The command line in fresh processes (the package on PYTHONPATH): it reads the file and
    writes the run; the device's compiled code is loaded from polhode's kernel cache, not
    compiled again (this process compiled it, the first child loads it or, after an edit of
    polhode's sources between the two, compiles it: the second child loads it)."""
    path = scenario(tmp_path, t_final=2.0)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(installed), *filter(None, os.environ.get("PYTHONPATH", "").split(os.pathsep))]))
    code = textwrap.dedent(f"""
        from polhode.cli import main
        rc = main(["simulate", {str(path)!r}, "-o", {str(tmp_path / "out")!r}, "--no-plots",
                   "--quiet", "--force"])
        import torsion_damper
        print(rc, torsion_damper.TorsionDamper.compiled().entry.cache_hits)
    """)
    for _ in range(2):
        run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env=env, timeout=600)
        assert run.returncode == 0, run.stderr
    rc, hits = run.stdout.split()
    assert rc == "0" and hits == "1"
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["t_final_s"] == 2.0 and summary["dissipated_J"] > 0.0


# ------------------------------------------------------------------------------ registration
def test_a_device_defined_after_polhode_is_imported_is_a_file_table(monkeypatch):
    monkeypatch.setattr(interface, "_FILE_DEVICES", dict(interface._FILE_DEVICES))

    class Late(interface.Model):
        file_table = "late_devices"

    assert T.device_class("late_devices", "late_devices") is Late
    assert "late_devices" in T.device_tables()
    with pytest.raises(ValueError, match=r"Other\.file_table: 'late_devices' is already the "
                                         r"table of .*Late"):
        class Other(interface.Model):
            file_table = "late_devices"
    with pytest.raises(ValueError, match=r"Bad\.file_table: expected a TOML key"):
        class Bad(interface.Model):
            file_table = "late devices"


# ------------------------------------------------------------------------------ cache key
CALLEE = "SCALE = {scale}\n\ndef scaled(x):\n    return SCALE * x\n"
CALLER = '''\
import {callee} as helpers
from {callee} import SCALE

def forces(t, x, p, w, out):
    out[0] = helpers.scaled(x[0]) + SCALE
'''


def test_the_device_key_follows_the_code_it_calls(tmp_path, monkeypatch):
    """An edit to the device's file, to a helper module it calls or to a constant it imports
    gives a new key (a new cache directory); the same sources give the same key; a closure
    cannot be keyed (its cells are values)."""
    monkeypatch.syspath_prepend(str(tmp_path))

    def key(scale, body=""):
        for name in ("probe_callee", "probe_caller"):
            sys.modules.pop(name, None)
        (tmp_path / "probe_callee.py").write_text(CALLEE.format(scale=scale))
        (tmp_path / "probe_caller.py").write_text(CALLER.format(callee="probe_callee") + body)
        importlib.invalidate_caches()
        return function_key(importlib.import_module("probe_caller").forces)

    first = key(2.0)
    assert first is not None and key(2.0) == first
    assert key(3.0) != first                         # the helper's constant
    assert key(2.0, "# an edit\n") != first          # the device's own file
    assert key(2.0) == first
    scale = 2.0

    def closure(t, x, p, w, out):
        out[0] = scale * x[0]

    assert function_key(closure) is None
    sys.modules.pop("probe_callee", None)
    sys.modules.pop("probe_caller", None)
