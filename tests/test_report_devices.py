"""The report with the spacecraft's own dampers (``[[ring_dampers]]``, ``[[pendulum_dampers]]``,
... in the spacecraft file): its design section judges the vehicle with them, not with the
hypothetical fuel ball; the numbers are those of :mod:`polhode.stability` on the same devices."""
from __future__ import annotations

import math

import numpy as np
import pytest

import polhode
from polhode.assessment import assess
from polhode.assessment.description import SpacecraftFileError, loads
from polhode.report.assemble import build

RINGS = """
name = "minor-axis spinner with two ring dampers"
[mass]
inertia = [0.1, 0.1, 0.02]
[spin]
axis = 3
rate = "750rpm"
[[ring_dampers]]
axis = [1.0, 0.0, 0.0]
inertia = 0.0004
damping = 0.004
[[ring_dampers]]
axis = [0.0, 1.0, 0.0]
inertia = 0.0004
damping = 0.004
"""

PENDULUM = """
name = "major-axis spinner with a pendulum damper"
[mass]
inertia = [60.0, 90.0, 120.0]
[spin]
axis = 3
rate = "10rpm"
[[pendulum_dampers]]
hinge = [0.0, 0.0, 0.8]
axis = [0.0, 1.0, 0.0]
arm = [0.0, 0.0, 1.0]
length = 0.3
mass = 2.0
stiffness = 1.0
damping = 0.3
"""


def _design(text, sims=False):
    desc = loads(text)
    a = assess(desc, simulations=sims)
    return desc, a, {v.key: v for v in a.verdicts}


def test_ring_dampers_decide_the_verdict_and_its_time_constant():
    desc, a, v = _design(RINGS)
    rings = [polhode.RingDamper((1, 0, 0), 0.0004, 0.004), polhode.RingDamper((0, 1, 0), 0.0004,
                                                                                 0.004)]
    top = a.top
    assert top.key == "spin.full_model"
    assert top.verdict == "unstable" and not top.hypothetical
    assert "with your RingDamper x2" in top.model
    lin = polhode.stability.linearize(polhode.Spacecraft([0.1, 0.1, 0.02], devices=rings),
                                      [0, 0, 750 * math.pi / 30])
    assert top.time_constant == pytest.approx(-1.0 / lin.max_real, rel=1e-9)
    est = v["spin.energy_sink_estimate"]
    es = polhode.stability.energy_sink_time_constant(
        polhode.Spacecraft([0.1, 0.1, 0.02], devices=rings), 3, 750 * math.pi / 30)
    assert est.time_constant == pytest.approx(es.time_constant, rel=1e-12)
    assert est.verdict == "unstable" and abs(est.details["ratio"] - 1.0) < 0.02
    assert "tuning" not in build(loads(RINGS), simulations=False).sections["design"]
    assert not any(x.hypothetical for x in a.verdicts)


def test_pendulum_damper_tuning_curve_and_confirming_run():
    desc, a, v = _design(PENDULUM, sims=True)
    top = a.top
    assert top.verdict == "asymptotically stable" and top.time_constant > 0
    sec = build(desc, simulations=False).sections["design"]
    t = sec["tuning"]
    assert t["device_name"] == "PendulumDamper" and t["current_value"] == 0.3
    assert t["best_time_constant_s"] < top.time_constant          # 0.3 is under-damped
    assert min(x for x in t["time_constants_s"] if x is not None) >= t["best_time_constant_s"]
    assert top.confirms is True and a.runs["design"][1]["outcome"] == "decays"
    assert "PendulumDamper" in top.model
    # the closed forms are the locked vehicle's: hub + bob at (0, 0, 1.1)
    locked = polhode.Spacecraft(desc.inertia_B, devices=desc.devices).locked_inertia
    assert "62.42, 92.42, 120" in " ".join(a.notes)
    assert np.allclose(np.diag(locked), [60 + 2 * 1.1 ** 2, 90 + 2 * 1.1 ** 2, 120])


def test_whole_report_renders_the_tuning_figure():
    rep = build(loads(PENDULUM), simulations=False)
    assert "damper_tuning" in rep.figures
    from polhode.report.html import render
    html = render(rep)
    assert "quasi-rigid energy sink" in html and "decay fastest" in html
    notes = rep.sections["principal_axes"]["notes"]
    assert any("your own devices are judged about the nominal spin" in n for n in notes)


def test_devices_that_tilt_the_principal_axes_are_left_out_with_the_reason():
    text = PENDULUM.replace("hinge = [0.0, 0.0, 0.8]", "hinge = [0.5, 0.0, 0.8]")
    _, a, v = _design(text)
    assert any(n.startswith("your devices are left out: devices: the devices at rest add "
                            "products") for n in a.notes)
    assert not a.top.hypothetical and "rigid body" in a.top.model
    assert v["spin.hypothetical_damper"].fidelity == max(x.fidelity for x in a.verdicts)


@pytest.mark.parametrize("table, message", [
    ("[[ring_dampers]]\naxis = [0, 0, 1]\ninertia = 0.05\ndamping = 1.0\n",
     r"^ring_dampers\[0\]\.inertia: J = 0.05"),
    ("[[ring_dampers]]\naxis = [0, 0, 1]\ninertia = 0.001\n",
     r"^ring_dampers\[0\]\.damping: missing required value"),
    ("[[slosh_pendulums]]\nhinge = [1, 0, 0]\nrest = [1, 0, 0]\nlength = 0.2\nmass = 1\n"
     "colour = 1\n", r"^slosh_pendulums\[0\]\.colour: unknown key")])
def test_bad_device_tables_name_the_key_path(table, message):
    with pytest.raises(SpacecraftFileError, match=message):
        loads("[mass]\ninertia = [0.1, 0.1, 0.02]\n" + table)


@pytest.mark.parametrize("speed, verdict", [("-900rpm", "stable"), ("-450rpm", "unstable")])
def test_dual_spinner_with_a_platform_damper_follows_example_II(speed, verdict):
    """The lecture's dual spinner (Examples I and II) with a ring damper on its platform: the
    design verdict, its linearised time constant and the energy-sink estimate agree with the
    bands of slide 38 (stable for w_R < -600 rpm, unstable in (-600, -300) rpm)."""
    from polhode.assessment.description import DEFAULT
    text = DEFAULT.replace("[rotor]\ninertia = 2.0\n",
                           f'[rotor]\ninertia = 2.0\nspeed = "{speed}"\n')
    assert speed in text
    text += "[[ring_dampers]]\naxis = [1.0, 0.0, 0.0]\ninertia = 0.05\ndamping = 0.1\n"
    _, a, v = _design(text)
    top = a.top
    assert top.key == "spin.full_model" and "rotor at its speed" in top.model
    assert top.verdict == {"stable": "asymptotically stable", "unstable": "unstable"}[verdict]
    assert not top.hypothetical
    assert v["spin.energy_sink_rule"].verdict == verdict
    est = v["spin.energy_sink_estimate"]
    assert est.verdict == verdict
    assert (top.time_constant > 0) == (verdict == "stable")
    assert (est.time_constant > 0) == (verdict == "stable")
    assert abs(est.details["ratio"] - 1.0) < 0.02
