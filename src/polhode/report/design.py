"""The verdict for the spacecraft as specified: its spin, its rotor, its damper, its orbit.

The first section of the report answers the engineer's question about their own design: is it
stable as specified, under each model, by what margin, and how fast does a nutation grow or
decay. Every number comes from :mod:`polhode.stability` (the analytic criteria, slides 25-59) and
from the eigenvalues of the full nonlinear model at the operating point
(:func:`polhode.stability.linearize`); the operating point itself is then simulated.

* **Margins.** With a rotor: the distance of the operating rotor speed to the nearest edge of
  the stable band of each model (rpm; negative when outside every stable band, the distance to
  the nearest one). Without a rotor: the relative gap between the spin-axis moment and the
  transverse moments that decides the verdict, ``min_k |I_a - I_k| / I_a`` (negative for an
  axis of the wrong kind). In a gravity-gradient orbit: the Euclidean distance of ``(k1, k3)``
  to the nearest boundary of the lecture's Fig. 6.9 (slides 56-58), negative outside the stable
  regions.
* **Time constants.** From the eigenvalues of the linearised model with the spacecraft's damper
  (or, without one, the report's hypothetical fuel ball, said so): the e-folding time
  ``1 / max Re(s)`` of a growing nutation, or ``1 / |Re(s)|`` of the slowest decaying mode that is
  not a conserved quantity (eigenvalues with ``|s|`` below the linearisation's tolerance).
* **The spacecraft's own dampers.** When the file gives devices (``[[ring_dampers]]``,
  ``[[pendulum_dampers]]``, ``[[slosh_pendulums]]``, ...), the verdicts are those of the vehicle
  with them: the analytic ones for the locked inertia (the devices held at rest,
  :attr:`polhode.Spacecraft.locked_inertia`), the linearisation and the confirming run with
  the devices themselves; also the quasi-rigid energy-sink time constant
  (:func:`polhode.stability.energy_sink_time_constant`, a rotor on the spin axis included)
  beside the linearised one, with a note
  where they disagree, and the time constant against the first device's damping
  (:func:`polhode.stability.tune_damper`, a figure).
"""
from __future__ import annotations

import math

import numpy as np

from ..spacecraft import FuelBall, Spacecraft, Wheel
from ..stability import (
    dual_spin,
    energy_sink_time_constant,
    gravity_gradient,
    linearize,
    principal_spin,
    tune_damper,
)
from ..stability.damper_tuning import nutation_time_constant
from ..stability.gravity_gradient_regions import k_plane_boundaries
from ..units import to_rpm
from . import simulations as S

#: Confirming run of the operating point: this many time constants, at least FLOOR_PERIODS spin
#: periods, at most CAP_PERIODS (then "inconclusive" says that the cap bound).
TIME_CONSTANTS = 5.0
FLOOR_PERIODS = 40.0
CAP_PERIODS = 5000.0
#: Points per boundary curve of the k-plane for the gravity-gradient margin (spacing 1e-3).
BOUNDARY_POINTS = 2001


#: ``(kind, tau)`` of the nutation from a linearisation's eigenvalues (the stability module's)
mode_time_constant = nutation_time_constant


def band_margin_rpm(ranges_rpm, w_rpm):
    """Signed distance (rpm) of ``w_rpm`` to the nearest edge of the stable bands
    ``ranges_rpm`` (a list of ``(lo, hi)``, infinite ends allowed): positive inside a band (to
    its nearer finite edge; ``inf`` for a band without one), negative outside every band (to
    the nearest band).

    >>> band_margin_rpm([(-math.inf, -300.0), (300.0, math.inf)], 450.0)
    150.0
    >>> band_margin_rpm([(-math.inf, -300.0), (300.0, math.inf)], -200.0)
    -100.0
    """
    best_out = math.inf
    for lo, hi in ranges_rpm:
        if lo < w_rpm < hi:
            return float(min(w_rpm - lo, hi - w_rpm))
        best_out = min(best_out, abs(w_rpm - lo) if math.isfinite(lo) else math.inf,
                       abs(w_rpm - hi) if math.isfinite(hi) else math.inf)
    return -float(best_out)


def inertia_margin(moments, axis, model):
    """Signed relative moment gap deciding a pure spin's verdict (module docstring): for the
    energy sink ``(I_a - max_k I_k) / I_a`` (positive: a major axis); rigid ``min_k |I_a - I_k|
    / I_a``, positive for a major or minor axis, negative for the intermediate one."""
    i_a = float(moments[axis - 1])
    others = [float(moments[k]) for k in range(3) if k != axis - 1]
    if model == "energy_sink":
        return (i_a - max(others)) / i_a
    gap = min(abs(i_a - i) for i in others) / i_a
    intermediate = (i_a - others[0]) * (i_a - others[1]) < 0
    return -gap if intermediate else gap


def k_plane_margin(k1, k3, region):
    """Distance of ``(k1, k3)`` to the nearest boundary of Fig. 6.9 (sampled curves of
    :func:`polhode.stability.gravity_gradient_regions.k_plane_boundaries`), negative when the
    point is in the unstable region."""
    d = math.inf
    for x, y in k_plane_boundaries(BOUNDARY_POINTS).values():
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.any():
            d = min(d, float(np.min(np.hypot(x[ok] - k1, y[ok] - k3))))
    return d if region != "unstable" else -d


def _lin_tau(sc, omega):
    lin = linearize(sc, omega)
    kind, tau = mode_time_constant(lin.eigenvalues, lin.tol)
    return {"verdict": lin.verdict, "max_real": lin.max_real, "time_constant_kind": kind,
            "time_constant_s": tau}


def _margin_text(value, unit):
    if value is None:
        return None
    if math.isinf(value):
        return "unbounded (no band edge on that side)"
    if unit == "rpm":
        return (f"{value:.4g} rpm inside the stable band" if value >= 0 else
                f"{-value:.4g} rpm outside the nearest stable band")
    if unit == "relative":
        return (f"{100 * value:.3g} % moment gap in favour" if value >= 0 else
                f"{-100 * value:.3g} % moment gap against")
    return (f"{value:.3g} from the nearest boundary (k-plane)" if value >= 0 else
            f"{-value:.3g} outside the stable regions (k-plane)")


def section(desc, damper, sims):
    """The report's ``design`` section (dict, JSON-able after ``jsonable``) and the confirming
    run of the operating point (or None)."""
    title = "Your design as specified"
    slides = "25-38, 47-59"
    out = {"title": title, "status": "ok", "reason": None, "slides": slides, "verdicts": [],
           "notes": [], "formulas": []}
    if desc.moments is None:
        out.update(status="skipped", reason="needs the mass properties ([mass])")
        return out, None
    m = desc.moments
    spin = desc.spin_axis is not None and desc.spin_rate not in (None, 0.0)
    run = None
    if spin:
        run = _spin_verdicts(desc, damper, sims, out)
    if desc.orbit is not None:
        _orbit_verdict(desc, m, out)
    if not out["verdicts"]:
        out.update(status="skipped", reason="the file gives neither a spin ([spin] axis and "
                   "rate) nor an orbit ([orbit]): there is no operating point to judge")
    return out, run


def own_spacecraft(desc, wheels=()):
    """The vehicle with the file's own devices in the report's principal frame P, and its
    locked moments ``(I1, I2, I3)``; ``(None, reason)`` when the devices at rest leave P no
    longer principal (a spin about a principal axis of the hub is then not steady)."""
    R = desc.C_BP.T                                         # v_P = C_BP^T v_B
    sc = Spacecraft(np.diag(desc.moments), wheels=wheels,
                    devices=[d.rotated(R) for d in desc.devices])
    J = sc.locked_inertia
    off = J - np.diag(np.diag(J))
    if np.max(np.abs(off)) > 1e-9 * np.max(np.abs(J)):
        return None, ("the devices at rest add products of inertia in the principal frame "
                      f"(largest {np.max(np.abs(off)):.3g} kg m²): place them so that the spin "
                      "axis stays a principal axis of the whole vehicle")
    return sc, np.diag(J).copy()


def _device_names(devices):
    names = [type(d).__name__ for d in devices]
    return ", ".join(f"{n} x{names.count(n)}" if names.count(n) > 1 else n
                     for n in dict.fromkeys(names))


def _tuning(sc, omega, out):
    """The first device's time constant against its damping (``out["tuning"]``), or a note."""
    dev = sc.devices[0]
    parameter = next((p for p in ("damping", "viscosity") if hasattr(dev, p)), None)
    if parameter is None:
        return
    try:
        t = tune_damper(sc, omega, device=0, parameter=parameter)
    except ValueError as exc:
        out["notes"].append(f"damper tuning skipped: {exc}")
        return
    out["tuning"] = dict(t.to_dict(), device_name=type(dev).__name__,
                         current_value=float(getattr(dev, parameter)))


def _spin_verdicts(desc, damper, sims, out):
    m, a, n = desc.moments, desc.spin_axis, desc.spin_rate
    e = np.eye(3)[a - 1]
    rotor = desc.rotor_inertia is not None and desc.rotor_speed is not None
    wheels = [Wheel(e, desc.rotor_inertia, desc.rotor_speed)] if rotor else []
    own = None
    if desc.devices:
        own, locked = own_spacecraft(desc, wheels)
        if own is None:
            out["notes"].append(f"your devices are left out: {locked}")
        else:
            m = locked
            out["notes"].append(
                f"with your devices ({_device_names(desc.devices)}): the analytic verdicts are "
                "those of the vehicle with them held at rest (moments "
                f"{', '.join(f'{v:.6g}' for v in m)} kg m²), the linearisation and the "
                "simulation integrate them")
    kind = principal_spin(m, a, n).axis_kind
    hyp = damper["hypothetical"] and own is None
    what = f"spin about axis {a} ({kind}) at {to_rpm(n):.4g} rpm"
    if rotor:
        i_r, w_r = desc.rotor_inertia, desc.rotor_speed
        what += f", rotor I_R = {i_r:.4g} kg m² at {to_rpm(w_r):.5g} rpm"
        r = dual_spin(m, a, n, i_r)
        pt = r.at(w_r)
        verdicts = {"rigid": pt.rigid_verdict, "energy_sink": pt.energy_sink_verdict}
        margins = {k: (band_margin_rpm(r.ranges_rpm(k), to_rpm(w_r)), "rpm") for k in verdicts}
        out["formulas"].append({"formula": "rigid: (n (I_a − I_b) + I_R ω_R)(n (I_a − I_c) + "
                                "I_R ω_R) > 0; energy sink: ((I_a − I_k) n + I_R ω_R) / (I_a n "
                                "+ I_R ω_R) > 0, k = b, c", "slides": "32-36"})
    else:
        if desc.rotor_inertia is not None:
            what += ", rotor at rest relative to the body"
            out["notes"].append("[rotor] gives no speed: the design is judged with the rotor at "
                                "rest relative to the body (w_R = 0, a rigid vehicle); the rotor "
                                "speeds that stabilise it are in the dual-spin section")
        r = principal_spin(m, a, n)
        verdicts = {"rigid": r.rigid_verdict, "energy_sink": r.energy_sink_verdict}
        margins = {k: (inertia_margin(m, a, k), "relative") for k in verdicts}
        out["formulas"].append({"formula": "rigid: K = n² (I_a − I_b)(I_a − I_c) / (I_b I_c) > 0; "
                                "energy sink: I_a > I_b, I_c (major-axis rule)",
                                "slides": "26-29"})
    lin_rigid = _lin_tau(Spacecraft(np.diag(m), wheels=wheels), n * e)
    if own is not None:
        lin_damped = _lin_tau(own, n * e)
        damper_text = f"your dampers: {_device_names(desc.devices)}"
    else:
        fuel = FuelBall(damper["inertia"], damper["viscosity"])
        lin_damped = _lin_tau(Spacecraft(np.diag(m), wheels=wheels, damper=fuel), n * e)
        damper_text = (f"fuel ball J = {damper['inertia']:.4g} kg m², "
                       f"Δ = {damper['viscosity']:.4g} N m s")
    for model, lin, label in (("rigid", lin_rigid, "rigid body"),
                              ("energy_sink", lin_damped, f"with energy dissipation "
                                                          f"({damper_text})")):
        value, unit = margins[model]
        out["verdicts"].append({
            "subject": what, "model": model, "model_text": label,
            "verdict": verdicts[model], "hypothetical": bool(hyp and model == "energy_sink"),
            "margin": value, "margin_unit": unit, "margin_text": _margin_text(value, unit),
            "time_constant_kind": lin["time_constant_kind"],
            "time_constant_s": lin["time_constant_s"],
            "linearized_verdict": lin["verdict"]})
    if own is not None:
        _energy_sink_estimate(own, a, n, out)
        if lin_damped["time_constant_kind"] == "decay":
            _tuning(own, n * e, out)
    if hyp:
        out["notes"].append("no [damper]: the verdict with energy dissipation holds for any "
                            "small dissipation; its time constant is that of a hypothetical "
                            f"{damper_text} (add a [damper] table for your own)")
    tau_d = lin_damped["time_constant_s"]
    period = 2.0 * math.pi / abs(n)
    t_final = FLOOR_PERIODS * period
    if tau_d is not None:
        t_final = max(t_final, TIME_CONSTANTS * tau_d)
    capped = t_final > CAP_PERIODS * period
    t_final = min(t_final, CAP_PERIODS * period)
    out["simulation"] = {"status": "skipped", "reason": "simulations disabled"}
    if not sims:
        return None
    run = S.spin_run(desc.moments if own is not None else m, a, n, t_final,
                     perturbation=desc.options["perturbation"],
                     rotor=(desc.rotor_inertia, desc.rotor_speed) if rotor else None,
                     damper=None if own is not None else (damper["inertia"],
                                                          damper["viscosity"]),
                     devices=own.devices if own is not None else ())
    expected = S.expected_outcome("energy_sink", verdicts["energy_sink"])
    entry = S.public(run)
    entry.update(expected=expected, confirms=S.confirms(expected, run["outcome"]),
                 time_constants=(t_final / tau_d if tau_d else None), capped=bool(capped),
                 cap_periods=CAP_PERIODS, status="ok", reason=None, subject=what,
                 damper=("hypothetical " if hyp else "") + damper_text, spin_rpm=to_rpm(n))
    if entry["confirms"] is None and expected is not None:
        entry["inconclusive_because"] = (
            f"the run stopped at the cap of {CAP_PERIODS:g} spin periods, "
            f"{t_final / tau_d:.2g} time constants" if capped else
            "the run is shorter than the time scale it had to confirm")
    out["simulation"] = entry
    return run


def _energy_sink_estimate(sc, axis, rate, out):
    """The quasi-rigid energy-sink time constant beside the linearised one (on the energy-sink
    verdict), with the method's note when they disagree."""
    v = next(v for v in out["verdicts"] if v["model"] == "energy_sink")
    try:
        es = energy_sink_time_constant(sc, axis, rate)
    except ValueError as exc:
        out["notes"].append(f"energy-sink estimate skipped: {exc}")
        return
    v["energy_sink_estimate"] = {"kind": es.kind, "time_constant_s": (
        abs(es.time_constant) if math.isfinite(es.time_constant) else None),
        "ratio_to_linearized": es.ratio}
    out["notes"] += list(es.notes)


def _gg_growth_time(g):
    """e-folding time (s) of the fastest growing gravity-gradient mode, None if none grows."""
    rate = max(g.pitch_growth_rate or 0.0, *(z.real for z in g.roll_yaw_roots))
    return 1.0 / rate if rate > 0.0 else None


def _orbit_verdict(desc, m, out):
    o = desc.orbit
    g = gravity_gradient(m, orbit_radius=o["radius"], mu=o["mu"],
                         planet_radius=o["planet_radius"])
    margin = k_plane_margin(g.k1, g.k3, g.region)
    out["verdicts"].append({
        "subject": f"principal axes 1, 2, 3 along the orbit frame a1, a2, a3 at "
                   f"{(o['radius'] - o['planet_radius']) / 1e3:.4g} km altitude",
        "model": "gravity_gradient", "model_text": "gravity gradient, rigid (linear)",
        "verdict": f"{g.verdict} ({g.region})", "hypothetical": False,
        "margin": margin, "margin_unit": "k-plane", "margin_text": _margin_text(margin, "k"),
        "k1": g.k1, "k3": g.k3, "time_constant_kind": "none" if g.verdict != "unstable"
        else "growth",
        "time_constant_s": _gg_growth_time(g),
        "energy_sink_verdict": g.energy_sink_verdict, "linearized_verdict": None})
    out["formulas"].append({"formula": "k1 = (I2 − I3)/I1, k3 = (I2 − I1)/I3; Lagrange: k1 > k3 > "
                            "0; DeBra-Delp: k1 > k3, k1 k3 > 0, 1 + 3 k1 + k1 k3 > 4 √(k1 k3)",
                            "slides": "56-58"})
