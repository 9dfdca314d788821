"""CCSDS Attitude Ephemeris Messages (polhode.aem): the quaternion sense on a known rotation, the
round trip, the published examples, malformed files refused by line and rule, the command line,
and Orekit's own AEM parser and writer (skipped without orekit-jpype and a Java runtime)."""
import datetime
import math
import os
import re
import shutil
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import polhode
from polhode import aem, cli
from polhode.attitude import (
    quat_conjugate,
    quat_from_axis_angle,
    quat_rates,
    quat_rotate,
    quat_to_dcm,
)

DATA = Path(__file__).parent / "data" / "aem"
EPS = np.finfo(float).eps
Q90Z = quat_from_axis_angle([0.0, 0.0, 1.0], np.pi / 2)       # B = N turned +90 deg about 3


def attitude(t, q, omega=None):
    return SimpleNamespace(t=np.asarray(t, float), q=np.asarray(q, float),
                           omega=None if omega is None else np.asarray(omega, float))


def data_lines(text):
    body = text.split("DATA_START\n", 1)[1].split("DATA_STOP", 1)[0]
    return [line.split() for line in body.splitlines() if line.strip()]


def random_attitude(rng, n=20):
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return attitude(np.arange(n) * 0.5, q, rng.normal(size=(n, 3)) * 0.2)


# --------------------------------------------------------------------------- the convention
def test_known_rotation_is_written_scalar_last_from_frame_a_to_frame_b(tmp_path):
    # 90 deg about z: B's x axis lies along N's y axis, q_NB = [cos 45, 0, 0, sin 45]
    assert np.allclose(quat_rotate(Q90Z, [1.0, 0, 0]), [0, 1, 0])
    text = aem.format_aem(attitude([0.0, 1.0], [Q90Z, Q90Z], [[0, 0, 0.1]] * 2),
                          epoch="2024-01-01T00:00:00", creation_date="2024-01-01T00:00:00")
    assert "REF_FRAME_A = EME2000\nREF_FRAME_B = SC_BODY_1\n" in text
    assert "ATTITUDE_TYPE = QUATERNION/ANGVEL\nANGVEL_FRAME = SC_BODY_1\n" in text
    row = [float(x) for x in data_lines(text)[0][1:]]
    # Q1 Q2 Q3 QC = e sin(phi/2), cos(phi/2) (CCSDS 504.0-B-2), then ANGVEL in deg/s
    assert row[:4] == [0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)]
    assert row[4:] == [0.0, 0.0, math.degrees(0.1)]
    path = tmp_path / "q90.aem"
    path.write_text(text)
    back = polhode.read_aem(path)
    assert np.allclose(back.dcm()[0], [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], atol=1e-15)  # C_BN
    assert np.array_equal(back.q[0], Q90Z)


def test_round_trip_of_a_simulation_keeps_q_bit_for_bit(tmp_path):
    traj = polhode.simulate([10.0, 30.0, 20.0], [0.3, 0.1, 2.0], 20.0, sample_dt=0.25,
                            q0=polhode.attitude.euler_to_quat([0.3, -0.2, 1.0], "321"))
    path = tmp_path / "run.aem"
    traj.to_aem(path, epoch="2025-01-01T00:00:00")
    back = polhode.read_aem(path, epoch="2025-01-01T00:00:00")
    assert back.object_name == (traj.spacecraft.name or "UNKNOWN")
    assert np.array_equal(back.q, traj.q)                      # 17 digits: the floats exactly
    assert np.array_equal(back.t, traj.t)                      # t = k/4 s: exact at 1e-12 s
    # deg/s and back: two roundings of 1/2 ulp, <= 0.9 eps relative measured
    assert np.max(np.abs(back.omega - traj.omega) / np.abs(traj.omega).max()) <= 2 * EPS
    assert np.allclose(back.euler("321"), traj.euler("321"), rtol=0, atol=1e-14)


_EPOCHS = st.sampled_from([("2016-12-31T22:00:00", "UTC"),    # spans the leap second of 2016
                           ("2000-01-01T12:00:00", "TT"), ("2024-060T01:02:03.5", "TAI"),
                           ("1999-12-31T23:59:59.999", "GPS"), ("2030-06-30T23:59:00", "TDB")])


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 30), epoch=_EPOCHS,
       t0=st.floats(-1e4, 1e4), rates=st.booleans())
def test_round_trip_to_round_off(tmp_path_factory, seed, n, epoch, t0, rates):
    rng = np.random.default_rng(seed)
    t = t0 + np.cumsum(rng.uniform(1e-3, 2e3, n))
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w = rng.uniform(-10.0, 10.0, (n, 3))
    path = tmp_path_factory.mktemp("rt") / "rt.aem"
    aem.write_aem(attitude(t, q, w if rates else None), path, epoch=epoch[0],
                  time_system=epoch[1])
    back = polhode.read_aem(path, epoch=epoch[0])
    assert back.time_system == epoch[1]
    assert np.array_equal(back.q, q)
    # each epoch is rounded to 1e-12 s (time_digits=12): <= 5e-13 s, then t = the exact
    # difference to the nearest float: <= 1/2 ulp(t)
    assert np.all(np.abs(back.t - t) <= 5e-13 + 0.5 * EPS * np.abs(t) * 1.0001)
    if rates:
        assert np.all(np.abs(back.omega - w) <= 2 * EPS * np.abs(w))   # measured <= 0.9 eps
    else:
        assert back.omega is None


def test_utc_leap_second_is_written_as_second_60(tmp_path):
    text = aem.format_aem(attitude([0.0, 1.0, 2.0], [[1.0, 0, 0, 0]] * 3),
                          epoch="2016-12-31T23:59:59", time_digits=3)
    assert [r[0] for r in data_lines(text)] == [
        "2016-12-31T23:59:59.000", "2016-12-31T23:59:60.000", "2017-01-01T00:00:00.000"]
    text = aem.format_aem(attitude([0.0, 1.0], [[1.0, 0, 0, 0]] * 2),
                          epoch="2017-12-31T23:59:59", time_digits=0)     # no leap second
    assert [r[0] for r in data_lines(text)] == ["2017-12-31T23:59:59", "2018-01-01T00:00:00"]


def test_leap_second_table_is_the_iers_one():
    # an independent copy of IERS Bulletin C's UTC-TAI history (1972 on), as Orekit reads it
    table = [(int(y), m, int(d), int(s)) for y, m, d, s in
             re.findall(r"(\d{4})\s+(\w{3})\.\s+(\d+)\s+-.*?(\d+)s$", IERS_UTC_TAI, re.M)]
    months = "Jan Feb Mar Apr May Jun Jul Aug Sep Oct Nov Dec".split()
    assert [((y, months.index(m) + 1, d), s) for y, m, d, s in table] == list(aem.LEAP_SECONDS)


def test_default_epoch_is_j2000_in_tt_and_said_so():
    text = aem.format_aem(attitude([0.0, 10.0], [[1.0, 0, 0, 0]] * 2))
    assert "TIME_SYSTEM = TT\n" in text
    assert "START_TIME = 2000-01-01T12:00:00.000000000000\n" in text
    assert "COMMENT no epoch given: t = 0 of the run is 2000-01-01T12:00:00 TT (J2000.0)" in text
    assert "TIME_SYSTEM = UTC\n" in aem.format_aem(attitude([0.0], [[1.0, 0, 0, 0]]),
                                                    epoch=datetime.datetime(2024, 5, 1))


def test_writer_options():
    att = attitude([0.0, 1.0, 2.0], [[1.0, 0, 0, 0]] * 3, [[0, 0, 1.0]] * 3)
    text = aem.format_aem(att, rates=False, interpolation="linear", object_id="2024-001A",
                          center_name=None, message_id="M1", comment=["first", "second"],
                          ref_frame="ICRF", body_frame="SC_BODY_2", originator="ME")
    assert "ATTITUDE_TYPE = QUATERNION\n" in text and "ANGVEL_FRAME" not in text
    assert "INTERPOLATION_METHOD = LINEAR\nINTERPOLATION_DEGREE = 1\n" in text
    assert "CENTER_NAME" not in text and "MESSAGE_ID = M1\n" in text
    assert text.startswith("CCSDS_AEM_VERS = 2.0\nCOMMENT first\nCOMMENT second\n")
    assert "REF_FRAME_A = ICRF\nREF_FRAME_B = SC_BODY_2\n" in text
    assert len(data_lines(text)[0]) == 5
    one = aem.format_aem(attitude([0.0], [[1.0, 0, 0, 0]]), interpolation=None)
    assert "INTERPOLATION" not in one


@pytest.mark.parametrize("kwargs, match", [
    (dict(epoch="2024-02-30T00:00:00"), "epoch: .*no such calendar date"),
    (dict(epoch="yesterday"), "epoch: 'yesterday' is not a CCSDS time"),
    (dict(epoch=datetime.datetime(2024, 1, 1, tzinfo=datetime.timezone.utc)),
     "epoch: give a naive"),
    (dict(epoch=12.5), "epoch: expected a time"),
    (dict(epoch="1970-01-01T00:00:00", time_system="UTC"), "epoch: UTC before 1972"),
    (dict(time_system="MET"), "time_system: expected one of UTC"),
    (dict(body_frame="EME2000"), "body_frame: expected a spacecraft frame"),
    (dict(ref_frame="SC_BODY_1"), "ref_frame: expected an inertial"),
    (dict(ref_frame="EME 2000"), "ref_frame: expected a frame name"),
    (dict(object_name="two\nlines"), "object_name: expected one line"),
    (dict(object_id=""), "object_id: expected one line of printable ASCII text, not empty"),
    (dict(time_digits=16), "time_digits: expected an integer 0..15"),
    (dict(interpolation="cubic"), "interpolation: expected 'auto'"),
    (dict(interpolation_degree=0), "interpolation_degree: expected a positive integer"),
    (dict(rates=True), "rates: True needs an angular velocity"),
    (dict(creation_date="now"), "creation_date: 'now' is not a CCSDS time"),
])
def test_writer_refuses_bad_options_by_name(kwargs, match):
    with pytest.raises(ValueError, match=match):
        aem.format_aem(attitude([0.0, 1.0], [[1.0, 0, 0, 0]] * 2), **kwargs)


@pytest.mark.parametrize("att, match", [
    (attitude([0.0, np.nan], [[1.0, 0, 0, 0]] * 2), "t: expected a finite"),
    (attitude([0.0, 0.0], [[1.0, 0, 0, 0]] * 2), r"t: AEM epochs increase strictly, and samples 0"),
    (attitude([0.0, 1e-13], [[1.0, 0, 0, 0]] * 2), "not increasing at time_digits=12"),
    (attitude([0.0], [[0.5, 0, 0, 0]]), "q: sample 0 has norm 0.5"),
    (attitude([0.0], [[1.0, 0, 0]]), r"q: expected finite quaternions of shape \(1, 4\)"),
    (attitude([0.0], [[1.0, 0, 0, 0]], [[np.inf, 0, 0]]), "omega: expected finite rates"),
])
def test_writer_refuses_a_bad_attitude_by_name(att, match):
    with pytest.raises(ValueError, match=match):
        aem.format_aem(att)


def test_trajectory_to_aem_is_atomic_and_thin(tmp_path):
    traj = polhode.simulate([1.0, 2.0, 3.0], [0.1, 0.0, 0.5], 2.0, sample_dt=1.0)
    path = tmp_path / "sub" / "t.aem"
    traj.to_aem(path, creation_date="2024-01-01T00:00:00")
    assert path.read_text() == aem.format_aem(traj, creation_date="2024-01-01T00:00:00")
    assert [p.name for p in path.parent.iterdir()] == ["t.aem"]     # no temporary file left
    assert oct(path.stat().st_mode & 0o777) == oct(0o666 & ~_umask())


def _umask():
    u = os.umask(0)
    os.umask(u)
    return u


# --------------------------------------------------------------------------- published examples
def test_annex_g4_example_two_quaternion_segments():
    """CCSDS 504.0-B-2 annex G, figure G-4 (as brahe ships it: test_assets/ccsds/aem)."""
    a = polhode.read_aem(DATA / "ccsds_504_annex_g4.aem")
    assert a.version == "2.0" and a.header["MESSAGE_ID"] == "A7015Z3"
    assert [len(s) for s in a.segments] == [4, 4] and len(a) == 8
    s0, s1 = a.segments
    assert s0.metadata["INTERPOLATION_METHOD"] == "hermite" and s0.comments[0].startswith("This")
    assert s1.metadata["OBJECT_NAME"] == "mars global surveyor"
    assert (s0.reference_frame, s0.body_frame, s0.reversed) == ("EME2000", "SC_BODY_1", False)
    qc = np.array([0.68427, 0.56748, 0.03146, 0.45689])              # QC first, then Q1 Q2 Q3
    assert np.allclose(a.q[0], qc / np.linalg.norm(qc), rtol=0, atol=1e-16)
    assert np.allclose(np.linalg.norm(a.q, axis=1), 1.0, rtol=0, atol=2e-16)
    # 21:29:07.2555 -> 22:08:03.5555 is 2336.3 s; the second segment starts 19d 14h 35m 53.3 s on
    assert a.t[1] == pytest.approx(2336.3, abs=1e-9)
    assert a.t[4] == pytest.approx(19 * 86400 + 14 * 3600 + 35 * 60 + 53.3, abs=1e-9)
    assert a.omega is None
    assert a.rotation().as_quat(scalar_first=True).shape == (8, 4)


def test_a_read_aem_writes_again(tmp_path):
    """Another tool's file, read and written by polhode (version 1.0 in, 2.0 out, any type in,
    quaternions out): the same instants and rotations."""
    a = polhode.read_aem(DATA / "ccsds_504_annex_g4.aem")
    aem.write_aem(a, tmp_path / "again.aem")
    b = polhode.read_aem(tmp_path / "again.aem")
    assert (b.epoch, b.time_system, b.object_name) == (
        "1996-11-28T21:29:07.255500000000", "UTC", "MARS GLOBAL SURVEYOR")
    assert np.array_equal(b.t, a.t) and np.array_equal(b.q, a.q)
    # t is a float: 2.6e6 s after the epoch its ulp is 4.7e-10 s, and so is the rewritten epoch's
    last = aem._parse_time(b.segments[-1].epochs[-1], "UTC")
    assert abs(float(last - aem._parse_time("1996-12-28T21:28:00.5555", "UTC"))) <= 4.7e-10


def test_annex_g5_spin_example():
    a = polhode.read_aem(DATA / "ccsds_504_annex_g5_spin.aem")
    s = a.segments[0]
    assert s.attitude_type == "SPIN" and s.comments == ["Spin KF ground solution, SPINKF rates"]
    assert a.epoch == "2006-090T05:00:00.071" and a.t[-1] == pytest.approx(0.875, abs=1e-12)
    # the spin axis (body z) points at right ascension SPIN_ALPHA, declination SPIN_DELTA
    z_N = quat_rotate(a.q, [0.0, 0.0, 1.0])
    alpha, delta = np.radians(s.values[:, 0]), np.radians(s.values[:, 1])
    assert np.allclose(z_N, np.column_stack([np.cos(delta) * np.cos(alpha),
                                             np.cos(delta) * np.sin(alpha), np.sin(delta)]),
                       rtol=0, atol=1e-15)
    assert a.omega is None          # SPIN_ANGLE_VEL is the spin angle's rate, not omega


def test_gsfc_mms_example_every_v2_type_with_rates():
    """Orekit's AEMExample17 (GSFC, 2023: the ADM v2 attitude types, day-of-year epochs)."""
    a = polhode.read_aem(DATA / "orekit_aem_example17_mms.aem")
    kinds = [s.attitude_type for s in a.segments]
    assert kinds == ["EULER_ANGLE/DERIVATIVE", "SPIN/NUTATION_MOM", "QUATERNION",
                     "QUATERNION/ANGVEL", "EULER_ANGLE/ANGVEL"]
    qa, ea = a.segments[3], a.segments[4]
    assert qa.epochs[0] == "2023-054T00:00:09.150001"
    assert qa.t[0] == pytest.approx(53 * 86400 + 9.150001, abs=1e-9)
    # the same attitude as quaternions and as ZXZ Euler angles (6 digits in the file)
    C_q, C_e = quat_to_dcm(qa.q), quat_to_dcm(ea.q)
    assert np.max(np.abs(C_q - C_e)) < 2e-5
    assert np.allclose(qa.omega, np.radians(qa.values[:, 4:7]), rtol=0, atol=0)
    assert np.array_equal(qa.omega, ea.omega)
    w = a.segments[0].omega                  # from ZXZ angle rates (1, 1, -1) deg/s
    assert w.shape == (10, 3) and np.all(np.isfinite(w))
    assert a.omega is None                   # the quaternion-only segments have none


# --------------------------------------------------------------------------- other conventions
def _file(version, frames, kind, rows, extra="", times=("2020-01-01T00:00:00",
                                                        "2020-01-01T00:00:02")):
    lines = "\n".join("2020-01-01T00:00:0%d " % i + " ".join(repr(float(x)) for x in r)
                      for i, r in enumerate(rows))
    return (f"CCSDS_AEM_VERS = {version}\nCREATION_DATE = 2020-01-01T00:00:00\nORIGINATOR = T\n"
            f"META_START\nOBJECT_NAME = X\nOBJECT_ID = Y\nREF_FRAME_A = {frames[0]}\n"
            f"REF_FRAME_B = {frames[1]}\nTIME_SYSTEM = TAI\nSTART_TIME = {times[0]}\n"
            f"STOP_TIME = {times[1]}\nATTITUDE_TYPE = {kind}\n{extra}META_STOP\nDATA_START\n"
            f"{lines}\nDATA_STOP\n")


def _other_conventions(q, w):
    """The attitude ``q_NB``, ``omega_BN_B`` as AEMs of each other convention the readers meet:
    name -> (text, has rates). The truths are built from the definitions, not by the reader."""
    qBN = quat_conjugate(q)
    cases = {
        # REF_FRAME_A the body: the file holds q_AB = q_BN, ANGVEL is N relative to B = -omega
        "reversed, ANGVEL in body": (_file("2.0", ("SC_BODY_1", "EME2000"), "QUATERNION/ANGVEL",
                                           np.column_stack([qBN[:, [1, 2, 3, 0]],
                                                            np.degrees(-w)]),
                                           "ANGVEL_FRAME = SC_BODY_1\n"), True),
        "ANGVEL in EME2000": (_file("2.0", ("EME2000", "SC_BODY_1"), "QUATERNION/ANGVEL",
                                    np.column_stack([q[:, [1, 2, 3, 0]],
                                                     np.degrees(quat_rotate(q, w))]),
                                    "ANGVEL_FRAME = EME2000\n"), True),
        "reversed, ANGVEL in EME2000": (_file("2.0", ("SC_BODY_1", "EME2000"),
                                              "QUATERNION/ANGVEL",
                                              np.column_stack([qBN[:, [1, 2, 3, 0]],
                                                               np.degrees(-quat_rotate(q, w))]),
                                              "ANGVEL_FRAME = REF_FRAME_B\n"), True),
        # version 1.0: scalar first, from B to A
        "v1 FIRST B2A": (_file("1.0", ("EME2000", "SC_BODY_1"), "QUATERNION", qBN,
                               "ATTITUDE_DIR = B2A\nQUATERNION_TYPE = FIRST\n"), False),
        "v1 LAST A2B derivative": (_file("1.0", ("EME2000", "SC_BODY_1"),
                                         "QUATERNION/DERIVATIVE",
                                         np.column_stack([q[:, [1, 2, 3, 0]],
                                                          quat_rates(q, w)[:, [1, 2, 3, 0]]]),
                                         "ATTITUDE_DIR = A2B\nQUATERNION_TYPE = LAST\n"), True),
    }
    return cases


@pytest.mark.parametrize("name", ["reversed, ANGVEL in body", "ANGVEL in EME2000",
                                  "reversed, ANGVEL in EME2000", "v1 FIRST B2A",
                                  "v1 LAST A2B derivative"])
def test_other_directions_and_versions_come_back_as_q_NB(tmp_path, name):
    rng = np.random.default_rng(7)
    truth = random_attitude(rng, 3)
    text, has_w = _other_conventions(truth.q, truth.omega)[name]
    (tmp_path / "c.aem").write_text(text)
    a = polhode.read_aem(tmp_path / "c.aem")
    sign = np.sign(np.sum(a.q * truth.q, axis=1))[:, None]
    assert np.max(np.abs(a.q * sign - truth.q)) <= 2 * EPS
    if has_w:
        assert np.max(np.abs(a.omega - truth.omega)) <= 4 * EPS
    else:
        assert a.omega is None
    assert (a.segments[0].reference_frame, a.segments[0].body_frame) == ("EME2000", "SC_BODY_1")


def test_euler_angles_are_polhodes_intrinsic_sequence(tmp_path):
    # ZXZ = "313" from A to B: C_BA = R3(a3) R1(a2) R3(a1), polhode's convention
    angles = np.array([[30.0, 40.0, 50.0]])
    (tmp_path / "e.aem").write_text(_file("2.0", ("EME2000", "SC_BODY_1"), "EULER_ANGLE", angles,
                                          "EULER_ROT_SEQ = ZXZ\n",
                                          times=("2020-01-01T00:00:00",) * 2))
    a = polhode.read_aem(tmp_path / "e.aem")
    assert np.allclose(a.euler("313")[0], np.radians(angles[0]), rtol=0, atol=1e-15)


def test_epoch_argument_and_segments_in_other_time_systems(tmp_path):
    att = attitude([0.0, 1.0], [[1.0, 0, 0, 0]] * 2)
    text = aem.format_aem(att, epoch="2020-01-01T00:00:00", time_system="UTC")
    tt = aem.format_aem(att, epoch="2020-01-01T00:01:09.184", time_system="TT")   # = UTC + 69.184
    both = text + tt.split("\n\n", 1)[1]
    (tmp_path / "two.aem").write_text(both)
    a = polhode.read_aem(tmp_path / "two.aem")
    assert a.t.tolist() == [0.0, 1.0, 0.0, 1.0]          # TT = TAI + 32.184 s = UTC + 69.184 s
    b = polhode.read_aem(tmp_path / "two.aem", epoch=datetime.datetime(2019, 12, 31, 23, 59, 59))
    assert b.t.tolist() == [1.0, 2.0, 1.0, 2.0]
    with pytest.raises(ValueError, match="epoch: 'soon' is not a CCSDS time"):
        polhode.read_aem(tmp_path / "two.aem", epoch="soon")
    tdb = aem.format_aem(att, epoch="2020-01-01T00:00:00", time_system="TDB")
    (tmp_path / "mixed.aem").write_text(text + tdb.split("\n\n", 1)[1])
    with pytest.raises(aem.AemFormatError, match="line 33: TIME_SYSTEM TDB and the first "
                                                 "segment's UTC are not on one time axis"):
        polhode.read_aem(tmp_path / "mixed.aem")


# --------------------------------------------------------------------------- malformed files
GOOD = """CCSDS_AEM_VERS = 2.0
CREATION_DATE = 2024-01-01T00:00:00
ORIGINATOR = TEST

META_START
OBJECT_NAME = SAT
OBJECT_ID = 2024-001A
REF_FRAME_A = EME2000
REF_FRAME_B = SC_BODY_1
TIME_SYSTEM = UTC
START_TIME = 2024-01-01T00:00:00
STOP_TIME = 2024-01-01T00:00:02
ATTITUDE_TYPE = QUATERNION/ANGVEL
ANGVEL_FRAME = SC_BODY_1
META_STOP

DATA_START
2024-01-01T00:00:00 0 0 0 1 0 0 1
2024-01-01T00:00:01 0 0 0.0087265354983739 0.9999619230641713 0 0 1
2024-01-01T00:00:02 0 0 0.0174524064372835 0.9998476951563913 0 0 1
DATA_STOP
"""


def _edit(old, new, count=1):
    assert old in GOOD
    return GOOD.replace(old, new, count)


MALFORMED = [
    ("", 1, "empty file"),
    (_edit("CCSDS_AEM_VERS = 2.0", "CCSDS_OEM_VERS = 2.0"), 1, "the first line of an AEM is"),
    (_edit("CCSDS_AEM_VERS = 2.0", "CCSDS_AEM_VERS = 3.0"), 1, "versions 2.0 and 1.0, got '3.0'"),
    (_edit("ORIGINATOR = TEST\n", ""), 4, "the header has no ORIGINATOR"),
    (_edit("ORIGINATOR = TEST", "ORIGINATOR = TEST\nAUTHOR = ME"), 4,
     "AUTHOR is not an AEM 2.0 header keyword"),
    (_edit("ORIGINATOR = TEST", "ORIGINATOR = TEST\nORIGINATOR = ME"), 4, "ORIGINATOR given twice"),
    (_edit("CREATION_DATE = 2024-01-01T00:00:00", "CREATION_DATE = 2024-01-01"), 2,
     "CREATION_DATE: '2024-01-01' is not a CCSDS time"),
    (_edit("OBJECT_NAME", "object_name"), 6, "keywords are upper case"),
    (_edit("OBJECT_ID = 2024-001A", "OBJECT_ID ="), 7, "OBJECT_ID has no value"),
    (_edit("OBJECT_ID = 2024-001A", "OBJECT_ID 2024-001A"), 7, "expected 'KEYWORD = value'"),
    (_edit("REF_FRAME_B = SC_BODY_1\n", ""), 14, "the metadata block has no REF_FRAME_B"),
    (_edit("REF_FRAME_B = SC_BODY_1", "REF_FRAME_B = SC_BODY_1\nATTITUDE_DIR = A2B"), 10,
     "ATTITUDE_DIR is an AEM 1.0 keyword, not one of version 2.0"),
    (_edit("OBJECT_ID = 2024-001A", "OBJECT_ID = 2024-001A\nOBJECT_ID = X"), 8, "given twice"),
    (_edit("TIME_SYSTEM = UTC", "TIME_SYSTEM = MET"), 10, "TIME_SYSTEM MET: times relative"),
    (_edit("TIME_SYSTEM = UTC", "TIME_SYSTEM = LOCAL"), 10, "TIME_SYSTEM: expected one of"),
    (_edit("START_TIME = 2024-01-01T00:00:00", "START_TIME = 2024-02-30T00:00:00"), 11,
     "START_TIME: '2024-02-30T00:00:00': no such calendar date"),
    (_edit("STOP_TIME = 2024-01-01T00:00:02", "STOP_TIME = 2023-12-31T00:00:02"), 12,
     "STOP_TIME is before START_TIME"),
    (_edit("ATTITUDE_TYPE = QUATERNION/ANGVEL", "ATTITUDE_TYPE = QUATERNION/RATE"), 13,
     "ATTITUDE_TYPE: expected one of the AEM 2.0 types"),
    (_edit("ANGVEL_FRAME = SC_BODY_1\n", ""), 14, "QUATERNION/ANGVEL needs ANGVEL_FRAME"),
    (_edit("ANGVEL_FRAME = SC_BODY_1", "ANGVEL_FRAME = ICRF"), 14,
     "ANGVEL_FRAME names REF_FRAME_A (EME2000) or REF_FRAME_B (SC_BODY_1), got 'ICRF'"),
    (_edit("ATTITUDE_TYPE = QUATERNION/ANGVEL", "ATTITUDE_TYPE = EULER_ANGLE"), 15,
     "EULER_ANGLE needs EULER_ROT_SEQ"),
    (_edit("ANGVEL_FRAME = SC_BODY_1", "ANGVEL_FRAME = SC_BODY_1\nEULER_ROT_SEQ = ZZX"), 15,
     "EULER_ROT_SEQ: three axes"),
    (_edit("ANGVEL_FRAME = SC_BODY_1", "ANGVEL_FRAME = SC_BODY_1\nINTERPOLATION_DEGREE = x"), 15,
     "INTERPOLATION_DEGREE: a positive integer"),
    (_edit("ANGVEL_FRAME = SC_BODY_1", "ANGVEL_FRAME = SC_BODY_1\nINTERPOLATION_METHOD = SPLINE"),
     15, "INTERPOLATION_METHOD: one of LINEAR, HERMITE, LAGRANGE"),
    (_edit("META_STOP\n", ""), 16, "DATA_START inside a metadata block (META_STOP missing)"),
    (_edit("META_STOP\n\nDATA_START", "META_STOP\nCOMMENT x\nDATA_START"), 16,
     "META_STOP is followed by DATA_START"),
    (_edit("2024-01-01T00:00:01 0 0 0.0087265354983739 0.9999619230641713 0 0 1",
           "2024-01-01T00:00:01 0 0 0.0087265354983739 0.9999619230641713 0 0"), 19,
     "QUATERNION/ANGVEL data lines hold an epoch and 7 numbers (Q1 Q2 Q3 QC ANGVEL_X ANGVEL_Y "
     "ANGVEL_Z), this one has 6"),
    (_edit("0.9998476951563913 0 0 1", "0.9998476951563913 0 0 nan"), 20,
     "ANGVEL_Z: expected a finite number, got 'nan'"),
    (_edit("0.9998476951563913 0 0 1", "0.9998476951563913 0 1e999 1"), 20,
     "ANGVEL_Y: expected a finite number, got '1e999'"),
    (_edit("0.9998476951563913 0 0 1", "0.9998476951563913 0 1_0 1"), 20,
     "ANGVEL_Y: expected a finite number, got '1_0'"),
    (_edit("2024-01-01T00:00:00 0 0 0 1 0 0 1", "2024-01-01T00:00:00 0 0 0 0.9 0 0 1"), 18,
     "the quaternion's norm is 0.9, not 1 (within 0.001)"),
    (_edit("2024-01-01T00:00:01 0 0", "2024-01-01T00:00:00 0 0"), 19,
     "epoch 2024-01-01T00:00:00 does not follow the previous line's"),
    (_edit("2024-01-01T00:00:02 0 0", "2024-01-01T00:00:03 0 0"), 20,
     "epoch 2024-01-01T00:00:03 is outside START_TIME .. STOP_TIME"),
    (_edit("2024-01-01T00:00:02 0 0", "2024-01-01T00:00:60 0 0"), 20,
     "epoch: '2024-01-01T00:00:60': no such time of day"),
    (_edit("2024-01-01T00:00:01 0 0", "2024-01-01 00:00:01 0 0"), 19,
     "data lines hold an epoch and 7 numbers"),
    (_edit("DATA_STOP\n", ""), 20, "the file ends inside a data block (no DATA_STOP)"),
    (_edit("DATA_STOP\n", "DATA_STOP\nMORE = 1\n"), 22, "expected META_START (a new segment)"),
    (_edit("2024-01-01T00:00:02 0 0 0.0174524064372835 0.9998476951563913 0 0 1\n",
           "2024-01-01T00:00:02 0 0 0.0174524064372835 0.9998476951563913 0 0 1\nSTOP = 1\n"), 21,
     "expected a data line or DATA_STOP"),
    (GOOD.split("META_START")[0], 3, "no segment"),
    (_edit("DATA_START\n2024-01-01T00:00:00 0 0 0 1 0 0 1\n"
           "2024-01-01T00:00:01 0 0 0.0087265354983739 0.9999619230641713 0 0 1\n"
           "2024-01-01T00:00:02 0 0 0.0174524064372835 0.9998476951563913 0 0 1\n",
           "DATA_START\n"), 18, "a data block holds at least one data line"),
    (_edit("2024-01-01T00:00:00", "1971-01-01T00:00:00", 2).replace(
        "STOP_TIME = 2024", "STOP_TIME = 1971"), 11, "UTC before 1972-01-01"),
    (_edit("REF_FRAME_A = EME2000", "REF_FRAME_A = EME 2000"), 8, "REF_FRAME_A: a frame name"),
]


@pytest.mark.parametrize("text, line, rule", MALFORMED,
                         ids=[f"line{m[1]}-{m[2][:30]}" for m in MALFORMED])
def test_malformed_files_are_refused_by_line_and_rule(tmp_path, text, line, rule):
    (tmp_path / "good.aem").write_text(GOOD)
    assert len(polhode.read_aem(tmp_path / "good.aem")) == 3
    path = tmp_path / "bad.aem"
    path.write_text(text)
    with pytest.raises(aem.AemFormatError) as info:
        polhode.read_aem(path)
    err = info.value
    assert (err.line, err.path) == (line, str(path)), str(err)
    assert rule in err.rule, str(err)
    assert str(err).startswith(f"{path}, line {line}: ")
    assert isinstance(err, ValueError)


def test_a_binary_file_is_refused_with_its_line(tmp_path):
    path = tmp_path / "bin.aem"
    path.write_bytes(GOOD.encode()[:60] + b"\n\xff\xfe\n")
    with pytest.raises(aem.AemFormatError, match=r"line 4: not a text file"):
        polhode.read_aem(path)


def test_v1_keys_and_leap_seconds_by_the_rules(tmp_path):
    v1 = _file("1.0", ("EME2000", "SC_BODY_1"), "QUATERNION", [[1.0, 0, 0, 0]],
               "ATTITUDE_DIR = A2B\n", times=("2020-01-01T00:00:00",) * 2)
    (tmp_path / "v1.aem").write_text(v1)
    with pytest.raises(aem.AemFormatError, match="line 14: ATTITUDE_TYPE QUATERNION needs "
                                                 "QUATERNION_TYPE"):
        polhode.read_aem(tmp_path / "v1.aem")
    (tmp_path / "v1.aem").write_text(v1.replace("ORIGINATOR = T", "ORIGINATOR = T\nMESSAGE_ID = 1"))
    with pytest.raises(aem.AemFormatError, match="line 4: MESSAGE_ID is not an AEM 1.0 header"):
        polhode.read_aem(tmp_path / "v1.aem")
    leap = GOOD.replace("2024-01-01T00:00:0", "2016-12-31T23:59:5").replace(
        "2016-12-31T23:59:52", "2016-12-31T23:59:60")
    (tmp_path / "leap.aem").write_text(leap)
    assert polhode.read_aem(tmp_path / "leap.aem").t.tolist() == [0.0, 1.0, 10.0]
    (tmp_path / "noleap.aem").write_text(leap.replace("2016-12-31", "2015-12-31"))
    with pytest.raises(aem.AemFormatError, match="line 12: STOP_TIME: .*no such time of day"):
        polhode.read_aem(tmp_path / "noleap.aem")


# --------------------------------------------------------------------------- the command line
def test_cli_simulate_writes_the_aem(tmp_path, capsys):
    out, path = str(tmp_path / "run"), tmp_path / "out.aem"
    assert cli.main(["simulate", "-o", out, "--t-final", "1", "--no-plots", "--aem", str(path),
                     "--epoch", "2024-06-01T00:00:00", "--ref-frame", "ICRF"]) == 0
    assert f"wrote {path} (CCSDS AEM 2.0, ICRF -> SC_BODY_1, t = 0 at 2024-06-01T00:00:00 UTC)" \
        in capsys.readouterr().out
    with np.load(os.path.join(out, "trajectory.npz")) as z:
        t, q, omega = z["t"], z["q"], z["omega"]
    back = polhode.read_aem(path)
    assert back.segments[0].metadata["REF_FRAME_A"] == "ICRF"
    assert np.array_equal(back.q, q) and np.max(np.abs(back.t - t)) <= 5e-13
    assert np.all(np.abs(back.omega - omega) <= 2 * EPS * np.abs(omega))


@pytest.mark.parametrize("argv, message", [
    (["--epoch", "2024-01-01T00:00:00"], "--epoch: applies to the AEM file; add --aem PATH"),
    (["--aem", "x.aem", "--epoch", "2024-13-01T00:00:00"], "epoch: '2024-13-01T00:00:00': no "
                                                             "such calendar date"),
    (["--aem", "x.aem", "--time-system", "MET"], "time_system: expected one of"),
])
def test_cli_refuses_bad_aem_options_before_the_run(tmp_path, capsys, argv, message):
    assert cli.main(["simulate", "-o", str(tmp_path / "o"), "--t-final", "1", "-q",
                     "--no-plots", *argv]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


# --------------------------------------------------------------------------- Orekit
IERS_UTC_TAI = """\
 1972  Jan.  1 - 1972  Jul.  1    10s
 1972  Jul.  1 - 1973  Jan.  1    11s
 1973  Jan.  1 - 1974  Jan.  1    12s
 1974  Jan.  1 - 1975  Jan.  1    13s
 1975  Jan.  1 - 1976  Jan.  1    14s
 1976  Jan.  1 - 1977  Jan.  1    15s
 1977  Jan.  1 - 1978  Jan.  1    16s
 1978  Jan.  1 - 1979  Jan.  1    17s
 1979  Jan.  1 - 1980  Jan.  1    18s
 1980  Jan.  1 - 1981  Jul.  1    19s
 1981  Jul.  1 - 1982  Jul.  1    20s
 1982  Jul.  1 - 1983  Jul.  1    21s
 1983  Jul.  1 - 1985  Jul.  1    22s
 1985  Jul.  1 - 1988  Jan.  1    23s
 1988  Jan.  1 - 1990  Jan.  1    24s
 1990  Jan.  1 - 1991  Jan.  1    25s
 1991  Jan.  1 - 1992  Jul.  1    26s
 1992  Jul.  1 - 1993  Jul.  1    27s
 1993  Jul.  1 - 1994  Jul.  1    28s
 1994  Jul.  1 - 1996  Jan.  1    29s
 1996  Jan.  1 - 1997  Jul.  1    30s
 1997  Jul.  1 - 1999  Jan.  1    31s
 1999  Jan.  1 - 2006  Jan.  1    32s
 2006  Jan.  1 - 2009  Jan.  1    33s
 2009  Jan.  1 - 2012  Jul.  1    34s
 2012  Jul.  1 - 2015  Jul.  1    35s
 2015  Jul.  1 - 2017  Jan.  1    36s
 2017  Jan.  1 -                  37s
"""


@pytest.fixture(scope="module")
def orekit(tmp_path_factory):
    """Orekit's CCSDS parser and writer through orekit-jpype, with the one datum they need here:
    the UTC-TAI history (IERS, written above), found by a DirectoryCrawler. EME2000 needs no
    data. Skipped without orekit-jpype or a Java runtime."""
    if shutil.which("java") is None and not os.environ.get("JAVA_HOME"):
        pytest.skip("no Java runtime (Orekit runs on the JVM)")
    orekit_jpype = pytest.importorskip("orekit_jpype", exc_type=ImportError)
    import jpype

    if not jpype.isJVMStarted():
        try:
            orekit_jpype.initVM()
        except Exception as exc:        # noqa: BLE001  (a JVM that does not start: as missing)
            pytest.skip(f"the Java runtime does not start: {exc}")
    from java.io import File
    from org.orekit.data import DataContext, DataSource, DirectoryCrawler
    from org.orekit.files.ccsds.ndm import ParserBuilder, WriterBuilder

    data = tmp_path_factory.mktemp("orekit-data")
    (data / "UTC-TAI.history").write_text(IERS_UTC_TAI)
    DataContext.getDefault().getDataProvidersManager().addProvider(
        DirectoryCrawler(File(str(data))))
    work = tmp_path_factory.mktemp("orekit")

    def parse(path_or_text):
        path = Path(path_or_text) if isinstance(path_or_text, Path) else work / "in.aem"
        if not isinstance(path_or_text, Path):
            path.write_text(path_or_text)
        segments = ParserBuilder().buildAemParser().parseMessage(
            DataSource(File(str(path)))).getSegments()
        out = []
        for seg in segments:
            coords = list(seg.getData().getAngularCoordinates())
            d0 = coords[0].getDate()
            rot = [c.getRotation() for c in coords]
            out.append(SimpleNamespace(
                q=np.array([[r.getQ0(), r.getQ1(), r.getQ2(), r.getQ3()] for r in rot]),
                matrix=np.array([[list(row) for row in r.getMatrix()] for r in rot]),
                omega=np.array([list(c.getRotationRate().toArray()) for c in coords]),
                dt=np.array([c.getDate().durationFrom(d0) for c in coords]),
                utc=[str(c.getDate()) for c in coords], java=seg))
        return out

    def write_kvn(path):
        from java.lang import StringBuilder
        from org.orekit.files.ccsds.ndm.adm.aem import AemWriter
        from org.orekit.files.ccsds.utils.generation import KvnGenerator
        from org.orekit.utils import Constants

        message = ParserBuilder().buildAemParser().parseMessage(DataSource(File(str(path))))
        sb = StringBuilder()
        gen = KvnGenerator(sb, AemWriter.KVN_PADDING_WIDTH, "orekit.aem", Constants.JULIAN_DAY, 0)
        WriterBuilder().buildAemWriter().writeMessage(gen, message)
        return str(sb.toString())

    return SimpleNamespace(parse=parse, write_kvn=write_kvn)


def _aligned(q, ref):
    """``q`` with each row's sign chosen nearest ``ref`` (q and -q are one attitude)."""
    return q * np.where(np.sum(q * ref, axis=1) < 0, -1.0, 1.0)[:, None]


def test_orekit_reads_the_known_rotation_as_polhodes_dcm(orekit, tmp_path):
    # CENTER_NAME = EARTH would make Orekit build the Earth from JPL ephemerides (not in this
    # minimal data set); the attitude does not depend on it
    path = tmp_path / "q90.aem"
    aem.write_aem(attitude([0.0, 1.0, 2.0], [Q90Z] * 3, [[0.01, 0.02, 0.3]] * 3), path,
                  epoch="2016-12-31T23:59:59", center_name=None)
    (seg,) = orekit.parse(path)
    # Orekit's Attitude rotation: the frame transform EME2000 -> spacecraft, matrix = C_BN
    assert np.allclose(seg.matrix, np.broadcast_to([[0, 1, 0], [-1, 0, 0], [0, 0, 1]], (3, 3, 3)),
                       rtol=0, atol=1e-15)
    assert np.allclose(seg.matrix, quat_to_dcm(np.array([Q90Z] * 3)), rtol=0, atol=1e-15)
    assert np.max(np.abs(_aligned(seg.q, np.array([Q90Z] * 3)) - Q90Z)) <= 1e-15
    assert np.max(np.abs(seg.omega - [0.01, 0.02, 0.3])) <= 1e-16       # omega_BN_B, rad/s
    # Orekit's UTC (from the IERS table) counts the leap second polhode wrote
    assert seg.utc == ["2016-12-31T23:59:59.000Z", "2016-12-31T23:59:60.000Z",
                       "2017-01-01T00:00:00.000Z"]
    assert seg.dt.tolist() == [0.0, 1.0, 2.0]


def test_orekit_reads_a_polhode_simulation_to_1e_15(orekit, tmp_path):
    traj = polhode.simulate([10.0, 30.0, 20.0], [0.4, 0.05, 3.0], 60.0, sample_dt=0.5,
                            q0=polhode.attitude.euler_to_quat([0.3, -0.2, 1.0], "321"))
    path = tmp_path / "run.aem"
    traj.to_aem(path, epoch="2024-03-01T12:00:00", center_name=None)
    (seg,) = orekit.parse(path)
    dq = np.max(np.abs(_aligned(seg.q, traj.q) - traj.q))
    dC = np.max(np.abs(seg.matrix - traj.dcm()))
    dw = np.max(np.abs(seg.omega - traj.omega))
    print(f"\nOrekit vs polhode, {len(traj)} samples: max |dq| = {dq:.2e}, max |dC_BN| = {dC:.2e}, "
          f"max |domega| = {dw:.2e} rad/s, max |dt| = {np.max(np.abs(seg.dt - traj.t)):.2e} s")
    assert dq <= 1e-15                        # Orekit normalises q again: <= 1 ulp measured
    # its matrix from q (Hipparchus) and scipy's: entries 2 (qi qj +- q0 qk), each rounded in
    # its own order: a few eps apart (5 eps measured)
    assert dC <= 8 * EPS
    assert dw <= 4 * EPS * np.abs(traj.omega).max()       # deg/s and back
    assert np.max(np.abs(seg.dt - traj.t)) <= 1e-12


@pytest.mark.parametrize("name", sorted(p.name for p in DATA.glob("*.aem")))
def test_polhode_reads_the_published_examples_as_orekit_does(orekit, name):
    text = (DATA / name).read_text()
    ours = polhode.read_aem(DATA / name)
    theirs = orekit.parse(re.sub(r"(?m)^CENTER_NAME.*\n", "", text))
    assert len(theirs) == len(ours.segments)
    for mine, seg in zip(ours.segments, theirs, strict=True):
        assert np.max(np.abs(_aligned(seg.q, mine.q) - mine.q)) <= 4e-16, mine
        # (mine.t - mine.t[0] rounds at ulp(t): the second G-4 segment starts 1.7e6 s on)
        assert np.max(np.abs(seg.dt - (mine.t - mine.t[0]))) <= 4 * EPS * np.abs(mine.t).max()
        if mine.omega is not None:
            assert np.max(np.abs(seg.omega - mine.omega)) <= 1e-16, mine


@pytest.mark.parametrize("name", ["reversed, ANGVEL in body", "v1 FIRST B2A",
                                  "v1 LAST A2B derivative"])
def test_polhode_reads_the_other_conventions_as_orekit_does(orekit, name):
    # (Orekit 13.1 takes a version 2.0 ANGVEL as spacecraft-frame components whatever
    # ANGVEL_FRAME says; polhode writes them in SC_BODY_1, where the two agree)
    truth = random_attitude(np.random.default_rng(3), 3)
    text, has_w = _other_conventions(truth.q, truth.omega)[name]
    (seg,) = orekit.parse(text)
    assert np.max(np.abs(_aligned(seg.q, truth.q) - truth.q)) <= 4e-16
    if has_w:
        assert np.max(np.abs(seg.omega - truth.omega)) <= 4 * EPS


def test_orekit_written_aem_reads_back_in_polhode(orekit, tmp_path):
    truth = random_attitude(np.random.default_rng(5), 9)
    path = tmp_path / "mine.aem"
    aem.write_aem(truth, path, epoch="2020-02-29T23:59:58", center_name=None)
    (tmp_path / "orekit.aem").write_text(orekit.write_kvn(path))
    back = polhode.read_aem(tmp_path / "orekit.aem")
    assert np.max(np.abs(_aligned(back.q, truth.q) - truth.q)) <= 4e-16
    assert np.max(np.abs(back.omega - truth.omega)) <= 4 * EPS
    assert np.max(np.abs(back.t - truth.t)) <= 1e-12
    assert back.epoch.startswith("2020-02-29T23:59:58")
