"""The content of the stability report: every number, the formula it came from and its slide.

:func:`build` turns a :class:`~polhode.assessment.description.SpacecraftDescription` into a
:class:`Report`: ``data`` (a JSON-able dict, written as ``report.json``) and ``figures`` (PNG
bytes, embedded in the HTML page). Sections, in order:

``mass``
    Mass properties and axis classification (slides 5-7).
``principal_axes``
    For each principal axis the rigid verdict (slide 26) and the energy-sink verdict (major-axis
    rule, slides 27-29 and 33-35), the numerical linearisation of the full model, rigid and with
    a fuel-ball damper (slide 30), and short simulations.
``dual_spin``
    Stable rotor-speed bands, rigid (slide 32) and energy sink (slides 33-36), for the rotor of
    the file or a hypothetical one; simulations at a stable and unstable speeds.
``gravity_gradient``
    Region of Fig. 6.9 (slides 47-58), the best of the 24 orientations (slide 59), libration runs.
``constant_torque``
    Gyroscopic stiffness of an axisymmetric spinner under a thruster torque (slides 40-46).

A section that lacks its inputs is kept with ``status: "skipped"`` and the reason; nothing is
invented without saying so (hypothetical rotor or damper parameters are flagged ``hypothetical``).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._json import jsonable
from .._version import __version__
from ..assessment import assess
from ..assessment import margins as D
from ..assessment import simulations as S
from ..assessment.analyses import HYPOTHETICAL_DAMPER_FRACTION, hypothetical_damper
from ..assessment.description import EQUAL_MOMENTS_RTOL, SpacecraftDescription, default
from ..batch.progress import Progress
from ..mass import principal as mass_principal
from ..spacecraft import CircularOrbit, FuelBall, GravityGradient, Spacecraft, Wheel
from ..stability import (
    constant_torque,
    dual_spin,
    gravity_gradient,
    gravity_gradient_orientations,
    linearize,  # the numerical confirmation (complex-step Jacobian)
    principal_spin,
)
from ..units import to_rpm
from . import figures as F

SCHEMA = "polhode-report/1"

#: Hypothetical rotor when the file gives none: this fraction of the spin-axis moment.
HYPOTHETICAL_ROTOR_FRACTION = 0.1
#: Run lengths in spin periods at least: conservative runs, damped runs (the assessment's
#: floor), and the cap on any run (:func:`_run_length`: the assessment's rule, long enough for
#: the time constant it must confirm).
RIGID_PERIODS = 20.0
DAMPED_PERIODS = D.FLOOR_PERIODS
CAP_PERIODS = D.CAP_PERIODS

AS_MOUNTED = "a1:+b1 a2:+b2 a3:+b3"
#: Grid points per axis of the elliptic orbit's (e, K) pitch chart and (k1, k3) chart (figures:
#: 0.02-0.05 spacing; most of an elliptic report's time is these charts, so no finer)
CHART_POINTS = 60
K_CHART_POINTS = 41


@dataclass
class Report:
    """The report: ``data`` (JSON-able dict) and ``figures`` (id -> dict with ``png`` bytes,
    ``caption`` and ``alt`` text)."""

    data: dict
    figures: dict = field(default_factory=dict)
    views: dict = field(default_factory=dict)     # id -> (title, Trajectory) for the 3-D viewer

    @property
    def sections(self):
        """The sections of ``data`` (dict id -> section)."""
        return self.data["sections"]

    def _repr_html_(self):
        """In a notebook: the verdicts and the Summary table (:func:`.html.summary_html`)."""
        from .html import summary_html

        return summary_html(self)


# ------------------------------------------------------------------------------ helpers
def _formula(text, slides):
    return {"formula": text, "slides": slides}


def _skipped(title, reason, slides):
    return {"title": title, "status": "skipped", "reason": reason, "slides": slides,
            "formulas": []}


def _rpm(x):
    return None if x is None else float(to_rpm(x))


def _others(axis):
    """The two transverse axes ``(b, c)`` with ``(b, c, axis)`` a cyclic order of (1, 2, 3)."""
    b = axis % 3 + 1
    return b, b % 3 + 1


class _Figures:
    """Collects the figures as PNG bytes with their caption and alt text."""

    def __init__(self):
        self.items = {}
        self.views = {}

    def view(self, key, run, title):
        """Keep ``run``'s trajectory for an interactive 3-D page (:mod:`polhode.viewer`)."""
        self.views[key] = (title, run["trajectory"])
        return key

    def add(self, key, fig, caption, alt):
        self.items[key] = {"png": F.png(fig), "caption": caption, "alt": alt}
        return key


# ------------------------------------------------------------------------------ linearisation
def _linearization(sc, omega, q=(1.0, 0.0, 0.0, 0.0)):
    """Eigenvalues of the full model's Jacobian at the equilibrium (``polhode.stability.
    linearize``), as JSON."""
    lin = linearize(sc, omega, q)
    ev = sorted(lin.eigenvalues, key=lambda z: (-z.real, -abs(z.imag)))
    return {"status": "ok", "verdict": lin.verdict, "max_real": lin.max_real, "tol": lin.tol,
            "residual": lin.residual, "states": list(lin.state_names),
            "eigenvalues": [[float(z.real), float(z.imag)] for z in ev],
            "unstable": bool(lin.max_real > lin.tol)}


def _agrees(lin, analytic, model):
    """Does the linearisation agree with the analytic verdict? None when nothing to compare.

    Rigid: 'unstable' <-> some eigenvalue with positive real part, 'marginally stable' <->
    none (all on the imaginary axis). Energy sink (with the fuel ball): 'unstable' <-> a positive
    real part, 'stable' <-> none (the zero eigenvalues of the conserved momentum remain).
    """
    if lin.get("status") != "ok" or analytic in (None, "degenerate"):
        return None
    if analytic == "unstable":
        return lin["unstable"]
    if model == "rigid":
        return lin["verdict"] == "marginally stable"
    return not lin["unstable"]


def _run_entry(run, expected, figs=None, view=None, capped=False):
    """The JSON entry of a confirming run; ``view = (key, title)`` keeps it for the viewer;
    ``capped``: the run was cut at :data:`CAP_PERIODS` (the only reason an inconclusive run may
    stay inconclusive; the entry says which)."""
    out = S.public(run)
    if figs is not None and view is not None:
        out["view"] = figs.view(view[0], run, view[1])
    out["expected"] = expected
    out["confirms"] = S.confirms(expected, run["outcome"])
    out["capped"] = bool(capped)
    if out["confirms"] is None and expected is not None:
        out["inconclusive_because"] = (
            f"the run was cut at {CAP_PERIODS:g} spin periods" if capped else
            "the angle neither crossed the growth threshold nor decayed within the run")
    return out


_OUTCOME_WORDS = {"grows": "grows", "decays": "decays", "bounded": "stays bounded"}


def _outcomes_text(runs):
    """'axis 1 (minor) stays bounded, axis 3 (intermediate) grows, ...' from what the runs of a
    figure did (the caption says what the plot shows, whatever the verdicts)."""
    return ", ".join(f"axis {a} ({kind}) {_OUTCOME_WORDS[run['outcome']]}"
                     for a, (kind, run) in sorted(runs.items()))


def _dual_outcomes_text(runs):
    return ", ".join(f"{to_rpm(w):+.0f} rpm {'rigid' if model == 'rigid' else 'damped'} "
                     f"{_OUTCOME_WORDS[run['outcome']]}" for w, model, run in runs)


def _run_length(rate, floor, growth=None, lin=None):
    """``(t_final s, capped)`` of a confirming spin run by the assessment's one rule
    (:func:`polhode.assessment.simulations.spin_run_length`), at least ``floor`` spin periods:
    for the rigid growth rate ``growth`` (1/s), or for the nutation time constant of the
    linearisation ``lin`` (a :func:`_linearization` dict;
    :func:`polhode.assessment.margins.mode_time_constant`)."""
    tau = None
    if growth:
        tau = -1.0 / growth
    if lin is not None and lin.get("status") == "ok":
        ev = [complex(re, im) for re, im in lin["eigenvalues"]]
        kind, t = D.mode_time_constant(ev, lin["tol"])
        tau = {"growth": -t, "decay": t}.get(kind) if t is not None else None
    return S.spin_run_length(rate, tau, floor_periods=floor)


# ------------------------------------------------------------------------------ sections
def _mass_section(desc, axis_kinds):
    title = "Mass properties and principal axes"
    if desc.moments is None:
        return _skipped(title, "no [mass] table: give mass.inertia (kg m^2) or [[mass.parts]]; "
                        "every analysis of this report needs the mass properties", "5-7")
    m = desc.moments
    p = mass_principal(np.diag(m))
    sym = None
    if p.kind == "axisymmetric":
        scale = float(np.max(m))
        for a in (1, 2, 3):
            b, c = _others(a)
            if abs(m[b - 1] - m[c - 1]) <= EQUAL_MOMENTS_RTOL * scale:
                sym = a
    out = {
        "title": title, "status": "ok", "reason": None, "slides": "5-7",
        "formulas": [
            _formula("I = Σ_k [ I_k + M_k (|r_k − r_G|² Id − (r_k − r_G)(r_k − r_G)ᵀ) ] "
                     "(about the centre of mass r_G = Σ M_k r_k / M)", "6-7"),
            _formula("C_BPᵀ I C_BP = diag(I1, I2, I3); the largest moment is the major axis, the "
                     "smallest the minor", "6"),
        ],
        "inertia_B": desc.inertia_B, "moments": m, "C_BP": desc.C_BP,
        "principal_is_body": desc.principal_is_body,
        "axes": [{"axis": a, "moment": float(m[a - 1]), "kind": axis_kinds[a - 1],
                  "direction_B": desc.C_BP[:, a - 1]} for a in (1, 2, 3)],
        "kind": p.kind, "shape": p.shape, "symmetry_axis": sym,
        "mass_kg": desc.mass_kg, "center_of_mass_m": desc.center_of_mass,
        "parts": [{"name": q.name, "kind": q.kind, "mass_kg": q.mass, "center_m": q.center,
                   "dimensions_m": dict(q.dimensions)} for q in desc.parts],
        "notes": [],
    }
    if not desc.principal_is_body:
        out["notes"].append("the inertia has products of inertia: the report works in the "
                            "principal frame P, principal axis k being the one closest to body "
                            "axis k (columns of C_BP); spin axis, rotor, torque and the orbit "
                            "alignment refer to P")
    return out


def _damper(desc, rate):
    if desc.damper is not None:
        return {"inertia": desc.damper["inertia"], "viscosity": desc.damper["viscosity"],
                "hypothetical": False}
    return hypothetical_damper(desc.moments, rate)     # the assessment's, the same fuel ball


def _principal_section(desc, sims, figs, skipped):
    title = "Spin about each principal axis"
    slides = "25-30, 33-35"
    if desc.moments is None:
        return _skipped(title, "needs the mass properties ([mass])", slides), None
    m = desc.moments
    notes = []
    nominal = desc.spin_rate is None or desc.spin_rate == 0.0
    rate = 1.0 if nominal else desc.spin_rate
    if nominal:
        notes.append("no nonzero spin rate in [spin]: verdicts for a nominal n = 1 rad/s (they "
                     "hold for any n != 0; frequencies and growth rates scale with |n|)")
    damper = _damper(desc, rate)
    if desc.devices:
        notes.append("your own devices are judged about the nominal spin, in 'Your design as "
                     "specified' (they are placed for it); the spins about every axis here use "
                     + ("the [damper] fuel ball" if not damper["hypothetical"] else
                        "a hypothetical fuel ball") + " for the energy-sink checks")
    if damper["hypothetical"]:
        notes.append(f"no [damper]: the energy-sink checks use a hypothetical fuel ball J = "
                     f"{damper['inertia']:.4g} kg m^2 ({HYPOTHETICAL_DAMPER_FRACTION:g} of the "
                     f"smallest moment), Delta = {damper['viscosity']:.4g} N m s (J |n| / 4)")
    axes = []
    kinds = []
    for a in (1, 2, 3):
        r = principal_spin(m, a, rate)
        kinds.append(r.axis_kind)
        w = rate * np.eye(3)[a - 1]
        lin_r = _linearization(Spacecraft(np.diag(m)), w)
        lin_d = _linearization(Spacecraft(np.diag(m), damper=FuelBall(damper["inertia"],
                                                                     damper["viscosity"])), w)
        entry: dict[str, Any] = {"axis": a, "result": r.to_dict(),
                                 "linearization": {"rigid": lin_r, "energy_sink": lin_d}}
        entry["linearization"]["rigid"]["agrees"] = _agrees(lin_r, r.rigid_verdict, "rigid")
        entry["linearization"]["energy_sink"]["agrees"] = _agrees(lin_d, r.energy_sink_verdict,
                                                                   "energy_sink")
        if lin_r.get("status") == "ok" and r.growth_rate:
            entry["linearization"]["rigid"]["growth_rate_relative_error"] = abs(
                lin_r["max_real"] - r.growth_rate) / r.growth_rate
        axes.append(entry)
    out = {"title": title, "status": "ok", "reason": None, "slides": slides,
           "rate": rate, "rate_rpm": _rpm(rate), "nominal_rate": nominal, "damper": damper,
           "formulas": [
               _formula("δω_b'' + K δω_b = 0,  K = n² (I_a − I_b)(I_a − I_c) / (I_b I_c) "
                        "[rad²/s²]: K > 0 marginally stable (nutation frequency √K), K < 0 "
                        "unstable (growth rate √−K)", "26"),
               _formula("energy sink: min 2T = Σ I_i ω_i² at fixed Γ² = Σ I_i² ω_i²; "
                        "det H3 = −(∂G/∂x)² · 2 I_b (1 − I_b/I_a), det H4 = det H3 · 2 I_c "
                        "(1 − I_c/I_a); minimum iff both < 0 ⇔ major axis (major-axis rule)",
                        "27-29, 33-35"),
               _formula("fuel ball (simulations): (I_i − J) ω_i' + ... = Δ σ_i, σ' + ω' + "
                        "ω × σ = −Δ σ / J", "30"),
           ],
           "axes": axes, "notes": notes}

    out["simulations"] = {"status": "skipped", "reason": None}
    if not sims:
        out["simulations"]["reason"] = "simulations disabled"
    elif nominal:
        out["simulations"]["reason"] = "no nonzero spin rate given ([spin].rate)"
    else:
        runs: dict[str, dict[int, Any]] = {"rigid": {}, "energy_sink": {}}
        eps = desc.options["perturbation"]
        for entry in axes:
            a, res = entry["axis"], entry["result"]
            t_r, cap_r = _run_length(rate, RIGID_PERIODS, growth=res["growth_rate"])
            run = S.spin_run(m, a, rate, t_r, perturbation=eps)
            runs["rigid"][a] = (res["axis_kind"], run)
            entry["simulation_rigid"] = _run_entry(run, S.expected_outcome(
                "rigid", res["rigid_verdict"]), figs,
                (f"spin_axis{a}_rigid", f"spin about axis {a} ({res['axis_kind']}), rigid"),
                cap_r)
            t_d, cap_d = _run_length(rate, DAMPED_PERIODS,
                                     lin=entry["linearization"]["energy_sink"])
            run = S.spin_run(m, a, rate, t_d, perturbation=eps,
                             damper=(damper["inertia"], damper["viscosity"]))
            runs["energy_sink"][a] = (res["axis_kind"], run)
            entry["simulation_energy_sink"] = _run_entry(run, S.expected_outcome(
                "energy_sink", res["energy_sink_verdict"]), figs,
                (f"spin_axis{a}_damped", f"spin about axis {a} ({res['axis_kind']}), fuel ball"),
                cap_d)
        params = {"n": f"{to_rpm(rate):.4g} rpm", "δω/n": f"{eps:g}"}
        out["simulations"] = {"status": "ok", "reason": None, "figures": [
            figs.add("principal_rigid", F.principal_nutation(runs["rigid"], m, "rigid", params),
                     "Nutation angle of a slightly perturbed spin about each principal axis, rigid "
                     f"body (slide 26): {_outcomes_text(runs['rigid'])}.",
                     "nutation angle against time, rigid body, three axes"),
            figs.add("principal_damped",
                     F.principal_nutation(runs["energy_sink"], m, "energy_sink",
                                          dict(params, J=f"{damper['inertia']:.3g} kg m²",
                                               Δ=f"{damper['viscosity']:.3g} N m s")),
                     f"The same spins with a {'hypothetical ' if damper['hypothetical'] else ''}"
                     "viscous fuel-ball damper (slide 30; major-axis rule, slides 27-29): "
                     f"{_outcomes_text(runs['energy_sink'])}.",
                     "nutation angle against time with a fuel-ball damper, three axes")]}
    if out["simulations"]["status"] == "skipped":
        skipped.append({"section": "principal_axes", "part": "simulations",
                        "reason": out["simulations"]["reason"]})
    return out, kinds


def _probe_speeds(r):
    """Rotor speeds to simulate: stable in both models, unstable in both, and (when it exists)
    rigid-stable but energy-sink unstable (the lecture's (-600, -300) rpm zone). rad/s."""
    lo, hi = r.rigid_critical_speeds
    p = r.energy_sink_pole
    es_lo, es_hi = min(lo, p), max(hi, p)
    width = es_hi - es_lo
    if width <= 0.0:
        width = abs(r.rate) * r.moments[r.axis - 1] / r.rotor_inertia or 1.0
    out = [("stable (both models)", es_hi + width / 3.0)]
    if hi > lo:
        out.append(("unstable (both models)", 0.5 * (lo + hi)))
    if p < lo:
        out.append(("rigid stable, energy sink unstable", 0.5 * (p + lo)))
    elif p > hi:
        out.append(("rigid stable, energy sink unstable", 0.5 * (hi + p)))
    return out


def _bands_text(intervals_rpm):
    """'w_R < -300 rpm or w_R > 300 rpm' from ``ranges_rpm`` intervals."""
    parts = []
    for lo, hi in intervals_rpm:
        if math.isinf(lo) and math.isinf(hi):
            parts.append("any w_R")
        elif math.isinf(lo):
            parts.append(f"w_R < {hi:.6g} rpm")
        elif math.isinf(hi):
            parts.append(f"w_R > {lo:.6g} rpm")
        else:
            parts.append(f"{lo:.6g} rpm < w_R < {hi:.6g} rpm")
    return " or ".join(parts) if parts else "no rotor speed"


def _dual_spin_section(desc, sims, figs, skipped, damper):
    title = "Dual spin: rotor speed bands"
    slides = "31-38"
    if desc.moments is None:
        return _skipped(title, "needs the mass properties ([mass])", slides)
    if desc.spin_axis is None or desc.spin_rate is None:
        return _skipped(title, "needs the spin axis and rate ([spin] axis, rate): the rotor "
                        "turns about the spin axis", slides)
    m, a, n = desc.moments, desc.spin_axis, desc.spin_rate
    notes = []
    if desc.rotor_inertia is not None:
        i_r, hyp = desc.rotor_inertia, False
    elif desc.options.get("rotor_inertia") is not None:
        i_r, hyp = desc.options["rotor_inertia"], True
        notes.append(f"no [rotor]: bands for a hypothetical rotor I_R = {i_r:g} kg m^2 "
                     "(report.rotor_inertia)")
    else:
        i_r, hyp = HYPOTHETICAL_ROTOR_FRACTION * float(m[a - 1]), True
        notes.append(f"no [rotor]: bands for a hypothetical rotor I_R = {i_r:.4g} kg m^2 "
                     f"({HYPOTHETICAL_ROTOR_FRACTION:g} of I_{a}); set report.rotor_inertia or "
                     "add a [rotor] table")
    r = dual_spin(m, a, n, i_r)
    rigid_rpm, sink_rpm = r.ranges_rpm("rigid"), r.ranges_rpm("energy_sink")
    out = {"title": title, "status": "ok", "reason": None, "slides": slides,
           "rotor_inertia": i_r, "hypothetical_rotor": hyp, "result": r.to_dict(),
           "rigid_text": _bands_text(rigid_rpm), "energy_sink_text": _bands_text(sink_rpm),
           "formulas": [
               _formula("rigid: K = (n (I_a − I_b) + I_R ω_R)(n (I_a − I_c) + I_R ω_R) / "
                        "(I_b I_c) > 0 (Example I)", "32, 37"),
               _formula("energy sink: ((I_a − I_k) n + I_R ω_R) / (I_a n + I_R ω_R) > 0 for "
                        "k = b, c; pole ω_R = −I_a n / I_R (Example II)", "33-36, 38"),
           ],
           "notes": notes + list(r.notes)}
    marks = []
    if desc.rotor_speed is not None:
        w = desc.rotor_speed
        sc = Spacecraft(np.diag(m), wheels=[Wheel(np.eye(3)[a - 1], i_r, w)])
        pt = r.at(w)
        lin = _linearization(sc, n * np.eye(3)[a - 1])
        lin["agrees"] = _agrees(lin, pt.rigid_verdict, "rigid")
        out["operating_point"] = {"point": pt.to_dict(), "linearization_rigid": lin}
        marks.append(("operating", w))
    probes = []
    for label, w in _probe_speeds(r):
        pt = r.at(w)
        e = np.eye(3)[a - 1]
        lin_r = _linearization(Spacecraft(np.diag(m), wheels=[Wheel(e, i_r, w)]), n * e)
        lin_d = _linearization(Spacecraft(np.diag(m), wheels=[Wheel(e, i_r, w)],
                                          damper=FuelBall(damper["inertia"],
                                                          damper["viscosity"])), n * e)
        lin_r["agrees"] = _agrees(lin_r, pt.rigid_verdict, "rigid")
        lin_d["agrees"] = _agrees(lin_d, pt.energy_sink_verdict, "energy_sink")
        probes.append({"label": label, "rotor_rate": w, "rotor_rate_rpm": _rpm(w),
                       "point": pt.to_dict(),
                       "linearization": {"rigid": lin_r, "energy_sink": lin_d}})
        marks.append((f"{to_rpm(w):.0f}", w))
    out["probes"] = probes
    out["figures"] = [figs.add(
        "rotor_bands", F.rotor_bands(r, marks),
        f"Stable rotor speeds about axis {a}. Rigid (slide 32): {out['rigid_text']}. With energy "
        f"dissipation (slide 36): {out['energy_sink_text']}.",
        "stable and unstable rotor-speed bands, rigid and energy-sink models")]

    out["simulations"] = {"status": "skipped", "reason": None}
    if not sims:
        out["simulations"]["reason"] = "simulations disabled"
    elif n == 0.0:
        out["simulations"]["reason"] = "spin rate n = 0 (a pure momentum wheel): no nutation " \
                                       "time scale of the body to simulate"
    else:
        eps = desc.options["perturbation"]
        runs = []
        for pr in probes:
            w, pt = pr["rotor_rate"], pr["point"]
            t_r, cap_r = _run_length(n, RIGID_PERIODS, growth=pt["growth_rate"])
            run = S.spin_run(m, a, n, t_r, perturbation=eps, rotor=(i_r, w))
            tag = f"rotor_{to_rpm(w):+.0f}rpm"
            pr["simulation_rigid"] = _run_entry(
                run, S.expected_outcome("rigid", pt["rigid_verdict"]), figs,
                (f"{tag}_rigid", f"dual spin, rotor at {to_rpm(w):+.0f} rpm, rigid"), cap_r)
            runs.append((w, "rigid", run))
            t_d, cap_d = _run_length(n, DAMPED_PERIODS, lin=pr["linearization"]["energy_sink"])
            run = S.spin_run(m, a, n, t_d, perturbation=eps, rotor=(i_r, w),
                             damper=(damper["inertia"], damper["viscosity"]))
            pr["simulation_energy_sink"] = _run_entry(
                run, S.expected_outcome("energy_sink", pt["energy_sink_verdict"]), figs,
                (f"{tag}_damped", f"dual spin, rotor at {to_rpm(w):+.0f} rpm, fuel ball"), cap_d)
            runs.append((w, "energy_sink", run))
        out["simulations"] = {"status": "ok", "reason": None, "figures": [figs.add(
            "dual_spin_runs",
            F.dual_spin_nutation(runs, m, {"n": f"{to_rpm(n):.4g} rpm",
                                           "I_R": f"{i_r:.3g} kg m²",
                                           "J": f"{damper['inertia']:.3g} kg m²"}),
            "Nutation of the dual spinner at the probe rotor speeds: rigid (dashed) and with the "
            f"fuel-ball damper (solid): {_dual_outcomes_text(runs)} (slides 37-38).",
            "nutation angle against time for several rotor speeds, rigid and damped")]}
    if out["simulations"]["status"] == "skipped":
        skipped.append({"section": "dual_spin", "part": "simulations",
                        "reason": out["simulations"]["reason"]})
    return out


def _orientation_quaternion(C_BA):
    """``q_NB`` of the attitude ``C_BN = C_BA`` (N = orbit frame at t = 0)."""
    from scipy.spatial.transform import Rotation
    return Rotation.from_matrix(np.asarray(C_BA).T).as_quat(scalar_first=True)


def _gravity_gradient_section(desc, sims, figs, skipped, known_run=None, known_gg=None):
    title = "Gravity-gradient stability"
    slides = "47-59"
    if desc.moments is None:
        return _skipped(title, "needs the mass properties ([mass])", slides)
    if desc.orbit is None:
        return _skipped(title, "no [orbit] table (give altitude, radius or mean_motion): the "
                        "gravity-gradient analysis needs the orbit", slides)
    m, o = desc.moments, desc.orbit
    g = gravity_gradient(m, orbit_radius=o["radius"], mu=o["mu"])
    ranked = gravity_gradient_orientations(m, orbit_radius=o["radius"], mu=o["mu"])
    best = ranked.best
    n = g.mean_motion
    orb = CircularOrbit(o["radius"], o["mu"], o["planet_radius"])
    lin = _linearization(Spacecraft(np.diag(m), torques=[GravityGradient(orb)]), [0.0, -n, 0.0])
    lin["agrees"] = _agrees(lin, g.verdict, "rigid")
    C_best = np.array(best.C_BA)
    lin_b = _linearization(Spacecraft(np.diag(m), torques=[GravityGradient(orb)]),
                           C_best @ np.array([0.0, -n, 0.0]), _orientation_quaternion(C_best))
    lin_b["agrees"] = _agrees(lin_b, best.result.verdict, "rigid")
    out: dict[str, Any]
    out = {"title": title, "status": "ok", "reason": None, "slides": slides,
           "orbit": {"radius_m": o["radius"], "altitude_m": o["radius"] - o["planet_radius"],
                     "mu": o["mu"], "mean_motion": n, "period_s": g.orbit_period},
           "as_described": {"label": AS_MOUNTED, "result": g.to_dict(), "linearization": lin},
           "best": {"label": best.label, "C_BA": best.C_BA, "result": best.result.to_dict(),
                    "linearization": lin_b},
           "orientations": [{"label": e.label, "k1": e.result.k1, "k3": e.result.k3,
                             "region": e.result.region, "verdict": e.result.verdict,
                             "energy_sink_verdict": e.result.energy_sink_verdict}
                            for e in ranked],
           "formulas": [
               _formula("n = √(μ / R³); M = 3 n² c × (I c), c the nadir in body axes", "48, 53"),
               _formula("pitch: I2 θ2'' + 3 n² (I1 − I3) θ2 = 0, stable iff I1 > I3", "55-56"),
               _formula("roll-yaw: s⁴ + s² n² (1 + 3 k1 + k1 k3) + 4 n⁴ k1 k3 = 0, "
                        "k1 = (I2 − I3)/I1, k3 = (I2 − I1)/I3", "57"),
               _formula("stable iff 1 + 3 k1 + k1 k3 > 0, k1 k3 > 0 and (1 + 3 k1 + k1 k3)² > "
                        "16 k1 k3 (Fig. 6.9); Lagrange k1 > k3 > 0 survives dissipation, "
                        "DeBra-Delp (k1, k3 < 0) does not", "57-58"),
               _formula("best: major axis on the orbit normal, minor axis on the nadir", "59"),
           ],
           "notes": ["the analysis is for the Earth-pointing attitude (body at rest in the orbit "
                     "frame, principal axis k along a_k as described); spin and rotor are not "
                     "part of it"] + list(g.notes)}
    pts = [(e.label, e.result.k1, e.result.k3) for e in ranked]
    out["figures"] = [figs.add(
        "k_plane", F.k_plane(pts, best=(best.label, best.result.k1, best.result.k3),
                             mounted=("as described", g.k1, g.k3)),
        f"Fig. 6.9: regions of the (k1, k3) plane (Lagrange green, DeBra-Delp blue, unstable "
        f"red). As described: k1 = {g.k1:.4g}, k3 = {g.k3:.4g} ({g.region}); best orientation "
        f"{best.label}: {best.result.region}.",
        "the k1-k3 stability chart with the spacecraft's points")]

    out["simulations"] = {"status": "skipped", "reason": None}
    if not sims:
        out["simulations"]["reason"] = "simulations disabled"
    else:
        t_final = S.GG_ORBITS * g.orbit_period
        cases = [("as described", np.eye(3), g, "as_described")]
        if best.label != AS_MOUNTED:
            cases.append((f"best: {best.label}", C_best, best.result, "best"))
        runs = []
        for label, C, res, key in cases:
            # the rigid body as described: the assessment's confirming run when it made one
            # (the same run: no devices, no damper), else its own
            run = (known_gg if key == "as_described" and known_gg is not None
                   and not desc.devices and desc.damper is None
                   else S.gravity_gradient_run(m, o, C, t_final))
            out[key]["simulation"] = _run_entry(run, S.expected_outcome("rigid", res.verdict),
                                                figs, (f"gravity_gradient_{key}",
                                                       f"gravity-gradient libration, {label}"))
            runs.append((f"{label}: {res.region}, {run['outcome']}", run))
        out["simulations"] = {"status": "ok", "reason": None, "figures": [figs.add(
            "libration", F.libration(runs, g.orbit_period,
                                     {"n": f"{n:.4g} rad/s",
                                      "initial": f"{math.degrees(S.GG_ANGLE):g} deg"}),
            "Libration about the orbit-frame equilibrium, full nonlinear gravity-gradient torque "
            "(slide 53), starting 1 deg off in each angle.",
            "roll, pitch and yaw libration angles against time in orbits")]}
    if out["simulations"]["status"] == "skipped":
        skipped.append({"section": "gravity_gradient", "part": "simulations",
                        "reason": out["simulations"]["reason"]})
    if desc.rotor_inertia and desc.rotor_speed and desc.spin_axis:
        out["momentum_bias"] = _momentum_bias(desc, m, n)
    if o.get("eccentricity", 0.0) > 0.0:
        out["elliptic"] = _elliptic_pitch(m, o, sims, figs, known_run)
        out["notes"].append(
            f"the orbit is elliptic (e = {o['eccentricity']:.4g}): the analysis above is that "
            "of the circular orbit of the same semi-major axis (e = 0), and its simulations "
            "run on that circular orbit; the actual orbit is analysed in 'elliptic' (pitch "
            "and roll-yaw Floquet verdicts about the periodic pitch libration), for the body "
            "as described")
    return out


def _momentum_bias(desc, m, n):
    """The file's rotor as a momentum wheel in gravity gradient: ``h = I_R w_R`` along the spin
    axis, in the orbit-frame attitudes (:func:`polhode.stability.momentum_bias_orientations`),
    the body as described and the best alignment, with the minimum bias when the wheel is on
    the pitch axis."""
    from ..stability import minimum_bias, momentum_bias_orientations
    h = float(desc.rotor_inertia * desc.rotor_speed)
    entries = momentum_bias_orientations(m, desc.spin_axis, h, mean_motion=n)
    described = next(x for x in entries if np.array_equal(np.array(x.C_BA), np.eye(3)))
    best = entries[0]
    out = {"wheel_axis": desc.spin_axis, "h": h,
           "formulas": [_formula("x² + B x + C = 0, B = 1 + 3 k1 + k1 k3 − a k3 − b k1 + a b, "
                                 "C = (4 k1 − a)(k3 − b), a = h/(n I1), b = h/(n I3)",
                                 "57 (h = 0); Hughes ch. 9")],
           "as_described": {"label": AS_MOUNTED, "verdict": described.verdict,
                            "tilt_deg": described.tilt_deg,
                            "result": None if described.result is None
                            else described.result.to_dict(), "note": described.note},
           "best": {"label": best.label, "verdict": best.verdict, "tilt_deg": best.tilt_deg,
                    "result": None if best.result is None else best.result.to_dict(),
                    "note": best.note}}
    if desc.spin_axis == 2:
        out["minimum_bias"] = minimum_bias(m, mean_motion=n).to_dict()
    return out


def _elliptic_pitch(m, o, sims, figs, known_run=None):
    """The elliptic orbit, as described (principal axes along the orbit frame): the periodic
    pitch libration of the family from theta = 0, followed in e from the circular orbit, its
    Floquet verdict and that of roll and yaw about it, the (e, K) and (k1, k3) charts with the
    point, and a confirming run of the full model."""
    from ..stability.elliptic_pitch import pitch_chart
    from ..stability.elliptic_roll_yaw import roll_yaw_chart, roll_yaw_elliptic
    e = float(o["eccentricity"])
    ry = roll_yaw_elliptic(e, inertia=tuple(float(x) for x in m))     # the thin plate too
    K, k1, k3, sol = ry.K, ry.k1, ry.k3, ry.pitch
    out: dict[str, Any] = {"e": e, "K": K, "formulas": [
        _formula("(1 + e cos v) θ'' − 2 e sin v (θ' − 1) + 3 K sin θ cos θ = 0, K = (I1 − I3)/I2, "
                 "' = d/dv (true anomaly); stable iff |tr M| < 2 (Floquet, det M = 1)",
                 "56 (e = 0); Modi & Brereton 1969"),
        _formula("roll-yaw about the periodic pitch: periodic coefficients in v; stable iff the "
                 "four Floquet multipliers lie on the unit circle", "57-58 (e = 0); Kane 1965")]}
    if not sol.found:
        out.update(status="no_solution", verdict="no libration", note=sol.summary)
    else:
        assert ry.multipliers is not None       # about the periodic pitch libration found
        out.update(status="ok", motion=sol.motion, note=sol.note, pitch_verdict=sol.verdict,
                   slope=sol.slope,
                   amplitude_deg=math.degrees(sol.amplitude), trace=sol.trace,
                   multipliers_abs=[float(abs(x)) for x in sol.multipliers],
                   determinant=sol.determinant, k1=k1, k3=k3,
                   roll_yaw_verdict=ry.roll_yaw_verdict,
                   roll_yaw_multipliers_abs=[float(abs(x)) for x in ry.multipliers],
                   verdict=ry.verdict)
        if sims:
            # the full model, pitch and roll-yaw: the assessment's confirming run when it made
            # one of the same libration (it does for a design on this orbit), else its own
            run = (known_run if known_run is not None and known_run["slope"] == sol.slope
                   else S.pitch_periodic_run(m, o, sol.slope))
            expected = {"stable": "bounded", "unstable": "departed"}.get(ry.verdict)
            run["confirms"] = None if expected is None or run["outcome"] == "inconclusive" \
                else run["outcome"] == expected
            out["simulation"] = run
    chart = pitch_chart(np.linspace(0.0, max(0.9, min(0.99, 1.1 * e)), CHART_POINTS),
                        np.linspace(-1.0, 1.0, CHART_POINTS))
    out["figures"] = [figs.add("pitch_chart", F.pitch_chart(chart, e, K),
                               f"Pitch libration on an elliptic orbit: the (e, K) chart of the "
                               f"periodic solution from θ = 0, this spacecraft at e = {e:.4g}, "
                               f"K = {K:.4g} ({out['verdict']}).",
                               "the (e, K) stability chart with the spacecraft's point")]
    k = np.linspace(-0.99, 0.99, K_CHART_POINTS)
    out["figures"].append(figs.add(
        "elliptic_k_plane", F.elliptic_k_plane(roll_yaw_chart(e, k, k), k1, k3),
        f"Fig. 6.9 on this orbit (e = {e:.4g}): pitch and roll-yaw Floquet verdicts about the "
        f"periodic pitch libration; this spacecraft at k1 = {k1:.4g}, k3 = {k3:.4g}.",
        "the (k1, k3) chart on the elliptic orbit with the spacecraft's point"))
    return out


def _constant_torque_section(desc, sims, figs, skipped):
    title = "Gyroscopic stiffness under a thruster torque"
    slides = "40-46"
    if desc.moments is None:
        return _skipped(title, "needs the mass properties ([mass])", slides)
    if desc.thruster_torque_B is None:
        return _skipped(title, "no [thruster] table (torque in N m, body axes)", slides)
    if desc.spin_axis is None or not desc.spin_rate:
        return _skipped(title, "needs a nonzero spin about a principal axis ([spin]): "
                        "gyroscopic stiffness comes from the spin", slides)
    m, a, n = desc.moments, desc.spin_axis, desc.spin_rate
    b, c = _others(a)
    scale = float(np.max(m))
    if abs(m[b - 1] - m[c - 1]) > EQUAL_MOMENTS_RTOL * scale:
        return _skipped(title, f"the closed form of slides 40-46 needs an axisymmetric body "
                        f"about the spin axis {a} (I_{b} = I_{c}); here I_{b} = "
                        f"{m[b - 1]:.6g} and I_{c} = {m[c - 1]:.6g} kg m^2. Simulate it "
                        "instead (polhode simulate)", slides)
    i, i3 = 0.5 * (m[b - 1] + m[c - 1]), float(m[a - 1])
    if i == i3:
        return _skipped(title, "spherical body (I = I3): no gyroscopic coupling, the torque "
                        "simply spins it up", slides)
    tq = desc.thruster_torque_P
    notes = []
    if tq[a - 1] != 0.0:
        notes.append(f"the axial part M_{a} = {tq[a - 1]:g} N m changes the spin rate "
                     f"(n' = M_{a} / I_{a}) and is left out of the closed form")
    r = constant_torque([i, i, i3], n, [tq[b - 1], tq[c - 1], 0.0])
    out = {"title": title, "status": "ok", "reason": None, "slides": slides,
           "axes": {"spin": a, "transverse": [b, c]}, "torque_P": tq, "result": r.to_dict(),
           "formulas": [
               _formula("λ = (I − I3) n / I, μ = M1 / I; ω1 = (μ/λ) sin λt, ω2 = (μ/λ)(cos λt "
                        "− 1)", "44"),
               _formula("θ1 = −A_p (1 − cos ω_p t) + A_n (1 − cos ω_n t), θ2 = A_p sin ω_p t − "
                        "A_n sin ω_n t; A_p = M1 I / ((I − I3) n² I3), ω_p = I3 n / I, "
                        "A_n = M1 / ((I − I3) n²), ω_n = n", "45-46"),
               _formula("tilt bound 2 (|A_p| + |A_n|) ∝ 1/n²: the faster the spin, the stiffer",
                        "46"),
           ],
           "notes": notes}
    if r.tilt_bound > 0.2:
        out["notes"].append(f"tilt bound {r.tilt_bound:.3g} rad is not small: the small-angle "
                            "solution is only indicative")
    out["simulations"] = {"status": "skipped", "reason": None}
    if not sims:
        out["simulations"]["reason"] = "simulations disabled"
    else:
        periods = [2.0 * math.pi / abs(w) for w in (r.precession_frequency, r.nutation_frequency)]
        t_final = desc.thruster_duration or 2.0 * max(periods)
        run = S.constant_torque_run(r, t_final)
        entry = S.public(run)
        entry["view"] = figs.view("constant_torque", run, "spin under a constant torque")
        tol = max(0.05 * r.tilt_bound, 1e-12)
        entry["tolerance_rad"] = tol
        entry["confirms"] = bool(run["max_error_rad"] <= tol)
        out["simulation"] = entry
        out["simulations"] = {"status": "ok", "reason": None, "figures": [figs.add(
            "epicycloid", F.epicycloid(run, r),
            f"Spin-axis motion under the constant torque: simulation against the epicycloid of "
            f"slide 46 (largest difference {run['max_error_rad']:.3g} rad, tilt bound "
            f"{r.tilt_bound:.3g} rad).",
            "epicycloid of the spin axis, simulation and closed form")]}
    if out["simulations"]["status"] == "skipped":
        skipped.append({"section": "constant_torque", "part": "simulations",
                        "reason": out["simulations"]["reason"]})
    return out


# ------------------------------------------------------------------------------ entry point
def _design_section(a, figs, sims):
    """The report's first section: the assessment (:func:`polhode.assessment.assess`), its
    ranked verdicts as JSON, the damper tuning of a design whose nutation decays, and the
    figure and 3-D view of the design's confirming run."""
    out = {"title": "Your design as specified", "status": "ok", "reason": None,
           "slides": "25-38, 47-59", "mode": a.mode, "mode_text": a.mode_text,
           "assessment": a.to_dict(), "notes": list(a.notes), "formulas": []}
    if a.top is None:
        out.update(status="skipped", reason="; ".join(a.notes) or "no operating point")
        return out
    for key, (title, run) in a.runs.items():
        figs.view(key, run, title)
    tune = a.extras.get("tuning_spacecraft")
    if tune is not None and a.top.key == "spin.full_model" and (a.top.time_constant or 0) > 0:
        D._tuning(tune[0], tune[1], out)
    if "tuning" in out:
        tn = out["tuning"]
        tn["figure"] = figs.add(
            "damper_tuning", F.damper_tuning(tn, {"n": f"{to_rpm(a.description.spin_rate):.4g} "
                                                       "rpm"}),
            f"Nutation time constant of the design's spin against the {tn['parameter']} of its "
            f"{tn['device_name']} (linearised full model): shortest, "
            f"{tn['best_time_constant_s']:.3g} s, at {tn['best_value']:.3g}; as specified "
            f"{tn['current_value']:.3g}. Too little damping dissipates little, too much locks "
            "the damper to the body (Den Hartog's tuned absorber).",
            "nutation time constant against damping, log-log")
    if sims and "design" in a.runs:
        run = a.runs["design"][1]
        top = a.top
        outcome = {"grows": "grows", "decays": "decays", "bounded": "stays bounded"}[
            run["outcome"]]
        agree = {True: "as the verdict predicts", False: "against the verdict",
                 None: "inconclusive"}[top.confirms]
        out["figures"] = [figs.add(
            "operating_point", F.nutation([("as specified", F.PALETTE[1], "-", run)],
                                          "Your design as specified",
                                          {"n": f"{to_rpm(a.description.spin_rate):.4g} rpm"}),
            f"Your design as specified ({top.motion}; {top.model}), from a transverse rate "
            f"perturbation: the nutation {outcome} over {run['t_final_s']:.4g} s ({agree}; "
            f"verdict: {top.verdict}).", "nutation angle against time of the design as specified")]
    return out


def build(desc=None, *, simulations=None, progress=False):
    """Compute the whole report for a spacecraft description.

    Parameters
    ----------
    desc : SpacecraftDescription, optional
        Default: the lecture's example satellite (:func:`~polhode.assessment.description.
        default`).
    simulations : bool, optional
        Run the confirming simulations (default: the file's ``report.simulations``, true).
    progress : bool or None
        A progress bar of the sections on stderr (:class:`polhode.batch.progress.Progress`):
        None shows it only on a terminal (the CLI), False never (default).

    Returns
    -------
    Report

    Examples
    --------
    >>> rep = build(simulations=False)
    >>> rep.sections["dual_spin"]["rigid_text"]
    'w_R < -300 rpm or w_R > 300 rpm'
    >>> rep.sections["dual_spin"]["energy_sink_text"]
    'w_R < -600 rpm or w_R > 300 rpm'
    >>> rep.sections["gravity_gradient"]["status"]
    'skipped'
    """
    t_start = time.perf_counter()
    if desc is None:
        desc = default()
    if not isinstance(desc, SpacecraftDescription):
        raise ValueError(f"desc: expected a SpacecraftDescription, got {type(desc).__name__}")
    sims = desc.options.get("simulations", True) if simulations is None else bool(simulations)
    figs = _Figures()
    skipped: list[dict[str, Any]] = []
    timing = {}
    bar = Progress(5, enabled=progress, desc="report", unit="section")

    t = time.perf_counter()
    principal, kinds = _principal_section(desc, sims, figs, skipped)
    timing["principal_axes"] = time.perf_counter() - t
    bar.update(1)
    damper = principal.get("damper")
    t = time.perf_counter()
    if damper is None and desc.moments is not None:
        damper = _damper(desc, 1.0)
    a = assess(desc, simulations=sims)
    design = _design_section(a, figs, sims)
    timing["design"] = time.perf_counter() - t
    bar.update(1)
    sections = {"design": design, "mass": _mass_section(desc, kinds)}
    sections["principal_axes"] = principal
    t = time.perf_counter()
    sections["dual_spin"] = _dual_spin_section(desc, sims, figs, skipped, damper)
    timing["dual_spin"] = time.perf_counter() - t
    bar.update(1)
    t = time.perf_counter()
    sections["gravity_gradient"] = _gravity_gradient_section(
        desc, sims, figs, skipped, a.extras.get("elliptic", {}).get("run"),
        a.runs.get("gravity_gradient", (None, None))[1])
    timing["gravity_gradient"] = time.perf_counter() - t
    bar.update(1)
    t = time.perf_counter()
    sections["constant_torque"] = _constant_torque_section(desc, sims, figs, skipped)
    timing["constant_torque"] = time.perf_counter() - t
    bar.update(1)
    skipped = [{"section": key, "part": None, "reason": sec["reason"]}
               for key, sec in sections.items() if sec["status"] == "skipped"] + skipped
    bar.close()
    timing["total"] = time.perf_counter() - t_start
    data = {
        "schema": SCHEMA,
        "polhode_version": __version__,
        "spacecraft": {"name": desc.name, "notes": desc.notes, "source": desc.source},
        "settings": {"simulations": sims, "rtol": S.RTOL, "atol": S.ATOL,
                     "samples": S.SAMPLES, "perturbation": desc.options["perturbation"],
                     "outcome_thresholds": {"grow": S.GROW, "decay": S.DECAY},
                     "linearization": True},
        "sections": sections,
        "skipped": skipped,
        "figures": {k: {"caption": v["caption"], "alt": v["alt"]} for k, v in figs.items.items()},
        "timing_s": timing,
    }
    return Report(data=jsonable(data), figures=figs.items, views=figs.views)
