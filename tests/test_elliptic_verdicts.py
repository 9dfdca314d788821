"""Issue #32 (3c, 4, 5, 6): the Floquet verdict at the circular orbit's pitch resonances
(M = +-I is stable), the thin plate k1 = k3 = 1 on an elliptic orbit (K from the inertia), the
verdict where no pitch libration exists (e = 0.6), the aligned release (which motion a verdict
is about), and the one rule of orbit input shared by the files and the command line."""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import polhode
import polhode.cli
from polhode import GravityGradient, KeplerOrbit, Spacecraft
from polhode.models.kepler import MAX_ECCENTRICITY, mean_from_true, orbit_size_and_shape
from polhode.spacecraft_tables import orbit as orbit_table
from polhode.stability import gravity_gradient, moments_from_k
from polhode.stability.elliptic_pitch import (
    NoPitchLibration,
    aligned_release,
    monodromy_verdict,
    pitch_chart,
    pitch_libration,
)
from polhode.stability.elliptic_roll_yaw import roll_yaw_chart, roll_yaw_elliptic
from polhode.toml_fields import FieldError

#: The circular orbit's pitch resonances sqrt(3 K) = j / 2: K = 1/12, 1/3, 3/4.
RESONANCES = (1.0 / 12.0, 1.0 / 3.0, 0.75)
#: A 3U CubeSat (issue #32): I1 along the motion, I2 about the orbit normal (pitch), I3 nadir.
CUBESAT = (0.30, 0.32, 0.021)
K_CUBESAT = (CUBESAT[0] - CUBESAT[2]) / CUBESAT[1]            # 0.871875
#: The flat plate of the issue: I2 = I1 + I3 (normal along the pitch axis), K = 14/16.
PLATE = (15.0, 16.0, 1.0)


def _k1(K, k3):
    """k1 with (k1 - k3) / (1 - k1 k3) = K."""
    return (K + k3) / (1.0 + K * k3)


# ------------------------------------------------------------------ 3c: the resonance bands

def test_monodromy_verdict_cases():
    """The 2 x 2 rule: |tr| < 2 stable, > 2 unstable; at |tr| = 2, +-I (semisimple) stable and a
    Jordan block unstable; an error-sized distance from +-I is +-I."""
    c, s = math.cos(1e-5), math.sin(1e-5)
    assert monodromy_verdict([[c, s / 2], [-2 * s, c]], 1e-10) == ("stable", "elliptic")
    ch, sh = math.cosh(1e-5), math.sinh(1e-5)
    assert monodromy_verdict([[ch, sh], [sh, ch]], 1e-10) == ("unstable", "hyperbolic")
    assert monodromy_verdict(-np.eye(2), 1e-10) == ("stable", "resonant")
    assert monodromy_verdict(np.eye(2) + [[1e-9, 2e-9], [-1e-9, -1e-9]], 1e-9) == \
        ("stable", "resonant")
    assert monodromy_verdict([[-1.0, 0.3], [0.0, -1.0]], 1e-9) == ("unstable", "parabolic")
    assert monodromy_verdict([[1.5, 2.0], [-1.0, 0.0]], 1e-9)[0] == "stable"     # tr 1.5
    assert monodromy_verdict([[3.0, 2.0], [1.0, 1.0]], 1e-9)[0] == "unstable"    # tr 4
    with pytest.raises(ValueError, match="M:"):
        monodromy_verdict([[math.nan, 0.0], [0.0, 1.0]], 1e-9)


@pytest.mark.parametrize("K0", RESONANCES)
@pytest.mark.parametrize("dK", [0.0, 1e-9, -1e-7, 1e-6, -1e-5, 3e-5, -1e-4, 2e-4])
def test_circular_resonances_are_stable(K0, dK):
    """e = 0 at and about sqrt(3K) = j/2, across the old 2e-4-wide bands: the monodromy is a
    rotation or +-I, stable; exactly at the resonance it is +-I (resonant)."""
    s = pitch_libration(0.0, K0 + dK)
    assert s.verdict == "stable", (K0, dK, s.trace, s.case)
    w = math.sqrt(3 * (K0 + dK))
    assert s.trace == pytest.approx(2 * math.cos(2 * math.pi * w), abs=1e-8)
    if dK == 0.0:
        assert s.case == "resonant"
        assert np.max(np.abs(s.monodromy - np.sign(s.trace) * np.eye(2))) < 8 * s.monodromy_error
    assert 0.0 < s.monodromy_error < 1e-7


@pytest.mark.parametrize("K0", RESONANCES)
def test_resonance_bands_agree_with_the_circular_chart(K0):
    """Roll-yaw at e = 0 across each band, for several k3 (the issue's (0.5, 0.2) is K = 1/3):
    stable, the region gravity_gradient calls Lagrange; the chart says the same."""
    k3s = np.array([0.05, 0.2, 0.4, 0.6])
    dKs = np.array([-2e-4, -5e-5, -1e-6, 0.0, 1e-6, 5e-5, 2e-4])
    for k3 in k3s:
        for dK in dKs:
            k1 = _k1(K0 + dK, k3)
            if not k1 < 1.0:
                continue
            r = roll_yaw_elliptic(0.0, k1, k3)
            gg = gravity_gradient(moments_from_k(k1, k3), mean_motion=1e-3)
            assert gg.region == "Lagrange"
            assert r.verdict == "stable", (k1, k3, r.pitch.case, r.roll_yaw_verdict)
    assert roll_yaw_elliptic(0.0, 0.5, 0.2).pitch.case == "resonant"
    k3 = np.linspace(0.02, 0.3, 8)
    k1 = np.unique(np.concatenate([_k1(K0 + dKs, b) for b in k3]))
    k1 = k1[k1 < 1.0]
    chart = roll_yaw_chart(0.0, k1, k3)
    K1, K3 = np.meshgrid(k1, k3)
    lagrange = K1 > K3
    assert np.all(chart.verdict[lagrange] == 1)
    pc = pitch_chart([0.0], K0 + dKs)
    assert np.all(pc.verdict == 1)


@settings(max_examples=150, deadline=None)
@given(k3=st.floats(1e-3, 0.997), frac=st.floats(1e-3, 0.999), near=st.sampled_from(
    (None, *RESONANCES)), dK=st.floats(-3e-4, 3e-4))
def test_lagrange_region_at_e0_agrees_with_gravity_gradient(k3, frac, near, dK):
    """Any (k1, k3) of the Lagrange region (k1 > k3 > 0), half of the draws inside the old
    resonance bands: roll_yaw_elliptic at e = 0 is stable where gravity_gradient says
    'marginally stable'."""
    if near is None:
        k1 = k3 + frac * (1.0 - k3)
    else:
        k1 = _k1(near + dK, k3)
    if not (k3 + 1e-4 < k1 < 1.0 - 1e-4):
        return
    gg = gravity_gradient(moments_from_k(k1, k3), mean_motion=1e-3)
    r = roll_yaw_elliptic(0.0, k1, k3)
    assert gg.verdict == "marginally stable" and gg.region == "Lagrange"
    assert r.verdict == "stable", (k1, k3, r.pitch.case, r.pitch.trace, r.roll_yaw_verdict)


def test_resonant_motion_stays_bounded_in_the_full_model():
    """(k1, k3) = (0.5, 0.2) at e = 0 (K = 1/3: the pitch monodromy is the identity): the full
    nonlinear 3-D model kicked by 1e-4 rad in roll, pitch and yaw (and 1e-4 n in the rates)
    stays within a few kicks for 40 orbits; a Jordan block would grow linearly, a 1e-6-wide
    tongue exponentially."""
    orbit = KeplerOrbit(2.0e7, 0.0)
    n = orbit.mean_motion
    sc = Spacecraft(100.0 * moments_from_k(0.5, 0.2), torques=[GravityGradient(orbit)])
    kick = 1e-4
    q0 = np.array([1.0, kick / 2, kick / 2, kick / 2])
    traj = polhode.simulate(sc, [kick * n, -n + kick * n, kick * n], 40 * orbit.period,
                            q0=q0 / np.linalg.norm(q0), rtol=1e-11, atol=1e-15,
                            sample_dt=orbit.period / 8)
    C = traj.dcm(relative_to="orbit")
    angles = np.stack([C[:, 1, 2], np.arctan2(C[:, 2, 0], C[:, 0, 0]), C[:, 0, 1]])
    dev = np.max(np.abs(angles), axis=0) / kick
    assert dev.max() < 5.0
    # no secular trend: the last ten orbits are no larger than the first ten
    assert dev[-80:].max() < 1.5 * dev[:80].max()


# ------------------------------------------------------------------ 4: the thin plate

def _full_model_monodromy(e, moments, slope, h=1e-6):
    """Central differences of the full model's flow over one orbit about the periodic pitch
    motion, in (delta1, delta3, eps1, eps3) with rates in units of n (as in
    tests/test_elliptic_roll_yaw.py, for any moments)."""
    orbit = KeplerOrbit(2.0e7, e)
    n = orbit.mean_motion
    sc = Spacecraft(list(moments), torques=[GravityGradient(orbit)])
    w2 = (slope - 1.0) * orbit.peak_rate

    def flow(z):
        d1, d3, e1, e3 = z
        q0 = np.array([1.0, d1 / 2, 0.0, d3 / 2])
        traj = polhode.simulate(sc, [n * e1, w2, n * e3], orbit.period, q0=q0 / np.linalg.norm(q0),
                                rtol=1e-13, atol=1e-16, sample_dt=orbit.period)
        q, w = traj.q[-1], traj.omega[-1]
        return np.array([2 * q[1] * np.sign(q[0]), 2 * q[3] * np.sign(q[0]), w[0] / n, w[2] / n])

    return np.column_stack([(flow(h * d) - flow(-h * d)) / (2 * h) for d in np.eye(4)])


def test_thin_plate_on_an_elliptic_orbit():
    """I2 = I1 + I3 (k1 = k3 = 1): analysed with K = (I1 - I3) / I2 = 0.875 from the inertia;
    its pitch is the family's at that K; roll-yaw, whose circular frequencies are exactly 1 and
    2 per orbit, is excited by the eccentricity (unstable); the monodromy is the full 3-D
    model's."""
    e = 0.1
    r = roll_yaw_elliptic(e, inertia=PLATE)
    assert (r.k1, r.k3, r.K) == (1.0, 1.0, 0.875)
    assert r.K == (PLATE[0] - PLATE[2]) / PLATE[1]
    ref = pitch_libration(e, 0.875, slope=r.pitch.slope)
    assert ref.slope == pytest.approx(r.pitch.slope, abs=1e-12)
    assert ref.verdict == r.pitch.verdict == "stable"
    assert r.roll_yaw_verdict == "unstable" and r.verdict == "unstable"
    assert float(np.max(np.abs(r.multipliers))) == pytest.approx(1.10076, rel=1e-4)
    M = _full_model_monodromy(e, PLATE, r.pitch.slope)
    np.testing.assert_allclose(r.monodromy, M, atol=2e-5 * max(1.0, float(np.max(np.abs(M)))))
    assert "amplitude" in r.motion and "roll and yaw about" in r.motion
    # the circular orbit: stable, as gravity_gradient says (the monodromy is the identity)
    c = roll_yaw_elliptic(0.0, inertia=PLATE)
    assert c.verdict == "stable"
    assert gravity_gradient(PLATE, mean_motion=1e-3).verdict == "marginally stable"
    np.testing.assert_allclose(c.monodromy, np.eye(4), atol=1e-8)


@pytest.mark.parametrize("nudge", [(1.0, 1.0 - 1e-9, 1.0), (1.0 + 1e-9, 1.0, 1.0),
                                   (1.0, 1.0, 1.0 - 1e-9), (1.0, 1.0 + 1e-9, 1.0)])
def test_thin_plate_nudged_gives_the_same_answer(nudge):
    """Moments off the plate by 1e-9 (a body, or a triangle-inequality violation by round-off
    that the checks absorb): K within 1e-8 of 0.875 and the same verdicts and multipliers."""
    base = roll_yaw_elliptic(0.1, inertia=PLATE)
    moments = [a * b for a, b in zip(PLATE, nudge, strict=True)]
    try:
        r = roll_yaw_elliptic(0.1, inertia=moments)
    except ValueError as exc:                   # I2 > I1 + I3 by 1.6e-8 is not a rigid body
        assert "inertia" in str(exc) and nudge[1] > 1.0
        return
    assert r.K == pytest.approx(0.875, abs=1e-8)
    assert abs(r.k1 - 1) < 1e-7 and abs(r.k3 - 1) < 1e-7
    assert (r.verdict, r.roll_yaw_verdict, r.pitch.verdict) == \
        (base.verdict, base.roll_yaw_verdict, base.pitch.verdict)
    np.testing.assert_allclose(np.sort(np.abs(r.multipliers)), np.sort(np.abs(base.multipliers)),
                               rtol=1e-6)


def test_thin_plate_ratios_are_refused_by_name():
    with pytest.raises(ValueError, match=r"k1, k3: .*thin plate.*inertia="):
        roll_yaw_elliptic(0.1, 1.0, 1.0)
    with pytest.raises(ValueError, match=r"k1, k3: .*I2 = I1 \+ I3"):
        roll_yaw_elliptic(0.1, 1.0, 0.5)
    with pytest.raises(ValueError, match="k1, k3: .*not both"):
        roll_yaw_elliptic(0.1, 0.5, 0.2, inertia=PLATE)
    r = roll_yaw_elliptic(0.1, 1 - 1e-9, 1 - 1e-9)      # (k1, k3) near the corner: I1 = I3
    assert r.K == 0.0 and any("thin-plate corner" in n for n in r.notes)


def test_thin_plate_on_the_command_line(capsys):
    argv = ["stability", "gravity-gradient", "--inertia", "15,16,1", "--perigee-altitude",
            "500km", "--eccentricity", "0.1", "--json"]
    assert polhode.cli.main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["elliptic"]["K"] == 0.875 and out["elliptic"]["verdict"] == "unstable"
    assert out["elliptic"]["pitch"]["verdict"] == "stable"


# ------------------------------------------------------------------ 4: no libration (e = 0.6)

def test_no_libration_is_a_verdict():
    """e = 0.6, the CubeSat: no libration about the aligned attitude (the family from the
    circular orbit ends near e = 0.35, shooting from 121 slopes finds none under 90 deg), the
    aligned release tumbles, and the periodic solutions that exist are listed, unstable."""
    r = pitch_libration(0.6, K_CUBESAT)
    assert isinstance(r, NoPitchLibration) and not r.found and r.verdict == "no libration"
    assert 0.3 < r.family_end < 0.4
    assert r.solutions and all(s.verdict == "unstable" for s in r.solutions)
    assert not any(s.center == 0.0 and s.amplitude < math.pi / 2 for s in r.solutions)
    for s in r.solutions:                                   # genuine periodic solutions
        assert s.residual < 1e-8 * max(1.0, abs(s.trace))
        assert max(abs(m) for m in s.multipliers) > 10.0
    assert r.aligned_release.tumbles and r.aligned_release.tumble_orbit < 1.0
    assert "no periodic libration" in r.summary and "tumbles" in r.summary
    json.dumps(r.to_dict(), allow_nan=False)
    ry = roll_yaw_elliptic(0.6, inertia=CUBESAT)
    assert ry.pitch.found is False and ry.verdict == "no periodic pitch solution"
    assert ry.multipliers is None and "no periodic pitch libration" in ry.motion
    json.dumps(ry.to_dict(), allow_nan=False)
    assert "tumbles after" in repr(ry)


def test_no_libration_on_the_command_line(capsys):
    argv = ["stability", "gravity-gradient", "--inertia", "0.30,0.32,0.021",
            "--perigee-altitude", "500km", "--eccentricity", "0.6"]
    assert polhode.cli.main(argv) == 0
    text = capsys.readouterr().out
    assert "pitch                  : -" not in text
    assert "no periodic libration about the aligned attitude" in text
    assert "other periodic solution" in text
    assert polhode.cli.main(argv + ["--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["elliptic"]["pitch"]["found"] is False
    assert out["elliptic"]["pitch"]["aligned_release"]["tumbles"] is True


def test_shooting_failure_falls_back_to_a_libration_found_by_scanning():
    """Where Newton from the slope asked for fails but a libration about theta = 0 under 90 deg
    exists, that one is returned, with a note (its motion says which it is)."""
    from polhode.stability.elliptic_pitch import pitch_periodic_solutions
    e, K = 0.2308, 0.5769
    s = pitch_libration(e, K)
    assert s.found and "did not converge" in s.note and s.amplitude < math.pi / 2
    assert s.slope == pytest.approx(1.2221, abs=1e-3) and "71.5" in s.motion
    assert any(abs(o.slope - s.slope) < 1e-8 for o in pitch_periodic_solutions(e, K))


# ------------------------------------------------------------------ 5: which motion

def _scipy_release(e, K, orbits, lim=math.pi / 2):
    def f(v, y):
        return [y[1], (2 * e * math.sin(v) * (y[1] - 1) - 3 * K * math.sin(y[0]) * math.cos(y[0]))
                / (1 + e * math.cos(v))]

    def crossed(v, y):
        return abs(y[0]) - lim
    crossed.terminal = True
    sol = solve_ivp(f, (0.0, 2 * math.pi * orbits), [0.0, 0.0], method="DOP853", rtol=1e-12,
                    atol=1e-12, events=crossed)
    if not len(sol.t_events[0]):
        return None
    return float(mean_from_true(sol.t_events[0][0], e) / (2 * math.pi))


def test_aligned_release_of_the_cubesat_at_e_03():
    """The issue's CubeSat at e = 0.3: its periodic libration (27 deg) is stable, but released
    aligned with the orbit frame at the orbit rate at perigee it tumbles (|pitch| > 90 deg)
    after 3.19 orbits (the issue quoted 11.4; scipy's DOP853 on the pitch equation and the full
    3-D model both give 3.186)."""
    lib = pitch_libration(0.3, K_CUBESAT, slope=-0.28)
    assert lib.verdict == "stable" and math.degrees(lib.amplitude) == pytest.approx(27.16, abs=0.01)
    assert "27.16 deg" in lib.motion and "-0.279442" in lib.motion
    rel = aligned_release(0.3, K_CUBESAT)
    assert rel.tumbles and rel.verdict == "tumbles"
    assert rel.tumble_orbit == pytest.approx(_scipy_release(0.3, K_CUBESAT, 10), abs=1e-4)
    assert rel.tumble_orbit == pytest.approx(3.186, abs=1e-3)
    assert "released" in rel.motion and "perigee" in rel.motion
    assert rel.max_per_orbit.size == 4 and rel.max_amplitude == pytest.approx(math.pi / 2, 1e-3)
    # the full nonlinear 3-D model from the same release: omega = -v'(perigee) about a2
    orbit = KeplerOrbit(6878e3 / 0.7, 0.3)
    sc = Spacecraft(list(CUBESAT), torques=[GravityGradient(orbit)])
    traj = polhode.simulate(sc, [0.0, -orbit.peak_rate, 0.0], 3.3 * orbit.period, rtol=1e-11,
                            atol=1e-14, sample_dt=orbit.period / 4000)
    C = traj.dcm(relative_to="orbit")
    theta = np.unwrap(np.arctan2(C[:, 2, 0], C[:, 0, 0]))
    first = traj.t[np.argmax(np.abs(theta) > math.pi / 2)] / orbit.period
    assert first == pytest.approx(rel.tumble_orbit, abs=5e-4)
    assert np.max(np.abs(C[:, 1, 2])) < 1e-12              # it stays in the orbit plane


@pytest.mark.parametrize("e, K, orbits", [(0.1, 0.5, 20), (0.2, K_CUBESAT, 20), (0.35, 0.6, 20),
                                          (0.6, 0.2, 5)])
def test_aligned_release_against_scipy(e, K, orbits):
    rel = aligned_release(e, K, orbits=orbits)
    ref = _scipy_release(e, K, orbits)
    assert rel.tumbles == (ref is not None)
    if ref is not None:
        assert rel.tumble_orbit == pytest.approx(ref, abs=1e-4)
    else:
        assert rel.max_per_orbit.size == orbits and rel.max_amplitude < math.pi / 2


def test_aligned_release_on_the_circular_orbit_is_the_equilibrium():
    rel = aligned_release(0.0, 0.5, orbits=3)
    assert not rel.tumbles and rel.max_amplitude == 0.0 and rel.tumble_orbit is None
    with pytest.raises(ValueError, match="orbits"):
        aligned_release(0.1, 0.5, orbits=0)
    with pytest.raises(ValueError, match="K:"):
        aligned_release(0.1, 1.5)


# ------------------------------------------------------------------ 6: orbit input

KM = 1e3
R = 6.378137e6

#: (the orbit in keys of orbit_size_and_shape, in km where a length) -> (a in m, e) or the
#: keys an error must name, then a word of its rule.
ORBITS = [
    ({"altitude": 700}, (R + 700 * KM, 0.0)),
    ({"radius": 7078}, (7078 * KM, 0.0)),
    ({"semi_major_axis": 9000, "eccentricity": 0.2}, (9000 * KM, 0.2)),
    ({"perigee_altitude": 700, "eccentricity": 0.1}, ((R + 700 * KM) / 0.9, 0.1)),
    ({"perigee_altitude": 500, "apogee_altitude": 2500},
     (R + 1500 * KM, 2000 * KM / (2 * R + 3000 * KM))),
    ({"perigee_altitude": 500, "eccentricity": MAX_ECCENTRICITY},
     ((R + 500 * KM) / (1 - MAX_ECCENTRICITY), MAX_ECCENTRICITY)),
    ({"altitude": 700, "eccentricity": 0.1}, (["altitude"], "circular")),
    ({"radius": 7078, "eccentricity": 0.1}, (["radius"], "circular")),
    ({"semi_major_axis": 7078, "eccentricity": 0.1}, (["eccentricity"], "perigee")),
    ({"perigee_altitude": -8, "eccentricity": 0.1}, (["perigee_altitude"], "surface")),
    ({"perigee_altitude": 0, "apogee_altitude": 900}, (["perigee_altitude"], "surface")),
    ({"perigee_altitude": 500}, (["perigee_altitude"], "eccentricity")),
    ({"apogee_altitude": 900, "eccentricity": 0.1}, (["apogee_altitude"], "give it with")),
    ({"perigee_altitude": 900, "apogee_altitude": 500}, (["apogee_altitude"], ">=")),
    ({"perigee_altitude": 500, "eccentricity": 0.9991}, (["eccentricity"], "0.999")),
    ({"semi_major_axis": 9000, "eccentricity": 1.0}, (["eccentricity"], "0.999")),
    ({"semi_major_axis": 9000, "eccentricity": -0.1}, (["eccentricity"], "0.999")),
    ({"altitude": 700, "radius": 7000}, (["altitude", "radius"], "exactly one")),
    ({"altitude": 700, "perigee_altitude": 500, "eccentricity": 0.1},
     (["altitude", "perigee_altitude"], "one way")),
]
_LENGTHS = {"altitude", "radius", "semi_major_axis", "perigee_altitude", "apogee_altitude"}


def _si(keys):
    return {k: v * KM if k in _LENGTHS else v for k, v in keys.items()}


def _file_face(keys):
    table = {k: f"{v}km" if k in _LENGTHS else float(v) for k, v in keys.items()}
    o = orbit_table(table, "orbit")
    return o["radius"], o["eccentricity"]


def _cli_face(keys, capsys):
    argv = ["stability", "gravity-gradient", "--inertia", "300,400,200", "--json"]
    for k, v in keys.items():
        argv += [f"--{k.replace('_', '-')}", f"{v}km" if k in _LENGTHS else repr(float(v))]
    try:
        rc = polhode.cli.main(argv)
    except SystemExit as exc:
        rc = exc.code
    out = capsys.readouterr()
    if rc != 0:
        return None, out.err
    d = json.loads(out.out)["input"]
    return (d["semi_major_axis"], d["eccentricity"]), ""


@pytest.mark.parametrize("keys, expected", ORBITS)
def test_orbit_input_is_one_rule_on_both_faces(keys, expected, capsys):
    """The same (a, e), or the same refusal naming the same keys (each face its own spelling:
    orbit.perigee_altitude, --perigee-altitude) with the same rule."""
    cli, err = _cli_face(keys, capsys)
    if isinstance(expected[0], list):
        names, rule = expected
        with pytest.raises(ValueError) as api:
            orbit_size_and_shape(_si(keys))
        with pytest.raises(FieldError) as file:
            _file_face(keys)
        assert cli is None, keys
        msg = str(file.value)
        cli_msg = err.strip().split("error: ", 1)[1]
        head, body = msg.split(": ", 1)
        cli_head, cli_body = cli_msg.split(": ", 1)
        mixture = len(names) > 1                  # a file heads those with its table
        assert {n.strip() for n in head.split(",")} == \
            ({"orbit"} if mixture else {f"orbit.{n}" for n in names})
        assert {n.strip() for n in cli_head.split(",")} == \
            {f"--{n.replace('_', '-')}" for n in names}
        assert rule in body and rule in str(api.value)
        assert "Traceback" not in err
        # the same message but for the spelling of the keys
        for k in sorted(_LENGTHS | {"eccentricity", "mean_motion"}, key=len, reverse=True):
            body = body.replace(f"orbit.{k}", f"--{k.replace('_', '-')}")
        assert body == cli_body
    else:
        a, e = expected
        for got in (orbit_size_and_shape(_si(keys)), _file_face(keys), cli):
            assert got[0] == pytest.approx(a, rel=1e-12) and got[1] == pytest.approx(e, 1e-12)


def test_kepler_orbit_constructors_follow_the_rule():
    o = KeplerOrbit.from_perigee_altitude(700e3, 0.1)
    assert o.perigee_radius == pytest.approx(R + 700e3, rel=1e-14)
    assert _file_face({"perigee_altitude": 700, "eccentricity": 0.1})[0] == \
        pytest.approx(o.semi_major_axis, rel=1e-15)
    with pytest.raises(ValueError, match="orbit.perigee_altitude: .*surface"):
        KeplerOrbit.from_perigee_altitude(-8e3, 0.1)
    with pytest.raises(ValueError, match="orbit.eccentricity: .*0.999"):
        KeplerOrbit.from_perigee_altitude(700e3, 0.9995)
    with pytest.raises(ValueError, match="orbit.apogee_altitude"):
        KeplerOrbit.from_altitudes(900e3, 500e3)


def test_readme_example_runs_and_means_the_perigee(capsys):
    """README's gravity-gradient example: the perigee altitude with the eccentricity (700 km
    up at perigee, not a semi-major axis of 7078 km whose perigee is under the surface)."""
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    line = next(x for x in readme.splitlines() if "stability gravity-gradient" in x)
    argv = line.split("#")[0].split()[1:]
    assert "--eccentricity" in argv and "--perigee-altitude" in argv
    assert polhode.cli.main(argv + ["--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    e = out["input"]["eccentricity"]
    assert out["input"]["semi_major_axis"] * (1 - e) == pytest.approx(R + 700e3, rel=1e-12)
    assert out["elliptic"]["verdict"] == "stable"
    # the old spelling is refused with a message that says what to write
    old = [x if x != "--perigee-altitude" else "--altitude" for x in argv]
    assert polhode.cli.main(old) == 2
    err = capsys.readouterr().err
    assert re.search(r"--altitude: .*circular.*--perigee-altitude.*--semi-major-axis", err)


def test_spacecraft_file_orbit_with_its_eccentricity(tmp_path, capsys):
    """--spacecraft FILE whose [orbit] is elliptic: the CLI analyses that orbit (its e too)."""
    path = tmp_path / "sat.toml"
    path.write_text('[mass]\ninertia = [100.0, 110.0, 20.0]\n[orbit]\nperigee_altitude = '
                    '"700km"\neccentricity = 0.1\n')
    assert polhode.cli.main(["stability", "gravity-gradient", "--spacecraft", str(path),
                             "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["input"]["eccentricity"] == pytest.approx(0.1)
    assert out["elliptic"]["e"] == pytest.approx(0.1)


def test_family_slopes_kept_on_disk_are_the_computed_ones(monkeypatch):
    """The chart's continuation is kept on disk: the second call reads it (the continuation is
    not run again) and gives the computed numbers bit for bit."""
    import polhode.stability.elliptic_pitch as P
    K = np.array([-0.4, 0.13, 0.77])
    first = P.family_slopes_kept(0.0123, K)
    assert np.array_equal(first, P.family_slopes(0.0123, K), equal_nan=True)

    def refuse(*a, **k):
        raise AssertionError("the continuation ran again")
    monkeypatch.setattr(P, "family_slopes", refuse)
    assert np.array_equal(P.family_slopes_kept(0.0123, K), first, equal_nan=True)
