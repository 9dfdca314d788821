"""Bad input, edge cases, untrusted files and determinism across the public surface."""
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import polhode
from polhode import cli, scenario
from polhode.planning import pack
from polhode.simulation import IntegrationError
from polhode.units import parse_rate

# ------------------------------------------------------------------ property-based input fuzzing
values = st.one_of(st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
                   st.text(max_size=12), st.booleans(),
                   st.lists(st.floats(-1e3, 1e3), max_size=4),
                   st.lists(st.text(max_size=5), max_size=3))
keys = st.sampled_from(["inertia", "omega", "t_final", "dt", "method", "rtol", "speed", "axis",
                        "law", "viscosity", "radius", "altitude", "torque", "q", "sample_dt",
                        "typo", "name"])
sections = st.sampled_from(["spacecraft", "initial", "simulation", "orbit",
                            "spacecraft.fuel_ball"])


def _toml_value(v):
    return json.dumps(v) if not isinstance(v, float) or np.isfinite(v) else (
        "nan" if np.isnan(v) else ("inf" if v > 0 else "-inf"))


@settings(max_examples=150, deadline=None)
@given(edits=st.lists(st.tuples(sections, keys, values), max_size=4))
def test_scenario_parser_accepts_or_names_the_problem(edits):
    doc = {"spacecraft": {"inertia": "[10, 30, 20]"}, "initial": {"omega": "[0, 0, 1]"},
           "simulation": {"t_final": "1.0"}}
    for sec, key, val in edits:
        doc.setdefault(sec, {})[key] = _toml_value(val)
    text = "\n".join(f"[{sec}]\n" + "\n".join(f"{k} = {v}" for k, v in kv.items())
                     for sec, kv in doc.items())
    try:
        scen = scenario.loads(text)
    except scenario.ScenarioError as exc:
        assert str(exc) and ":" in str(exc)       # "<key path>: <rule>"
        return
    pack(scen.spacecraft)                        # a scenario that parsed is a valid model


@settings(max_examples=300, deadline=None)
@given(text=st.text(max_size=20))
def test_rate_parser_never_returns_a_bad_number(text):
    try:
        x = parse_rate(text, "--rate")
    except ValueError as exc:
        assert "--rate" in str(exc)
        return
    assert np.isfinite(x)


@settings(max_examples=100, deadline=None)
@given(m=st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=0, max_size=5))
def test_spacecraft_inertia_is_valid_or_refused(m):
    try:
        sc = polhode.Spacecraft(m)
    except ValueError as exc:
        assert str(exc).startswith("inertia")
        return
    moments = np.linalg.eigvalsh(sc.inertia)
    assert moments[0] > 0 and moments[0] + moments[1] >= moments[2] * (1 - 1e-9)


# ------------------------------------------------------------------ numerical edge cases
@pytest.mark.parametrize("scale, rate", [(1e-6, 1e4), (1e9, 1e-3), (1e9, 1e4), (1e-6, 0.0)])
def test_tiny_and_huge_inertias_and_rates(scale, rate):
    I = scale * np.array([1.0, 2.0, 2.5])
    w0 = rate * np.array([0.3, 0.2, 1.0])
    t_final = 20.0 / max(rate, 1e-3)
    tr = polhode.simulate(I, w0, t_final, rtol=1e-11, atol=1e-12 * max(rate, 1e-30),
                          sample_dt=t_final / 50)
    T, H = tr.energy(), tr.angular_momentum("inertial")
    if rate == 0:
        assert np.all(tr.omega == 0)             # exact: every rate term is a product with 0
        return
    assert np.max(np.abs(T / T[0] - 1)) < 1e-9
    assert np.max(np.linalg.norm(H - H[0], axis=1)) / np.linalg.norm(H[0]) < 1e-9


def test_spherical_and_axisymmetric_bodies_through_every_api():
    from polhode import free, stability
    for I in ([5.0, 5.0, 5.0], [5.0, 5.0, 8.0]):
        w0 = [0.1, 0.2, 1.0]
        ex = free.exact(I, w0)
        ax = free.axisymmetric(I, w0)
        tr = polhode.simulate(I, w0, 10.0, rtol=1e-12, atol=1e-14, sample_dt=1.0)
        assert np.allclose(ex.omega(tr.t), tr.omega, atol=1e-9)
        assert np.allclose(ax.omega(tr.t), tr.omega, atol=1e-9)
        for axis in (1, 2, 3):
            r = stability.principal_spin(I, axis, 1.0)
            assert r.rigid_verdict in ("marginally stable", "degenerate", "unstable")
        lin = stability.linearize(I, [0, 0, 1.0])
        assert lin.max_real <= lin.tol


def test_wheels_at_rest_and_orbit_just_above_the_surface():
    orb = polhode.CircularOrbit(radius=polhode.spacecraft.R_EARTH + 1.0)
    sc = polhode.Spacecraft([300.0, 400.0, 200.0], wheels=[polhode.Wheel([0, 0, 1], 1.0)],
                            torques=[polhode.GravityGradient(orb)])
    tr = polhode.simulate(sc, [0, -orb.mean_motion, 0], orb.period, sample_dt=orb.period / 10)
    assert np.allclose(tr.wheel_speed, 0.0) and np.all(np.isfinite(tr.omega))


def test_stiff_damper_with_a_too_large_fixed_step_is_refused():
    sc = polhode.Spacecraft([10.0, 30.0, 20.0], damper=polhode.FuelBall(2.0, 200.0))
    with pytest.raises(ValueError, match="dt: .*stability limit.*dop853"):
        polhode.simulate(sc, [6.0, 0.1, 0.1], 1.0, method="rk4", dt=0.05, sample_dt=0.1)
    # the default step and the adaptive method handle it
    a = polhode.simulate(sc, [6.0, 0.1, 0.1], 1.0, method="rk4", sample_dt=0.1)
    b = polhode.simulate(sc, [6.0, 0.1, 0.1], 1.0, sample_dt=0.1)
    assert np.allclose(a.omega, b.omega, rtol=1e-8)


def test_a_blow_up_is_an_error_not_a_silent_nan():
    with pytest.raises(IntegrationError, match="non-finite.*dt"):
        polhode.simulate([1.0, 2.0, 2.5], [100.0, 50.0, 80.0], 100.0, method="rk4", dt=1.0,
                         sample_dt=1.0)


# ------------------------------------------------------------------ untrusted files, outputs
def test_cli_output_directory_of_another_scenario_is_not_overwritten(tmp_path, capsys):
    out = str(tmp_path / "run")
    assert cli.main(["simulate", "-o", out, "--t-final", "1", "-q", "--no-plots"]) == 0
    assert cli.main(["simulate", "-o", out, "--t-final", "1", "-q", "--no-plots"]) == 0
    assert cli.main(["simulate", "-o", out, "--t-final", "2", "-q", "--no-plots"]) == 2
    assert "different scenario" in capsys.readouterr().err
    assert cli.main(["simulate", "-o", out, "--t-final", "2", "-q", "--no-plots",
                     "--force"]) == 0


def test_names_from_files_never_choose_output_paths(tmp_path):
    evil = tmp_path / "evil.toml"
    evil.write_text('name = "../../escaped"\n[spacecraft]\ninertia = [1, 2, 2.5]\n'
                    '[initial]\nomega = [0, 0, 1]\n[simulation]\nt_final = 1\n')
    out = tmp_path / "out"
    assert cli.main(["simulate", str(evil), "-o", str(out), "-q", "--no-plots"]) == 0
    written = {p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*") if p.is_file()}
    assert all(w.startswith("out/") or w == "evil.toml" for w in written)
    assert not (tmp_path.parent / "escaped").exists()


def test_failures_reach_cli_users_without_tracebacks(tmp_path, capsys):
    bad = tmp_path / "b.toml"
    bad.write_text("[spacecraft]\ninertia = [1, 2, 2.5]\n[initial]\nomega = [100, 50, 80]\n"
                   "[simulation]\nt_final = 100\nmethod = 'rk4'\ndt = 1.0\nsample_dt = 1.0\n")
    assert cli.main(["simulate", str(bad), "-o", str(tmp_path / "o"), "-q"]) == 1
    err = capsys.readouterr().err
    assert "non-finite" in err and "Traceback" not in err
    with pytest.raises(IntegrationError):
        cli.main(["--debug", "simulate", str(bad), "-o", str(tmp_path / "o2"), "-q"])


# ------------------------------------------------------------------ determinism
@pytest.mark.parametrize("method", ["dop853", "rk4", "splitting", "exact"])
def test_same_inputs_give_bit_identical_outputs(method):
    import numba
    kw = dict(method=method, sample_dt=0.5)
    if method in ("rk4", "splitting"):
        kw["dt"] = 0.01
    runs = []
    for threads in (1, numba.config.NUMBA_NUM_THREADS):
        numba.set_num_threads(threads)
        runs.append(polhode.simulate([10.0, 30.0, 20.0], [0.1, 0.01, 6.0], 20.0, **kw))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    # pinned: one run is one compiled kernel call on the same inputs, whatever the thread count
    assert np.array_equal(runs[0].q, runs[1].q) and np.array_equal(runs[0].omega, runs[1].omega)


@settings(max_examples=120, deadline=None)
@given(text=st.text(alphabet="0123456789.,-e +naif", max_size=16),
       rate=st.text(alphabet="0123456789.-erpmdg/s", max_size=8))
def test_stability_cli_arguments_exit_2_or_answer(text, rate):
    import contextlib
    import io
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main(["stability", "spin", "--inertia", text, "--axis", "3",
                             "--rate", rate, "--json"])
        except SystemExit as exc:           # argparse usage errors
            code = exc.code
    assert code in (0, 2)
    assert "Traceback" not in err.getvalue()
    if code == 0:
        payload = json.loads(out.getvalue())
        assert payload["results"] if "results" in payload else payload


@settings(max_examples=80, deadline=None)
@given(edits=st.lists(st.tuples(st.sampled_from(["mass", "spin", "rotor", "damper", "orbit",
                                                 "thruster", "name", "notes"]),
                                st.sampled_from(["inertia", "rate", "axis", "radius",
                                                 "altitude", "torque", "viscosity", "x"]),
                                values), max_size=3))
def test_report_spacecraft_file_builds_or_names_the_problem(edits):
    from polhode.assessment import description as SF
    text = SF.DEFAULT
    for sec, key, val in edits:
        if sec in ("name", "notes"):
            text = f"{sec} = {json.dumps(str(val))}\n" + text
        else:
            text += f"\n[{sec}_extra]\n{key} = {_toml_value(val)}\n" if sec == "x" else \
                f"\n[{sec}]\n{key} = {_toml_value(val)}\n"
    try:
        SF.loads(text)
    except (SF.SpacecraftFileError, ValueError) as exc:
        assert str(exc)


# ------------------------------------------------------------------ Ctrl-C during a kernel call
def test_ctrl_c_inside_a_kernel_call_is_held_back_then_raised():
    """``_jit.interrupts_deferred``: SIGINT inside the block is recorded, the block completes,
    ``KeyboardInterrupt`` follows; the previous handler is restored."""
    import os
    import signal

    from polhode._jit import interrupts_deferred

    done = []
    with pytest.raises(KeyboardInterrupt):
        with interrupts_deferred():
            os.kill(os.getpid(), signal.SIGINT)
            done.append(sum(range(1000)))            # bytecodes run: the handler has fired
    assert done == [499500]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    with interrupts_deferred():                      # nothing pending: nothing raised
        pass


CTRL_C_AT_RANDOM = """
import json, os, signal
import numpy as np
from polhode import batch
signal.signal(signal.SIGALRM, lambda s, f: os.kill(os.getpid(), signal.SIGINT))
w = np.random.default_rng(0).normal(scale=0.5, size=(16, 3))
batch.simulate([10.0, 30.0, 20.0], w, 1.0, dt=0.01, threads=1)
other, interrupted = [], 0
for k in range(2000):
    try:
        signal.setitimer(signal.ITIMER_REAL, 1e-6 * (k % 1500 + 1))
        batch.simulate([10.0, 30.0, 20.0], w, 0.05, dt=0.01, threads=1)
        signal.setitimer(signal.ITIMER_REAL, 0)
    except KeyboardInterrupt:
        signal.setitimer(signal.ITIMER_REAL, 0)
        interrupted += 1
    except Exception as exc:
        signal.setitimer(signal.ITIMER_REAL, 0)
        other.append(repr(exc))
print(json.dumps([interrupted, other]))
"""


@pytest.mark.slow
def test_ctrl_c_at_random_moments_of_batch_calls_is_always_a_keyboard_interrupt():
    """numba's unboxing of the torque-function tuple calls back into Python; a
    KeyboardInterrupt raised there came out as a TypeError (25 in 6000 calls with SIGINT at
    random moments, when measured). In a fresh interpreter, SIGINT at 2000 moments spread over
    each call: every one that lands is a KeyboardInterrupt."""
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", CTRL_C_AT_RANDOM], capture_output=True,
                         text=True, timeout=300, check=True).stdout
    interrupted, other = json.loads(out.strip().splitlines()[-1])
    assert other == []
    assert interrupted > 500                         # the signals did land inside the calls


# ------------------------------------------------------------------ extreme orbits
@settings(max_examples=60, deadline=None)
@given(exp=st.floats(6.9, 308.0), mu_exp=st.floats(0.0, 30.0))
def test_extreme_orbits_are_valid_or_named(exp, mu_exp):
    """A circular orbit far beyond any planet (the fuzzer found altitude = 7e300 m, whose R^3
    overflowed in the mean motion) is built with a finite positive gravity-gradient scale, or
    refused by name; so is the stability chart's orbit."""
    r, mu = 10.0 ** exp, 10.0 ** mu_exp
    try:
        orbit = polhode.CircularOrbit(r, mu=mu)
    except ValueError as exc:
        assert "orbit.radius" in str(exc)
    else:
        n = orbit.mean_motion
        assert 0.0 < 3.0 * n * n < np.inf
        assert n == pytest.approx(np.sqrt(mu / r) / r, rel=1e-14)
        pack(polhode.Spacecraft([10, 20, 25], torques=[polhode.GravityGradient(orbit)]))
    for kw in (dict(orbit_radius=r), dict(mean_motion=1.0 / r)):
        try:
            res = polhode.stability.gravity_gradient([10.0, 20.0, 25.0], mu=mu, **kw)
        except ValueError as exc:
            assert next(iter(kw)) in str(exc)
        else:
            assert np.isfinite(res.mean_motion) and res.mean_motion > 0


def test_fuzzer_found_orbit_is_a_scenario_error():
    text = ('[spacecraft]\ninertia = [300.0, 400.0, 200.8]\n[orbit]\naltitude = 7e300\n'
            '[initial]\nomega = [0.0, -0.0010551, 0.0]\n[simulation]\nt_final = 3.0\n')
    with pytest.raises(scenario.ScenarioError, match="orbit.radius"):
        scenario.loads(text, "fuzz")
