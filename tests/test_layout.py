"""core.layout: the structure code encodes and decodes in one place (named bits), and the state
layout by name agrees with the kernels' sizes and with the packed model of every device."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import polhode
from polhode.core import layout as L
from polhode.models import cmg as C
from polhode.models import equations as E
from polhode.models import wheel as W
from polhode.planning import pack


@settings(deadline=None)             # the first example compiles the accessors
@given(nw=st.integers(0, 255), nc=st.integers(0, 255), flags=st.lists(st.booleans(), min_size=8,
                                                                      max_size=8))
def test_structure_code_round_trips_through_describe(nw, nc, flags):
    fuel, gg, acc, inertial, callables, torques, motor, dissipation = flags
    code = L.structure_code(nw, nc, fuel, gg, acc, inertial, callables, torques, motor,
                            dissipation)
    d = L.describe(code)
    assert (d["wheels"], d["cmgs"]) == (nw, nc)
    assert (d["fuel"], d["gravity_gradient"], d["accumulators"], d["inertial_torque"],
            d["callables"], d["wheel_torques"]) == (fuel, gg, acc, inertial, callables, torques)
    assert (d["no_motor_power"], d["no_dissipation"]) == (not motor, not dissipation)
    assert not d["diagonal_inertia"] and not d["diagonal_mass"]
    lay = L.StateLayout.of(code)
    # the kernels' accessors (compiled) and the Python layout give the same sizes
    assert L.structure_size(code) == lay.size == L.size_of_structure(code)
    assert L.structure_work(code) == lay.work.start
    assert L.structure_wheels(code) == nw and L.structure_cmgs(code) == nc
    assert L.structure_fuel(code) == fuel and L.structure_acc(code) == acc


def test_state_layout_of_every_device_matches_the_packed_model_and_the_initial_state():
    sc = polhode.Spacecraft(
        [10.0, 30.0, 20.0],
        wheels=[polhode.Wheel([0, 0, 1], 2.0, speed=3.0),
                polhode.Wheel([1, 0, 0], 1.0, speed=-1.0)],
        cmgs=[polhode.CMG([0, 1, 0], [1, 0, 0], 5.0, angle=0.25)],
        damper=polhode.FuelBall(1.5, 0.5, rate=[0.1, 0.2, 0.3]))
    lay = sc.layout
    assert L.StateLayout.of(pack(sc).structure) == lay
    y = sc.initial_state(np.array([1.0, 0.0, 0.0, 0.0]), np.array([0.4, 0.5, 0.6]))
    assert y.size == lay.size == 7 + 2 + 1 + 3 + 3
    assert y[lay.q].tolist() == [1.0, 0.0, 0.0, 0.0] and y[lay.omega].tolist() == [0.4, 0.5, 0.6]
    assert y[lay.wheel_speed].tolist() == [3.0, -1.0] and y[lay.gimbal_angle].tolist() == [0.25]
    assert y[lay.fuel_rate].tolist() == [0.1, 0.2, 0.3] and y[lay.work].tolist() == [0.0] * 3
    # the blocks tile the state in order, with nothing left over
    blocks = [lay.q, lay.omega, lay.wheel_speed, lay.gimbal_angle, lay.fuel_rate, lay.work]
    assert [b.start for b in blocks[1:]] == [b.stop for b in blocks[:-1]]
    assert blocks[-1].stop == lay.size
    rigid = polhode.Spacecraft([10.0, 30.0, 20.0]).layout       # no devices, no accumulators
    assert rigid.size == 7 and rigid.work == slice(7, 7) and rigid.fuel_rate == slice(7, 7)


def test_parameter_blocks_by_name():
    sc = polhode.Spacecraft([10.0, 30.0, 20.0],
                            wheels=[polhode.Wheel([0, 0, 1], 2.0, law="viscous", friction=0.3)],
                            cmgs=[polhode.CMG([0, 1, 0], [1, 0, 0], 5.0, rate=0.125)])
    m = pack(sc)
    w, c = E.wheel_params(1, 0), E.cmg_params(1, 0)
    assert m.fpar[w:w + 3].tolist() == [0.0, 0.0, 1.0]
    assert m.fpar[w + W.W_INERTIA] == 2.0 and m.fpar[w + W.W_FRICTION] == 0.3
    assert m.fpar[c:c + 3].tolist() == [0.0, 1.0, 0.0]
    assert m.fpar[c + C.C_SPIN:c + C.C_SPIN + 3].tolist() == [1.0, 0.0, 0.0]
    assert m.fpar[c + C.C_MOMENTUM] == 5.0 and m.fpar[c + C.C_RATE] == 0.125
    assert (m.fpar.size, m.ipar.size) == E.params_size(1, 1)
