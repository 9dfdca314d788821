"""Monte Carlo campaigns: reproducible draws, physical validity, statistics and worst cases.

Independent truths: the draws recomputed here from the documented generator order
(``numpy.random.default_rng(seed)``, keys alphabetically, all rows at once); the triangle
inequality and positive definiteness checked here with numpy; statistics recomputed with numpy
from the per-run results; per-run results compared with :func:`polhode.batch.simulate` on the
drawn inputs.
"""
from __future__ import annotations

import numpy as np
import pytest

import polhode
from polhode import batch
from polhode.batch import Normal, Table, Uniform, monte_carlo

I_LECTURE = [10.0, 30.0, 20.0]      # slide 37: I1 + I3 = I2, on the triangle-inequality edge
W0 = [0.0, 1.0, 0.05]
KW = dict(dt=0.02)


def physical(tensors):
    m = np.linalg.eigvalsh(tensors)
    return (m[:, 0] > 0) & (m[:, 0] + m[:, 1] >= m[:, 2] * (1 - 1e-9))


def test_same_seed_same_campaign_other_seed_other():
    disp = {"inertia": Normal(std=[0.5, 0.5, 0.5]), "omega0": Uniform(half_width=0.1)}
    a = monte_carlo(I_LECTURE, W0, 5.0, n=24, seed=7, dispersions=disp, **KW)
    b = monte_carlo(I_LECTURE, W0, 5.0, n=24, seed=7, dispersions=disp, chunk_size=5, threads=1,
                    **KW)
    c = monte_carlo(I_LECTURE, W0, 5.0, n=24, seed=8, dispersions=disp, **KW)
    for k in a.inputs:          # pinned: the same generator and operations, run by run
        assert np.array_equal(a.inputs[k], b.inputs[k])
        assert not np.array_equal(a.inputs[k], c.inputs[k])
    for k in a.batch.data:      # pinned: one rk4_run per run, whatever the chunks and threads
        assert np.array_equal(a.batch.data[k], b.batch.data[k], equal_nan=True)
    assert a.summary == b.summary and a.n_resampled == b.n_resampled   # numpy on equal arrays


def test_draws_follow_the_documented_generator_and_distributions():
    n, seed = 400, 11
    std = np.array([0.3, 0.2, 0.1])
    sc = polhode.Spacecraft([10.0, 25.0, 20.0])
    mc = monte_carlo(sc, W0, 0.1, n=n, seed=seed, on_invalid="error", dt=0.01,
                     dispersions={"inertia": Normal(std=std),
                                  "omega0": Uniform(low=[-1, 0, 0], high=[1, 2, 0.1])},
                     reduce=("final",))
    rng = np.random.default_rng(seed)                     # keys in alphabetical order
    # pinned: the same generator and the same correctly rounded mean + std z, lo + (hi - lo) u
    dI = std * rng.standard_normal((n, 3))
    w = np.array([-1.0, 0, 0]) + np.array([2.0, 2.0, 0.1]) * rng.random((n, 3))
    # the inertia comes back in the shape it was dispersed in: its diagonal, (n, 3)
    assert np.array_equal(mc.inputs["inertia"], np.array([10, 25, 20.0]) + dI)
    assert np.array_equal(mc.inputs["omega0"], w)
    # and the statistics of the draws are those asked for (4-sigma bounds)
    moments = mc.inputs["inertia"]
    assert np.all(np.abs(moments.mean(0) - [10, 25, 20]) < 4 * std / np.sqrt(n))
    assert np.all(np.abs(moments.std(0, ddof=1) / std - 1) < 4 / np.sqrt(2 * n))
    assert np.all((w >= [-1, 0, 0]) & (w <= [1, 2, 0.1]))


def test_invalid_inertias_rejected_resampled_or_refused():
    disp = {"inertia": Normal(std=[0.5, 0.5, 0.5])}
    n, seed = 200, 3
    rng = np.random.default_rng(seed)
    draws = np.array(I_LECTURE) + 0.5 * rng.standard_normal((n, 3))
    tensors = np.array([np.diag(d) for d in draws])
    n_bad = int((~physical(tensors)).sum())
    assert 0.3 * n < n_bad < 0.7 * n                 # the lecture's body is on the edge

    rej = monte_carlo(I_LECTURE, W0, 1.0, n=n, seed=seed, dispersions=disp, on_invalid="reject",
                      reduce=("max_nutation",), **KW)
    # the same eigvalsh on the same tensors and the same comparison, in one process
    assert rej.n_rejected == n_bad and len(rej) == n - n_bad
    assert np.array_equal(rej.sample_index, np.flatnonzero(physical(tensors)))
    assert np.array_equal(rej.inputs["inertia"], draws[rej.sample_index])
    assert sum(rej.invalid_reasons.values()) == n_bad
    assert set(rej.invalid_reasons) == {"principal moments violate the triangle inequality"}

    res = monte_carlo(I_LECTURE, W0, 1.0, n=n, seed=seed, dispersions=disp,
                      on_invalid="resample", reduce=("max_nutation",), **KW)
    assert len(res) == n and res.n_rejected == 0 and res.n_resampled >= n_bad
    assert np.all(physical(np.array([np.diag(d) for d in res.inputs["inertia"]])))
    ok = physical(tensors)
    assert np.array_equal(res.inputs["inertia"][ok], draws[ok])      # valid draws kept as drawn

    with pytest.raises(ValueError, match=rf"{n_bad} of {n} draws are not physical"):
        monte_carlo(I_LECTURE, W0, 1.0, n=n, seed=seed, dispersions=disp, on_invalid="error",
                    **KW)


@pytest.mark.slow
def test_damper_dispersions_respect_the_fuel_inertia_limit():
    sc = polhode.Spacecraft([10.0, 25.0, 20.0], damper=polhode.FuelBall(9.0, 1.0))
    mc = monte_carlo(sc, W0, 1.0, n=64, seed=1, on_invalid="reject", reduce=("nutation",),
                     dispersions={"damper_inertia": Normal(std=1.0),
                                  "damper_viscosity": Uniform(low=-0.5, high=2.0)}, **KW)
    J, D = mc.inputs["damper_inertia"], mc.inputs["damper_viscosity"]
    assert np.all((J > 0) & (J < 10.0) & (D > 0))
    assert mc.n_rejected == 64 - len(mc) > 0
    assert set(mc.invalid_reasons) <= {"fuel_ball.inertia not below the smallest moment",
                                       "fuel_ball.viscosity not > 0", "fuel_ball.inertia not > 0"}


def test_summary_and_worst_cases_recomputed():
    mc = monte_carlo(I_LECTURE, W0, 20.0, n=50, seed=5, n_worst=3,
                     dispersions={"omega0": Normal(std=[0.2, 0.05, 0.2])}, **KW)
    v = mc.batch.max_nutation
    s = mc.summary["max_nutation"]
    assert s["mean"] == pytest.approx(v.mean(), rel=1e-12)
    assert s["std"] == pytest.approx(v.std(ddof=1), rel=1e-12)
    assert [s["p5"], s["p50"], s["p95"]] == pytest.approx(np.percentile(v, [5, 50, 95]))
    assert s["min"] == v.min() and s["max"] == v.max() and s["count"] == 50   # exact selections
    order = np.argsort(-v)[:3]
    assert [w["run"] for w in mc.worst] == order.tolist()
    assert mc.worst[0]["max_nutation"] == v.max()
    assert mc.worst[0]["inputs"]["omega0"] == mc.inputs["omega0"][order[0]].tolist()
    # the campaign is the batch of its drawn inputs
    # (measured from the nominal H direction at t = 0, the campaign's default reference axis)
    again = batch.simulate(I_LECTURE, mc.inputs["omega0"], 20.0, axis=mc.info["axis"], **KW)
    assert np.array_equal(again.max_nutation, v)         # pinned: one kernel, the same inputs
    assert "max_nutation" in repr(mc)


def test_tables_in_order_and_with_replacement(tmp_path):
    rows = np.array([[0.0, 1.0, 0.1], [0.0, 1.0, -0.1], [0.1, 1.0, 0.0]])
    seq = monte_carlo(I_LECTURE, W0, 1.0, n=3, seed=0, reduce=("final",),
                      dispersions={"omega0": Table(rows, replace=False)}, **KW)
    assert np.array_equal(seq.inputs["omega0"], rows)
    boot = monte_carlo(I_LECTURE, W0, 1.0, n=30, seed=0, reduce=("final",),
                       dispersions={"omega0": Table(rows)}, **KW)
    idx = np.random.default_rng(0).integers(0, 3, size=30)
    assert np.array_equal(boot.inputs["omega0"], rows[idx])
    boot.to_npz(tmp_path / "mc.npz")
    with np.load(tmp_path / "mc.npz") as z:
        assert np.array_equal(z["input_omega0"], rows[idx])
    with pytest.raises(ValueError, match="3 rows taken in order cannot give 4 samples"):
        monte_carlo(I_LECTURE, W0, 1.0, n=4, dispersions={"omega0": Table(rows, replace=False)},
                    **KW)


@pytest.mark.parametrize("kwargs, match", [
    (dict(dispersions={"inertia": Normal(std=[0.1, -0.1, 0.1])}),
     r"dispersions\['inertia'\].std: must be >= 0"),
    (dict(dispersions={"omega0": Uniform(low=1.0, high=0.0)}), "low must be <= high"),
    (dict(dispersions={"omega0": Uniform(low=0.0)}), "needs low and high"),
    (dict(dispersions={"omega0": Normal(std=[0.1, 0.1])}), r"expected shape \(3,\)"),
    (dict(dispersions={"omega0": Table([[0.0, 1.0]])}), r"table of shape \(rows, 3\)"),
    (dict(dispersions={"mass": Normal(std=1.0)}), "unknown key 'mass'"),
    (dict(dispersions={"damper_viscosity": Normal(std=1.0)}), "no fuel-ball damper"),
    (dict(dispersions={"omega0": 0.1}), "expected a Normal, Uniform or Table"),
    (dict(dispersions={}), "non-empty dict"),
    (dict(n=0), "n: expected a positive number of runs"),
    (dict(on_invalid="ignore"), "on_invalid: unknown value 'ignore'"),
    (dict(percentiles=(5, 150)), r"percentiles: must be in \[0, 100\]"),
    (dict(worst_by="final_state"), "worst_by: 'final_state' is not a per-run scalar field"),
])
def test_bad_input_is_named(kwargs, match):
    args = dict(n=8, seed=0, dispersions={"omega0": Normal(std=0.1)}, **KW)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        monte_carlo(polhode.Spacecraft([10.0, 25.0, 20.0]), W0, 1.0, **args)
