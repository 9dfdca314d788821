"""Read a run directory written by ``polhode simulate SCENARIO -o RUN_DIR``.

``trajectory.npz`` holds the states, the inertia and the name, but not the devices' geometry
(wheel axes and inertias, CMG rotors, fuel inertia) that the total angular momentum needs. The
scenario named in ``summary.json`` supplies it: the spacecraft is rebuilt from that file when the
file can be found and agrees with the run (same inertia and device counts, and the same initial
``H_N`` as ``summary.json`` to 1e-9 relative). Otherwise the body is taken as rigid and, when
devices carried momentum, the page says that its ``H`` is the hub's ``I omega`` only.
"""
from __future__ import annotations

import dataclasses
import json
import os
from typing import NamedTuple

import numpy as np

from ..spacecraft import Spacecraft
from ..trajectory import Trajectory

#: Relative agreement of the rebuilt model's initial H_N with summary.json (the JSON keeps 17
#: digits; the npz the full float64 states, so only round-off separates a matching model).
H_MATCH_RTOL = 1e-9


class Run(NamedTuple):
    """A loaded run: the trajectory, ``summary.json`` (or ``{}``) and caveats for the page."""

    trajectory: Trajectory
    summary: dict
    notes: list


def _read_npz(path):
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except Exception as exc:  # noqa: BLE001  (zip, pickle and format errors of many types)
        raise ValueError(f"RUN_DIR: {path} is not a readable trajectory file "
                         f"({type(exc).__name__}: {exc})") from None
    for key in ("t", "q", "omega", "inertia"):
        if key not in arrays:
            raise ValueError(f"RUN_DIR: {path} lacks the array {key!r}; is it a polhode "
                             "trajectory (polhode simulate -o RUN_DIR)?")
    return arrays


def _scenario_spacecraft(source, run_dir):
    """The spacecraft of the scenario ``source`` (as written in summary.json), or a reason."""
    from .. import scenario as S

    if source == "<built-in default>":
        return S.default().spacecraft, None
    candidates = [source] if os.path.isabs(source) else [
        source, os.path.join(run_dir, source), os.path.join(os.path.dirname(
            os.path.abspath(run_dir)), source)]
    for path in candidates:
        if os.path.isfile(path):
            try:
                return S.load(path).spacecraft, None
            except ValueError as exc:
                return None, f"its scenario file {path} cannot be read ({exc})"
    return None, f"its scenario file {source!r} was not found"


def _momentum_matches(traj, summary):
    H0 = summary.get("angular_momentum_N_Nms", {}).get("initial") if summary else None
    if H0 is None:
        return None
    H0 = np.asarray(H0, dtype=float)
    H = traj.angular_momentum("inertial")[0]
    return bool(np.linalg.norm(H - H0) <= H_MATCH_RTOL * max(float(np.linalg.norm(H0)), 1e-300))


def load_run(run_dir):
    """Load ``RUN_DIR/trajectory.npz`` (and ``summary.json``) as a :class:`Run`.

    Raises ``ValueError`` naming ``RUN_DIR`` when the directory is missing or holds no readable
    trajectory.
    """
    run_dir = os.fspath(run_dir)
    if not os.path.isdir(run_dir):
        raise ValueError(f"RUN_DIR: {run_dir!r} is not a directory")
    path = os.path.join(run_dir, "trajectory.npz")
    if not os.path.isfile(path):
        raise ValueError(f"RUN_DIR: {run_dir!r} holds no trajectory (no trajectory.npz); write "
                         f"one with: polhode simulate SCENARIO -o {run_dir}")
    z = _read_npz(path)
    summary = {}
    spath = os.path.join(run_dir, "summary.json")
    if os.path.isfile(spath):
        try:
            with open(spath, encoding="utf-8") as f:
                summary = json.load(f)
        except (OSError, ValueError):
            summary = {}
        if not isinstance(summary, dict):
            summary = {}
    name = str(z["name"]) if "name" in z else str(summary.get("name") or "")
    rigid = Spacecraft(z["inertia"], name=name)
    n = z["t"].shape[0]
    wheels = z.get("wheel_speed", np.zeros((n, 0)))
    cmgs = z.get("gimbal_angle", np.zeros((n, 0)))
    damper = z.get("damper_rate")
    notes: list[str] = []
    reason = "summary.json names no scenario"
    source = summary.get("scenario")
    if isinstance(source, str) and source:
        sc, reason = _scenario_spacecraft(source, run_dir)
        if sc is not None:
            same = (np.allclose(sc.inertia, rigid.inertia, rtol=1e-12, atol=0.0)
                    and len(sc.wheels) == wheels.shape[1] and len(sc.cmgs) == cmgs.shape[1]
                    and (sc.damper is None) == (damper is None))
            if same:
                traj = Trajectory.load_npz(path, dataclasses.replace(sc, name=name))
                if _momentum_matches(traj, summary) is not False:
                    return Run(traj, summary, notes)
            reason = f"its scenario file {source!r} no longer describes this run"
    traj = Trajectory.load_npz(path, rigid)
    devices = (cmgs.shape[1] > 0 or np.any(wheels != 0)
               or (damper is not None and np.any(damper != 0)))
    if devices and _momentum_matches(traj, summary) is not True:
        notes.append(f"The spacecraft's devices could not be rebuilt ({reason}): H and the "
                     "momentum ellipsoid shown are those of the hub alone, I omega, without the "
                     "momentum of its wheels, gyros or fuel.")
    return Run(traj, summary, notes)
