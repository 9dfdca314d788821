"""One self-contained HTML page from a :class:`~polhode.report.build.Report`.

The page needs no network and runs no script: figures are embedded as base64 PNG ``data:`` URIs,
the style sheet is inline, and there is no JavaScript. Every string that came from a file (name,
notes, part names, source path) and every generated string goes through :func:`html.escape`, so
a ``<script>`` in a spacecraft's name is shown as text, never run.
"""
from __future__ import annotations

import base64
import html as _html
import math
import struct

STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0 auto;
       max-width: 62rem; padding: 1rem 1.5rem 3rem; color: #1d1d1d; line-height: 1.45; }
h1 { font-size: 1.6rem; margin-bottom: .2rem; }
h2 { font-size: 1.25rem; border-bottom: 2px solid #0072B2; padding-bottom: .2rem;
     margin-top: 2.2rem; }
h3 { font-size: 1.05rem; margin-top: 1.4rem; }
table { border-collapse: collapse; margin: .6rem 0; font-size: .92rem; }
th, td { border: 1px solid #c9c9c9; padding: .25rem .55rem; text-align: left;
         vertical-align: top; }
th { background: #f0f4f8; }
td.num { font-variant-numeric: tabular-nums; text-align: right; white-space: nowrap; }
.badge { display: inline-block; font-size: .75rem; padding: .05rem .45rem; border-radius: .6rem;
         margin-left: .5rem; vertical-align: middle; color: #fff; }
.ok { background: #009E73; } .skipped { background: #999; }
.yes { color: #00704f; font-weight: 600; } .no { color: #b33c00; font-weight: 600; }
.maybe { color: #7a6a00; }
.reason { background: #f6f6f6; border-left: 4px solid #999; padding: .4rem .8rem; }
.notes li, .formulas li { margin: .2rem 0; }
.formulas code { background: #f4f1e8; padding: .1rem .3rem; border-radius: .2rem; }
.slide { color: #555; font-size: .85rem; }
figure { margin: 1rem 0; } figure img { max-width: 100%; height: auto;
                                         border: 1px solid #ddd; }
figcaption { font-size: .88rem; color: #333; max-width: 46rem; }
.meta { color: #555; font-size: .85rem; }
nav ul { columns: 2; font-size: .92rem; }
"""


def e(x):
    """HTML-escaped text of ``x`` (quotes too, safe in attributes)."""
    return _html.escape("" if x is None else str(x), quote=True)


def num(x, unit="", digits=6):
    """Readable number: 6 significant digits, 'n/a' for None, the unit appended."""
    if x is None:
        return "n/a"
    if isinstance(x, bool):
        return "yes" if x else "no"
    x = float(x)
    if math.isinf(x):
        text = "+∞" if x > 0 else "−∞"
    else:
        text = f"{x:.{digits}g}"
    return f"{text} {unit}".rstrip()


def _complex(pair, tol=0.0, digits=4):
    """'a + bi' text of ``[re, im]``; parts within ``tol`` of zero shown as 0."""
    re_, im = (0.0 if abs(x) <= tol else x for x in pair)
    if im == 0:
        return f"{re_:.{digits}g}"
    sign = "+" if im >= 0 else "−"
    return f"{re_:.{digits}g} {sign} {abs(im):.{digits}g}i"


def _yes(flag):
    if flag is None:
        return '<span class="maybe">inconclusive</span>'
    return '<span class="yes">yes</span>' if flag else '<span class="no">no</span>'


def png_size(data):
    """(width, height) in px from a PNG's IHDR chunk."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("png_size: not a PNG")
    return struct.unpack(">II", data[16:24])


def _img(fig):
    w, h = png_size(fig["png"])
    b64 = base64.b64encode(fig["png"]).decode("ascii")
    return (f'<figure><img src="data:image/png;base64,{b64}" width="{w}" height="{h}" '
            f'alt="{e(fig["alt"])}"><figcaption>{e(fig["caption"])}</figcaption></figure>')


def _table(head, rows, num_cols=()):
    out = ["<table><thead><tr>", "".join(f"<th>{e(h)}</th>" for h in head), "</tr></thead><tbody>"]
    for row in rows:
        cells = []
        for k, cell in enumerate(row):
            raw = isinstance(cell, _Raw)
            text = cell.html if raw else e(cell)
            cls = ' class="num"' if k in num_cols else ""
            cells.append(f"<td{cls}>{text}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


class _Raw:
    """Already-escaped HTML for a table cell."""

    def __init__(self, html):
        self.html = html


def _formulas(sec):
    if not sec.get("formulas"):
        return ""
    items = "".join(f'<li><code>{e(f["formula"])}</code> <span class="slide">'
                    f'({_slides(f["slides"])})</span></li>' for f in sec["formulas"])
    return f'<h3>Formulas</h3><ul class="formulas">{items}</ul>'


def _slides(text):
    """'slide 26' or 'slides 27-29, 33-35' (escaped)."""
    text = str(text)
    word = "slides" if any(c in text for c in "-,") else "slide"
    return e(f"{word} {text}")


def _notes(notes):
    if not notes:
        return ""
    return '<ul class="notes">' + "".join(f"<li>{e(n)}</li>" for n in notes) + "</ul>"


def _figures(keys, figures):
    return "".join(_img(figures[k]) for k in keys or () if k in figures)


def _sim_status(sec, figures):
    sims = sec.get("simulations")
    if not sims:
        return ""
    if sims["status"] == "skipped":
        return f'<p class="reason">Simulations skipped: {e(sims["reason"])}</p>'
    return _figures(sims.get("figures"), figures)


def _lin_cell(lin):
    if not lin or lin.get("status") != "ok":
        return _Raw(e("not available" if not lin else lin.get("reason")))
    ev = ", ".join(_complex(z, lin["tol"]) for z in lin["eigenvalues"])
    return _Raw(f"{e(lin['verdict'])}; max Re = {e(num(lin['max_real'], '1/s', 4))}; agrees: "
                f"{_yes(lin.get('agrees'))}<br><small>{e(ev)}</small>")


def _sim_cell(run):
    if not run:
        return "not run"
    return _Raw(f"{e(run['outcome'])} (max/initial {e(num(run['ratio_max'], digits=3))}, "
                f"{e(num(run['t_final_s'], 's', 4))}); confirms: {_yes(run['confirms'])}")


# ------------------------------------------------------------------------------ sections
def _mass(sec, figures):
    rows = [(a["axis"], num(a["moment"]), a["kind"],
             "[" + ", ".join(f"{x:.4g}" for x in a["direction_B"]) + "]") for a in sec["axes"]]
    out = [_table(("principal axis", "moment (kg m²)", "kind", "direction in body axes"),
                  rows, (1,))]
    shape = sec["kind"] + (f", {sec['shape']}" if sec["shape"] else "")
    if sec["symmetry_axis"]:
        shape += f", symmetry axis {sec['symmetry_axis']}"
    out.append(f"<p>Body: {e(shape)}.</p>")
    if sec["mass_kg"] is not None:
        com = ", ".join(f"{x:.4g}" for x in sec["center_of_mass_m"])
        out.append(f"<p>Mass {e(num(sec['mass_kg'], 'kg'))}, centre of mass [{e(com)}] m "
                   f"(body axes).</p>")
        parts = [(p["name"] or "(unnamed)", p["kind"], num(p["mass_kg"]),
                  "[" + ", ".join(f"{x:.4g}" for x in p["center_m"]) + "]",
                  ", ".join(f"{k} = {v:g}" for k, v in p["dimensions_m"].items()))
                 for p in sec["parts"]]
        out.append(_table(("part", "kind", "mass (kg)", "centre (m)", "dimensions (m)"), parts,
                          (2,)))
    inertia = [[f"{x:.6g}" for x in row] for row in sec["inertia_B"]]
    out.append("<p>Inertia about the centre of mass, body axes (kg m²):</p>")
    out.append(_table(("", "x", "y", "z"),
                      [[ax, *r] for ax, r in zip("xyz", inertia, strict=True)], (1, 2, 3)))
    return "".join(out)


def _principal(sec, figures):
    out = [f"<p>Spin rate n = {e(num(sec['rate'], 'rad/s'))} "
           f"({e(num(sec['rate_rpm'], 'rpm'))}).</p>"]
    rows = []
    for a in sec["axes"]:
        r = a["result"]
        rigid = r["rigid_verdict"]
        if r["nutation_frequency"]:
            rigid += f", nutation frequency {num(r['nutation_frequency'], 'rad/s')}"
        if r["growth_rate"]:
            rigid += f", growth rate {num(r['growth_rate'], '1/s')}"
        rows.append((a["axis"], r["axis_kind"], num(r["stiffness"], "rad²/s²"), rigid,
                     f"{r['energy_sink_verdict']} ({r['energy_extremum']}; det H3 = "
                     f"{num(r['det_H3'], digits=4)}, det H4 = {num(r['det_H4'], digits=4)})"))
    out.append(_table(("axis", "kind", "K (slide 26)", "rigid verdict (slide 26)",
                       "energy sink (slides 27-29, 33-35)"), rows, (2,)))
    out.append("<h3>Numerical confirmation</h3><p>Eigenvalues of the complex-step Jacobian of the "
               "full nonlinear model (<code>polhode.stability.linearize</code>), and simulations "
               "from a perturbed spin (nutation angle between the spin axis and H). With the "
               "fuel ball the linearisation's own label reads \u201cmarginally stable\u201d even "
               "where the energy sink says \u201cstable\u201d: the conserved angular momentum "
               "leaves eigenvalues at zero, while every nutation mode decays. So "
               "\u201cstable\u201d agrees when no eigenvalue has a positive real part; the "
               "decay time is given in the first section.</p>")
    rows = []
    for a in sec["axes"]:
        lin = a["linearization"]
        rows.append((a["axis"], _lin_cell(lin["rigid"]), _lin_cell(lin["energy_sink"]),
                     _sim_cell(a.get("simulation_rigid")),
                     _sim_cell(a.get("simulation_energy_sink"))))
    out.append(_table(("axis", "linearised, rigid", "linearised, with fuel ball",
                       "simulation, rigid", "simulation, with fuel ball"), rows))
    d = sec["damper"]
    out.append(f"<p>Fuel ball{' (hypothetical)' if d['hypothetical'] else ''}: J = "
               f"{e(num(d['inertia'], 'kg m²', 4))}, Δ = {e(num(d['viscosity'], 'N m s', 4))}."
               "</p>")
    out.append(_sim_status(sec, figures))
    return "".join(out)


def _dual_spin(sec, figures):
    r = sec["result"]
    hyp = " (hypothetical)" if sec["hypothetical_rotor"] else ""
    out = [f"<p>Rotor{e(hyp)} I_R = {e(num(sec['rotor_inertia'], 'kg m²'))} on axis "
           f"{e(r['axis'])}, body spin n = {e(num(r['rate_rpm'], 'rpm'))}.</p>",
           "<ul>",
           f"<li><b>Rigid model</b> (slide 32, Example I): stable for "
           f"<b>{e(sec['rigid_text'])}</b>; critical speeds "
           f"{e(', '.join(num(x, 'rpm') for x in r['rigid_critical_speeds_rpm']))}.</li>",
           f"<li><b>With energy dissipation</b> (slides 33-36, Example II): stable for "
           f"<b>{e(sec['energy_sink_text'])}</b>; pole (zero axial momentum) at "
           f"{e(num(r['energy_sink_pole_rpm'], 'rpm'))}.</li>", "</ul>"]
    out.append(_figures(sec.get("figures"), figures))
    if "operating_point" in sec:
        p = sec["operating_point"]["point"]
        out.append(f"<p>Operating speed w_R = {e(num(p['rotor_rate_rpm'], 'rpm'))}: rigid "
                   f"<b>{e(p['rigid_verdict'])}</b>, energy sink "
                   f"<b>{e(p['energy_sink_verdict'])}</b>.</p>")
    rows = []
    for pr in sec["probes"]:
        p = pr["point"]
        lin = pr["linearization"]
        rows.append((pr["label"], num(pr["rotor_rate_rpm"], "rpm", 5),
                     f"{p['rigid_verdict']} / {p['energy_sink_verdict']}",
                     _lin_cell(lin["rigid"]), _lin_cell(lin["energy_sink"]),
                     _sim_cell(pr.get("simulation_rigid")),
                     _sim_cell(pr.get("simulation_energy_sink"))))
    out.append("<h3>Probe speeds: numerical confirmation</h3>")
    out.append(_table(("probe", "w_R", "verdict rigid / energy sink", "linearised, rigid",
                       "linearised, with fuel ball", "simulation, rigid",
                       "simulation, with fuel ball"), rows, (1,)))
    out.append(_sim_status(sec, figures))
    return "".join(out)


def _gg_rows(res):
    pitch = res["pitch_verdict"]
    if res["pitch_frequency_ratio"] is not None:
        pitch += f", libration {res['pitch_frequency_ratio']:.4g} n"
    ry = res["roll_yaw_verdict"]
    if res["roll_yaw_frequency_ratios"] is not None:
        ry += ", libration " + ", ".join(f"{x:.4g} n" for x in res["roll_yaw_frequency_ratios"])
    return [("k1, k3", f"{res['k1']:.6g}, {res['k3']:.6g}"), ("region (Fig. 6.9)", res["region"]),
            ("verdict (rigid, linear)", res["verdict"]), ("pitch (slides 55-56)", pitch),
            ("roll-yaw (slide 57)", ry), ("with dissipation (slide 58)",
                                          res["energy_sink_verdict"]),
            ("failed conditions", "; ".join(res["failed_conditions"]) or "none")]


def _elliptic_pitch(ell, figures):
    """The elliptic-orbit pitch libration part of the gravity-gradient section."""
    rows = [("e, K = (I1 − I3)/I2", f"{ell['e']:.4g}, {ell['K']:.4g}"),
            ("verdict (Floquet: pitch and roll-yaw)", ell["verdict"])]
    if ell["status"] == "ok":
        rows += [("periodic pitch libration: θ'(0), amplitude",
                  f"{ell['slope']:.6g}, {ell['amplitude_deg']:.4g} deg"),
                 ("pitch: tr M, det M, verdict",
                  f"{ell['trace']:.6g}, {ell['determinant']:.12g}, {ell['pitch_verdict']}"),
                 ("pitch |multipliers|", ", ".join(f"{x:.6g}" for x in ell["multipliers_abs"])),
                 ("roll-yaw (k1, k3)", f"{ell['k1']:.4g}, {ell['k3']:.4g}: "
                                       f"{ell['roll_yaw_verdict']}"),
                 ("roll-yaw |multipliers|",
                  ", ".join(f"{x:.6g}" for x in ell["roll_yaw_multipliers_abs"]))]
        rows.append(("the motion judged", ell["motion"]))
        if ell.get("note"):
            rows.append(("note", ell["note"]))
        sim = ell.get("simulation")
        if sim:
            rows.append(("simulation (full model)",
                         _Raw(e(f"a {sim['kick_rad']:g} rad kick grew {sim['growth']:.3g}x in "
                                f"{sim['orbits']} orbits: {sim['outcome']}; confirms: ")
                              + _yes(sim["confirms"]))))
    else:
        rows.append(("note", ell["note"]))
    return ("<h3>On the elliptic orbit: pitch libration, roll and yaw</h3>"
            + _table(("quantity", "value"), rows)
            + _figures(ell.get("figures"), figures))


def _momentum_bias(mb):
    """The rotor as a momentum wheel in gravity gradient."""
    rows = [("wheel", f"principal axis {mb['wheel_axis']}, h = {mb['h']:.6g} N m s")]
    for key, title in (("as_described", "as described"), ("best", "best alignment")):
        part = mb[key]
        res = part["result"]
        text = f"{part['verdict']}: {part['note']}" if res is None else (
            f"{res['verdict']} (k1 = {res['k1']:.4g}, k3 = {res['k3']:.4g}, h/(n I2) = "
            f"{res['bias']:.4g}; failed: {'; '.join(res['failed_conditions']) or 'none'})")
        rows.append((f"{title}: {part['label']}", text))
    mn = mb.get("minimum_bias")
    if mn:
        def f(x):
            return "none (pitch unstable)" if x is None else f"|h| >= {x:.6g} N m s"
        rows.append(("minimum bias along / against the orbit normal",
                     f"{f(mn['along_orbit_normal'])} / {f(mn['against_orbit_normal'])}"))
    return ("<h3>With the rotor as a momentum wheel</h3>" + _table(("quantity", "value"), rows))


def _gravity_gradient(sec, figures):
    o = sec["orbit"]
    out = [f"<p>Circular orbit: radius {e(num(o['radius_m'] / 1e3, 'km'))} (altitude "
           f"{e(num(o['altitude_m'] / 1e3, 'km'))}), mean motion n = "
           f"{e(num(o['mean_motion'], 'rad/s'))}, period {e(num(o['period_s'], 's'))}.</p>"]
    for key, title in (("as_described", "As described (principal axis k along orbit axis a_k)"),
                       ("best", f"Best of the 24 orientations: {sec['best']['label']}")):
        part = sec[key]
        rows = _gg_rows(part["result"]) + [("linearised (full model)",
                                            _lin_cell(part["linearization"])),
                                           ("simulation", _sim_cell(part.get("simulation")))]
        out.append(f"<h3>{e(title)}</h3>")
        out.append(_table(("quantity", "value"), rows))
    out.append(_figures(sec.get("figures"), figures))
    rows = [(k + 1, o_["label"], f"{o_['k1']:+.4f}", f"{o_['k3']:+.4f}", o_["region"],
             o_["verdict"], o_["energy_sink_verdict"]) for k, o_ in enumerate(sec["orientations"])]
    out.append("<h3>All 24 orientations, best first (slide 59)</h3>")
    out.append(_table(("#", "alignment", "k1", "k3", "region", "rigid", "with dissipation"),
                      rows, (2, 3)))
    out.append(_sim_status(sec, figures))
    if "momentum_bias" in sec:
        out.append(_momentum_bias(sec["momentum_bias"]))
    if "elliptic" in sec:
        out.append(_elliptic_pitch(sec["elliptic"], figures))
    return "".join(out)


def _constant_torque(sec, figures):
    r = sec["result"]
    a = sec["axes"]
    tq = ", ".join(f"{x:.4g}" for x in sec["torque_P"])
    rows = [("spin axis, transverse axes", f"{a['spin']}; {a['transverse'][0]}, "
                                          f"{a['transverse'][1]}"),
            ("I (transverse), I3 (axial)", f"{num(r['transverse_inertia'])}, "
                                           f"{num(r['axial_inertia'])} kg m²"),
            ("torque (principal axes)", f"[{tq}] N m"),
            ("λ, μ", f"{num(r['lam'], 'rad/s')}, {num(r['mu'], 'rad/s²')}"),
            ("precession A_p, ω_p", f"{num(r['precession_amplitude'], 'rad')}, "
                                    f"{num(r['precession_frequency'], 'rad/s')}"),
            ("nutation A_n, ω_n", f"{num(r['nutation_amplitude'], 'rad')}, "
                                  f"{num(r['nutation_frequency'], 'rad/s')}"),
            ("tilt bound 2 (|A_p| + |A_n|)", num(r["tilt_bound"], "rad"))]
    sim = sec.get("simulation")
    if sim:
        rows.append(("simulation vs closed form",
                     _Raw(f"largest difference {e(num(sim['max_error_rad'], 'rad', 3))} "
                          f"(tolerance {e(num(sim['tolerance_rad'], 'rad', 3))}); confirms: "
                          f"{_yes(sim['confirms'])}")))
    return _table(("quantity", "value"), rows) + _sim_status(sec, figures)


def _verdict_cells(v):
    conf = v["confirms"]
    runs = "; ".join(f"{c['what']}: {c['outcome']}" + (f" ({c['detail']})" if c["detail"] else "")
                     for c in v["confirmations"])
    return (_Raw(f'<b>{e(v["verdict"])}</b>'), v["motion"], v["model"] + (
        " (hypothetical)" if v["hypothetical"] else ""), v["fidelity_text"],
        v["margin_text"] or "–", v["time_constant_text"] or "–",
        _Raw(_yes(conf) + (f" {e(runs)}" if runs else "")))


_VERDICT_HEAD = ("verdict", "motion", "model", "rank", "margin", "time constant",
                 "confirmed by simulation")


def _design(sec, figures):
    a = sec["assessment"]
    out = [f"<p>Operating mode: <b>{e(a['mode_text'])}</b>. The verdicts below are ranked by "
           "fidelity (the full model as specified first, hypothetical devices last); the first "
           "is the design's.</p>",
           _table(_VERDICT_HEAD, [_verdict_cells(v) for v in a["verdicts"]])]
    if a["disagreements"]:
        out.append("<p><b>Where the analyses disagree:</b></p><ul>" + "".join(
            f"<li>{e(d)}</li>" for d in a["disagreements"]) + "</ul>")
    if a["other"]:
        out.append("<h3>Other motions (not this design's operating mode)</h3>")
        out.append(_table(_VERDICT_HEAD, [_verdict_cells(v) for v in a["other"]]))
    for v in a["verdicts"]:
        for n in v["notes"]:
            out.append(f"<p>{e(v['model'])}: {e(n)}</p>")
    tn = sec.get("tuning")
    if tn:
        out.append("<p>" + e(
            f"Damping of the {tn['device_name']} ({tn['parameter']}) that makes the nutation "
            f"decay fastest: {tn['best_value']:.4g} (time constant "
            f"{num(tn['best_time_constant_s'], 's', 4)}; as specified {tn['current_value']:.4g})"
            ".") + "</p>")
        out.append(_figures([tn.get("figure")], figures))
    out.append(_figures(sec.get("figures", []), figures))
    return "".join(out)


_RENDER = {"design": _design, "mass": _mass, "principal_axes": _principal, "dual_spin": _dual_spin,
           "gravity_gradient": _gravity_gradient, "constant_torque": _constant_torque}


def _principal_rows(sec):
    """Summary rows of the per-axis verdicts; two axes of equal moments (an axisymmetric body's
    transverse pair) are one row, since a spin about any axis of their plane is the same."""
    axes = sec["axes"]
    rows: list[tuple[str, str]] = []
    done: set[int] = set()
    hyp = " (hypothetical damper)" if sec["damper"]["hypothetical"] else ""
    for a in axes:
        r = a["result"]
        kind = r["axis_kind"]
        if a["axis"] in done:
            continue
        if kind.endswith("(tied)"):
            pair = [b for b in axes if b["result"]["axis_kind"] == kind]
            done.update(b["axis"] for b in pair)
            role = kind.split()[0]
            sink = r["energy_sink_verdict"]
            if sink == "degenerate":
                sink = "settles into a spin about some axis of their plane (the largest moment)"
            rows.append((f"spin about axes {'-'.join(str(b['axis']) for b in pair)} (transverse "
                         f"pair, {role})",
                         "rigid: neutral within the pair's plane (K = 0, slide 26), bounded out "
                         f"of it; with dissipation{hyp}: {sink}"))
            continue
        rows.append((f"spin about axis {a['axis']} ({kind})",
                     f"rigid: {r['rigid_verdict']}; with dissipation{hyp}: "
                     f"{r['energy_sink_verdict']}"))
    return rows


def _summary(data):
    """The Summary table: the assessment's verdict first (the design's, with its motion, model,
    margin, time constant and confirmation), then its other verdicts, the motions that are not
    the design's, and the skipped sections. It renders the assessment and decides nothing."""
    s = data["sections"]
    rows: list[tuple[str | _Raw, str | _Raw]] = []
    d = s["design"]
    if d["status"] == "ok":
        a = d["assessment"]
        top = a["verdict"]
        conf = {True: "confirmed by simulation", False: "CONTRADICTED by simulation",
                None: "not confirmed by simulation"}[top["confirms"]]
        rows.append((_Raw(f"<b>verdict</b> ({e(a['mode_text'])})"), _Raw(
            f"<b>{e(top['verdict'])}</b>"
            + e(f"; margin {top['margin_text']}" if top["margin_text"] else "")
            + e(f"; {top['time_constant_text']}" if top["time_constant_text"] else "")
            + e(f" — {top['motion']}; {top['model']}; {conf}"))))
        for dis in a["disagreements"]:
            rows.append(("disagreement", dis))
        for v in a["verdicts"][1:]:
            rows.append((f"{v['fidelity_text']}: {v['model']}" + (
                " (hypothetical)" if v["hypothetical"] else ""), v["verdict"] + (
                f"; {v['time_constant_text']}" if v["time_constant_text"] else "")))
        for v in a["other"]:
            rows.append((f"other motion: {v['motion']}", f"{v['verdict']} ({v['model']})"))
        for n in a["notes"]:
            rows.append(("note", n))
    if s["dual_spin"]["status"] == "ok":
        dd = s["dual_spin"]
        hyp = (f" (hypothetical rotor I_R = {dd['rotor_inertia']:.4g} kg m²)"
               if dd["hypothetical_rotor"] else "")
        rows.append((f"rotor speeds that stabilise the spin, rigid{hyp}", dd["rigid_text"]))
        rows.append((f"rotor speeds that stabilise the spin, with dissipation{hyp}",
                     dd["energy_sink_text"]))
    for k in data["skipped"]:
        what = k["section"] + (f" ({k['part']})" if k["part"] else "")
        rows.append((f"skipped: {what}", k["reason"]))
    return _table(("item", "result"), rows)


def _views(links):
    """Links to the interactive 3-D pages of the confirming simulations (``polhode view``)."""
    if not links:
        return ""
    items = "".join(f'<li><a href="{e(href)}">{e(title)}</a></li>'
                    for title, href in links.values())
    return ('<section id="views"><h2>Interactive 3-D views</h2><p>Each confirming simulation '
            "as a page of its own (body, principal axes, ω and H, the polhode on the momentum "
            f"ellipsoid; offline, no network):</p><ul>{items}</ul></section>")


#: What a section's badge says: whether it was computed (never a verdict: that is the Summary's)
_BADGE = {"ok": "computed", "skipped": "skipped"}


def summary_html(report):
    """The report's heading and Summary table as an HTML fragment (no figures, no script): what
    a notebook shows for a :class:`~polhode.report.assemble.Report` (its ``_repr_html_``); the
    whole page is :func:`render`."""
    data = report.data
    name = data["spacecraft"]["name"]
    return (f'<div class="polhode-report"><h3>Stability report: {e(name)}</h3>'
            + _summary(data)
            + f'<p>polhode {e(data["polhode_version"])}; the sections, figures and formulas are '
              "in the page that <code>polhode.report.write(report, path)</code> writes.</p></div>")


def render(report, view_links=None):
    """The HTML page (str) of a :class:`~polhode.report.build.Report`; ``view_links`` (id ->
    (title, relative href)) adds links to the interactive 3-D pages."""
    data, figures = report.data, report.figures
    sc = data["spacecraft"]
    name = sc["name"]
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             '<meta name="viewport" content="width=device-width, initial-scale=1">',
             f"<title>polhode stability report: {e(name)}</title>",
             f"<style>{STYLE}</style></head><body>",
             f"<header><h1>Stability report: {e(name)}</h1>"]
    if sc["notes"]:
        parts.append(f"<p>{e(sc['notes'])}</p>")
    parts.append(f'<p class="meta">Source: {e(sc["source"] or "(none)")} · polhode '
                 f'{e(data["polhode_version"])} · every number is also in the report\'s JSON '
                 "file next to this page · slides are those of the lecture (Tema 6).</p></header>")
    nav = "".join(f'<li><a href="#{e(k)}">{e(v["title"])}</a> <span class="badge '
                  f'{e(v["status"])}">{e(_BADGE[v["status"]])}</span></li>'
                  for k, v in data["sections"].items())
    parts.append(f"<nav><ul>{nav}</ul></nav>")
    parts.append('<section id="summary"><h2>Summary</h2>' + _summary(data) + "</section>")
    for key, sec in data["sections"].items():
        parts.append(f'<section id="{e(key)}"><h2>{e(sec["title"])}<span class="badge '
                     f'{e(sec["status"])}">{e(_BADGE[sec["status"]])}</span></h2>')
        if sec["status"] == "skipped":
            parts.append(f'<p class="reason">Skipped: {e(sec["reason"])} '
                         f'({_slides(sec["slides"])}).</p>')
        else:
            parts.append(_RENDER[key](sec, figures))
            parts.append(_notes(sec.get("notes")))
            parts.append(_formulas(sec))
        parts.append("</section>")
    parts.append(_views(view_links))
    settings = data["settings"]
    parts.append(f'<footer><p class="meta">Simulations: DOP853, rtol {e(settings["rtol"])}, '
                 f'{e(settings["samples"])} samples per run; outcome "grows" above '
                 f'{e(settings["outcome_thresholds"]["grow"])}x the initial angle, "decays" below '
                 f'{e(settings["outcome_thresholds"]["decay"])}x. Built in '
                 f'{e(num(data["timing_s"]["total"], "s", 3))}.</p></footer>')
    parts.append("</body></html>\n")
    return "\n".join(parts)
