"""polhode._jit.call: the literal arguments of a kernel are found from its source by name (no
argument positions written by callers), and a wrong explicit position is refused."""
from __future__ import annotations

import inspect

import numpy as np
import pytest

import polhode
from polhode._jit import call, literal_positions
from polhode.integrators import batch, batch_rigid, batch_soa, dop853, rk4, rk4_rigid
from polhode.planning import pack


@pytest.mark.parametrize("kernel, names", [
    (rk4.rk4, ("structure",)), (rk4_rigid.rk4_rigid, ("flags",)), (dop853.dop853, ("structure",)),
    (batch.rk4_batch, ("structure",)), (batch.dop853_batch, ("structure",)),
    (batch_soa.rk4_blocks_generic, ("structure", "lanes", "flags")),
    (batch_rigid.rk4_blocks_rigid, ("structure", "rflags", "lanes", "flags"))])
def test_literal_positions_are_the_parameters_given_to_literally(kernel, names):
    params = list(inspect.signature(kernel.py_func).parameters)
    assert literal_positions(kernel) == tuple(sorted(params.index(n) for n in names))


def test_a_wrong_literal_position_is_refused_and_the_right_one_runs():
    sc = polhode.Spacecraft([10.0, 30.0, 20.0])
    model = pack(sc)
    y0 = sc.initial_state(np.array([1.0, 0.0, 0.0, 0.0]), np.array([0.0, 0.01, 1.0]))
    out_t, out_y = np.empty(3), np.empty((3, y0.size))
    args = (y0, 0.01, 10, 0.01, 5, *model, out_t, out_y)
    with pytest.raises(ValueError, match=r"literal: rk4 takes its literals at positions \(9,\)"):
        call(rk4.rk4, *args, literal=(8,))
    rows = call(rk4.rk4, *args)
    assert rows == 3 and out_t[-1] == pytest.approx(0.1)
    assert call(rk4.rk4, *args, literal=(9,)) == rows
