"""Trajectories: sampled states of a simulation and the quantities derived from them.

Shapes: time first, components last: ``t`` (n,), ``q`` (n, 4) q_NB scalar first, ``omega`` (n, 3)
omega_BN_B in rad/s, ``wheel_speed`` (n, nw) rad/s relative to the body, ``gimbal_angle`` (n, nc)
rad, ``damper_rate`` (n, 3) sigma_B rad/s (or None), ``device_states`` (n, k) the states of the
devices of the model interface (:mod:`polhode.models.interface`; or None).
"""
from __future__ import annotations

import html
import json
import os
import tempfile
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from . import _validate as V
from .models import coupling
from .models.kepler import orbit_frame
from .spacecraft import Spacecraft


def atomic_write(path, write):
    """Call ``write(tmp_path)`` then rename onto ``path``: readers never see a partial file."""
    path = os.fspath(path)
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    suffix = os.path.splitext(path)[1]
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".tmp-", suffix=suffix)
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)       # mkstemp makes 0600; give the usual mode
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def orbit_dcm_NA(t, mean_motion, angle=None):
    """``C_NA(t)`` (n, 3, 3): orbit frame A in inertial components, A = N at t = 0, A rotating
    about ``-a2`` at the mean motion (slides 47-48), or by the given ``angle`` u(t) (rad, the
    orbit's :meth:`~polhode.models.kepler.KeplerOrbit.angle` on an elliptic orbit). Columns are
    a1 (local horizontal, along the motion), a2 (minus orbit normal), a3 (nadir)."""
    a = np.asarray(t, dtype=float) * mean_motion if angle is None else np.asarray(angle, float)
    return orbit_frame(a)


@dataclass
class Trajectory:
    """Sampled output of :func:`polhode.simulate`."""

    spacecraft: Spacecraft
    t: np.ndarray
    q: np.ndarray
    omega: np.ndarray
    wheel_speed: np.ndarray
    gimbal_angle: np.ndarray
    damper_rate: np.ndarray | None
    work: np.ndarray | None          # (n, 3): motor work, external work, dissipated energy (J)
    info: dict = field(default_factory=dict)
    device_states: np.ndarray | None = None     # (n, k), in the order of spacecraft.devices

    # ----- construction from a raw state history ---------------------------------------------
    @classmethod
    def from_states(cls, spacecraft: Spacecraft, t: ArrayLike, y: np.ndarray,
                    info: dict) -> Trajectory:
        lay = spacecraft.layout
        q = y[:, lay.q] / np.linalg.norm(y[:, lay.q], axis=1, keepdims=True)
        damper = y[:, lay.fuel_rate].copy() if lay.has_fuel else None
        work = y[:, lay.work].copy() if lay.has_work else None
        devices = y[:, lay.device_states].copy() if lay.n_device_states else None
        return cls(spacecraft, np.asarray(t, float), q, y[:, lay.omega].copy(),
                   y[:, lay.wheel_speed].copy(), y[:, lay.gimbal_angle].copy(), damper, work,
                   dict(info), devices)

    def __len__(self):
        return self.t.shape[0]

    def __repr__(self):
        return (f"Trajectory({self.spacecraft.name!r}, {len(self)} samples, "
                f"t = 0 .. {self.t[-1]:g} s, method={self.info.get('method')!r})")

    def _repr_markdown_(self):
        d = self.drift()
        rows = [("spacecraft", html.escape(str(self.spacecraft.name))),
                ("method", self.info.get("method")),
                ("samples", len(self)), ("t", f"0 .. {self.t[-1]:g} s"),
                ("steps", self.info.get("steps")),
                ("final omega [rad/s]", np.array2string(self.omega[-1], precision=6)),
                ("relative drift of abs(H)", f"{d['angular_momentum_norm']:.2e}"),
                ("relative energy-balance error", f"{d['energy_balance']:.2e}")]
        return ("**Trajectory**\n\n| quantity | value |\n|---|---|\n"
                + "\n".join(f"| {k} | {v} |" for k, v in rows) + "\n")

    # ----- attitude ----------------------------------------------------------------------------
    def rotation(self) -> Rotation:
        """scipy ``Rotation`` stack of C_NB (active: body axes -> inertial axes)."""
        return Rotation.from_quat(self.q, scalar_first=True)

    def dcm(self, relative_to: str = "inertial") -> np.ndarray:
        """``C_BN`` (n, 3, 3) mapping N components to B components; with
        ``relative_to="orbit"``, ``C_BA`` relative to the orbit frame of the gravity gradient."""
        C_BN = np.transpose(self.rotation().as_matrix(), (0, 2, 1))
        if relative_to == "inertial":
            return C_BN
        if relative_to == "orbit":
            orbit = self.spacecraft.orbit
            if orbit is None:
                raise ValueError("relative_to: 'orbit' needs a spacecraft with a GravityGradient")
            return C_BN @ orbit.frame_NA(self.t)
        raise ValueError(f"relative_to: expected 'inertial' or 'orbit', got {relative_to!r}")

    def euler(self, seq: str = "321", relative_to: str = "inertial") -> np.ndarray:
        """Euler angles (n, 3) of the intrinsic sequence ``seq`` (rad), in sequence order, of B
        relative to N (or to the orbit frame A). For gravity gradient, ``euler("321", "orbit")``
        is the lecture's (theta3, theta2, theta1) (slide 49)."""
        from .attitude import dcm_to_euler
        return dcm_to_euler(self.dcm(relative_to), seq)

    def pitch(self) -> np.ndarray:
        """The pitch angle (n,) of the body relative to the orbit frame, rad, *unwrapped*:
        ``theta = atan2(C_BA[2, 0], C_BA[0, 0])``, the rotation about the orbit normal a2
        (slides 49, 55), continued through +-180 deg so that a planar tumble reads as a pitch
        angle that keeps growing (the "321" angles of ``euler("321", "orbit")`` then flip roll
        and yaw to 180 deg instead). Exact for planar motion (no roll or yaw); otherwise the
        pitch of the projection of body axis b1 on the orbit plane."""
        C = self.dcm("orbit")
        return np.unwrap(np.arctan2(C[:, 2, 0], C[:, 0, 0]))

    # ----- invariants ----------------------------------------------------------------------------
    def _device_shares(self):
        """Each device's ``(H_B share, T share)`` at the samples, from its own model."""
        sc = self.spacecraft
        for i, w in enumerate(sc.wheels):
            yield w.momentum_energy(self.omega, self.wheel_speed[:, i])
        for c, g in enumerate(sc.cmgs):
            yield g.momentum_energy(self.omega, self.gimbal_angle[:, c:c + 1])
        if sc.damper is not None and self.damper_rate is not None:
            yield sc.damper.momentum_energy(self.omega, self.damper_rate)
        start = 0
        # None when no device has a state: each device then reads an empty (n, 0) block
        states = (np.zeros((len(self.t), 0)) if self.device_states is None
                  else self.device_states)
        for dev in sc.devices:
            n = len(type(dev).states)
            yield dev.momentum_energy(self.omega, states[:, start:start + n])
            start += n
        if sc.devices:      # translating devices coupled through the centre of mass
            yield coupling.momentum_energy(sc.devices, self.omega, states)

    def _momentum_B(self):
        H = self.omega @ cast(np.ndarray, self.spacecraft.inertia).T   # stored as an ndarray
        for h, _ in self._device_shares():
            H += h
        return H

    def angular_momentum(self, frame: str = "inertial") -> np.ndarray:
        """Total angular momentum (n, 3), N m s, in ``frame`` "inertial" (H_N) or "body" (H_B):
        ``H = I w + sum e_i I_Ri Omega_i + sum h_c s_c + J sigma`` (slides 3-6, 33)."""
        H_B = self._momentum_B()
        if frame == "body":
            return H_B
        if frame == "inertial":
            return self.rotation().apply(H_B)
        raise ValueError(f"frame: expected 'inertial' or 'body', got {frame!r}")

    def _axis_B(self, axis):
        """A unit body direction: principal axis 1, 2, 3 (polhode's numbering), a (3,) body
        direction, or None: the principal axis nearest H_B at the first sample."""
        from .mass.principal_axes import principal
        p = principal(self.spacecraft.inertia)
        if axis is None:
            H0 = self._momentum_B()[0]
            if not np.linalg.norm(H0) > 0:
                raise ValueError("axis: H = 0 at the first sample; give the axis")
            return p.C_BP[:, p.nearest(H0)]
        if np.ndim(axis) == 0:
            if isinstance(axis, bool) or axis not in (1, 2, 3):
                raise ValueError(f"axis: expected a principal axis 1, 2 or 3 or a body direction, "
                                 f"got {axis!r}")
            return p.C_BP[:, int(axis) - 1]
        e, _ = V.unit_vector(axis, "axis")
        return e

    def nutation(self, axis: ArrayLike | int | None = None) -> np.ndarray:
        """Nutation angle (n,), rad: the angle between a body axis and the total angular
        momentum H (the lecture's theta for the symmetry axis, slides 13-15; without torque H
        is fixed in N, so this is the axis' cone about H).

        ``axis``: principal axis 1, 2 or 3 (polhode's numbering: axis k nearest body axis k), a
        direction in body axes, or None (default): the principal axis nearest H at the first
        sample, the spin axis of a spinner."""
        e = self._axis_B(axis)
        H = self._momentum_B()
        c = (H @ e) / np.linalg.norm(H, axis=1)
        return np.arccos(np.clip(c, -1.0, 1.0))

    def flip_times(self, axis: ArrayLike | int | None = None) -> np.ndarray:
        """Times (s) at which a body axis turns over relative to H: where its nutation angle
        (:meth:`nutation`) crosses 90 deg, interpolated linearly between samples. For a
        Dzhanibekov tumble about the intermediate axis, consecutive differences are the flip
        time of the closed form (:func:`polhode.free.flip_time`); a major-axis rule flip of a
        damped minor-axis spinner is one crossing."""
        d = self.nutation(axis) - 0.5 * np.pi
        k = np.flatnonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0)
        return self.t[k] + (self.t[k + 1] - self.t[k]) * d[k] / (d[k] - d[k + 1])

    def energy(self) -> np.ndarray:
        """Total rotational kinetic energy (n,), J (slide 8, plus devices)::

            T = 1/2 w.I w + sum_i I_Ri Omega_i (e_i.w + Omega_i / 2) + sum_c h_c s_c.w
                + J w.sigma + J |sigma|^2 / 2

        The rotors' constant spin energy (1/2 I_R Omega^2 of a CMG rotor) is left out; the
        devices of the model interface add their energy E_d (kinetic and spring potential).
        """
        w = self.omega
        T = 0.5 * np.einsum("ni,ij,nj->n", w, np.asarray(self.spacecraft.inertia), w)
        for _, e in self._device_shares():
            T += e
        return T

    def _work(self, k):
        if self.work is None:
            if not self.spacecraft.is_rigid:
                raise ValueError("work and dissipation were not integrated for this run "
                                 "(Spacecraft energy_budget=False)")
            return np.zeros(len(self))       # a bare rigid body: no motor, torque or damper
        return self.work[:, k]

    def motor_work(self) -> np.ndarray:
        """Work done by wheel and CMG motors since t = 0 (n,), J (friction excluded)."""
        return self._work(0)

    def external_work(self) -> np.ndarray:
        """Work done by external torques since t = 0 (n,), J: integral of M . w."""
        return self._work(1)

    def dissipated(self) -> np.ndarray:
        """Energy dissipated by the fuel ball and wheel friction since t = 0 (n,), J."""
        return self._work(2)

    def drift(self) -> dict:
        """Largest relative change of energy (balance-corrected) and of |H| over the run."""
        T = self.energy()
        balance = T - T[0] - self.motor_work() - self.external_work() + self.dissipated()
        Hn = np.linalg.norm(self.angular_momentum("inertial"), axis=1)
        ts = abs(T[0]) if T[0] != 0 else 1.0
        hs = Hn[0] if Hn[0] != 0 else 1.0
        return {"energy_balance": float(np.max(np.abs(balance)) / ts),
                "angular_momentum_norm": float(np.max(np.abs(Hn - Hn[0])) / hs)}

    # ----- export ----------------------------------------------------------------------------
    def columns(self) -> dict:
        """Ordered mapping column name -> (n,) array, SI units in the names."""
        cols = {"t_s": self.t}
        for i, c in enumerate("0123"):
            cols[f"q{c}"] = self.q[:, i]
        for i in range(3):
            cols[f"omega{i + 1}_rad_s"] = self.omega[:, i]
        for i in range(self.wheel_speed.shape[1]):
            cols[f"wheel{i + 1}_speed_rad_s"] = self.wheel_speed[:, i]
        for i in range(self.gimbal_angle.shape[1]):
            cols[f"cmg{i + 1}_angle_rad"] = self.gimbal_angle[:, i]
        if self.damper_rate is not None:
            for i in range(3):
                cols[f"sigma{i + 1}_rad_s"] = self.damper_rate[:, i]
        if self.device_states is not None:
            k = 0
            for d, dev in enumerate(self.spacecraft.devices):
                for name in type(dev).states:
                    cols[f"device{d + 1}_{name}"] = self.device_states[:, k]
                    k += 1
        cols["energy_J"] = self.energy()
        H = self.angular_momentum("inertial")
        for i in range(3):
            cols[f"H{i + 1}_N_Nms"] = H[:, i]
        if self.work is not None:
            cols["motor_work_J"] = self.motor_work()
            cols["external_work_J"] = self.external_work()
            cols["dissipated_J"] = self.dissipated()
        return cols

    def to_csv(self, path: str | os.PathLike) -> None:
        """Write all columns as CSV (atomically)."""
        cols = self.columns()
        data = np.column_stack(list(cols.values()))
        atomic_write(path, lambda p: np.savetxt(p, data, delimiter=",", header=",".join(cols),
                                                comments="", fmt="%.17g"))

    def to_npz(self, path: str | os.PathLike) -> None:
        """Write the raw arrays and metadata as ``.npz`` (atomically); read back with
        :meth:`load_npz`."""
        arrays: dict[str, Any] = {
            k: v for k, v in (("t", self.t), ("q", self.q), ("omega", self.omega),
                              ("wheel_speed", self.wheel_speed),
                              ("gimbal_angle", self.gimbal_angle),
                              ("damper_rate", self.damper_rate), ("work", self.work),
                              ("device_states", self.device_states))
            if v is not None}
        arrays["inertia"] = self.spacecraft.inertia
        arrays["name"] = np.array(self.spacecraft.name or "")
        arrays["info_json"] = np.array(json.dumps(self.info, default=str))
        atomic_write(path, lambda p: np.savez_compressed(p, **arrays))

    def to_xarray(self):
        """An ``xarray.Dataset``: dimension ``time`` (s) and the component dimensions
        (``quaternion_component``, ``axis``, ``wheel``, ``cmg``, ``device_state``); ``q``,
        ``omega`` (B), ``angular_momentum`` (N), ``energy``, the device states and the energy
        budget, each with its unit, frame and meaning as attributes, and the spacecraft, method
        and conventions as the dataset's. Needs the optional package xarray
        (``pip install 'polhode[xarray]'``); ``ds.to_netcdf(path)`` then writes NetCDF."""
        from .xarray_export import trajectory_dataset

        return trajectory_dataset(self)

    def to_netcdf(self, path: str | os.PathLike) -> None:
        """Write the columns as a NetCDF-3 file with a ``time`` coordinate (scipy.io, atomic)."""
        from scipy.io import netcdf_file

        cols = self.columns()

        def write(p):
            with netcdf_file(p, "w") as f:
                f.createDimension("time", len(self))
                for name, arr in cols.items():
                    var = f.createVariable("time" if name == "t_s" else name, "d", ("time",))
                    var[:] = arr
                    var.units = name.rsplit("_", 2)[-1] if "_" in name else "1"
                f.title = f"polhode trajectory of {self.spacecraft.name}"
        atomic_write(path, write)

    def to_aem(self, path: str | os.PathLike, **options: Any) -> None:
        """Write the attitude as a CCSDS Attitude Ephemeris Message (AEM version 2.0, KVN,
        CCSDS 504.0-B-2), atomically, for GMAT, STK and Orekit; read one back with
        :func:`polhode.read_aem`.

        One segment: ``REF_FRAME_A = EME2000`` (the inertial frame N), ``REF_FRAME_B =
        SC_BODY_1`` (B), data lines ``epoch Q1 Q2 Q3 QC`` with ``[Q1, Q2, Q3, QC] = [q1, q2, q3,
        q0]`` of ``q_NB`` (CCSDS: scalar last, the rotation from A to B) and, by default, the
        rates ``omega_BN_B`` in deg/s (``QUATERNION/ANGVEL``, ``ANGVEL_FRAME = SC_BODY_1``).
        ``t = 0`` is ``epoch`` (in ``time_system``, UTC by default); without one it is
        J2000.0, 2000-01-01T12:00:00 TT. Conventions: docs/conventions.md ("CCSDS AEM
        quaternions") and docs/aem.md.

        ``options``: those of :func:`polhode.aem.format_aem` (``epoch``, ``time_system``,
        ``ref_frame``, ``body_frame``, ``object_name``, ``object_id``, ``center_name``,
        ``originator``, ``message_id``, ``comment``, ``rates``, ``interpolation``,
        ``interpolation_degree``, ``creation_date``, ``time_digits``); an invalid one raises
        ``ValueError`` naming it. Example: :mod:`polhode.aem`."""
        from .aem import write_aem

        write_aem(self, path, **options)

    @staticmethod
    def load_npz(path: str | os.PathLike, spacecraft: Spacecraft | None = None) -> Trajectory:
        """Read a trajectory written by :meth:`to_npz`. ``spacecraft`` describes the model;
        without it, a rigid spacecraft of the inertia (and name) the file holds, which is
        enough unless the file has wheel, CMG, damper or device states (then the spacecraft is
        needed to interpret them, and the error says so)."""
        with np.load(path, allow_pickle=False) as z:
            n = z["t"].shape[0]
            if spacecraft is None:
                devices = [k for k in ("wheel_speed", "gimbal_angle", "damper_rate",
                                       "device_states") if k in z and np.size(z[k])]
                if devices:
                    raise ValueError(f"spacecraft: {os.fspath(path)} holds {', '.join(devices)}; "
                                     "pass the spacecraft that made it to interpret them")
                if "inertia" not in z:
                    raise ValueError(f"spacecraft: {os.fspath(path)} holds no inertia; pass the "
                                     "spacecraft")
                spacecraft = Spacecraft(z["inertia"], name=str(z["name"]) if "name" in z else "")
            get = lambda k, shape: z[k] if k in z else np.zeros(shape)  # noqa: E731
            return Trajectory(spacecraft, z["t"], z["q"], z["omega"], get("wheel_speed", (n, 0)),
                              get("gimbal_angle", (n, 0)),
                              z["damper_rate"] if "damper_rate" in z else None,
                              z["work"] if "work" in z else None,
                              json.loads(str(z["info_json"])),
                              z["device_states"] if "device_states" in z else None)
