"""Dampers given by their damping ratio (issue #32, 7: the parameter engineers have):
``c = 2 zeta sqrt(k J)`` (Den Hartog), checked against the free decay of the oscillator itself."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import polhode
from polhode.assessment.description import loads


def test_spring_mass_damper_ratio_is_the_decay_of_its_oscillator():
    """The spring-mass damper on a body at rest, no spin (no centrifugal stiffness): its
    displacement decays as exp(-zeta w_n t) with w_n = sqrt(k / mu)."""
    zeta, k, m = 0.05, 8.0, 2.0
    d = polhode.SpringMassDamper(axis=(0, 0, 1), position=(0, 0, 0), mass=m, stiffness=k,
                                 damping_ratio=zeta, x0=0.01)
    assert d.damping == pytest.approx(2 * zeta * math.sqrt(k * m), rel=1e-15)
    sc = polhode.Spacecraft([1e6, 1e6, 1e6], devices=[d])
    wn = math.sqrt(k / m)
    traj = polhode.simulate(sc, [0.0, 0.0, 0.0], 20.0, rtol=1e-11, atol=1e-14, sample_dt=0.01)
    x = traj.device_states[:, 0]
    peaks = [i for i in range(1, len(x) - 1) if x[i] > x[i - 1] and x[i] >= x[i + 1]]
    rate = -np.polyfit(traj.t[peaks], np.log(x[peaks]), 1)[0]
    assert rate == pytest.approx(zeta * wn, rel=2e-3)


def test_pendulum_ratio_and_the_rules():
    p = polhode.PendulumDamper(hinge=(0, 0, 0.5), axis=(0, 1, 0), arm=(0, 0, 1), length=0.2,
                               mass=1.0, stiffness=2.0, damping_ratio=0.2)
    assert p.damping == pytest.approx(2 * 0.2 * math.sqrt(2.0 * 1.0 * 0.2 ** 2), rel=1e-15)
    assert dataclasses.replace(p, damping=0.3).damping == 0.3       # tuning replaces damping
    with pytest.raises(ValueError, match="pendulum_damper.damping_ratio: give damping or"):
        polhode.PendulumDamper(hinge=(0, 0, 0.5), axis=(0, 1, 0), arm=(0, 0, 1), length=0.2,
                               mass=1.0, stiffness=2.0, damping=0.1, damping_ratio=0.2)
    with pytest.raises(ValueError, match="needs a spring"):
        polhode.SpringMassDamper(axis=(0, 0, 1), position=(1, 0, 0), mass=1.0,
                                 damping_ratio=0.1)
    with pytest.raises(ValueError, match="damping_ratio: must be a finite number >= 0"):
        polhode.SpringMassDamper(axis=(0, 0, 1), position=(1, 0, 0), mass=1.0, stiffness=1.0,
                                 damping_ratio=-0.1)


def test_a_file_takes_the_ratio():
    d = loads("[mass]\ninertia = [100, 100, 40]\n[[spring_mass_dampers]]\naxis = [0, 0, 1]\n"
              "position = [0.5, 0, 0]\nmass = 2\nstiffness = 8\ndamping_ratio = 0.1\n")
    assert d.devices[0].damping == pytest.approx(0.8, rel=1e-15)


def _mode_ratio(spacecraft, omega, frequency):
    """``-Re s / |s|`` of the linearised mode whose ``|s|`` is nearest ``frequency`` (rad/s):
    the damping ratio of that mode (``s = -zeta w_n +- i w_n sqrt(1 - zeta^2)``)."""
    ev = polhode.stability.linearize(spacecraft, omega).eigenvalues
    ev = ev[ev.imag > 0]
    s = ev[np.argmin(np.abs(np.abs(ev) - frequency))]
    assert abs(abs(s) - frequency) < 1e-3 * frequency        # that mode is there
    return -s.real / abs(s)


PANEL = dict(hinge=(0.6, 0.1, 0.0), axis=(0.0, 0.3, 1.0), arm=(1.0, 0.0, 0.2), length=0.8,
             mass=3.0, inertia=[[0.4, 0.05, 0.0], [0.05, 0.3, 0.02], [0.0, 0.02, 0.5]],
             stiffness=6.0, spacecraft_mass=10.0)


def _panel_hinge_inertia():
    """``J_theta = mu L^2 + a . J0 a`` (kg m^2) written out here: the reduced mass
    ``m M / (m + M)`` of the translation and the panel's own moment about the hinge axis."""
    a = np.array(PANEL["axis"]) / np.linalg.norm(PANEL["axis"])
    mu = PANEL["mass"] * PANEL["spacecraft_mass"] / (PANEL["mass"] + PANEL["spacecraft_mass"])
    return mu * PANEL["length"] ** 2 + a @ np.array(PANEL["inertia"]) @ a


@pytest.mark.filterwarnings("ignore:hinged_panel.axis")
def test_hinged_panel_ratio_is_its_cantilevered_mode():
    """c = 2 zeta sqrt(k J_theta); on a still hub whose inertia dwarfs the panel's (its hub mass
    finite: the reduced mass counts) the linearised panel mode has the ratio zeta."""
    zeta = 0.08
    panel = polhode.HingedPanel(**PANEL, damping_ratio=zeta)
    J = _panel_hinge_inertia()
    assert panel.damping == pytest.approx(2 * zeta * math.sqrt(PANEL["stiffness"] * J),
                                          rel=1e-14)
    sc = polhode.Spacecraft([1e9, 1.1e9, 1.2e9], devices=[panel])
    wn = math.sqrt(PANEL["stiffness"] / J)
    assert _mode_ratio(sc, [0.0, 0.0, 0.0], wn) == pytest.approx(zeta, rel=1e-6)
    assert dataclasses.replace(panel, damping=0.3).damping == 0.3
    with pytest.raises(ValueError, match="hinged_panel.damping_ratio: needs a spring"):
        polhode.HingedPanel(**dict(PANEL, stiffness=0.0), damping_ratio=zeta)
    with pytest.raises(ValueError, match="hinged_panel.damping_ratio: give damping or"):
        polhode.HingedPanel(**PANEL, damping=0.1, damping_ratio=zeta)


SLOSH = dict(hinge=(0.9, 0.0, 0.1), rest=(1.0, 0.0, 0.0), length=0.3, mass=4.0,
             spacecraft_mass=40.0)


def test_slosh_ratio_is_its_swing_at_the_stated_spin():
    """c = 2 zeta mu L^2 Omega sqrt(R / L) at the stated spin; the linearised spinner (a hub
    that dwarfs the bob, spinning at that rate) has the swing in the spin plane at Omega sqrt(R
    / L) with the ratio zeta, and the swing across it at Omega sqrt(1 + R / L) with zeta sqrt(R /
    (R + L)), as the docstring says."""
    zeta, Om = 0.1, 2.0
    R, L = SLOSH["hinge"][0], SLOSH["length"]
    mu = SLOSH["mass"] * SLOSH["spacecraft_mass"] / (SLOSH["mass"] + SLOSH["spacecraft_mass"])
    slosh = polhode.SloshPendulum(**SLOSH, damping_ratio=zeta, spin_rate=Om,
                                  spin_axis=(0, 0, 1))
    wn = Om * math.sqrt(R / L)
    assert slosh.damping == pytest.approx(2 * zeta * mu * L * L * wn, rel=1e-14)
    assert slosh.damping_ratio is None and slosh.spin_rate is None      # now in damping
    sc = polhode.Spacecraft([1e9, 1.1e9, 1.2e9], devices=[slosh])
    assert _mode_ratio(sc, [0.0, 0.0, Om], wn) == pytest.approx(zeta, rel=1e-6)
    across = Om * math.sqrt(1.0 + R / L)
    assert _mode_ratio(sc, [0.0, 0.0, Om], across) == pytest.approx(
        zeta * math.sqrt(R / (R + L)), rel=1e-6)
    # the same ratio at twice the spin: twice the damping
    fast = polhode.SloshPendulum(**SLOSH, damping_ratio=zeta, spin_rate=2 * Om,
                                 spin_axis=(0, 0, 1))
    assert fast.damping == pytest.approx(2 * slosh.damping, rel=1e-14)


@pytest.mark.parametrize("extra, match", [
    (dict(damping_ratio=0.1, spin_axis=(0, 0, 1)), r"slosh_pendulum.spin_rate: damping_ratio "
                                                   "needs the steady spin"),
    (dict(damping_ratio=0.1, spin_rate=2.0), r"slosh_pendulum.spin_axis: damping_ratio needs"),
    (dict(spin_rate=2.0), r"slosh_pendulum.spin_rate: the spin at which damping_ratio"),
    (dict(damping_ratio=0.1, spin_rate=-2.0, spin_axis=(0, 0, 1)),
     r"slosh_pendulum.spin_rate"),
    (dict(damping_ratio=0.1, spin_rate=2.0, spin_axis=(1, 0, 0)), r"slosh_pendulum.hinge: on "
                                                                  "the spin axis"),
    (dict(damping_ratio=0.1, spin_rate=2.0, spin_axis=(0, 1, 0)), r"slosh_pendulum.rest: .* is "
                                                                  "not the pendulum's rest"),
    (dict(damping_ratio=0.1, damping=0.2, spin_rate=2.0, spin_axis=(0, 0, 1)),
     r"slosh_pendulum.damping_ratio: give damping or damping_ratio, not both"),
    (dict(damping_ratio=-0.1, spin_rate=2.0, spin_axis=(0, 0, 1)),
     r"slosh_pendulum.damping_ratio: must be a finite number >= 0"),
])
def test_slosh_ratio_refusals_name_the_field(extra, match):
    kw = dict(SLOSH, **extra)
    if extra.get("spin_axis") == (1, 0, 0):
        kw["hinge"] = (0.9, 0.0, 0.0)                 # on the x axis
    with pytest.raises(ValueError, match=match):
        polhode.SloshPendulum(**kw)


def test_files_take_the_panel_and_slosh_ratios():
    d = loads("[mass]\ninertia = [100, 100, 40]\n[[hinged_panels]]\nhinge = [0.6, 0.1, 0]\n"
              "axis = [0, 0, 1]\narm = [1, 0, 0]\nlength = 0.8\nmass = 3\n"
              "inertia = [0.4, 0.3, 0.5]\nstiffness = 6\ndamping_ratio = 0.05\n"
              "[[slosh_pendulums]]\nhinge = [0.9, 0, 0.1]\nrest = [1, 0, 0]\nlength = 0.3\n"
              "mass = 4\ndamping_ratio = 0.1\nspin_rate = \"60 rpm\"\nspin_axis = [0, 0, 1]\n")
    panel, slosh = d.devices
    assert panel.damping == pytest.approx(2 * 0.05 * math.sqrt(6 * (3 * 0.64 + 0.5)), rel=1e-14)
    assert slosh.damping == pytest.approx(2 * 0.1 * 4 * 0.09 * 2 * math.pi * math.sqrt(3.0),
                                          rel=1e-14)
