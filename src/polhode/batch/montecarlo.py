"""Monte Carlo campaigns: seeded dispersions of a nominal spacecraft, run as one batch.

Draws come from one ``numpy.random.Generator`` (``numpy.random.default_rng(seed)``), key by key
in alphabetical order, all N rows of a key at once, in the driver process: the same seed gives the
same samples and, since every run is computed independently, the same results whatever the
number of threads, chunks or Dask workers.

Non-physical draws (an inertia that is not positive definite or violates the triangle
inequality ``I_i + I_j >= I_k``, slide 6; a fuel-ball inertia not below the smallest moment; a
non-positive viscosity; a wheel inertia not below the vehicle's moment about its axis) are
rejected, resampled or an error, as ``on_invalid`` says, and counted.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from .. import _json
from .. import _validate as V
from ..spacecraft import Spacecraft
from . import campaign
from . import spec as S
from .result import DEFAULT_REDUCE, BatchResult

ON_INVALID = ("reject", "resample", "error")
#: Dispersible quantities: key -> per-run shape given the spacecraft (nw wheels, nc CMGs).
KEYS = ("omega0", "inertia", "wheel_speed", "gimbal_angle", "damper_rate", "damper_inertia",
        "damper_viscosity")


def _param(value, name, shape, *, nonnegative=False):
    a = V.finite_array(value, name)
    try:
        a = np.broadcast_to(a, shape).astype(float)
    except ValueError:
        raise ValueError(f"{name}: expected shape {shape} (or one that broadcasts to it), "
                         f"got {np.shape(value)}") from None
    if nonnegative and np.any(a < 0):
        raise ValueError(f"{name}: must be >= 0, got {np.asarray(value).tolist()}")
    return a


def _relative(rel, name, nominal):
    """``rel * |nominal|`` per component: a relative (fractional) spread, ``rel`` >= 0."""
    return _param(rel, f"{name}.rel", nominal.shape, nonnegative=True) * np.abs(nominal)


@dataclass(frozen=True)
class Normal:
    """Gaussian dispersion: ``mean + std * z``, ``z`` standard normal per component.

    ``std`` (>= 0) and ``mean`` broadcast to the quantity's shape; ``mean=None`` is the nominal
    value. ``rel`` instead of ``std`` gives a relative one-sigma spread, ``std = rel *
    |nominal|`` per component (``Normal(rel=0.02)``: 2 % of each value). For ``"inertia"``, a
    (3,) ``std`` (or a scalar ``rel``) disperses the diagonal (the moments along the body axes)
    and a (3, 3) one every entry of a symmetric tensor (upper triangle mirrored).
    """

    std: ArrayLike | None = None
    mean: ArrayLike | None = None
    rel: ArrayLike | None = None

    def __post_init__(self):
        if (self.std is None) == (self.rel is None):
            raise ValueError("Normal: give exactly one of std (absolute) and rel (relative to "
                             "the nominal value)")

    def draw(self, rng, n, nominal, name):
        mean = nominal if self.mean is None else _param(self.mean, f"{name}.mean", nominal.shape)
        if self.rel is not None:
            std = _relative(self.rel, name, mean)
        else:
            std = _param(self.std, f"{name}.std", nominal.shape, nonnegative=True)
        return mean + std * rng.standard_normal((n,) + nominal.shape)

    def shape_of(self):
        spread = self.std if self.rel is None else self.rel
        assert spread is not None       # exactly one of std and rel (__post_init__)
        return np.shape(spread)


@dataclass(frozen=True)
class Uniform:
    """Uniform dispersion on ``[low, high]`` per component, or ``nominal +- half_width``.

    Give either ``low`` and ``high`` (``low <= high``), ``half_width`` (>= 0), or ``rel``, a
    relative half width (``Uniform(rel=0.05)``: ``nominal +- 5 %`` per component).
    """

    low: ArrayLike | None = None
    high: ArrayLike | None = None
    half_width: ArrayLike | None = None
    rel: ArrayLike | None = None

    def draw(self, rng, n, nominal, name):
        if self.half_width is not None or self.rel is not None:
            if (self.low is not None or self.high is not None
                    or (self.half_width is not None and self.rel is not None)):
                raise ValueError(f"{name}: give low and high, half_width, or rel, only one")
            hw = (_relative(self.rel, name, nominal) if self.rel is not None else
                  _param(self.half_width, f"{name}.half_width", nominal.shape, nonnegative=True))
            lo, hi = nominal - hw, nominal + hw
        else:
            if self.low is None or self.high is None:
                raise ValueError(f"{name}: a Uniform needs low and high (or half_width)")
            lo = _param(self.low, f"{name}.low", nominal.shape)
            hi = _param(self.high, f"{name}.high", nominal.shape)
            if np.any(lo > hi):
                raise ValueError(f"{name}: low must be <= high, got low={lo.tolist()}, "
                                 f"high={hi.tolist()}")
        return lo + (hi - lo) * rng.random((n,) + nominal.shape)

    def shape_of(self):
        for v in (self.half_width, self.rel, self.low, self.high):
            if v is not None:
                return np.shape(v)
        return ()


@dataclass(frozen=True)
class Table:
    """Samples given as a table of rows (e.g. from a test campaign or another program).

    ``replace=True``: rows drawn uniformly at random with replacement (the empirical
    distribution); ``replace=False``: rows taken in order (N must not exceed the rows; resampling
    is then impossible).
    """

    values: ArrayLike
    replace: bool = True

    def rows(self, name, row_shape):
        a = V.finite_array(self.values, f"{name}.values")
        if a.ndim == len(row_shape):
            a = a[:, None] if a.ndim == 1 and row_shape == () else a
        if a.shape[1:] != tuple(row_shape) or a.shape[0] == 0:
            want = "(" + ", ".join(["rows", *map(str, row_shape)]) + ")"
            raise ValueError(f"{name}.values: expected a non-empty table of shape {want}, got "
                             f"{a.shape}")
        return a

    def shape_of(self):
        return np.shape(self.values)[1:]


def _full_tensor(dist):
    """True when an inertia dispersion is over the whole tensor (3, 3), not the diagonal."""
    shape = dist.shape_of()
    return len(shape) >= 2 and tuple(shape[-2:]) == (3, 3)


def _inertia_draw(dist, rng, n, nominal, name, offset):
    """Draw inertia tensors (n, 3, 3) from ``dist`` about the nominal tensor."""
    full = _full_tensor(dist)
    if isinstance(dist, Table):
        rows = dist.rows(name, (3, 3) if full else (3,))
        x = _table_rows(dist, rows, rng, n, name, offset)
    else:
        x = dist.draw(rng, n, nominal if full else nominal.diagonal().copy(), name)
    if full:
        up = np.triu(x)
        return up + np.transpose(np.triu(x, 1), (0, 2, 1))
    out = np.broadcast_to(nominal - np.diag(nominal.diagonal()), (n, 3, 3)).copy()
    idx = np.arange(3)
    out[:, idx, idx] += x
    return out


def _table_rows(dist, rows, rng, n, name, offset):
    if dist.replace:
        return rows[rng.integers(0, rows.shape[0], size=n)]
    if offset + n > rows.shape[0]:
        raise ValueError(f"{name}.values: {rows.shape[0]} rows taken in order cannot give "
                         f"{offset + n} samples (use replace=True or fewer runs)")
    return rows[offset:offset + n]


def _nominal(sc, omega0, key):
    if key == "omega0":
        return omega0
    if key == "inertia":
        return sc.inertia
    if key == "wheel_speed":
        return np.array([w.speed for w in sc.wheels])
    if key == "gimbal_angle":
        return np.array([c.angle for c in sc.cmgs])
    d = sc.damper
    return {"damper_rate": d.rate, "damper_inertia": np.array(d.inertia),
            "damper_viscosity": np.array(d.viscosity)}[key]


def _draw(dispersions, sc, omega0, rng, n, offset):
    """One draw of ``n`` rows of every dispersed key (alphabetical order)."""
    out = {}
    for key in sorted(dispersions):
        dist = dispersions[key]
        name = f"dispersions[{key!r}]"
        nominal = np.asarray(_nominal(sc, omega0, key), dtype=float)
        if key == "inertia":
            out[key] = _inertia_draw(dist, rng, n, nominal, name, offset)
        elif isinstance(dist, Table):
            out[key] = _table_rows(dist, dist.rows(name, nominal.shape), rng, n, name, offset)
        else:
            out[key] = dist.draw(rng, n, nominal, name)
    return out


def _validity(sc, draws, n):
    I = draws.get("inertia", np.broadcast_to(sc.inertia, (n, 3, 3)))
    J = draws.get("damper_inertia", np.full(n, sc.damper.inertia if sc.damper else 0.0))
    D = draws.get("damper_viscosity", np.full(n, sc.damper.viscosity if sc.damper else 0.0))
    return S.check_runs(sc, np.asarray(I), np.asarray(J), np.asarray(D))[:2]


@dataclass
class MonteCarloResult:
    """A Monte Carlo campaign (see :func:`monte_carlo`).

    Attributes
    ----------
    inputs : dict of str -> ndarray
        The drawn values of each dispersed quantity for the runs that were run, ``(n,)`` + the
        shape it was dispersed in (an inertia dispersed by its diagonal comes back (n, 3)).
    sample_index : ndarray
        (n,) index of each run in the original draw (runs rejected as non-physical are missing).
    batch : BatchResult
        The per-run results.
    summary : dict
        For each scalar per-run field: ``mean``, ``std`` (ddof=1), ``min``, ``max``, ``p<q>``
        percentiles, ``count`` of finite values and ``nan`` count.
    worst : list of dict
        The ``n_worst`` runs with the largest (or smallest) ``worst_by``: run, sample index,
        value and inputs.
    n_requested, n_rejected, n_resampled : int
        Runs asked for, dropped as non-physical (``on_invalid="reject"``), and redrawn
        (``"resample"``, counting every redraw).
    invalid_reasons : dict of str -> int
        Why draws were non-physical, with counts.
    seed : int or None
    info : dict
        ``percentiles``, ``worst_by``, the reference ``axis`` used (unit, body axes),
        ``stable_nutation`` and ``confidence``.
    stable : ndarray of bool or None
        (n,) per run: largest nutation angle <= ``stable_nutation``.
    fraction_stable : float or None
        The fraction of stable runs.
    fraction_stable_interval : tuple of float or None
        Its Wilson score interval at ``info["confidence"]`` (:func:`wilson_interval`).
    """

    inputs: dict
    sample_index: np.ndarray
    batch: BatchResult
    summary: dict
    worst: list
    n_requested: int
    n_rejected: int
    n_resampled: int
    invalid_reasons: dict
    seed: object
    info: dict = field(default_factory=dict)
    stable: np.ndarray | None = None
    fraction_stable: float | None = None
    fraction_stable_interval: tuple[float, float] | None = None

    def __len__(self):
        return int(self.sample_index.shape[0])

    def __repr__(self):
        lines = [f"MonteCarloResult: {len(self)} runs of {self.n_requested} requested "
                 f"(seed {self.seed}), {self.n_rejected} rejected, {self.n_resampled} resampled"]
        if self.fraction_stable is not None:
            # set together (monte_carlo)
            assert self.fraction_stable_interval is not None and self.stable is not None
            lo, hi = self.fraction_stable_interval
            lines.append(f"  stable (max nutation <= "
                         f"{math.degrees(self.info['stable_nutation']):.3g} deg): "
                         f"{int(self.stable.sum())} of {len(self)} = {self.fraction_stable:.3g} "
                         f"({100 * self.info['confidence']:.3g} % interval {lo:.3g}-{hi:.3g})")
        for k, s in self.summary.items():
            pcts = ", ".join(f"{p}={s[p]:.4g}" for p in s if p.startswith("p"))
            lines.append(f"  {k}: mean {s['mean']:.4g}, std {s['std']:.4g}, min {s['min']:.4g}, "
                         f"max {s['max']:.4g}, {pcts}")
        return "\n".join(lines)

    def to_npz(self, path):
        """Write the batch result plus the drawn inputs (``input_<key>``) and ``sample_index``."""
        import json

        from ..trajectory import atomic_write
        arrays = dict(self.batch.data)
        for k, v in self.inputs.items():
            arrays[f"input_{k}"] = v
        arrays["sample_index"] = self.sample_index
        meta = {"summary": self.summary, "worst": self.worst, "n_requested": self.n_requested,
                "n_rejected": self.n_rejected, "n_resampled": self.n_resampled,
                "invalid_reasons": self.invalid_reasons, "seed": self.seed,
                "batch_info": self.batch.info, "info": self.info,
                "fraction_stable": self.fraction_stable,
                "fraction_stable_interval": self.fraction_stable_interval}
        if self.stable is not None:
            arrays["stable"] = self.stable
        arrays["info_json"] = np.array(json.dumps(meta, default=_json.default))
        atomic_write(path, lambda p: np.savez_compressed(p, **arrays))


def summarize(data, percentiles=(5, 50, 95)):
    """Statistics of every 1-D per-run field of ``data`` (NaNs counted and left out)."""
    out = {}
    for k, v in data.items():
        if v.ndim != 1 or k == "status":
            continue
        x = v.astype(float)
        finite = x[np.isfinite(x)]
        s: dict[str, float] = {"count": int(finite.size), "nan": int(x.size - finite.size)}
        if finite.size:
            s.update(mean=float(finite.mean()),
                     std=float(finite.std(ddof=1)) if finite.size > 1 else 0.0,
                     min=float(finite.min()), max=float(finite.max()))
            for p, val in zip(percentiles, np.percentile(finite, percentiles), strict=True):
                s[f"p{p:g}"] = float(val)
        else:
            s.update(mean=math.nan, std=math.nan, min=math.nan, max=math.nan)
            for p in percentiles:
                s[f"p{p:g}"] = math.nan
        out[k] = s
    return out


def _worst_cases(data, worst_by, worst, n_worst, index, inputs):
    """The ``n_worst`` runs with the largest (``worst="max"``) or smallest ``worst_by``."""
    worst_list = []
    if n_worst and worst_by is not None:
        if worst_by not in data or data[worst_by].ndim != 1:
            scalars = sorted(k for k, v in data.items() if v.ndim == 1)
            raise ValueError(f"worst_by: {worst_by!r} is not a per-run scalar field of this "
                             f"campaign; fields: {scalars}")
        v = data[worst_by].astype(float)
        key = np.where(np.isfinite(v), v, -np.inf if worst == "max" else np.inf)
        order = np.argsort(-key if worst == "max" else key, kind="stable")[:n_worst]
        for r in order:
            worst_list.append({"run": int(r), "sample_index": int(index[r]),
                               worst_by: float(v[r]),
                               "inputs": {k: np.asarray(a[r]).tolist() for k, a in inputs.items()}})
    return worst_list


def _physical_draws(dispersions, sc, omega0, n, seed, on_invalid, max_redraws):
    """The draws of a campaign with the non-physical ones handled as ``on_invalid`` says:
    ``(draws, index, counts, n_resampled)`` (index: the runs kept, in the original order)."""
    rng = np.random.default_rng(seed)
    draws = _draw(dispersions, sc, omega0, rng, n, 0)
    ok, reasons = _validity(sc, draws, n)
    counts: dict[str, int] = {}
    for r in reasons[~ok]:
        counts[r] = counts.get(r, 0) + 1
    n_resampled = 0
    index = np.arange(n)
    if not np.all(ok):
        if on_invalid == "error":
            i = int(np.argmax(~ok))
            raise ValueError(f"dispersions: {int((~ok).sum())} of {n} draws are not physical "
                             f"(first: run {i}, {reasons[i]}); use on_invalid='reject' or "
                             "'resample', or narrow the dispersions")
        if on_invalid == "reject":
            index = np.flatnonzero(ok)
            if index.size == 0:
                raise ValueError(f"dispersions: all {n} draws are not physical "
                                 f"({', '.join(counts)})")
            draws = {k: v[index] for k, v in draws.items()}
        else:
            if any(isinstance(d, Table) and not d.replace for d in dispersions.values()):
                raise ValueError("on_invalid: 'resample' needs every Table to draw with "
                                 "replace=True (rows taken in order cannot be redrawn)")
            for _ in range(int(max_redraws)):
                bad = np.flatnonzero(~ok)
                if bad.size == 0:
                    break
                n_resampled += int(bad.size)
                new = _draw(dispersions, sc, omega0, rng, bad.size, 0)
                for k in draws:
                    draws[k][bad] = new[k]
                sub_ok, sub_reasons = _validity(sc, new, bad.size)
                for r in sub_reasons[~sub_ok]:
                    counts[r] = counts.get(r, 0) + 1
                ok[bad] = sub_ok
            if not np.all(ok):
                raise ValueError(f"dispersions: {int((~ok).sum())} draws still not physical after "
                                 f"{max_redraws} redraws ({', '.join(counts)}); narrow the "
                                 "dispersions")
    return draws, index, counts, n_resampled


def monte_carlo(spacecraft: Spacecraft, omega0: ArrayLike, t_final: float, *, n: int,
                dispersions: dict, seed: int | None = None, on_invalid: str = "resample",
                max_redraws: int = 100, q0: ArrayLike | None = None, method: str = "rk4",
                dt: float | None = None, rtol: float = 1e-10, atol: float = 1e-12,
                reduce: str | Sequence[str] = DEFAULT_REDUCE, axis: ArrayLike | int | None = None,
                settle_tol: float = math.radians(1.0), percentiles: Sequence[float] = (5, 50, 95),
                worst_by: str | None = None, worst: str = "max", n_worst: int = 5,
                stable_nutation: float | None = math.radians(10.0), confidence: float = 0.95,
                chunk_size: int | None = None, client=None, scheduler: str | None = None,
                store=None, progress: bool | None = None, on_chunk=None,
                threads: int | None = None) -> MonteCarloResult:
    """Run ``n`` dispersed copies of ``spacecraft`` and summarise them.

    Parameters
    ----------
    spacecraft : Spacecraft or array_like
        The nominal model.
    omega0 : (3,) array_like
        Nominal initial body rate, rad/s (dispersed with the key ``"omega0"``).
    t_final : float
        End time of every run, s.
    n : int
        Number of runs requested.
    dispersions : dict
        Key -> :class:`Normal`, :class:`Uniform` or :class:`Table`. Keys: ``"omega0"`` (3,)
        rad/s; ``"inertia"`` (3,) diagonal or (3, 3) tensor, kg m^2; ``"wheel_speed"`` (nw,)
        rad/s; ``"gimbal_angle"`` (nc,) rad; ``"damper_rate"`` (3,) rad/s;
        ``"damper_inertia"`` kg m^2 and ``"damper_viscosity"`` N m s (scalars).
    seed : int, optional
        Seed of ``numpy.random.default_rng``; the same seed gives the same campaign.
    on_invalid : {"reject", "resample", "error"}
        Non-physical draws: drop them (fewer runs), redraw them (all keys of those rows, until
        valid, at most ``max_redraws`` rounds), or raise ``ValueError``.
    percentiles : sequence of float
        Percentiles (0-100) reported in ``summary``.
    worst_by, worst, n_worst : str, {"max", "min"}, int
        The field that ranks the worst cases (default ``"max_nutation"`` when it is computed,
        else none), which end is worst, and how many are kept.
    axis : {1, 2, 3} or (3,) array_like, optional
        Reference body axis of the nutation, flip and sense reductions. Default: the direction
        of the nominal vehicle's angular momentum ``H_B`` at t = 0
        (:func:`nominal_momentum_direction`), so that the nutation of a spinner or a dual
        spinner is measured from its own spin; the major axis when ``H = 0``.
    stable_nutation : float or None
        A run counts as stable when its largest nutation angle stays at or below this (rad,
        default 10 deg); ``stable``, ``fraction_stable`` and its ``confidence`` (default 95 %)
        Wilson interval are reported. ``None``: no classification.
    q0, method, dt, rtol, atol, reduce, settle_tol : optional
        As :func:`polhode.batch.simulate` (integrator, step, reductions).
    chunk_size, client, scheduler, store, progress, on_chunk, threads : optional
        As :func:`polhode.batch.simulate` (chunks, Dask, resumable store, progress).

    Returns
    -------
    MonteCarloResult

    Examples
    --------
    The lecture's body diag(10, 30, 20) kg m^2 is flat (10 + 20 = 30, the edge of the triangle
    inequality), so about half of the draws of its moments are not physical and are redrawn:

    >>> from polhode import Spacecraft
    >>> from polhode.batch import Normal, monte_carlo
    >>> mc = monte_carlo(Spacecraft([10.0, 30.0, 20.0]), [0.0, 1.0, 0.05], 20.0, n=16, seed=1,
    ...                  dispersions={"inertia": Normal(std=[0.5, 0.5, 0.5])}, dt=0.02)
    >>> len(mc), mc.n_rejected, mc.n_resampled > 0
    (16, 0, True)
    >>> bool(mc.summary["max_nutation"]["max"] < 0.2)     # a stable major-axis spin
    True
    """
    sc = spacecraft if isinstance(spacecraft, Spacecraft) else Spacecraft(spacecraft)
    omega0 = V.vector3(omega0, "omega0")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n: expected a positive number of runs, got {n!r}")
    n = int(n)
    V.choice(on_invalid, "on_invalid", ON_INVALID)
    V.choice(worst, "worst", ("max", "min"))
    if not isinstance(dispersions, dict) or not dispersions:
        raise ValueError("dispersions: expected a non-empty dict of key -> Normal/Uniform/Table")
    for k, d in dispersions.items():
        if k not in KEYS:
            raise ValueError(f"dispersions: unknown key {k!r}; expected some of {list(KEYS)}")
        if not isinstance(d, (Normal, Uniform, Table)):
            raise ValueError(f"dispersions[{k!r}]: expected a Normal, Uniform or Table, got {d!r}")
        if (k == "wheel_speed" and not sc.wheels) or (k == "gimbal_angle" and not sc.cmgs):
            raise ValueError(f"dispersions[{k!r}]: this spacecraft has no such device")
        if k.startswith("damper") and sc.damper is None:
            raise ValueError(f"dispersions[{k!r}]: this spacecraft has no fuel-ball damper")
    pct = tuple(float(p) for p in np.atleast_1d(V.finite_array(percentiles, "percentiles")))
    if any(not 0.0 <= p <= 100.0 for p in pct):
        raise ValueError(f"percentiles: must be in [0, 100], got {list(pct)}")
    confidence = V.scalar(confidence, "confidence")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence: must be in (0, 1), got {confidence!r}")
    if isinstance(n_worst, bool) or not isinstance(n_worst, (int, np.integer)) or n_worst < 0:
        raise ValueError(f"n_worst: expected a non-negative integer, got {n_worst!r}")

    draws, index, counts, n_resampled = _physical_draws(dispersions, sc, omega0, n, seed,
                                                        on_invalid, max_redraws)
    n_run = index.size
    w0 = draws.pop("omega0", np.broadcast_to(omega0, (n_run, 3)).copy())
    vary = dict(draws)
    if axis is None:
        axis = nominal_momentum_direction(sc, omega0, q0)
    spec = S.build(sc, w0, t_final, q0=q0, method=method, dt=dt, rtol=rtol, atol=atol,
                   vary=vary or None, reduce=reduce, axis=axis, settle_tol=settle_tol)
    res = campaign.run(spec, chunk_size=chunk_size, client=client, scheduler=scheduler,
                       store=store, progress=progress, on_chunk=on_chunk, threads=threads,
                       desc="monte carlo")
    inputs = dict(draws)
    if "inertia" in inputs and not _full_tensor(dispersions["inertia"]):
        inputs["inertia"] = inputs["inertia"][:, [0, 1, 2], [0, 1, 2]].copy()   # as given: (3,)
    if "omega0" in dispersions:
        inputs["omega0"] = w0
    summary = summarize(res.data, pct)
    stable = fraction = interval = None
    if stable_nutation is not None and "max_nutation" in res.data:
        limit = V.scalar(stable_nutation, "stable_nutation", positive=True)
        stable = np.asarray(res.data["max_nutation"] <= limit)
        fraction = float(stable.mean())
        interval = wilson_interval(int(stable.sum()), stable.size, confidence)
    if worst_by is None and "max_nutation" in res.data:
        worst_by = "max_nutation"
    worst_list = _worst_cases(res.data, worst_by, worst, n_worst, index, inputs)
    n_rejected = n - n_run
    info = {"percentiles": list(pct), "worst_by": worst_by,
            "axis": S.reference_axis(axis, sc.inertia).tolist(),
            "stable_nutation": stable_nutation, "confidence": confidence}
    return MonteCarloResult(inputs, index, res, summary, worst_list, n, n_rejected, n_resampled,
                            counts, seed, info, stable, fraction, interval)


def nominal_momentum_direction(spacecraft, omega0, q0=None):
    """The default reference axis of a campaign: the direction of the nominal spacecraft's total
    angular momentum ``H_B`` at t = 0 (body axes; the spin axis of a spinner, the wheel axis of a
    momentum-bias vehicle at rest), or ``None`` (the major axis) when ``H = 0``."""
    from ..trajectory import Trajectory
    y0 = spacecraft.initial_state(np.array([1.0, 0.0, 0.0, 0.0]) if q0 is None else q0, omega0)
    H = Trajectory.from_states(spacecraft, [0.0], y0[None, :], {}).angular_momentum("body")[0]
    norm = float(np.linalg.norm(H))
    return H / norm if norm > 0.0 else None


def wilson_interval(k, n, confidence=0.95):
    """Wilson score interval of a binomial proportion ``k / n`` at ``confidence`` (Wilson 1927,
    *J. Am. Stat. Assoc.* 22(158); Brown, Cai & DasGupta 2001 recommend it over the normal
    approximation, which fails near 0 and 1): ``(low, high)``."""
    from scipy.stats import norm
    if n <= 0:
        return (math.nan, math.nan)
    z = float(norm.ppf(0.5 + 0.5 * confidence))
    p = k / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    low = 0.0 if k == 0 else max(0.0, centre - half)      # exactly 0 and 1 at the ends, where
    high = 1.0 if k == n else min(1.0, centre + half)     # round-off would leave 1 - 1e-16
    return (low, high)
