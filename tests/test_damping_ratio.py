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
