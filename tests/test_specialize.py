"""The right-hand side specialised on its structure code is the general one, bit for bit.

:func:`polhode.core.specialize.specialize` folds the structure code into the source of the
right-hand side and of the momentum (a compile-time saving). Independent check: the general
function, compiled for a structure known only at run time (``rhs`` and ``momentum`` called from
Python), against the specialised one (compiled for the literal code), on random states of every
model structure; and the folding itself on a small function.
"""
from __future__ import annotations

import linecache

import numpy as np
import pytest
from numba import literally, njit

import polhode
from polhode.core import layout as L
from polhode.core.specialize import specialize
from polhode.models import equations as E
from polhode.models.spring_mass_damper import SpringMassDamper
from polhode.planning import pack
from polhode.units import rpm

I_FULL = np.array([[12.0, 0.3, -0.2], [0.3, 30.0, 0.1], [-0.2, 0.1, 20.0]])
ORBIT = polhode.CircularOrbit(radius=7.0e6)

STRUCTURES = {
    "rigid": lambda: polhode.Spacecraft([12.0, 30.0, 20.0]),
    "full inertia, torques": lambda: polhode.Spacecraft(
        I_FULL, torques=[polhode.BodyTorque([0.01, 0, 0]), polhode.InertialTorque([0, 0.01, 0])]),
    "gravity gradient, three wheels": lambda: polhode.Spacecraft(
        I_FULL, wheels=[polhode.Wheel(np.eye(3)[0], 0.2, 0.0, law="free"),
                        polhode.Wheel(np.eye(3)[1], 0.2, 10.0),
                        polhode.Wheel(np.eye(3)[2], 0.2, 20.0, law="viscous", friction=1e-3)],
        torques=[polhode.GravityGradient(ORBIT)]),
    "torque table": lambda: polhode.Spacecraft(
        [12.0, 30.0, 20.0], wheels=[polhode.Wheel([1, 0, 0], 0.3, 20.0, law="torque",
                                                  torque=[[0, 0.0], [5, 0.01]])]),
    "CMG and fuel ball": lambda: polhode.Spacecraft(
        I_FULL, cmgs=[polhode.CMG([1, 0, 0], [0, 1, 0], 5.0, rate=0.1)],
        damper=polhode.FuelBall(1.0, 0.5)),
    "dual spin, no budget": lambda: polhode.Spacecraft(
        [12.0, 30.0, 20.0], wheels=[polhode.Wheel([0, 0, 1], 2.0, rpm(400))],
        energy_budget=False),
    "device and wheel": lambda: polhode.Spacecraft(
        I_FULL, wheels=[polhode.Wheel([0, 0, 1], 2.0, rpm(400))],
        devices=[SpringMassDamper((1, 0, 0), (0, 0.5, 0.2), 2.0, 30.0, 0.4, x0=0.01)]),
}


@njit
def _literal_rhs(t, an1, an3, y, fpar, ipar, tab, fns, structure, dy):
    literally(structure)
    E.rhs_orbit(t, an1, an3, y, fpar, ipar, tab, fns, structure, dy)


@njit
def _literal_momentum(y, fpar, ipar, fns, structure):
    literally(structure)
    return E.momentum(y, fpar, ipar, fns, structure)


@njit
def _general_momentum(y, fpar, ipar, fns, structure):
    return E.momentum(y, fpar, ipar, fns, structure)


@pytest.mark.parametrize("name", list(STRUCTURES))
def test_specialised_equals_general_bit_for_bit(name):
    sc = STRUCTURES[name]()
    fpar, ipar, tab, fns, structure = pack(sc)
    n = L.StateLayout.of(structure).size
    rng = np.random.default_rng(7)
    for _ in range(5):
        y = rng.normal(size=n)
        y[:4] /= np.linalg.norm(y[:4])
        t = float(rng.uniform(0, 10))
        an1, an3 = E.orbit_direction(fpar, structure, t)
        general = np.empty(n)
        E.rhs(t, y, fpar, ipar, tab, fns, structure, general)       # structure not a literal
        special = np.empty(n)
        _literal_rhs(t, an1, an3, y, fpar, ipar, tab, fns, structure, special)
        # bits, not a bound: both are compiled in this process for this CPU, from the same
        # operations in the same order, with fastmath off (no contraction): pinned arithmetic
        assert np.array_equal(general, special), name
        assert (_general_momentum(y, fpar, ipar, fns, structure)
                == _literal_momentum(y, fpar, ipar, fns, structure))


def test_rigid_body_source_keeps_no_device_code():
    structure = pack(polhode.Spacecraft([12.0, 30.0, 20.0]))[-1]
    func = specialize(E._rhs_orbit, "structure", structure, E._ACCESSORS)
    source = "".join(linecache.getlines(func.__code__.co_filename))
    for gone in ("wheel.add", "wheel.rates", "cmg.add", "fuel_ball.", "_devices(",
                 "gravity_gradient.", "torques.add", "if ", "structure_"):
        assert gone not in source, gone
    assert "rigid_body.quaternion_rate" in source


def _toy(x, code):
    n = L.structure_wheels(code)
    out = 0.0
    if n != 0 and L.structure_fuel(code) == 0:
        out += 1.0
    else:
        out -= 1.0
    if n > 2:
        out *= 10.0
    return out + n


@pytest.mark.parametrize("nw,fuel", [(0, False), (1, False), (3, False), (1, True)])
def test_folding_keeps_the_meaning(nw, fuel):
    code = L.structure_code(nw, 0, fuel, False, False)
    func = specialize(_toy, "code", code, (L.structure_wheels, L.structure_fuel))
    assert func(0.0, code) == _toy(0.0, code)
    source = "".join(linecache.getlines(func.__code__.co_filename))
    assert "structure_wheels" not in source and "if " not in source


def test_specialize_refuses_what_is_not_a_def():
    with pytest.raises(TypeError, match="not a function defined by 'def'"):
        specialize(lambda x: x, "x", 0, ())
