"""The analyses that apply to a design as specified, each turned into a :class:`Verdict`.

:func:`assess` recognises the design's operating mode (:data:`~.verdict.MODES`) from what the
description gives (a spin, a rotor with its speed, an orbit), runs the analyses of that mode on
the design *as specified* (its own devices, its rotor at its speed, its orbit with its
eccentricity) and ranks them (:mod:`.verdict`). Each verdict is confirmed by a nonlinear
simulation of its own model from a small perturbation of its motion, and, where the design's own
initial state is another motion (an Earth pointer released aligned with the orbit frame), from
that state too.

Sources: slides 25-38 (spins, dual spin, energy sink), 47-59 (gravity gradient) of the lecture;
Hughes, *Spacecraft Attitude Dynamics* (2004), ch. 9 (momentum bias, spinning satellites in
orbit); Modi & Brereton 1969 and Kane 1965 (elliptic orbits); Lyapunov's first method (slides
14-16) for every linearisation.
"""
from __future__ import annotations

import dataclasses
import math
import time
from typing import Any, Literal

import numpy as np

from ..models.gravity_gradient import CircularOrbit
from ..spacecraft import FuelBall, GravityGradient, Spacecraft, Wheel
from ..stability import (
    dual_spin,
    energy_sink_time_constant,
    gravity_gradient,
    linearize,
    momentum_bias_orientations,
    principal_spin,
    spinning_satellite,
)
from ..stability.damper_tuning import nutation_time_constant
from ..units import to_rpm
from . import margins as Mg
from . import simulations as S
from .verdict import CLOSED_FORM, ESTIMATE, FIDELITY, FULL, HYPOTHETICAL, Assessment, Verdict

#: The two models of the closed forms: rigid, and with internal energy dissipation.
_Model = Literal["rigid", "energy_sink"]
#: Hypothetical fuel ball of a design without dampers (for a time constant only, ranked last;
#: also the report's per-axis energy-sink checks): J = this fraction of the smallest moment,
#: Delta = J |n| / 4 (a relative-rate time constant of 4 / |n|, near the fastest damping).
HYPOTHETICAL_DAMPER_FRACTION = 0.1
HYPOTHETICAL_DAMPER_RATE = 0.25
#: Relative tolerance for an axisymmetric body about the spin axis (spinning satellites).
AXISYMMETRY_RTOL = 1e-6
#: Orbits of the confirming runs in orbit (the periodic motions have their own lengths).
ORBIT_RUN_ORBITS = 10.0


def linear_word(kind):
    """The verdict of a linearisation from its modes (``kind`` of
    :func:`~polhode.stability.nutation_time_constant`): a growing mode is "unstable"; all the
    moving modes decaying is "asymptotically stable" (the zero eigenvalues of conserved
    quantities, the neighbouring spins of the same family, left out); else "marginally
    stable"."""
    return {"growth": "unstable", "decay": "asymptotically stable"}.get(kind, "marginally stable")


def signed_tau(kind, tau):
    """A ``(kind, tau)`` of :func:`~polhode.stability.nutation_time_constant` as one signed
    time constant, s (negative: grows)."""
    if tau is None or kind == "none":
        return None
    return -float(tau) if kind == "growth" else float(tau)


def hypothetical_damper(moments, rate):
    """The fuel ball of :data:`HYPOTHETICAL_DAMPER_FRACTION` (dict: inertia, viscosity)."""
    j = HYPOTHETICAL_DAMPER_FRACTION * float(np.min(moments))
    return {"inertia": j, "viscosity": HYPOTHETICAL_DAMPER_RATE * j * abs(rate),
            "hypothetical": True}


#: A [spin] about principal axis 2 whose rate is the orbit's mean motion to this fraction is the
#: body at rest in the orbit frame (an Earth pointer), not a spinning satellite.
ORBIT_RATE_RTOL = 0.1


def orbit_rate_spin(desc):
    """Whether ``[spin]`` is the orbit rate about the pitch axis (principal axis 2): the body
    turning once per orbit, at rest in the orbit frame, an Earth pointer (either sign taken:
    files write the orbit rate as the user thinks of it)."""
    if desc.orbit is None or desc.spin_axis != 2 or not desc.spin_rate:
        return False
    o = desc.orbit
    n = math.sqrt(o["mu"] / o["radius"] ** 3)
    return abs(abs(desc.spin_rate) - n) <= ORBIT_RATE_RTOL * n


def mode_of(desc):
    """The operating mode of a description (a key of :data:`~.verdict.MODES`)."""
    spin = (desc.spin_axis is not None and desc.spin_rate not in (None, 0.0)
            and not orbit_rate_spin(desc))
    rotor = desc.rotor_inertia is not None and desc.rotor_speed not in (None, 0.0)
    if desc.orbit is not None:
        if spin:
            return "spinning_in_orbit"
        return "momentum_bias" if rotor else "earth_pointing"
    if spin:
        return "dual_spin" if rotor else "inertial_spin"
    return "none"


def _rotor_note(desc, notes):
    if desc.rotor_inertia is not None and desc.rotor_speed in (None, 0.0):
        notes.append("[rotor] gives no speed (or zero): the rotor is at rest relative to the "
                     "body, so the design is judged as a rigid vehicle (w_R = 0); the rotor "
                     "speeds that would change the verdict are in the dual-spin section")


def _design_parts(desc, a):
    """The design's own spacecraft at the spin about principal axis ``a`` (principal frame P):
    its rotor at its speed, its devices, its [damper] fuel ball; and the locked moments."""
    e = np.eye(3)[a - 1]
    rotor = desc.rotor_inertia is not None and desc.rotor_speed not in (None, 0.0)
    wheels = [Wheel(e, desc.rotor_inertia, desc.rotor_speed)] if rotor else []
    fb = None if desc.damper is None else FuelBall(desc.damper["inertia"],
                                                   desc.damper["viscosity"])
    devices = [d.rotated(desc.C_BP.T) for d in desc.devices]
    sc = Spacecraft(np.diag(desc.moments), wheels=wheels, damper=fb, devices=devices)
    J = sc.locked_inertia
    off = J - np.diag(np.diag(J))
    if np.max(np.abs(off)) > 1e-9 * np.max(np.abs(J)):
        raise ValueError(
            "devices: the devices at rest add products of inertia in the principal frame "
            f"(largest {np.max(np.abs(off)):.3g} kg m²): place them so that the spin axis stays "
            "a principal axis of the whole vehicle")
    return sc, np.diag(J).copy(), wheels, fb


def _words_devices(desc):
    parts = []
    if desc.devices:
        parts.append(Mg._device_names(desc.devices))
    if desc.damper is not None:
        parts.append(f"fuel ball J = {desc.damper['inertia']:.4g} kg m², Δ = "
                     f"{desc.damper['viscosity']:.4g} N m s")
    return ", ".join(parts)


# ------------------------------------------------------------------------------ spins
class _Runs:
    """Confirming runs shared between verdicts of the same model (one run per model)."""

    def __init__(self, sims):
        self.sims = sims
        self.cache = {}
        self.kept = {}             # key -> (title, run) for the report's views and figures

    def get(self, key, make):
        if not self.sims:
            return None
        if key not in self.cache:
            self.cache[key] = make()
        return self.cache[key]


def _confirm_spin(v, run, what):
    if run is None:
        return
    detail = (f"nutation {run['initial']:.3g}° → max {run['max']:.3g}°, "
              f"{run['ratio_final']:.3g}x at the end, over {run['t_final_s']:.4g} s")
    if run.get("capped"):
        detail += " (cut at the run-length cap)"
    v.confirm(what, run["outcome"], detail,
              {k: run[k] for k in ("t_final_s", "initial", "max", "ratio_max", "ratio_final")},
              view=run.get("view"))


def spin_verdicts(desc, runs, notes, extras):
    """Verdicts of a spin about principal axis ``desc.spin_axis`` (torque-free, a rotor on the
    spin axis at its speed, the design's dampers): full model linearised, the energy-sink
    estimate, the rigid closed forms and the energy-sink rule, a hypothetical fuel ball last."""
    a, n = desc.spin_axis, desc.spin_rate
    e = np.eye(3)[a - 1]
    try:
        sc, m, wheels, fb = _design_parts(desc, a)
    except ValueError as exc:           # devices that tilt the principal axes: no steady spin
        notes.append(f"your devices are left out: {exc}; the verdicts are those of the vehicle "
                     "without them")
        desc = dataclasses.replace(desc, devices=())
        sc, m, wheels, fb = _design_parts(desc, a)
    dampers = bool(desc.devices) or fb is not None
    if desc.devices:
        notes.append(f"with your devices ({Mg._device_names(desc.devices)}): the closed forms "
                     "are those of the vehicle with them held at rest (moments "
                     f"{', '.join(f'{v:.6g}' for v in m)} kg m²); the full model, its "
                     "linearisation and its simulation integrate them")
    kind = principal_spin(m, a, n).axis_kind
    motion = f"spin about axis {a} ({kind}) at {to_rpm(n):.4g} rpm"
    rotor = bool(wheels)
    if rotor:
        i_r, w_r = desc.rotor_inertia, desc.rotor_speed
        motion += f", rotor I_R = {i_r:.4g} kg m² at {to_rpm(w_r):.5g} rpm"
        ds = dual_spin(m, a, n, i_r)
        pt = ds.at(w_r)
        closed: dict[_Model, str] = {"rigid": pt.rigid_verdict,
                                     "energy_sink": pt.energy_sink_verdict}
        margin = {k: (Mg.band_margin_rpm(ds.ranges_rpm(k), to_rpm(w_r)), "rpm") for k in closed}
        rigid_growth = pt.growth_rate
        src = {"rigid": "slides 32, 37 (Example I)", "energy_sink": "slides 33-36, 38 (Example II)"}
    else:
        ps = principal_spin(m, a, n)
        closed = {"rigid": ps.rigid_verdict, "energy_sink": ps.energy_sink_verdict}
        margin = {k: (Mg.inertia_margin(m, a, k), "relative") for k in closed}
        rigid_growth = ps.growth_rate
        src = {"rigid": "slide 26", "energy_sink": "slides 27-29 (major-axis rule)"}
    out = []
    # -- the full model as specified
    lin = linearize(sc, n * e)
    k, tau = nutation_time_constant(lin.eigenvalues, lin.tol)
    mkey: _Model = "energy_sink" if dampers else "rigid"
    words = "full model, linearised: " + ("rigid body" if not dampers else
                                          f"with your {_words_devices(desc)}")
    if rotor:
        words += ", rotor at its speed"
    v0 = Verdict("spin.full_model", linear_word(k), motion, words, FULL,
                 "linearised full model (polhode.stability.linearize; Lyapunov, slides 14-16)",
                 margin[mkey][0], Mg._margin_text(*margin[mkey]), signed_tau(k, tau),
                 details={"max_real_per_s": lin.max_real, "tol": lin.tol})
    out.append(v0)
    t_f, capped = S.spin_run_length(n, signed_tau(k, tau))

    def design_run():
        run = S.spin_run(desc.moments, a, n, t_f, perturbation=desc.options["perturbation"],
                         rotor=(desc.rotor_inertia, desc.rotor_speed) if rotor else None,
                         damper=None if fb is None else (fb.inertia, fb.viscosity),
                         devices=sc.devices)
        run["capped"] = capped
        runs.kept["design"] = ("your design as specified", run)
        run["view"] = "design"
        return run

    what = f"the design from a transverse rate of {desc.options['perturbation']:g} n"
    _confirm_spin(v0, runs.get("design", design_run), what)
    # -- the quasi-rigid energy-sink estimate with the design's dampers
    if dampers:
        try:
            es = energy_sink_time_constant(sc, a, n)
        except ValueError as exc:
            notes.append(f"energy-sink estimate not applicable: {exc}")
        else:
            word = {"decay": "stable", "growth": "unstable"}.get(es.kind, "marginally stable")
            v1 = Verdict("spin.energy_sink_estimate", word, motion,
                         f"quasi-rigid energy sink (your {_words_devices(desc)} driven by the "
                         "rigid nutation)", ESTIMATE,
                         "slides 27-30; Hughes ch. 5 (energy-sink method)",
                         margin["energy_sink"][0], Mg._margin_text(*margin["energy_sink"]),
                         es.time_constant if math.isfinite(es.time_constant) else None,
                         details={"linearized_time_constant_s": es.linearized_time_constant,
                                  "ratio": es.ratio}, notes=list(es.notes))
            _confirm_spin(v1, runs.get("design", design_run), what)
            out.append(v1)
        extras["tuning_spacecraft"] = (sc, n * e)
    # -- the rigid closed form
    vr = Verdict("spin.rigid_closed_form", closed["rigid"], motion,
                 "rigid body, closed form" + (" (your dampers held at rest)" if dampers else ""),
                 CLOSED_FORM, src["rigid"], margin["rigid"][0],
                 Mg._margin_text(*margin["rigid"]),
                 -1.0 / rigid_growth if rigid_growth else None)
    if dampers:
        def rigid_run():
            t_r, cap_r = S.spin_run_length(n, -1.0 / rigid_growth if rigid_growth else None)
            run = S.spin_run(m, a, n, t_r, perturbation=desc.options["perturbation"],
                             rotor=(desc.rotor_inertia, desc.rotor_speed) if rotor else None)
            run["capped"] = cap_r
            return run
        _confirm_spin(vr, runs.get("rigid", rigid_run), "the rigid vehicle, same perturbation")
    else:
        _confirm_spin(vr, runs.get("design", design_run), what)
    out.append(vr)
    # -- the energy-sink rule (any small dissipation)
    hyp = hypothetical_damper(m, n)
    vs = Verdict("spin.energy_sink_rule", closed["energy_sink"], motion,
                 "with any small internal energy dissipation, closed form", CLOSED_FORM,
                 src["energy_sink"], margin["energy_sink"][0],
                 Mg._margin_text(*margin["energy_sink"]))
    if dampers:
        _confirm_spin(vs, runs.get("design", design_run), what)
    out.append(vs)
    # -- a hypothetical fuel ball (time constant of a design without dampers): ranked last
    if not dampers:
        sc_h = Spacecraft(np.diag(m), wheels=wheels,
                          damper=FuelBall(hyp["inertia"], hyp["viscosity"]))
        lin_h = linearize(sc_h, n * e)
        kh, tauh = nutation_time_constant(lin_h.eigenvalues, lin_h.tol)
        vh = Verdict("spin.hypothetical_damper", linear_word(kh), motion,
                     f"full model with a hypothetical fuel ball J = {hyp['inertia']:.4g} kg m², "
                     f"Δ = {hyp['viscosity']:.4g} N m s (your design has no damper)",
                     HYPOTHETICAL, "slide 30; linearised", margin["energy_sink"][0],
                     Mg._margin_text(*margin["energy_sink"]), signed_tau(kh, tauh),
                     hypothetical=True)
        t_h, cap_h = S.spin_run_length(n, signed_tau(kh, tauh))

        def hyp_run():
            run = S.spin_run(m, a, n, t_h, perturbation=desc.options["perturbation"],
                             rotor=(desc.rotor_inertia, desc.rotor_speed) if rotor else None,
                             damper=(hyp["inertia"], hyp["viscosity"]))
            run["capped"] = cap_h
            runs.kept["hypothetical"] = ("the design with a hypothetical fuel ball", run)
            run["view"] = "hypothetical"
            return run
        _confirm_spin(vh, runs.get("hypothetical", hyp_run),
                      "the design with that fuel ball, same perturbation")
        out.append(vh)
    return out


# ------------------------------------------------------------------------------ orbits
def _circular(o):
    return CircularOrbit(o["radius"], o["mu"], o["planet_radius"])


def _orbit_words(o):
    alt = (o["radius"] - o["planet_radius"]) / 1e3
    e = o.get("eccentricity", 0.0)
    if e > 0.0:
        rp = o["radius"] * (1.0 - e) - o["planet_radius"]
        return (f"elliptic orbit e = {e:.4g}, perigee altitude {rp / 1e3:.4g} km, semi-major "
                f"axis {o['radius'] / 1e3:.6g} km")
    return f"circular orbit at {alt:.4g} km altitude"


def _confirm_orbit(v, run, what):
    if run is None:
        return
    detail = (f"largest angle {run['initial']:.3g}° → max {run['max']:.3g}° in "
              f"{run['orbits']:.3g} orbits")
    v.confirm(what, run["outcome"], detail,
              {k: run[k] for k in ("orbits", "initial", "max", "ratio_max")},
              view=run.get("view"))


def earth_pointing_verdicts(desc, runs, notes, extras):
    """Principal axes along the orbit frame under gravity gradient: on an elliptic orbit the
    Floquet verdict about the periodic pitch libration first, then (or on a circular orbit
    first) the linearised full model, the closed forms of Fig. 6.9."""
    m, o = desc.moments, desc.orbit
    e = float(o.get("eccentricity", 0.0))
    out = []
    if e > 0.0:
        out += _elliptic_verdicts(desc, runs, notes, extras)
    g = gravity_gradient(m, orbit_radius=o["radius"], mu=o["mu"],
                         planet_radius=o["planet_radius"])
    orb = _circular(o)
    where = _orbit_words(o) if e == 0.0 else (
        f"circular orbit of the same semi-major axis ({o['radius'] / 1e3:.6g} km; the actual "
        f"orbit has e = {e:.4g})")
    motion = f"principal axes 1, 2, 3 along the orbit frame a1, a2, a3, {where}"
    fid = FULL if e == 0.0 else CLOSED_FORM
    devices = [d.rotated(desc.C_BP.T) for d in desc.devices]
    fb = None if desc.damper is None else FuelBall(desc.damper["inertia"],
                                                   desc.damper["viscosity"])
    sc = Spacecraft(np.diag(m), torques=[GravityGradient(orb)], devices=devices, damper=fb)
    lin = linearize(sc, [0.0, -g.mean_motion, 0.0])
    k, tau = nutation_time_constant(lin.eigenvalues, lin.tol)
    margin = Mg.k_plane_margin(g.k1, g.k3, g.region)
    words = "full model in gravity gradient, linearised" + (
        f", with your {_words_devices(desc)}" if devices or fb else "")
    v0 = Verdict("gravity_gradient.full_model", linear_word(k), motion, words, fid,
                 "polhode.stability.linearize (slides 53-58)", margin,
                 Mg._margin_text(margin, "k"), signed_tau(k, tau),
                 details={"k1": g.k1, "k3": g.k3, "region": g.region})

    def gg_run():
        run = S.gravity_gradient_run(m, o, np.eye(3), S.GG_ORBITS * g.orbit_period,
                                     devices=devices, damper=fb)
        runs.kept["gravity_gradient"] = ("gravity-gradient libration, as described", run)
        run["view"] = "gravity_gradient"
        return run
    what = (f"{math.degrees(S.GG_ANGLE):g}° off in roll, pitch and yaw at orbit rate"
            + (" (circular orbit)" if e > 0.0 else ""))
    _confirm_orbit(v0, runs.get("gravity_gradient", gg_run), what)
    out.append(v0)
    vc = Verdict("gravity_gradient.closed_form", g.verdict, motion,
                 f"gravity gradient, rigid, closed form (Fig. 6.9: {g.region})", CLOSED_FORM,
                 "slides 55-58", margin, Mg._margin_text(margin, "k"),
                 -Mg._gg_growth_time(g) if Mg._gg_growth_time(g) else None,
                 details={"k1": g.k1, "k3": g.k3, "region": g.region})
    if not (devices or fb):
        _confirm_orbit(vc, runs.get("gravity_gradient", gg_run), what)
    out.append(vc)
    out.append(Verdict("gravity_gradient.energy_sink_rule", g.energy_sink_verdict, motion,
                       "gravity gradient with internal energy dissipation, closed form "
                       "(Lagrange survives it, DeBra-Delp does not)", CLOSED_FORM, "slide 58"))
    if o.get("j2", 0.0) > 0.0:
        notes.append("J2 moves the orbit plane (nodal regression); the analyses above are "
                     "about the orbit frame of the Keplerian orbit (the simulations with J2 "
                     "are polhode simulate's)")
    return out


def _elliptic_verdicts(desc, runs, notes, extras):
    """The periodic pitch libration on the elliptic orbit (the family from theta = 0, followed
    in e from the circular orbit; elsewhere the nearest libration about the aligned attitude),
    its Floquet verdict with roll and yaw, confirmed from a kick of that libration; and the
    design's own release aligned with the orbit frame at perigee (the planar pitch equation,
    :func:`~polhode.stability.aligned_release`), confirmed by the full 3-D model."""
    from ..stability.elliptic_pitch import aligned_release
    from ..stability.elliptic_roll_yaw import roll_yaw_elliptic
    m, o = desc.moments, desc.orbit
    e = float(o["eccentricity"])
    ry = roll_yaw_elliptic(e, inertia=tuple(float(x) for x in m))   # the thin plate too
    K, sol = ry.K, ry.pitch
    src = "Modi & Brereton 1969 (pitch); Kane 1965 (roll-yaw); Floquet, det M = 1"
    model = "full model on the actual orbit: Floquet multipliers of pitch and roll-yaw"
    if not sol.found:
        v = Verdict("elliptic.periodic_libration", "no libration",
                    f"a periodic pitch libration about the orbit frame, {_orbit_words(o)}",
                    model, FULL, src, details=sol.to_dict(), notes=[sol.summary])
        extras["elliptic"] = {"status": "no_solution", "e": e, "K": K, "result": sol}
    else:
        word = {"stable": "stable (periodic)", "unstable": "unstable (periodic)"}.get(
            ry.verdict, "no libration")
        v = Verdict("elliptic.periodic_libration", word,
                    f"{sol.motion}, {_orbit_words(o)}", model, FULL, src,
                    details={"pitch_verdict": sol.verdict, "pitch_trace": sol.trace,
                             "roll_yaw_verdict": ry.roll_yaw_verdict, "k1": ry.k1,
                             "k3": ry.k3, "K": K, "slope": sol.slope,
                             "amplitude_deg": math.degrees(sol.amplitude)},
                    notes=[x for x in (sol.note, *ry.notes) if x])
        extras["elliptic"] = {"status": "ok", "e": e, "K": K, "solution": sol, "roll_yaw": ry}
        if runs.sims:
            # long enough for the largest multiplier to carry the kick past the departure
            # threshold (20 orbits at least, 200 at most)
            mu = max([abs(x) for x in (*sol.multipliers, *(ry.multipliers if ry.multipliers
                                                            is not None else ()))] + [1.0])
            need = math.log(2.0 * S.PITCH_DEPARTED) / math.log(mu) if mu > 1.0 + 1e-9 else 0
            run = S.pitch_periodic_run(m, o, sol.slope,
                                       periods=int(min(200, max(S.PITCH_ORBITS, math.ceil(need)))))
            extras["elliptic"]["run"] = run
            v.confirm(f"that libration kicked by {run['kick_rad']:g} rad in each angle",
                      run["outcome"],
                      f"the kick grew {run['growth']:.3g}x in {run['orbits']} orbits",
                      {"growth": run["growth"], "orbits": run["orbits"]})
    rel = aligned_release(e, K)
    detail = (f"tumbles after {rel.tumble_orbit:.3g} orbits (|pitch| > 90°)" if rel.tumbles
              else f"pitch within {math.degrees(rel.max_amplitude):.3g}° for {rel.orbits} orbits")
    r = Verdict("elliptic.aligned_release", "unstable" if rel.tumbles else "marginally stable",
                f"{rel.motion}, {_orbit_words(o)} (the design's own initial state)",
                "the planar pitch equation on the actual orbit, integrated", FULL,
                "Modi & Brereton 1969; polhode.stability.aligned_release",
                details={"tumble_orbit": rel.tumble_orbit, "orbits": rel.orbits,
                         "max_amplitude_deg": math.degrees(rel.max_amplitude)},
                notes=[detail])
    if runs.sims:
        if rel.tumbles:
            assert rel.tumble_orbit is not None     # set where it tumbles
            periods = int(math.ceil(rel.tumble_orbit)) + 2
        else:
            periods = S.RELEASE_ORBITS
        run = S.aligned_release_run(m, o, periods=periods, kick=S.RELEASE_KICK)
        r.confirm(f"the same release in the full 3-D model, {S.RELEASE_KICK:g} rad off in "
                  "each angle (roll and yaw free)",
                  {"bounded": "bounded", "departed": "grows"}[run["outcome"]], run["detail"],
                  run["numbers"])
    # of the two full-model verdicts, the one that fails first (conservative: a motion of the
    # design that grows); the periodic libration when they agree
    return [r, v] if r.stable is False and v.stable is not False else [v, r]


def momentum_bias_verdicts(desc, runs, notes, extras):
    """A wheel of momentum ``h = I_R w_R`` on principal axis ``desc.rotor_axis`` of a body whose
    principal axes are along the orbit frame (Hughes ch. 9): the full model linearised at the
    equilibrium (the aligned attitude when the wheel is on the orbit normal, else the tilted
    equilibrium nearby), and the closed form."""
    m, o = desc.moments, desc.orbit
    ax = desc.rotor_axis
    h = float(desc.rotor_inertia * desc.rotor_speed)
    orb = _circular(o)
    n = orb.mean_motion
    e = float(o.get("eccentricity", 0.0))
    entries = momentum_bias_orientations(m, ax, h, mean_motion=n)
    described = next(x for x in entries if np.array_equal(np.array(x.C_BA), np.eye(3)))
    where = _orbit_words(o) if e == 0.0 else (
        f"circular orbit of the same semi-major axis (the actual orbit has e = {e:.4g})")
    wheel = f"wheel h = {h:.6g} N m s on principal axis {ax}"
    out = []
    C_eq = np.eye(3) if described.equilibrium_C_BA is None else np.array(
        described.equilibrium_C_BA)
    tilt = "" if not described.tilt_deg else f" (tilted {described.tilt_deg:.3g}° by the wheel)"
    motion = f"principal axes along the orbit frame{tilt}, {wheel}, {where}"
    devices = [d.rotated(desc.C_BP.T) for d in desc.devices]
    wh = Wheel(np.eye(3)[ax - 1], desc.rotor_inertia, desc.rotor_speed)
    sc = Spacecraft(np.diag(m), wheels=[wh], torques=[GravityGradient(orb)], devices=devices)
    from scipy.spatial.transform import Rotation
    q_eq = Rotation.from_matrix(C_eq.T).as_quat(scalar_first=True)
    if described.result is not None or described.equilibrium_C_BA is not None:
        lin = linearize(sc, C_eq @ np.array([0.0, -n, 0.0]), q_eq)
        k, tau = nutation_time_constant(lin.eigenvalues, lin.tol)
        v0 = Verdict("momentum_bias.full_model", linear_word(k), motion,
                     "full model (wheel, gravity gradient" + (", your devices" if devices else "")
                     + "), linearised", FULL if e == 0.0 else CLOSED_FORM,
                     "polhode.stability.linearize; Hughes ch. 9", time_constant=signed_tau(k, tau))

        def mb_run():
            run = S.gravity_gradient_run(m, o, C_eq, ORBIT_RUN_ORBITS * orb.period,
                                         wheels=[wh], devices=devices)
            runs.kept["momentum_bias"] = ("momentum-bias libration, as described", run)
            run["view"] = "momentum_bias"
            return run
        _confirm_orbit(v0, runs.get("momentum_bias", mb_run),
                       f"{math.degrees(S.GG_ANGLE):g}° off in roll, pitch and yaw at orbit rate")
        out.append(v0)
    else:
        notes.append(f"no equilibrium near the aligned attitude with this wheel: "
                     f"{described.note}")
    res = described.result
    vc = Verdict("momentum_bias.closed_form", described.verdict, motion,
                 "momentum bias in gravity gradient, closed form", CLOSED_FORM,
                 "Hughes ch. 9 (slide 57 with h = 0)",
                 details={} if res is None else res.to_dict(), notes=[described.note])
    out.append(vc)
    extras["momentum_bias"] = {"h": h, "axis": ax, "entries": entries}
    return out


def spinning_in_orbit_verdicts(desc, runs, notes, extras):
    """A satellite spinning about principal axis ``a`` with its axes along the orbit frame at
    t = 0 (so about the orbit normal for ``a = 2``): Thomson's spinning satellite in gravity
    gradient (axisymmetric about the spin axis; a rotor on it adds its momentum to the axial
    one), confirmed by the full model in orbit; the torque-free spin verdicts after."""
    m, o = desc.moments, desc.orbit
    a, s = desc.spin_axis, desc.spin_rate
    b, c = [k for k in (1, 2, 3) if k != a]
    orb = _circular(o)
    n = orb.mean_motion
    e = float(o.get("eccentricity", 0.0))
    out = []
    rotor = desc.rotor_inertia is not None and desc.rotor_speed not in (None, 0.0)
    h = float(desc.rotor_inertia * desc.rotor_speed) if rotor else 0.0
    J = float(m[a - 1])
    motion = (f"spin about axis {a} at {to_rpm(s):.4g} rpm"
              + (f" with a rotor h = {h:.4g} N m s" if rotor else "")
              + (", the spin axis on the orbit normal" if a == 2 else
                 f", the spin axis along orbit axis a{a}") + f", {_orbit_words(o)}")
    axisym = abs(m[b - 1] - m[c - 1]) <= AXISYMMETRY_RTOL * float(np.max(m))
    if a == 2 and axisym:
        # the axis moves with the total axial momentum J w2 + h; Thomson's s is the absolute
        # rate about the orbit normal, -b2 at this attitude (w = (0, -n, 0) is sigma = 1)
        s_eff = -(s + h / J)
        r = spinning_satellite(float(m[b - 1]), J, s_eff, mean_motion=n)
        v0 = Verdict("spinning_in_orbit.closed_form", r.verdict, motion,
                     "spinning satellite in gravity gradient, linear (axisymmetric body"
                     + (", rotor momentum added to the spin's" if rotor else "") + ")",
                     FULL if (e == 0.0 and not desc.devices and desc.damper is None)
                     else CLOSED_FORM, "Thomson 1962; Hughes ch. 9",
                     details=r.to_dict())
        out.append(v0)
    else:
        v0 = None
        notes.append("the closed form of a spinning satellite in gravity gradient needs an "
                     "axisymmetric body spinning about the orbit normal (axis 2 along a2); "
                     "the simulation in orbit below judges this design")
    if runs.sims:
        run = S.spin_in_orbit_run(desc.moments, o, a, s, ORBIT_RUN_ORBITS * orb.period,
                                  rotor=(desc.rotor_inertia, desc.rotor_speed) if rotor else None)
        runs.kept["spin_in_orbit"] = ("spinning in orbit, as described", run)
        run["view"] = "spin_in_orbit"
        if v0 is None:
            v0 = Verdict("spinning_in_orbit.simulation",
                         {"grows": "unstable", "bounded": "marginally stable",
                          "decays": "asymptotically stable"}[run["outcome"]], motion,
                         "full nonlinear model in orbit, simulated (no linear analysis "
                         "applies)", FULL, "polhode.simulate")
            out.append(v0)
        v0.confirm("the spin axis tilted 1° off the orbit-frame axis", run["outcome"],
                   f"tilt 1° → max {run['max']:.3g}° in {run['orbits']:.3g} orbits",
                   {"max_deg": run["max"], "orbits": run["orbits"]}, view="spin_in_orbit")
    # the torque-free verdicts of the same spin: a lower rank (they ignore the orbit)
    sub = spin_verdicts(desc, runs, notes, extras)
    for v in sub:
        v.fidelity = max(v.fidelity, CLOSED_FORM)
        v.key = "torque_free." + v.key
        v.model += " (torque-free: the gravity gradient left out)"
    return out + sub


# ------------------------------------------------------------------------------ the assessment
def _disagreements(verdicts):
    """Words for each verdict that contradicts the top one about the same motion, and which to
    trust."""
    out: list[str] = []
    if not verdicts:
        return out
    top = verdicts[0]
    for v in verdicts[1:]:
        if v.stable is None or top.stable is None or v.stable == top.stable:
            continue
        why = ("it ranks higher in fidelity" if top.fidelity != v.fidelity else
               "of two full-model verdicts on the design's motions the one that fails comes "
               "first" if top.stable is False else "it comes first in the ranking")
        if top.fidelity == FULL and v.fidelity != FULL:
            why = "it is the full model as specified"
        if v.key.endswith("energy_sink_rule") and top.stable:
            why += ("; the rule adds internal energy dissipation that the design as specified "
                    "does not model: if the vehicle has liquids or flexible parts, expect it")
        out.append(f"{v.model} ({FIDELITY[v.fidelity]}) says {v.verdict}; trust the "
                   f"verdict above ({top.verdict}): {why}")
    return out


def assess(design, *, simulations=True):
    """The assessment of a design (module docstring): its mode, its ranked verdicts, their
    confirming simulations.

    Parameters
    ----------
    design : SpacecraftDescription, str or path
        A parsed description (:func:`polhode.report.loads`) or the path of a spacecraft file.
    simulations : bool
        Run the confirming simulations (default).

    Returns
    -------
    Assessment

    Examples
    --------
    >>> from polhode.assessment import assess
    >>> a = assess(None, simulations=False)       # the lecture's example satellite
    >>> a.mode, a.top.verdict
    ('inertial_spin', 'unstable')
    """
    from .description import SpacecraftDescription, default, load
    if design is None:
        desc = default()
    elif isinstance(design, SpacecraftDescription):
        desc = design
    else:
        desc = load(design)
    t0 = time.perf_counter()
    notes: list[str] = []
    extras: dict[str, Any] = {}
    runs = _Runs(bool(simulations))
    mode = mode_of(desc)
    verdicts, other = [], []
    if desc.moments is None:
        notes.append("no [mass]: every analysis needs the mass properties")
        mode = "none"
    else:
        _rotor_note(desc, notes)
        if orbit_rate_spin(desc):
            notes.append("[spin] is the orbit rate about the pitch axis "
                         f"({to_rpm(desc.spin_rate):.4g} rpm): the body is at rest in the orbit "
                         "frame, an Earth pointer, and is judged as one")
        if mode in ("inertial_spin", "dual_spin"):
            verdicts = spin_verdicts(desc, runs, notes, extras)
        elif mode == "earth_pointing":
            verdicts = earth_pointing_verdicts(desc, runs, notes, extras)
        elif mode == "momentum_bias":
            verdicts = momentum_bias_verdicts(desc, runs, notes, extras)
            other = earth_pointing_verdicts(desc, _Runs(False), [], {})
            for v in other:
                v.motion += " (without the wheel: not this design's motion)"
        elif mode == "spinning_in_orbit":
            verdicts = spinning_in_orbit_verdicts(desc, runs, notes, extras)
            other = earth_pointing_verdicts(desc, _Runs(False), [], {})
            for v in other:
                v.motion += " (an Earth-pointing attitude: not this spinner's motion)"
        else:
            notes.append("the file gives neither a spin ([spin] axis and rate) nor an orbit "
                         "([orbit]): there is no operating point to judge")
    out = Assessment(desc.name, mode, verdicts, other, notes=notes,
                     timing_s={"total": time.perf_counter() - t0}, extras=extras,
                     runs=runs.kept, description=desc)
    out.disagreements = _disagreements(out.verdicts)
    return out
