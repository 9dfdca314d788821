"""CCSDS Attitude Ephemeris Messages (AEM): polhode's attitude into GMAT, STK and Orekit, and
theirs back into polhode.

An AEM (CCSDS 504.0-B-2, *Attitude Data Messages*, version 2.0, 2024, section 4) is a text file
(KVN, keyword = value) of a header, then one or more segments, each a metadata block
(``META_START`` .. ``META_STOP``) and a data block (``DATA_START`` .. ``DATA_STOP``) of lines
``epoch value value ...``.

Quaternion convention (``docs/conventions.md``, "CCSDS AEM quaternions"):

* CCSDS writes ``Q1 Q2 Q3 QC``: **scalar last**, and the quaternion rotates frame A
  (``REF_FRAME_A``) **to** frame B (``REF_FRAME_B``): ``QC = cos(phi/2)``,
  ``(Q1, Q2, Q3) = e sin(phi/2)`` for the rotation by ``phi`` about ``e`` that carries A's triad
  onto B's (CCSDS 504.0-B-2 annex on attitude representations; ADM v1 had a
  ``QUATERNION_TYPE = FIRST | LAST`` and ``ATTITUDE_DIR = A2B | B2A``, version 2.0 fixed both).
* polhode's ``q_NB = [q0, q1, q2, q3]`` carries N's triad onto B's (``R(q) = C_NB``). With
  ``REF_FRAME_A = EME2000`` (N) and ``REF_FRAME_B = SC_BODY_1`` (B) the CCSDS quaternion is the
  same rotation, so ``[Q1, Q2, Q3, QC] = [q1, q2, q3, q0]``: only the scalar moves. Orekit reads
  it as ``Rotation(QC, Q1, Q2, Q3)``, the frame transform from EME2000 to the spacecraft frame,
  whose matrix is polhode's ``C_BN`` (checked against Orekit's parser in ``tests/test_aem.py``).
* ``QUATERNION/ANGVEL`` adds ``ANGVEL_X ANGVEL_Y ANGVEL_Z``: the angular velocity of frame B
  relative to frame A in deg/s, in the components of ``ANGVEL_FRAME`` (A or B). polhode writes
  ``omega_BN_B`` (its ``omega``) converted to deg/s, with ``ANGVEL_FRAME = SC_BODY_1``.

Time: every epoch is a calendar time in the segment's ``TIME_SYSTEM``. polhode's ``t`` is in SI
seconds from an epoch that the user gives (``epoch``); without one, ``t = 0`` is
2000-01-01T12:00:00 in ``TIME_SYSTEM = TT``, which is J2000.0. In UTC the leap seconds of the
IERS table (:data:`LEAP_SECONDS`, TAI - UTC = 37 s since 2017-01-01) are counted, so a span that
crosses one is written with its ``23:59:60`` second.

>>> import os, pathlib, tempfile
>>> import numpy as np
>>> import polhode
>>> from polhode.attitude import quat_from_axis_angle
>>> traj = polhode.simulate([10.0, 30.0, 20.0], [0.0, 0.0, 0.1], 20.0, sample_dt=5.0,
...                         q0=quat_from_axis_angle([0, 0, 1], np.pi / 2))
>>> path = os.path.join(tempfile.mkdtemp(), "spin.aem")
>>> traj.to_aem(path, epoch="2024-03-01T00:00:00", creation_date="2024-03-01T00:00:00")
>>> lines = pathlib.Path(path).read_text().splitlines()
>>> first = [line for line in lines if line.startswith("2024")][0].split()
>>> first[0]
'2024-03-01T00:00:00.000000000000'
>>> first[1:5]                     # Q1 Q2 Q3 QC: 90 deg about z, scalar last
['0.0000000000000000e+00', '0.0000000000000000e+00', '7.0710678118654746e-01',
 '7.0710678118654757e-01']
>>> first[5:]                      # ANGVEL_X, _Y, _Z: omega_BN_B in deg/s
['0.0000000000000000e+00', '0.0000000000000000e+00', '5.7295779513082330e+00']
>>> back = read_aem(path)
>>> back.t.tolist(), bool(np.array_equal(back.q, traj.q))
([0.0, 5.0, 10.0, 15.0, 20.0], True)
>>> float(np.max(np.abs(back.omega - traj.omega)))
0.0
"""
from __future__ import annotations

import bisect
import datetime as _dt
import math
import os
import re
import tempfile
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, NoReturn

import numpy as np
from scipy.spatial.transform import Rotation

from ._validate import QUAT_NORM_TOL
from ._version import __version__
from .attitude import (
    SEQUENCES,
    dcm_to_euler,
    euler_to_quat,
    omega_from_euler_rates,
    quat_conjugate,
    quat_multiply,
    quat_rotate,
)

__all__ = ["read_aem", "write_aem", "format_aem", "AttitudeEphemeris", "AemSegment",
           "AemFormatError", "LEAP_SECONDS", "J2000_EPOCH"]

#: The epoch of ``t = 0`` when none is given: J2000.0 in ``TIME_SYSTEM = TT``.
J2000_EPOCH = "2000-01-01T12:00:00"

#: TAI - UTC (s) from each date on, IERS Bulletin C (integer steps since 1972-01-01; the last,
#: 37 s, since 2017-01-01; Bulletin C 70 of July 2025: no leap second at the end of 2025).
LEAP_SECONDS = (
    ((1972, 1, 1), 10), ((1972, 7, 1), 11), ((1973, 1, 1), 12), ((1974, 1, 1), 13),
    ((1975, 1, 1), 14), ((1976, 1, 1), 15), ((1977, 1, 1), 16), ((1978, 1, 1), 17),
    ((1979, 1, 1), 18), ((1980, 1, 1), 19), ((1981, 7, 1), 20), ((1982, 7, 1), 21),
    ((1983, 7, 1), 22), ((1985, 7, 1), 23), ((1988, 1, 1), 24), ((1990, 1, 1), 25),
    ((1991, 1, 1), 26), ((1992, 7, 1), 27), ((1993, 7, 1), 28), ((1994, 7, 1), 29),
    ((1996, 1, 1), 30), ((1997, 7, 1), 31), ((1999, 1, 1), 32), ((2006, 1, 1), 33),
    ((2009, 1, 1), 34), ((2012, 7, 1), 35), ((2015, 7, 1), 36), ((2017, 1, 1), 37),
)

_MJD0 = _dt.date(1858, 11, 17).toordinal()          # ordinal of MJD 0
_LEAP_MJD = [_dt.date(*d).toordinal() - _MJD0 for d, _ in LEAP_SECONDS]
_LEAP_DAT = [s for _, s in LEAP_SECONDS]
_DAY = 86400

# Time systems polhode converts: the atomic ones by their constant offset from TAI (s, X - TAI;
# UTC through LEAP_SECONDS), the others (TDB, TCB, TCG, UT1) each on its own uniform count.
_ATOMIC = {"UTC": Fraction(0), "TAI": Fraction(0), "TT": Fraction(32184, 1000),
           "GPS": Fraction(-19), "GST": Fraction(-19), "QZSST": Fraction(-19),
           "BDT": Fraction(-33)}
_OWN_SCALE = ("TDB", "TCB", "TCG", "UT1")
_READ_TIME_SYSTEMS = tuple(_ATOMIC) + _OWN_SCALE
_WRITE_TIME_SYSTEMS = ("UTC", "TAI", "TT", "GPS", "TDB", "TCB", "TCG")

_TIME = re.compile(r"(\d{4})-(?:(\d{2})-(\d{2})|(\d{3}))T(\d{2}):(\d{2}):(\d{2})(?:\.(\d*))?Z?")
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_KV = re.compile(r"([A-Za-z][A-Za-z0-9_]*)\s*=\s*(.*?)")
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_\-]*")
#: Spacecraft frames of the SANA registry (and Orekit's SpacecraftBodyFrame): SC_BODY_1, ...
_SPACECRAFT_FRAME = re.compile(
    r"(?:ACC|ACTUATOR|AST|CSS|DSS|ESA|GYRO|GYRO_FRAME|IMU|IMU_FRAME|INSTRUMENT|MTA|RW|SA|SC_BODY|"
    r"SENSOR|STARTRACKER|TAM)(?:_[A-Z0-9]+)?", re.IGNORECASE)


class AemFormatError(ValueError):
    """A malformed AEM file: ``path``, the 1-based ``line`` and the ``rule`` it broke."""

    def __init__(self, path: str, line: int, rule: str):
        self.path, self.line, self.rule = path, line, rule
        super().__init__(f"{path}, line {line}: {rule}")


class _TimeError(ValueError):
    """A time string or span that polhode cannot place (the caller adds where)."""


# --------------------------------------------------------------------------- time arithmetic
def _dat(mjd: int) -> int:
    """TAI - UTC (s) on the UTC day ``mjd``."""
    k = bisect.bisect_right(_LEAP_MJD, mjd) - 1
    if k < 0:
        raise _TimeError("UTC before 1972-01-01 had fractional TAI - UTC steps; polhode counts "
                         "UTC from 1972 on (give the time in TAI or TT)")
    return _LEAP_DAT[k]


def _day_length(mjd: int) -> int:
    """Seconds in the UTC day ``mjd``: 86400, or 86401 when a leap second ends it."""
    return _DAY + _dat(mjd + 1) - _dat(mjd)


def _parse_time(text: str, system: str) -> Fraction:
    """The instant ``text`` (CCSDS ``YYYY-MM-DDThh:mm:ss[.d...]`` or ``YYYY-DDDThh:mm:ss[.d...]``)
    of time system ``system`` as an exact count of seconds from MJD 0: TAI seconds for UTC
    (``86400 MJD + seconds of day + (TAI - UTC)``), the system's own seconds otherwise."""
    m = _TIME.fullmatch(text.strip())
    if m is None:
        raise _TimeError(f"{text!r} is not a CCSDS time YYYY-MM-DDThh:mm:ss[.d...] or "
                         "YYYY-DDDThh:mm:ss[.d...]")
    year, month, day, doy, hh, mm, ss, frac = m.groups()
    try:
        if doy is not None:
            first = _dt.date(int(year), 1, 1)
            date = first + _dt.timedelta(days=int(doy) - 1)
            if not 1 <= int(doy) or date.year != first.year:
                raise ValueError
        else:
            date = _dt.date(int(year), int(month), int(day))
    except (ValueError, OverflowError):
        raise _TimeError(f"{text!r}: no such calendar date") from None
    h, mi, s = int(hh), int(mm), int(ss)
    mjd = date.toordinal() - _MJD0
    leap = system == "UTC" and h == 23 and mi == 59 and s == 60 and _day_length(mjd) > _DAY
    if h > 23 or mi > 59 or (s > 59 and not leap):
        raise _TimeError(f"{text!r}: no such time of day (hh <= 23, mm <= 59, ss <= 59; "
                         "ss = 60 only in the leap second of a UTC day that has one)")
    sod = Fraction(h * 3600 + mi * 60 + s)
    if frac:
        sod += Fraction(int(frac), 10 ** len(frac))
    count = mjd * _DAY + sod
    return count + _dat(mjd) if system == "UTC" else count


def _tai_family(count: Fraction, system: str) -> tuple[str, Fraction]:
    """A count of :func:`_parse_time` on a common axis: TAI seconds for the atomic systems."""
    if system in _ATOMIC:
        return "TAI", count - (_ATOMIC[system] if system != "UTC" else 0)
    return system, count


def _format_time(units: int, scale: int, digits: int, system: str) -> str:
    """The calendar string of the count ``units / scale`` s (from MJD 0, as :func:`_parse_time`
    returns it) in ``system``, with ``digits`` decimals of the second."""
    if system == "UTC":
        mjd = (units // scale - 37) // _DAY
        while True:
            sod = units - (mjd * _DAY + _dat(mjd)) * scale
            if sod < 0:
                mjd -= 1
            elif sod >= _day_length(mjd) * scale:
                mjd += 1
            else:
                break
    else:
        mjd, sod = divmod(units, _DAY * scale)
    try:
        date = _dt.date.fromordinal(mjd + _MJD0)
    except (ValueError, OverflowError):
        raise _TimeError("a time outside the years 1..9999") from None
    whole, frac = divmod(sod, scale)
    if whole >= _DAY:                       # the leap second 23:59:60 of a UTC day
        h, mi, s = 23, 59, 60 + whole - _DAY
    else:
        h, rest = divmod(whole, 3600)
        mi, s = divmod(rest, 60)
    out = f"{date.year:04d}-{date.month:02d}-{date.day:02d}T{h:02d}:{mi:02d}:{s:02d}"
    return out + (f".{frac:0{digits}d}" if digits else "")


def _epoch_text(epoch: Any) -> str:
    """A user's ``epoch``: a CCSDS time string or a naive ``datetime`` (taken in the file's
    TIME_SYSTEM)."""
    if isinstance(epoch, _dt.datetime):
        if epoch.tzinfo is not None:
            raise ValueError(f"epoch: give a naive datetime (it is taken in time_system), got "
                             f"{epoch!r}")
        return epoch.strftime("%Y-%m-%dT%H:%M:%S") + f".{epoch.microsecond:06d}"
    if isinstance(epoch, str):
        return epoch.strip()
    raise ValueError(f"epoch: expected a time 'YYYY-MM-DDThh:mm:ss[.fff]' or a datetime, got "
                     f"{epoch!r}")


# --------------------------------------------------------------------------- attitude types
#: ATTITUDE_TYPE -> the data columns after the epoch (CCSDS 504.0-B-2 section 4, AEM data).
_COLUMNS = {
    "QUATERNION": ("Q1", "Q2", "Q3", "QC"),
    "QUATERNION/DERIVATIVE": ("Q1", "Q2", "Q3", "QC", "Q1_DOT", "Q2_DOT", "Q3_DOT", "QC_DOT"),
    "QUATERNION/ANGVEL": ("Q1", "Q2", "Q3", "QC", "ANGVEL_X", "ANGVEL_Y", "ANGVEL_Z"),
    "QUATERNION/RATE": ("Q1", "Q2", "Q3", "QC", "X_RATE", "Y_RATE", "Z_RATE"),
    "EULER_ANGLE": ("ANGLE_1", "ANGLE_2", "ANGLE_3"),
    "EULER_ANGLE/DERIVATIVE": ("ANGLE_1", "ANGLE_2", "ANGLE_3",
                               "ANGLE_1_DOT", "ANGLE_2_DOT", "ANGLE_3_DOT"),
    "EULER_ANGLE/ANGVEL": ("ANGLE_1", "ANGLE_2", "ANGLE_3", "ANGVEL_X", "ANGVEL_Y", "ANGVEL_Z"),
    "EULER_ANGLE/RATE": ("ANGLE_1", "ANGLE_2", "ANGLE_3", "X_RATE", "Y_RATE", "Z_RATE"),
    "SPIN": ("SPIN_ALPHA", "SPIN_DELTA", "SPIN_ANGLE", "SPIN_ANGLE_VEL"),
    "SPIN/NUTATION": ("SPIN_ALPHA", "SPIN_DELTA", "SPIN_ANGLE", "SPIN_ANGLE_VEL",
                      "NUTATION", "NUTATION_PER", "NUTATION_PHASE"),
    "SPIN/NUTATION_MOM": ("SPIN_ALPHA", "SPIN_DELTA", "SPIN_ANGLE", "SPIN_ANGLE_VEL",
                          "MOMENTUM_ALPHA", "MOMENTUM_DELTA", "NUTATION_VEL"),
}
_TYPES = {
    "1.0": ("QUATERNION", "QUATERNION/DERIVATIVE", "QUATERNION/RATE", "EULER_ANGLE",
            "EULER_ANGLE/RATE", "SPIN", "SPIN/NUTATION"),
    "2.0": ("QUATERNION", "QUATERNION/DERIVATIVE", "QUATERNION/ANGVEL", "EULER_ANGLE",
            "EULER_ANGLE/DERIVATIVE", "EULER_ANGLE/ANGVEL", "SPIN", "SPIN/NUTATION",
            "SPIN/NUTATION_MOM"),
}
_HEADER_KEYS = {"1.0": ("CREATION_DATE", "ORIGINATOR"),
                "2.0": ("CREATION_DATE", "ORIGINATOR", "MESSAGE_ID")}
_META_COMMON = ("OBJECT_NAME", "OBJECT_ID", "CENTER_NAME", "REF_FRAME_A", "REF_FRAME_B",
                "TIME_SYSTEM", "START_TIME", "USEABLE_START_TIME", "USEABLE_STOP_TIME",
                "STOP_TIME", "ATTITUDE_TYPE", "EULER_ROT_SEQ", "INTERPOLATION_METHOD",
                "INTERPOLATION_DEGREE")
_META_KEYS = {"1.0": _META_COMMON + ("ATTITUDE_DIR", "QUATERNION_TYPE", "RATE_FRAME"),
              "2.0": _META_COMMON + ("ANGVEL_FRAME",)}
_META_REQUIRED = {"1.0": ("OBJECT_NAME", "OBJECT_ID", "REF_FRAME_A", "REF_FRAME_B",
                          "ATTITUDE_DIR", "TIME_SYSTEM", "START_TIME", "STOP_TIME",
                          "ATTITUDE_TYPE"),
                  "2.0": ("OBJECT_NAME", "OBJECT_ID", "REF_FRAME_A", "REF_FRAME_B",
                          "TIME_SYSTEM", "START_TIME", "STOP_TIME", "ATTITUDE_TYPE")}
_INTERPOLATION = ("LINEAR", "HERMITE", "LAGRANGE")
#: A quaternion whose norm is within this of 1 is unit to round-off (a normalised float
#: quaternion is within ~2 eps): written and read as it is, so a round trip keeps it bit for bit.
_UNIT_TOL = 1e-15


def _rot_seq(text: str) -> str | None:
    """``EULER_ROT_SEQ`` (``"ZXZ"`` in version 2.0, ``"313"`` in 1.0) as polhode's ``"313"``."""
    s = text.strip().upper().translate(str.maketrans("XYZ", "123"))
    return s if s in SEQUENCES else None


def _is_spacecraft_frame(name: str) -> bool:
    return _SPACECRAFT_FRAME.fullmatch(name.strip()) is not None


# --------------------------------------------------------------------------- the result
@dataclass(eq=False)
class AemSegment:
    """One segment of an AEM: its metadata and its data, converted to polhode's conventions.

    Attributes
    ----------
    metadata : dict of str to str
        The metadata block's keywords and values as written (``COMMENT`` lines in
        ``comments``).
    comments : list of str
        The ``COMMENT`` lines of the metadata block, then those of the data block.
    epochs : list of str
        The epochs of the data lines, as written, in ``metadata["TIME_SYSTEM"]``.
    t : ndarray, shape (n,)
        s from the epoch of the :class:`AttitudeEphemeris` (its ``epoch``), SI seconds.
    q : ndarray, shape (n, 4)
        ``q_NB`` scalar first (polhode's convention, ``R(q) = C_NB``), N the reference frame and
        B the spacecraft frame (see ``reference_frame``, ``body_frame``); unit norm.
    omega : ndarray, shape (n, 3), or None
        ``omega_BN_B`` in rad/s where the data carry an angular velocity or the derivatives
        it follows from (``QUATERNION/ANGVEL``, ``QUATERNION/DERIVATIVE``,
        ``EULER_ANGLE/ANGVEL``, ``EULER_ANGLE/DERIVATIVE``), else None.
    values : ndarray, shape (n, k)
        The numbers of the data lines as written (deg, deg/s, ... as in the file), columns
        ``columns``.
    columns : tuple of str
        The CCSDS names of the data columns after the epoch (``Q1 Q2 Q3 QC ...``).
    line : int
        The line of the segment's ``META_START``.
    """

    metadata: dict[str, str]
    comments: list[str]
    epochs: list[str]
    t: np.ndarray
    q: np.ndarray
    omega: np.ndarray | None
    values: np.ndarray
    columns: tuple[str, ...]
    line: int

    @property
    def attitude_type(self) -> str:
        """``ATTITUDE_TYPE``, upper case."""
        return self.metadata["ATTITUDE_TYPE"].strip().upper()

    @property
    def time_system(self) -> str:
        return self.metadata["TIME_SYSTEM"].strip().upper()

    @property
    def reversed(self) -> bool:
        """True when ``REF_FRAME_A`` is the spacecraft frame (the file's quaternion rotates the
        body to the reference frame; ``q`` is its inverse, q_NB as always)."""
        a, b = self.metadata["REF_FRAME_A"], self.metadata["REF_FRAME_B"]
        return _is_spacecraft_frame(a) and not _is_spacecraft_frame(b)

    @property
    def reference_frame(self) -> str:
        """The frame N of ``q`` (``REF_FRAME_A``, or ``REF_FRAME_B`` when ``reversed``)."""
        return self.metadata["REF_FRAME_B" if self.reversed else "REF_FRAME_A"]

    @property
    def body_frame(self) -> str:
        """The frame B of ``q`` (``REF_FRAME_B``, or ``REF_FRAME_A`` when ``reversed``)."""
        return self.metadata["REF_FRAME_A" if self.reversed else "REF_FRAME_B"]

    def __len__(self) -> int:
        return self.t.shape[0]

    def __repr__(self) -> str:
        return (f"AemSegment({self.metadata.get('OBJECT_NAME', '')!r}, {self.attitude_type}, "
                f"{self.reference_frame} -> {self.body_frame}, {len(self)} lines from "
                f"{self.epochs[0]} {self.time_system})")


@dataclass(eq=False)
class AttitudeEphemeris:
    """An AEM read by :func:`read_aem`: the attitude history of all its segments, trajectory
    style (``t``, ``q``, ``omega``, :meth:`rotation`, :meth:`dcm`, :meth:`euler`), for comparing
    another tool's attitude with a polhode :class:`~polhode.trajectory.Trajectory`.

    Attributes
    ----------
    path : str
    version : str
        ``CCSDS_AEM_VERS``: ``"2.0"`` or ``"1.0"``.
    header : dict of str to str
        ``CREATION_DATE``, ``ORIGINATOR`` and (version 2.0) ``MESSAGE_ID``.
    comments : list of str
        The header's ``COMMENT`` lines.
    segments : list of AemSegment
    epoch : str
        The instant ``t = 0``, a calendar time in ``time_system``: the ``epoch`` given to
        :func:`read_aem`, else the first data line's epoch.
    time_system : str
        The first segment's ``TIME_SYSTEM``.
    t : ndarray, shape (n,)
        s from ``epoch``, the segments one after the other (in file order; segments may
        overlap, so ``t`` need not increase across a segment boundary).
    q : ndarray, shape (n, 4)
        ``q_NB`` scalar first, unit norm (see :class:`AemSegment`).
    omega : ndarray, shape (n, 3), or None
        ``omega_BN_B`` (rad/s) when every segment has it, else None.
    """

    path: str
    version: str
    header: dict[str, str]
    comments: list[str]
    segments: list[AemSegment]
    epoch: str
    time_system: str
    t: np.ndarray = field(init=False)
    q: np.ndarray = field(init=False)
    omega: np.ndarray | None = field(init=False)

    def __post_init__(self):
        self.t = np.concatenate([s.t for s in self.segments])
        self.q = np.concatenate([s.q for s in self.segments])
        rates = [s.omega for s in self.segments if s.omega is not None]
        self.omega = np.concatenate(rates) if len(rates) == len(self.segments) else None

    def __len__(self) -> int:
        return self.t.shape[0]

    def __repr__(self) -> str:
        return (f"AttitudeEphemeris({os.path.basename(self.path)!r}, version {self.version}, "
                f"{len(self.segments)} segment(s), {len(self)} lines, t = 0 at {self.epoch} "
                f"{self.time_system})")

    @property
    def object_name(self) -> str:
        """The first segment's ``OBJECT_NAME``."""
        return self.segments[0].metadata["OBJECT_NAME"]

    def rotation(self) -> Rotation:
        """scipy ``Rotation`` stack of ``C_NB`` (active: body axes -> reference axes), as
        :meth:`polhode.trajectory.Trajectory.rotation`."""
        return Rotation.from_quat(self.q, scalar_first=True)

    def dcm(self) -> np.ndarray:
        """``C_BN`` (n, 3, 3) mapping reference-frame components to body components."""
        return np.transpose(self.rotation().as_matrix(), (0, 2, 1))

    def euler(self, seq: str = "321") -> np.ndarray:
        """Euler angles (n, 3) of the intrinsic sequence ``seq`` (rad), in sequence order, of B
        relative to N, as :meth:`polhode.trajectory.Trajectory.euler`."""
        return dcm_to_euler(self.dcm(), seq)


# --------------------------------------------------------------------------- reading
def read_aem(path: str | os.PathLike, *, epoch: str | _dt.datetime | None = None
             ) -> AttitudeEphemeris:
    """Read a CCSDS Attitude Ephemeris Message (KVN, version 2.0 or 1.0), every segment.

    Each segment's attitude becomes polhode's ``q_NB`` (scalar first; N the reference frame,
    B the spacecraft frame, whichever of ``REF_FRAME_A`` / ``REF_FRAME_B`` it is), and its
    rates, where the data carry them, ``omega_BN_B`` in rad/s (docs/aem.md, "Reading").

    Parameters
    ----------
    path : str or os.PathLike
        The ``.aem`` file (KVN text).
    epoch : str or datetime, optional
        The instant ``t = 0`` of the result, a calendar time in the first segment's
        ``TIME_SYSTEM`` (e.g. the epoch a polhode run was written with, to compare the two
        on one time axis). Default: the first data line's epoch.

    Returns
    -------
    AttitudeEphemeris
        ``t`` (n,) s, ``q`` (n, 4), ``omega`` (n, 3) rad/s or None, ``segments``.

    Raises
    ------
    AemFormatError
        (a ``ValueError``) a malformed file, with its line number and the rule it broke:
        a keyword out of place, unknown, repeated or missing; a data line with the wrong
        number of values or a value that is not a finite number; a quaternion whose norm is
        not 1 (within ``QUAT_NORM_TOL``); epochs that do not increase or leave
        ``START_TIME .. STOP_TIME``; a time that is not a calendar time; ``TIME_SYSTEM``
        MET, MRT, SCLK or GMST (their epoch or clock is not in the file). Every
        ``ATTITUDE_TYPE`` of the standard is read; the ``SPIN`` types and the version 1.0
        ``/RATE`` types give ``omega = None`` (their rates are not an angular velocity; they
        are in ``values``).

    Notes
    -----
    Data lines: ``QUATERNION`` (``Q1 Q2 Q3 QC``: scalar last, rotation from A to B),
    ``/DERIVATIVE`` (``dQ/dt`` in 1/s: ``omega = 2 vec(q* ⊗ dq/dt)``), ``/ANGVEL`` (the rate of
    B relative to A, deg/s, in ``ANGVEL_FRAME`` components); ``EULER_ANGLE`` (deg, the
    intrinsic sequence ``EULER_ROT_SEQ`` from A to B, ``C_BA = R_k(a3) R_j(a2) R_i(a1)``,
    polhode's own sense), ``/DERIVATIVE`` (angle rates, deg/s, through
    :func:`polhode.attitude.omega_from_euler_rates`); ``SPIN`` (right ascension ``alpha`` and
    declination ``delta`` of B's z axis and the spin angle ``phi``, deg: the ``"313"`` angles
    ``(alpha + 90, 90 - delta, phi)``, as Orekit reads them). CCSDS 504.0-B-2 section 4 and
    annex; version 1.0 (CCSDS 504.0-B-1): ``QUATERNION_TYPE``, ``ATTITUDE_DIR`` honoured.

    >>> import os, pathlib, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "two.aem")
    >>> _ = pathlib.Path(path).write_text('''CCSDS_AEM_VERS = 2.0
    ... CREATION_DATE = 2024-01-01T00:00:00
    ... ORIGINATOR = DOCS
    ... META_START
    ... OBJECT_NAME = SAT
    ... OBJECT_ID = 2024-001A
    ... REF_FRAME_A = EME2000
    ... REF_FRAME_B = SC_BODY_1
    ... TIME_SYSTEM = UTC
    ... START_TIME = 2016-12-31T23:59:59
    ... STOP_TIME = 2017-01-01T00:00:00
    ... ATTITUDE_TYPE = QUATERNION
    ... META_STOP
    ... DATA_START
    ... 2016-12-31T23:59:59 0 0 0.7071067811865476 0.7071067811865476
    ... 2016-12-31T23:59:60 0 0 0 1
    ... 2017-01-01T00:00:00 0 0 0 -1
    ... DATA_STOP
    ... ''')
    >>> att = read_aem(path)
    >>> att.t.tolist()              # the leap second is a second
    [0.0, 1.0, 2.0]
    >>> att.q[0].round(12).tolist(), att.omega is None    # 90 deg about z: scalar first again
    ([0.707106781187, 0.0, 0.0, 0.707106781187], True)
    """
    p = os.fspath(path)
    with open(p, "rb") as f:
        raw = f.read()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise AemFormatError(p, raw[:exc.start].count(b"\n") + 1,
                             "not a text file (a KVN AEM is ASCII)") from None
    return _Parser(p, text).parse(epoch)


class _Parser:
    """The KVN state machine of an AEM: header, then segments (metadata, data)."""

    def __init__(self, path: str, text: str):
        self.path = path
        self.lines = [(n, s.strip()) for n, s in enumerate(text.split("\n"), start=1)
                      if s.strip()]
        self.last = self.lines[-1][0] if self.lines else 1       # the last line with text

    def fail(self, line: int, rule: str) -> NoReturn:
        raise AemFormatError(self.path, line, rule)

    def kv(self, n: int, s: str, block: str) -> tuple[str, str]:
        if s == "COMMENT" or (s.startswith("COMMENT") and s[7].isspace()):
            return "COMMENT", s[7:].strip()
        m = _KV.fullmatch(s)
        if m is None:
            self.fail(n, f"expected 'KEYWORD = value' in the {block}, got {s[:60]!r}")
        key, value = m.group(1), m.group(2)
        if key != key.upper():
            self.fail(n, f"keywords are upper case (CCSDS 502/504 KVN): {key!r}")
        if not value:
            self.fail(n, f"{key} has no value")
        return key, value

    # ----- the message
    def parse(self, epoch) -> AttitudeEphemeris:
        if not self.lines:
            self.fail(1, "empty file: an AEM starts with 'CCSDS_AEM_VERS = 2.0'")
        n, s = self.lines[0]
        m = _KV.fullmatch(s)
        if m is None or m.group(1) != "CCSDS_AEM_VERS":
            self.fail(n, "the first line of an AEM is 'CCSDS_AEM_VERS = 2.0' (or 1.0)")
        try:
            version = f"{float(m.group(2)):.1f}"
        except ValueError:
            version = m.group(2)
        if version not in _TYPES:
            self.fail(n, f"CCSDS_AEM_VERS: polhode reads versions 2.0 and 1.0, got "
                         f"{m.group(2)!r}")
        self.version = version
        header: dict[str, str] = {}
        comments: list[str] = []
        i = 1
        while i < len(self.lines) and self.lines[i][1] != "META_START":
            n, s = self.lines[i]
            key, value = self.kv(n, s, "header")
            if key == "COMMENT":
                comments.append(value)
            elif key not in _HEADER_KEYS[version]:
                extra = (" (MESSAGE_ID is a version 2.0 keyword)" if key == "MESSAGE_ID"
                         else "")
                self.fail(n, f"{key} is not an AEM {version} header keyword "
                             f"({', '.join(_HEADER_KEYS[version])}, COMMENT){extra}")
            elif key in header:
                self.fail(n, f"{key} given twice in the header")
            else:
                header[key] = value
                if key == "CREATION_DATE":
                    self.time(n, value, "UTC", "CREATION_DATE", creation=True)
            i += 1
        where = self.lines[i][0] if i < len(self.lines) else self.last
        for key in ("CREATION_DATE", "ORIGINATOR"):
            if key not in header:
                self.fail(where, f"the header has no {key} (required, CCSDS 504.0-B-2 AEM "
                                 "header)")
        if i == len(self.lines):
            self.fail(self.last, "no segment: the header is followed by META_START")
        raw_segments = []
        while i < len(self.lines):
            i, seg = self.segment(i)
            raw_segments.append(seg)
        return self.assemble(header, comments, raw_segments, epoch)

    def time(self, n: int, text: str, system: str, key: str, creation: bool = False):
        try:
            return _parse_time(text, system)
        except _TimeError as exc:
            if creation:        # CREATION_DATE: only its form matters, any date before 1972
                try:
                    return _parse_time(text, "TAI")
                except _TimeError:
                    pass
            self.fail(n, f"{key}: {exc}")

    # ----- one segment
    def segment(self, i: int):
        start, s = self.lines[i]
        if s != "META_START":
            self.fail(start, f"expected META_START (a new segment) or the end of the file, got "
                             f"{s[:60]!r}")
        meta: dict[str, tuple[str, int]] = {}
        comments: list[str] = []
        i += 1
        while True:
            if i == len(self.lines):
                self.fail(self.last, "the file ends inside a metadata block (no META_STOP)")
            n, s = self.lines[i]
            if s == "META_STOP":
                break
            if s in ("DATA_START", "META_START", "DATA_STOP"):
                self.fail(n, f"{s} inside a metadata block (META_STOP missing)")
            key, value = self.kv(n, s, "metadata")
            if key == "COMMENT":
                comments.append(value)
            elif key not in _META_KEYS[self.version]:
                other = "1.0" if self.version == "2.0" else "2.0"
                if key in _META_KEYS[other]:
                    self.fail(n, f"{key} is an AEM {other} keyword, not one of version "
                                 f"{self.version} (CCSDS 504.0-B-2 dropped ATTITUDE_DIR, "
                                 "QUATERNION_TYPE and RATE_FRAME and added ANGVEL_FRAME)")
                self.fail(n, f"{key} is not an AEM {self.version} metadata keyword")
            elif key in meta:
                self.fail(n, f"{key} given twice in one metadata block")
            else:
                meta[key] = (value, n)
            i += 1
        stop = n
        info = self.metadata(meta, stop)
        i += 1
        if i == len(self.lines) or self.lines[i][1] != "DATA_START":
            self.fail(self.lines[i][0] if i < len(self.lines) else self.last,
                      "META_STOP is followed by DATA_START")
        i += 1
        rows: list[tuple[int, str, list[float]]] = []
        while True:
            if i == len(self.lines):
                self.fail(self.last, "the file ends inside a data block (no DATA_STOP)")
            n, s = self.lines[i]
            if s == "DATA_STOP":
                break
            if s == "COMMENT" or (s.startswith("COMMENT") and s[7].isspace()):
                comments.append(s[7:].strip())
            else:
                rows.append(self.data_line(n, s, info))
            i += 1
        if not rows:
            self.fail(n, "a data block holds at least one data line")
        return i + 1, (start, meta, comments, info, rows)

    def metadata(self, meta: dict[str, tuple[str, int]], stop: int) -> dict[str, Any]:
        v = self.version
        for key in _META_REQUIRED[v]:
            if key not in meta:
                self.fail(stop, f"the metadata block has no {key} (required in AEM {v})")
        get = lambda k: meta[k][0].strip()      # noqa: E731
        line = lambda k: meta[k][1]             # noqa: E731
        system = get("TIME_SYSTEM").upper()
        if system not in _READ_TIME_SYSTEMS:
            if system in ("MET", "MRT", "SCLK", "GMST"):
                self.fail(line("TIME_SYSTEM"), f"TIME_SYSTEM {system}: times relative to a "
                          "mission's own epoch or clock, which the file does not hold; polhode "
                          f"reads {', '.join(_READ_TIME_SYSTEMS)}")
            self.fail(line("TIME_SYSTEM"), f"TIME_SYSTEM: expected one of "
                      f"{', '.join(_READ_TIME_SYSTEMS)}, got {get('TIME_SYSTEM')!r}")
        times = {k: self.time(line(k), get(k), system, k)
                 for k in ("START_TIME", "STOP_TIME", "USEABLE_START_TIME", "USEABLE_STOP_TIME")
                 if k in meta}
        if times["STOP_TIME"] < times["START_TIME"]:
            self.fail(line("STOP_TIME"), "STOP_TIME is before START_TIME")
        for k in ("USEABLE_START_TIME", "USEABLE_STOP_TIME"):
            if k in times and not times["START_TIME"] <= times[k] <= times["STOP_TIME"]:
                self.fail(line(k), f"{k} is outside START_TIME .. STOP_TIME")
        if ("USEABLE_START_TIME" in times and "USEABLE_STOP_TIME" in times
                and times["USEABLE_STOP_TIME"] < times["USEABLE_START_TIME"]):
            self.fail(line("USEABLE_STOP_TIME"), "USEABLE_STOP_TIME is before "
                                                 "USEABLE_START_TIME")
        kind = get("ATTITUDE_TYPE").upper()
        if kind not in _TYPES[v]:
            self.fail(line("ATTITUDE_TYPE"), f"ATTITUDE_TYPE: expected one of the AEM {v} "
                      f"types {', '.join(_TYPES[v])}, got {get('ATTITUDE_TYPE')!r}")
        for k in ("REF_FRAME_A", "REF_FRAME_B"):
            if _NAME.fullmatch(get(k)) is None:
                self.fail(line(k), f"{k}: a frame name (letters, digits, '_', '-'), got "
                                   f"{get(k)!r}")
        seq = None
        if "EULER_ROT_SEQ" in meta:
            seq = _rot_seq(get("EULER_ROT_SEQ"))
            if seq is None:
                self.fail(line("EULER_ROT_SEQ"), "EULER_ROT_SEQ: three axes X, Y, Z (or 1, 2, "
                          "3), no axis twice in a row, e.g. ZXZ or ZYX; got "
                          f"{get('EULER_ROT_SEQ')!r}")
        if seq is None and (kind.startswith("EULER") or kind == "QUATERNION/RATE"):
            self.fail(stop, f"ATTITUDE_TYPE {kind} needs EULER_ROT_SEQ")
        angvel_in_a = False
        if "ANGVEL_FRAME" in meta:
            f = get("ANGVEL_FRAME")
            a, b = get("REF_FRAME_A"), get("REF_FRAME_B")
            if f.upper() not in (a.upper(), b.upper(), "REF_FRAME_A", "REF_FRAME_B"):
                self.fail(line("ANGVEL_FRAME"), f"ANGVEL_FRAME names REF_FRAME_A ({a}) or "
                          f"REF_FRAME_B ({b}), got {f!r}")
            angvel_in_a = f.upper() in (a.upper(), "REF_FRAME_A") and a.upper() != b.upper()
        elif kind.endswith("/ANGVEL"):
            self.fail(stop, f"ATTITUDE_TYPE {kind} needs ANGVEL_FRAME (the frame of the "
                            "angular velocity's components)")
        first, b2a = False, False                # version 2.0: scalar last, A to B
        if v == "1.0":
            d = get("ATTITUDE_DIR").upper()
            if d not in ("A2B", "B2A"):
                self.fail(line("ATTITUDE_DIR"), f"ATTITUDE_DIR: A2B or B2A, got {d!r}")
            b2a = d == "B2A"
            if kind.startswith("QUATERNION"):
                if "QUATERNION_TYPE" not in meta:
                    self.fail(stop, f"ATTITUDE_TYPE {kind} needs QUATERNION_TYPE (FIRST or "
                                    "LAST) in AEM 1.0")
                qt = get("QUATERNION_TYPE").upper()
                if qt not in ("FIRST", "LAST"):
                    self.fail(line("QUATERNION_TYPE"), f"QUATERNION_TYPE: FIRST or LAST, got "
                                                       f"{qt!r}")
                first = qt == "FIRST"
        if "INTERPOLATION_METHOD" in meta:
            im = get("INTERPOLATION_METHOD").upper()
            if im not in _INTERPOLATION:
                self.fail(line("INTERPOLATION_METHOD"), f"INTERPOLATION_METHOD: one of "
                          f"{', '.join(_INTERPOLATION)}, got {get('INTERPOLATION_METHOD')!r}")
        if "INTERPOLATION_DEGREE" in meta:
            deg = get("INTERPOLATION_DEGREE")
            if not deg.isdigit() or int(deg) < 1:
                self.fail(line("INTERPOLATION_DEGREE"), f"INTERPOLATION_DEGREE: a positive "
                                                        f"integer, got {deg!r}")
        return {"system": system, "times": times, "kind": kind, "seq": seq, "first": first,
                "b2a": b2a, "angvel_in_a": angvel_in_a, "ncol": len(_COLUMNS[kind])}

    def data_line(self, n: int, s: str, info: dict[str, Any]):
        parts = s.split()
        kind, ncol = info["kind"], info["ncol"]
        if len(parts) != ncol + 1:
            if "=" in s:
                self.fail(n, f"expected a data line or DATA_STOP, got {s[:60]!r}")
            self.fail(n, f"{kind} data lines hold an epoch and {ncol} numbers "
                         f"({' '.join(_COLUMNS[kind])}), this one has {len(parts) - 1}")
        count = self.time(n, parts[0], info["system"], "epoch")
        values = []
        for k, x in enumerate(parts[1:]):
            if _NUMBER.fullmatch(x) is None or not math.isfinite(float(x)):
                self.fail(n, f"{_COLUMNS[kind][k]}: expected a finite number, got {x!r}")
            values.append(float(x))
        return n, parts[0], count, values

    # ----- conversion to polhode's conventions
    def assemble(self, header, comments, raw_segments, epoch) -> AttitudeEphemeris:
        first_system = raw_segments[0][3]["system"]
        if epoch is not None:
            text = _epoch_text(epoch)
            try:
                ref_count = _parse_time(text, first_system)
            except _TimeError as exc:
                raise ValueError(f"epoch: {exc}") from None
            ref_text = text
        else:
            ref_count, ref_text = raw_segments[0][4][0][2], raw_segments[0][4][0][1]
        family, ref = _tai_family(ref_count, first_system)
        segments = []
        for start, meta, seg_comments, info, rows in raw_segments:
            fam, _ = _tai_family(Fraction(0), info["system"])
            if fam != family:
                self.fail(meta["TIME_SYSTEM"][1], f"TIME_SYSTEM {info['system']} and the first "
                          f"segment's {first_system} are not on one time axis (polhode "
                          f"converts between {', '.join(_ATOMIC)} only)")
            t_lo, t_hi = info["times"]["START_TIME"], info["times"]["STOP_TIME"]
            prev = None
            for n, text, count, _ in rows:
                if not t_lo <= count <= t_hi:
                    self.fail(n, f"epoch {text} is outside START_TIME .. STOP_TIME")
                if prev is not None and count <= prev:
                    self.fail(n, f"epoch {text} does not follow the previous line's (epochs "
                                 "increase within a segment)")
                prev = count
            t = np.array([float(_tai_family(c, info["system"])[1] - ref) for _, _, c, _ in rows])
            values = np.array([r[3] for r in rows], dtype=float)
            q, omega = self.attitude(info, values, [r[0] for r in rows])
            seg = AemSegment({k: v for k, (v, _) in meta.items()}, seg_comments,
                             [r[1] for r in rows], t, q, omega, values, _COLUMNS[info["kind"]],
                             start)
            if seg.reversed:
                _finish_reversed(seg)
            segments.append(seg)
        return AttitudeEphemeris(self.path, self.version, header, comments, segments,
                                 ref_text, first_system)

    def attitude(self, info: dict[str, Any], values: np.ndarray, lines: list[int]):
        """``(q_NB, omega_BN_B or None)`` of a segment's data (see :func:`read_aem`)."""
        kind = info["kind"]
        omega_AB = None                      # omega of B relative to A, in B components, rad/s
        if kind.startswith("QUATERNION"):
            raw = values[:, :4]
            q = raw[:, [3, 0, 1, 2]] if not info["first"] else raw.copy()
            norm = np.linalg.norm(q, axis=1)
            bad = np.flatnonzero(~(np.abs(norm - 1.0) <= QUAT_NORM_TOL))
            if bad.size:
                self.fail(lines[bad[0]], f"the quaternion's norm is {norm[bad[0]]:.6g}, not 1 "
                                         f"(within {QUAT_NORM_TOL:g})")
            off = np.abs(norm - 1.0) > _UNIT_TOL      # unit to round-off: kept bit for bit
            q[off] = q[off] / norm[off, None]
            if info["b2a"]:
                q = quat_conjugate(q)
            if kind == "QUATERNION/DERIVATIVE":
                qd = values[:, 4:8]
                qd = qd[:, [3, 0, 1, 2]] if not info["first"] else qd
                if info["b2a"]:
                    qd = quat_conjugate(qd)
                omega_AB = 2.0 * quat_multiply(quat_conjugate(q), qd)[:, 1:]
            elif kind == "QUATERNION/ANGVEL":
                omega_AB = np.radians(values[:, 4:7])
        elif kind.startswith("EULER_ANGLE"):
            angles = np.radians(values[:, :3])
            q = euler_to_quat(angles, info["seq"])
            if kind == "EULER_ANGLE/DERIVATIVE":
                omega_AB = omega_from_euler_rates(angles, np.radians(values[:, 3:6]),
                                                  info["seq"])
            elif kind == "EULER_ANGLE/ANGVEL":
                omega_AB = np.radians(values[:, 3:6])
            if info["b2a"]:
                q = quat_conjugate(q)
        else:                                                   # SPIN, SPIN/NUTATION(_MOM)
            alpha, delta, phi = np.radians(values[:, :3]).T
            q = euler_to_quat(np.column_stack([alpha + 0.5 * np.pi, 0.5 * np.pi - delta, phi]),
                              "313")
            if info["b2a"]:
                q = quat_conjugate(q)
        if omega_AB is not None and info["angvel_in_a"]:
            omega_AB = quat_rotate(quat_conjugate(q), omega_AB)        # A -> B components
        return q, omega_AB


def _finish_reversed(segment: AemSegment) -> None:
    """When ``REF_FRAME_A`` is the spacecraft frame: ``q_NB = q_AB*`` and ``omega_BN_B =
    -C_AB omega_BA_B`` (N = frame B of the file, the body = frame A)."""
    q_AB = segment.q
    segment.q = quat_conjugate(q_AB)
    if segment.omega is not None:
        segment.omega = -quat_rotate(q_AB, segment.omega)


# --------------------------------------------------------------------------- writing
def format_aem(attitude: Any, *, epoch: str | _dt.datetime | None = None,
               time_system: str | None = None, ref_frame: str = "EME2000",
               body_frame: str = "SC_BODY_1", object_name: str | None = None,
               object_id: str = "UNKNOWN", center_name: str | None = "EARTH",
               originator: str = "POLHODE", message_id: str | None = None,
               comment: str | list[str] | None = None, rates: bool | None = None,
               interpolation: str | None = "auto", interpolation_degree: int | None = None,
               creation_date: str | _dt.datetime | None = None, time_digits: int = 12) -> str:
    """The text of a CCSDS AEM version 2.0 (KVN) of an attitude history: one segment.

    Parameters
    ----------
    attitude : Trajectory or AttitudeEphemeris
        Anything with ``t`` (n,) s, ``q`` (n, 4) ``q_NB`` scalar first and ``omega`` (n, 3)
        ``omega_BN_B`` rad/s (or None); a ``spacecraft.name`` gives ``OBJECT_NAME``.
    epoch : str or datetime, optional
        The instant ``t = 0``, a calendar time ``YYYY-MM-DDThh:mm:ss[.fff]`` (or
        ``YYYY-DDDT...``) in ``time_system``. Default: the ``epoch`` of an
        :class:`AttitudeEphemeris`, else :data:`J2000_EPOCH` (2000-01-01T12:00:00), with
        ``time_system`` TT: J2000.0; the file says so in a ``COMMENT``.
    time_system : str, optional
        ``TIME_SYSTEM``: UTC, TAI, TT, GPS, TDB, TCB or TCG. Default: UTC when ``epoch`` is
        given, TT for the default epoch (an :class:`AttitudeEphemeris`: its own).
    ref_frame : str
        ``REF_FRAME_A``, the inertial frame N of ``q`` (default EME2000; ICRF, GCRF, ... as the
        receiving tool names them).
    body_frame : str
        ``REF_FRAME_B``, a spacecraft frame name of the SANA registry (default SC_BODY_1).
    object_name, object_id, center_name, originator, message_id : str
        ``OBJECT_NAME`` (default: the spacecraft's name, else UNKNOWN), ``OBJECT_ID`` (the
        international designator; default UNKNOWN), ``CENTER_NAME`` (default EARTH; None omits
        it), ``ORIGINATOR``, ``MESSAGE_ID`` (omitted by default).
    comment : str or list of str, optional
        ``COMMENT`` lines for the header.
    rates : bool, optional
        ``True``: ``ATTITUDE_TYPE = QUATERNION/ANGVEL`` with ``omega`` in deg/s,
        ``ANGVEL_FRAME = body_frame``; ``False``: ``QUATERNION``. Default: rates when
        ``omega`` exists.
    interpolation : str or None
        ``INTERPOLATION_METHOD``: ``"auto"`` (HERMITE with rates, LAGRANGE without), HERMITE,
        LAGRANGE or LINEAR; None omits it.
    interpolation_degree : int, optional
        ``INTERPOLATION_DEGREE`` (default 7, 1 for LINEAR, at most n - 1).
    creation_date : str or datetime, optional
        ``CREATION_DATE`` (UTC). Default: now.
    time_digits : int
        Decimals of the seconds of each epoch, 0..15 (default 12: 1e-12 s, below the
        round-off of a float ``t`` beyond a few thousand seconds).

    Returns
    -------
    str

    Raises
    ------
    ValueError
        naming the parameter and the rule: a name that is not a frame name, a body frame that
        is not a spacecraft frame, an epoch that is not a calendar time, ``t`` not finite or
        not increasing at ``time_digits`` (two samples with one epoch), ``q`` not unit,
        ``rates=True`` without ``omega``.

    Notes
    -----
    Data lines ``epoch Q1 Q2 Q3 QC [ANGVEL_X ANGVEL_Y ANGVEL_Z]``: ``[q1, q2, q3, q0]`` of
    ``q_NB`` (CCSDS 504.0-B-2: scalar last, rotation from frame A to frame B; module docstring)
    and ``degrees(omega_BN_B)``, 17 significant digits (a float exactly). The signs of ``q``
    are kept as the trajectory has them (continuous in time, which interpolation needs).

    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> att = SimpleNamespace(t=np.array([0.0, 1.0]), q=np.array([[1.0, 0, 0, 0]] * 2),
    ...                       omega=None)
    >>> text = format_aem(att, epoch="2025-06-30T12:00:00", creation_date="2025-06-30T00:00:00")
    >>> print(text)     # doctest: +ELLIPSIS
    CCSDS_AEM_VERS = 2.0
    CREATION_DATE = 2025-06-30T00:00:00
    ORIGINATOR = POLHODE
    <BLANKLINE>
    META_START
    COMMENT polhode ...: Q1 Q2 Q3 QC = q_NB scalar last, rotation EME2000 -> SC_BODY_1
    COMMENT t = 0 of the run is 2025-06-30T12:00:00 UTC
    OBJECT_NAME = UNKNOWN
    OBJECT_ID = UNKNOWN
    CENTER_NAME = EARTH
    REF_FRAME_A = EME2000
    REF_FRAME_B = SC_BODY_1
    TIME_SYSTEM = UTC
    START_TIME = 2025-06-30T12:00:00.000000000000
    STOP_TIME = 2025-06-30T12:00:01.000000000000
    ATTITUDE_TYPE = QUATERNION
    INTERPOLATION_METHOD = LAGRANGE
    INTERPOLATION_DEGREE = 1
    META_STOP
    <BLANKLINE>
    DATA_START
    2025-06-30T12:00:00.000000000000  0.0000000000000000e+00  ...  1.0000000000000000e+00
    2025-06-30T12:00:01.000000000000  0.0000000000000000e+00  ...  1.0000000000000000e+00
    DATA_STOP
    <BLANKLINE>
    """
    # ----- the attitude
    try:
        t = np.array(getattr(attitude, "t", None), dtype=float, ndmin=1)
        q = np.array(getattr(attitude, "q", None), dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"attitude: expected t (n,) in s and q (n, 4), got {exc}") from None
    n = t.shape[0]
    if t.ndim != 1 or n == 0 or not np.all(np.isfinite(t)):
        raise ValueError(f"t: expected a finite (n,) array of times in s, n >= 1, got shape "
                         f"{t.shape}")
    if q.shape != (n, 4) or not np.all(np.isfinite(q)):
        raise ValueError(f"q: expected finite quaternions of shape ({n}, 4), got {q.shape}")
    norm = np.linalg.norm(q, axis=1)
    bad = np.flatnonzero(~(np.abs(norm - 1.0) <= QUAT_NORM_TOL))
    if bad.size:
        raise ValueError(f"q: sample {bad[0]} has norm {norm[bad[0]]:.6g}, not 1 (within "
                         f"{QUAT_NORM_TOL:g})")
    off = np.abs(norm - 1.0) > _UNIT_TOL
    if np.any(off):
        q = q.copy()
        q[off] = q[off] / norm[off, None]
    omega = getattr(attitude, "omega", None)
    if rates is None:
        rates = omega is not None
    if rates:
        if omega is None:
            raise ValueError("rates: True needs an angular velocity, and this attitude has "
                             "omega = None; pass rates=False")
        w = np.array(omega, dtype=float)
        if w.shape != (n, 3) or not np.all(np.isfinite(w)):
            raise ValueError(f"omega: expected finite rates of shape ({n}, 3) in rad/s, got "
                             f"{w.shape}")
    # ----- names
    ref_frame = _name(ref_frame, "ref_frame")
    body_frame = _name(body_frame, "body_frame")
    if not _is_spacecraft_frame(body_frame):
        raise ValueError(f"body_frame: expected a spacecraft frame of the SANA registry "
                         f"(SC_BODY_1, SC_BODY_2, INSTRUMENT_1, ...), got {body_frame!r}")
    if _is_spacecraft_frame(ref_frame):
        raise ValueError(f"ref_frame: expected an inertial (or other reference) frame such as "
                         f"EME2000, ICRF or GCRF, not the spacecraft frame {ref_frame!r}")
    if object_name is None:
        object_name = getattr(getattr(attitude, "spacecraft", None), "name", None) or getattr(
            attitude, "object_name", None) or "UNKNOWN"
    object_name = _text(object_name, "object_name")
    object_id = _text(object_id, "object_id")
    originator = _text(originator, "originator")
    center = None if center_name is None else _text(center_name, "center_name")
    message = None if message_id is None else _text(message_id, "message_id")
    comments = [] if comment is None else [comment] if isinstance(comment, str) else list(comment)
    comments = [_text(c, "comment", empty=True) for c in comments]
    # ----- time
    if isinstance(time_digits, bool) or not isinstance(time_digits, (int, np.integer)) or not (
            0 <= time_digits <= 15):
        raise ValueError(f"time_digits: expected an integer 0..15, got {time_digits!r}")
    default_epoch = epoch is None and getattr(attitude, "epoch", None) is None
    if epoch is None and not default_epoch:
        epoch = attitude.epoch
        if time_system is None:
            time_system = getattr(attitude, "time_system", None)
    if time_system is None:
        time_system = "TT" if default_epoch else "UTC"
    if not isinstance(time_system, str) or time_system.strip().upper() not in _WRITE_TIME_SYSTEMS:
        raise ValueError(f"time_system: expected one of {', '.join(_WRITE_TIME_SYSTEMS)}, got "
                         f"{time_system!r}")
    system = time_system.strip().upper()
    epoch_text = J2000_EPOCH if default_epoch else _epoch_text(epoch)
    try:
        e = _parse_time(epoch_text, system)
    except _TimeError as exc:
        raise ValueError(f"epoch: {exc}") from None
    scale = 10 ** int(time_digits)
    units = [round((e + Fraction(x)) * scale) for x in t.tolist()]
    step = np.flatnonzero(np.diff(np.array(units, dtype=object)) <= 0)
    if step.size:
        k = int(step[0])
        raise ValueError(f"t: AEM epochs increase strictly, and samples {k} and {k + 1} "
                         f"(t = {t[k]!r}, {t[k + 1]!r} s) are not increasing at time_digits="
                         f"{time_digits}")
    try:
        epochs = [_format_time(u, scale, int(time_digits), system) for u in units]
    except _TimeError as exc:
        raise ValueError(f"epoch: epoch + t reaches {exc}") from None
    if creation_date is None:
        created = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%S")
    else:
        created = _epoch_text(creation_date)
        try:
            _parse_time(created, "TAI")
        except _TimeError as exc:
            raise ValueError(f"creation_date: {exc}") from None
    # ----- interpolation
    method = None
    if interpolation is not None:
        method = str(interpolation).strip().upper()
        if method == "AUTO":
            method = "HERMITE" if rates else "LAGRANGE"
        if method not in _INTERPOLATION:
            raise ValueError(f"interpolation: expected 'auto', {', '.join(_INTERPOLATION)} or "
                             f"None, got {interpolation!r}")
    if interpolation_degree is None:
        degree = 1 if method == "LINEAR" else min(7, n - 1)
    else:
        if isinstance(interpolation_degree, bool) or not isinstance(
                interpolation_degree, (int, np.integer)) or interpolation_degree < 1:
            raise ValueError(f"interpolation_degree: expected a positive integer, got "
                             f"{interpolation_degree!r}")
        degree = int(interpolation_degree)
    if n == 1:
        method = None                               # one sample: nothing to interpolate
    # ----- the message
    kind = "QUATERNION/ANGVEL" if rates else "QUATERNION"
    out = ["CCSDS_AEM_VERS = 2.0"]
    out += [f"COMMENT {c}".rstrip() for c in comments]
    out += [f"CREATION_DATE = {created}", f"ORIGINATOR = {originator}"]
    if message is not None:
        out.append(f"MESSAGE_ID = {message}")
    out += ["", "META_START",
            f"COMMENT polhode {__version__}: Q1 Q2 Q3 QC = q_NB scalar last, rotation "
            f"{ref_frame} -> {body_frame}"]
    if rates:
        out.append(f"COMMENT ANGVEL is omega_BN_B in deg/s: the rate of {body_frame} relative "
                   f"to {ref_frame}, {body_frame} components")
    if default_epoch:
        out.append(f"COMMENT no epoch given: t = 0 of the run is {J2000_EPOCH} {system}"
                   + (" (J2000.0)" if system == "TT" else ""))
    else:
        out.append(f"COMMENT t = 0 of the run is {epoch_text} {system}")
    out += [f"OBJECT_NAME = {object_name}", f"OBJECT_ID = {object_id}"]
    if center is not None:
        out.append(f"CENTER_NAME = {center}")
    out += [f"REF_FRAME_A = {ref_frame}", f"REF_FRAME_B = {body_frame}",
            f"TIME_SYSTEM = {system}", f"START_TIME = {epochs[0]}", f"STOP_TIME = {epochs[-1]}",
            f"ATTITUDE_TYPE = {kind}"]
    if rates:
        out.append(f"ANGVEL_FRAME = {body_frame}")
    if method is not None:
        out += [f"INTERPOLATION_METHOD = {method}", f"INTERPOLATION_DEGREE = {degree}"]
    out += ["META_STOP", "", "DATA_START"]
    cols = q[:, [1, 2, 3, 0]]
    if rates:
        cols = np.column_stack([cols, np.degrees(w)])
    for stamp, row in zip(epochs, cols.tolist(), strict=True):
        out.append(stamp + "".join(f" {x: .16e}" for x in row))
    out += ["DATA_STOP", ""]
    return "\n".join(out)


def write_aem(attitude: Any, path: str | os.PathLike, **options: Any) -> None:
    """Write :func:`format_aem` of ``attitude`` to ``path`` (atomically: a temporary file in the
    same directory, then a rename, as :func:`polhode.trajectory.atomic_write`, so a reader
    never sees half a file). ``options``: those of :func:`format_aem`.

    >>> import os, tempfile
    >>> from types import SimpleNamespace
    >>> path = os.path.join(tempfile.mkdtemp(), "one.aem")
    >>> write_aem(SimpleNamespace(t=[0.0], q=[[1.0, 0, 0, 0]], omega=[[0, 0, 0.1]]), path)
    >>> read_aem(path).epoch, read_aem(path).time_system
    ('2000-01-01T12:00:00.000000000000', 'TT')
    """
    text = format_aem(attitude, **options)
    p = os.fspath(path)
    d = os.path.dirname(os.path.abspath(p))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".tmp-", suffix=".aem")
    try:
        with os.fdopen(fd, "w", encoding="ascii", newline="\n") as f:
            f.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, p)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _name(value: Any, name: str) -> str:
    if not isinstance(value, str) or _NAME.fullmatch(value.strip()) is None:
        raise ValueError(f"{name}: expected a frame name (letters, digits, '_', '-'), got "
                         f"{value!r}")
    return value.strip()


def _text(value: Any, name: str, empty: bool = False) -> str:
    if not isinstance(value, str):
        raise ValueError(f"{name}: expected a string, got {value!r}")
    v = value.strip()
    if (not v and not empty) or not v.isascii() or not v.isprintable():
        raise ValueError(f"{name}: expected one line of printable ASCII text"
                         f"{'' if empty else ', not empty'}, got {value!r}")
    return v

