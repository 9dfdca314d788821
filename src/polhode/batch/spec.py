"""Checking batch inputs and packing them into a :class:`BatchSpec`: plain arrays, picklable.

A batch is N runs of one spacecraft *structure* (the same devices, :mod:`polhode.core.layout`) that
may differ in their initial state (rates, attitude, wheel speeds, gimbal angles, fuel rate) and
in some parameters (inertia, fuel-ball inertia and viscosity, any field of a device of the model
interface: ``"devices[0].damping"``). Varied parameters give each run its own row of ``fpar``;
otherwise all runs share one row.
"""
from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass, field, fields, replace

import numpy as np

from .. import _validate as V
from .. import planning
from .._version import __version__
from ..core import symmetric3
from ..integrators import batch as K
from ..integrators import rk4_rigid
from ..models import equations as E
from ..models import rigid_body
from ..simulation import fixed_step_schedule, sample_times  # noqa: F401  (re-exported)
from ..spacecraft import Spacecraft
from .result import DEFAULT_REDUCE, REDUCTIONS

METHODS = ("rk4", "dop853")
#: Keys of ``vary=`` and the per-run shape of each (``nw``, ``nc`` from the spacecraft).
VARY_KEYS = ("inertia", "wheel_speed", "gimbal_angle", "damper_rate", "damper_inertia",
             "damper_viscosity")
#: A ``vary=`` key of a device's field: ``devices[i].<field>``, the field of the i-th device of
#: ``Spacecraft.devices`` (a dataclass field; each run's device is made with
#: ``dataclasses.replace``, so the device's own checks judge every value).
DEVICE_KEY = re.compile(r"^devices\[(\d+)\]\.([A-Za-z_]\w*)$")


@dataclass(frozen=True)
class BatchSpec:
    """Everything needed to integrate runs ``[start, stop)`` of a batch (see :func:`build`).

    ``y0`` (N, ny) initial states; ``fpar`` (N, nf) per-run parameters or (1, nf) shared;
    ``spacecraft`` the nominal model (its ``pack()`` gives ``ipar``, ``tab``, ``fns`` and the
    structure code); schedule and reduction settings as plain numbers.
    """

    spacecraft: Spacecraft
    y0: np.ndarray
    fpar: np.ndarray
    method: str
    t_final: float
    dt: float
    n_steps: int
    last_dt: float
    stride: int
    t_out: np.ndarray
    keep_samples: bool
    rtol: float
    atol: float
    max_steps: int
    axis: np.ndarray
    settle_tol: float
    reduce: tuple
    flags: int
    offset: int = 0
    meta: dict = field(default_factory=dict)
    #: the flags of :func:`polhode.integrators.rk4_rigid.plan_rows` for all runs when RK4
    #: integrates them with the rigid-body kernel, else -1 (set by :func:`build`: one choice for
    #: the whole batch, so that results do not depend on how it is split)
    rigid: int = -1

    @property
    def n_runs(self):
        return self.y0.shape[0]

    def part(self, start, stop):
        """The runs ``[start, stop)`` as a spec of their own (for a worker)."""
        fpar = self.fpar if self.fpar.shape[0] == 1 else self.fpar[start:stop]
        return replace(self, y0=self.y0[start:stop], fpar=fpar, offset=self.offset + start)

    def digest(self):
        """SHA-256 of every input that determines the results (hex string)."""
        h = hashlib.sha256()
        model = planning.pack(self.spacecraft)
        fn_names = [getattr(f, "__qualname__", getattr(f, "__name__", repr(type(f))))
                    for f in model.fns[0]]
        fn_names += [type(d).__qualname__ for d in self.spacecraft.devices]
        h.update(repr(("polhode-batch", 1, __version__, self.method, self.t_final, self.dt,
                       self.n_steps, self.last_dt, self.stride, self.keep_samples, self.rtol,
                       self.atol, self.max_steps, self.settle_tol, self.reduce, self.flags,
                       self.rigid,
                       int(model.structure), fn_names)).encode())
        for a in (self.y0, self.fpar, model.ipar, model.tab, self.t_out, self.axis):
            a = np.ascontiguousarray(a)
            h.update(repr((a.dtype.str, a.shape)).encode())
            h.update(a.tobytes())
        return h.hexdigest()


# ------------------------------------------------------------------------------ helpers
def _batch_array(value, name, tail):
    """``(array, N)`` for a per-run array of shape (N, *tail), or ``(array, None)`` for one
    value of shape ``tail`` shared by every run. Finite numbers; empty batches refused."""
    a = V.finite_array(value, name)
    tail = tuple(tail)
    if a.shape == tail:
        return a, None
    if a.ndim == len(tail) + 1 and a.shape[1:] == tail:
        if a.shape[0] == 0:
            raise ValueError(f"{name}: empty batch, shape {a.shape}")
        return a, a.shape[0]
    per_run = "(" + ", ".join(["N", *map(str, tail)]) + ")" if tail else "(N,)"
    one = str(tail) if tail else "a scalar"
    raise ValueError(f"{name}: expected shape {per_run} or {one}, got {a.shape}")


def _common_n(sizes):
    """The common N of the batch arrays ``{name: (N or None, shape)}``; mismatches named."""
    given = {k: v for k, v in sizes.items() if v[0] is not None}
    if not given:
        return 1
    ns = {v[0] for v in given.values()}
    if len(ns) > 1:
        desc = ", ".join(f"{k} has {v[0]} runs (shape {v[1]})" for k, v in given.items())
        raise ValueError(f"batch arrays disagree on the number of runs: {desc}")
    return ns.pop()


def reference_axis(axis, inertia):
    """The unit body axis of the nutation, flip and sense reductions.

    ``None``: the major principal axis of ``inertia`` (sign chosen so that its largest
    component is positive); 1, 2, 3: body axis B1, B2, B3; else a 3-vector in B components.
    """
    if axis is None:
        _, vecs = np.linalg.eigh(inertia)
        e = vecs[:, 2].copy()
        if e[np.argmax(np.abs(e))] < 0:
            e = -e
        return e
    if isinstance(axis, (int, np.integer)) and not isinstance(axis, bool):
        if axis not in (1, 2, 3):
            raise ValueError(f"axis: a body axis number must be 1, 2 or 3, got {axis}")
        e = np.zeros(3)
        e[axis - 1] = 1.0
        return e
    e, _ = V.unit_vector(axis, "axis")
    return e


def check_runs(spacecraft, inertia, damper_inertia, damper_viscosity):
    """Physical validity of each run's parameters (vectorised).

    Returns ``(ok, reasons, moments)``: ``ok`` (N,) bool, a list of (N,) strings, empty where
    ok, and the principal moments (N, 3) in ascending order (kg m^2). The
    rules are those of :class:`polhode.Spacecraft`: a symmetric, positive-definite inertia
    satisfying the triangle inequality (slide 6; :func:`polhode._validate.inertia_tensor`), a
    fuel inertia J > 0 below the smallest principal moment, a viscosity > 0, each wheel's I_R
    below the vehicle's moment about its axis, and a positive-definite effective inertia.
    """
    n = inertia.shape[0]
    reasons = np.full(n, "", dtype=object)
    ok = np.ones(n, dtype=bool)

    def flag(mask, text):               # the first rule a run breaks
        new = mask & ok
        reasons[new] = text
        ok[new] = False

    scale = np.max(np.abs(inertia), axis=(1, 2))
    scale = np.where(scale > 0, scale, 1.0)
    asym = np.max(np.abs(inertia - np.transpose(inertia, (0, 2, 1))), axis=(1, 2))
    flag(asym > V.INERTIA_RTOL * scale, "inertia not symmetric")
    sym = 0.5 * (inertia + np.transpose(inertia, (0, 2, 1)))
    moments = symmetric3.eigvalsh(sym)
    flag(~(moments[:, 0] > 0), "inertia not positive definite")
    flag(moments[:, 0] + moments[:, 1] < moments[:, 2] * (1.0 - V.INERTIA_RTOL),
         "principal moments violate the triangle inequality")
    if spacecraft.damper is not None:
        flag(~(damper_inertia > 0), "fuel_ball.inertia not > 0")
        flag(~(damper_viscosity > 0), "fuel_ball.viscosity not > 0")
        flag(~(damper_inertia < moments[:, 0]), "fuel_ball.inertia not below the smallest moment")
    for i, w in enumerate(spacecraft.wheels):
        eie = np.einsum("i,nij,j->n", w.axis, sym, w.axis)
        flag(~(w.inertia < eie), f"wheels[{i}].inertia not below the moment about its axis")
    A = spacecraft.effective_inertia(
        sym, damper_inertia if spacecraft.damper is not None else None)
    # A is the inertia itself without a fuel ball or torque-law wheels: the same eigenvalues
    smallest = moments[:, 0] if np.array_equal(A, sym) else symmetric3.eigvalsh(A)[:, 0]
    flag(~(smallest > 0), "effective inertia not positive definite")
    return ok, reasons, moments


#: the rules of :func:`polhode.simulate`, so the same ``dt`` gives the same steps and times
schedule = fixed_step_schedule


def rk4_sample_times(dt, n_steps, last_dt, stride):
    """Times of the rows :func:`polhode.integrators.batch.rk4_run` samples (0, every ``stride``
    steps, and t_final)."""
    steps = list(range(stride, n_steps, stride))
    if not steps or steps[-1] != n_steps:
        steps.append(n_steps)
    t = [0.0] + [(k * dt if k < n_steps else (n_steps - 1) * dt + last_dt) for k in steps]
    return np.array(t)


# ------------------------------------------------------------------------------ build
def build(spacecraft, omega0, t_final, *, q0=None, method="rk4", dt=None, rtol=1e-10, atol=1e-12,
          max_steps=10**8, vary=None, reduce=DEFAULT_REDUCE, axis=None, settle_tol=math.radians(1),
          sample_dt=None, reduce_dt=None, until_settled=False):
    """Validate the inputs of :func:`polhode.batch.simulate` and pack them into a BatchSpec."""
    if not isinstance(spacecraft, Spacecraft):
        spacecraft = Spacecraft(spacecraft)
    sc = spacecraft
    V.choice(method, "method", METHODS)
    t_final = V.scalar(t_final, "t_final", positive=True)
    vary = {} if vary is None else dict(vary)
    for k in vary:
        if k not in VARY_KEYS and not DEVICE_KEY.match(k):
            raise ValueError(f"vary: unknown key {k!r}; expected some of {list(VARY_KEYS)} or "
                             "'devices[i].<field>' (a field of the i-th device)")
    reduce = _checked_reduce(reduce, sc)
    arrays, n = _run_arrays(sc, omega0, q0, vary)
    runs = _per_run_values(sc, arrays, n)
    fpar, imin = _parameter_rows(sc, vary, runs, n)
    y0 = _initial_states(sc, runs, n)

    # schedule and options
    if sample_dt is not None:
        sample_dt = V.scalar(sample_dt, "sample_dt", positive=True)
        if sample_dt > t_final:
            raise ValueError(f"sample_dt: {sample_dt:g} s is longer than t_final = {t_final:g} s")
    if reduce_dt is not None:
        if method != "dop853":
            raise ValueError("reduce_dt: only for method='dop853' (rk4 reduces after every step)")
        reduce_dt = V.scalar(reduce_dt, "reduce_dt", positive=True)
        if reduce_dt > t_final:
            raise ValueError(f"reduce_dt: {reduce_dt:g} s is longer than t_final = {t_final:g} s")
        if sample_dt is not None and reduce_dt != sample_dt:
            raise ValueError("reduce_dt: with sample_dt, dop853 reduces at the sample times; "
                             "give one of them")
    rtol, atol, max_steps = V.integrator_tolerances(rtol, atol, max_steps)
    settle_tol = V.scalar(settle_tol, "settle_tol", positive=True)
    if settle_tol >= math.pi / 2:
        raise ValueError(f"settle_tol: must be below pi/2 rad (an angle to the axis line), got "
                         f"{settle_tol!r}")
    e = reference_axis(axis, sc.inertia)
    dt, n_steps, last_dt, stride, t_out, keep = _steps(method, sc, t_final, dt, sample_dt,
                                                       reduce_dt, runs, imin)
    flags = _flags(reduce, until_settled, sample_dt)
    meta = {"layout": {"wheels": len(sc.wheels), "cmgs": len(sc.cmgs),
                       "fuel": int(sc.damper is not None),
                       "accumulators": int(sc.accumulates), "state_size": sc.state_size()},
            "varied": sorted(vary)}
    return BatchSpec(sc, np.ascontiguousarray(y0), np.ascontiguousarray(fpar), method, t_final,
                     float(dt), int(n_steps), float(last_dt), int(stride),
                     np.ascontiguousarray(t_out, dtype=float), bool(keep), rtol, atol,
                     int(max_steps), e, settle_tol, reduce, flags, 0, meta,
                     _rigid_flags(sc, method, fpar, y0))


def _rigid_flags(sc, method, fpar, y0):
    """The rigid-body kernel's flags for these runs (:func:`polhode.integrators.rk4_rigid.
    plan_rows`), or -1 when RK4 must take the general kernels (or the method is DOP853)."""
    if method != "rk4":
        return -1
    model = planning.pack(sc)
    model = model._replace(structure=E.with_diagonal_bits(model.structure, fpar))
    found = rk4_rigid.plan_rows(model, fpar, y0, want_par=False)
    return -1 if found is None else int(found[1])


def _checked_reduce(reduce, sc):
    """The reductions asked for, checked, in order, without repeats."""
    if isinstance(reduce, str):
        reduce = (reduce,)
    reduce = tuple(reduce)
    for r in reduce:
        if r not in REDUCTIONS:
            raise ValueError(f"reduce: unknown reduction {r!r}; expected some of "
                             f"{list(REDUCTIONS)}")
    reduce = tuple(dict.fromkeys(reduce))
    if "orbit_angle" in reduce and sc.orbit is None:
        raise ValueError("reduce: 'orbit_angle' needs a spacecraft with a GravityGradient torque")
    return reduce


def _run_arrays(sc, omega0, q0, vary):
    """The per-run inputs, checked: ``({key: (array, N or None)}, N)``, each (N, ...) or a
    single value broadcast to all runs."""
    nw, nc = len(sc.wheels), len(sc.cmgs)
    arrays = {}
    arrays["omega0"] = _batch_array(omega0, "omega0", (3,))
    if q0 is not None:
        arrays["q0"] = _batch_array(q0, "q0", (4,))
    tails = {"wheel_speed": (nw,), "gimbal_angle": (nc,), "damper_rate": (3,),
             "damper_inertia": (), "damper_viscosity": ()}
    for k, v in vary.items():
        name = f"vary[{k!r}]"
        if (k == "wheel_speed" and nw == 0) or (k == "gimbal_angle" and nc == 0):
            device = "wheels" if k == "wheel_speed" else "CMGs"
            raise ValueError(f"{name}: this spacecraft has no {device}")
        if k.startswith("damper") and sc.damper is None:
            raise ValueError(f"{name}: this spacecraft has no fuel-ball damper")
        if DEVICE_KEY.match(k):
            arrays[k] = _batch_array(v, name, np.shape(_device_field(sc, k, name)))
        elif k == "inertia":
            a = V.finite_array(v, name)
            if a.ndim == 2 and a.shape[1] == 3 and a.shape[0] > 0:
                arrays[k] = (a, a.shape[0])
            elif a.ndim == 3 and a.shape[1:] == (3, 3) and a.shape[0] > 0:
                arrays[k] = (a, a.shape[0])
            elif a.ndim in (2, 3) and a.shape[0] == 0:
                raise ValueError(f"{name}: empty batch, shape {a.shape}")
            else:
                raise ValueError(f"{name}: expected (N, 3) principal moments or (N, 3, 3) "
                                 f"tensors, got shape {a.shape}")
        elif k in ("wheel_speed", "gimbal_angle") and (nw if k == "wheel_speed" else nc) == 1:
            a = V.finite_array(v, name)
            if a.ndim == 1:
                a = a[:, None]
            arrays[k] = _batch_array(a, name, tails[k])
        else:
            arrays[k] = _batch_array(v, name, tails[k])
    n = _common_n({(k if k in ("omega0", "q0") else f"vary[{k!r}]"): (v[1], v[0].shape)
                   for k, v in arrays.items()})
    return arrays, n


def _device_field(sc, key, name):
    """The nominal value of the device field of ``vary`` key ``key`` (``devices[i].<field>``),
    checked: a device of this spacecraft, and a field of its dataclass."""
    m = DEVICE_KEY.match(key)
    assert m is not None                            # called for the device keys only
    i, attr = int(m.group(1)), m.group(2)
    if i >= len(sc.devices):
        raise ValueError(f"{name}: this spacecraft has {len(sc.devices)} device(s) "
                         f"(devices[0] to devices[{len(sc.devices) - 1}])" if sc.devices
                         else f"{name}: this spacecraft has no devices")
    dev = sc.devices[i]
    names = [f.name for f in fields(dev) if f.init]
    if attr not in names:
        raise ValueError(f"{name}: {type(dev).__name__} has no field {attr!r}; its fields: "
                         f"{names}")
    value = getattr(dev, attr)
    return 0.0 if value is None else value


def _as_field(a):
    """A run's value of a device field as the dataclass holds it: a float, or (nested) tuples
    of floats."""
    return float(a) if a.ndim == 0 else tuple(_as_field(r) for r in a)


def _device_runs(sc, arrays, n):
    """Each run's devices, a tuple per run, or None when no device field is varied: the
    nominal device with that run's values, made by ``dataclasses.replace`` (so the device's
    own ``__post_init__`` checks them; an error names the run and the key)."""
    varied: dict = {}
    for key, (a, size) in arrays.items():
        m = DEVICE_KEY.match(key)
        if m:
            varied.setdefault(int(m.group(1)), []).append((key, m.group(2), a, size))
    if not varied:
        return None
    runs = []
    for r in range(n):
        devices = list(sc.devices)
        for i, items in varied.items():
            kw = {attr: _as_field(a if size is None else a[r]) for _, attr, a, size in items}
            try:
                devices[i] = replace(sc.devices[i], **kw)
            except (ValueError, TypeError) as exc:
                keys = ", ".join(repr(k) for k, *_ in items)
                raise ValueError(f"vary[{keys}]: run {r}: {exc}") from None
        runs.append(tuple(devices))
    return runs


def _device_rows(sc, model, runs, fpar, n):
    """Check each run as a :class:`Spacecraft` of its own (its inertia, fuel ball and devices:
    the rules across models, such as the devices' effective inertia, are the spacecraft's) and
    write its devices' parameters into its row of ``fpar`` (``models.equations.pack_devices``,
    as :func:`polhode.planning.pack` does for one run). A varied field that would change how
    the devices are composed (which are coupled, ``ipar``) is refused."""
    nw, nc = len(sc.wheels), len(sc.cmgs)
    s = sc.layout.device_states.start
    fuel = sc.damper is not None
    for r in range(n):
        devices = sc.devices if runs["devices"] is None else runs["devices"][r]
        damper = replace(sc.damper, inertia=float(runs["J"][r]),
                         viscosity=float(runs["D"][r])) if fuel else None
        try:
            replace(sc, inertia=runs["inertia"][r], damper=damper, devices=devices)
        except ValueError as exc:
            raise ValueError(f"vary: run {r} is not physical: {exc}") from None
        if runs["devices"] is None:
            continue
        ipar = model.ipar.copy()
        E.pack_devices(devices, [d.compiled() for d in devices], fpar[r], ipar, nw, nc, s)
        if not np.array_equal(ipar, model.ipar):
            raise ValueError(f"vary: run {r} changes how the devices are composed (which of "
                             "them are coupled through the centre of mass, a spacecraft_mass "
                             "given or None); vary such a field in separate batches")


def _per_run_values(sc, arrays, n):
    """Every per-run value as an (N, ...) array (the spacecraft's own where not varied):
    ``omega, q, wheel_speed, gimbal_angle, damper_rate, J, D, inertia``, and ``devices``, each
    run's devices where a device field is varied (:func:`_device_runs`; else None)."""
    def per_run(key, default):
        if key not in arrays:
            a = np.asarray(default, dtype=float)
        else:
            a, size = arrays[key]
            if size is not None:
                return a.copy()
        return np.broadcast_to(a, (n,) + a.shape).copy()

    fuel = sc.damper is not None
    q = per_run("q0", np.array([1.0, 0.0, 0.0, 0.0]))
    # row by row, as _validate.quaternion does, so a run starts from the same bits as a single run
    qn = np.array([float(np.linalg.norm(r)) for r in q]) if "q0" in arrays else np.ones(n)
    bad = np.abs(qn - 1.0) > V.QUAT_NORM_TOL
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ValueError(f"q0: a quaternion must have unit norm (scalar first); run {i} has norm "
                         f"{qn[i]:g} ({int(bad.sum())} of {n} runs)")
    if "q0" in arrays:
        q = q / qn[:, None]
    if "inertia" in arrays:
        a = arrays["inertia"][0]
        if a.ndim == 2:             # principal moments: the diagonal tensors, in one go
            inertia = np.zeros((n, 3, 3))
            inertia[:, (0, 1, 2), (0, 1, 2)] = a
        else:
            inertia = a.copy()
    else:
        inertia = np.broadcast_to(sc.inertia, (n, 3, 3))
    return {"omega": per_run("omega0", np.zeros(3)), "q": q,
            "wheel_speed": per_run("wheel_speed", np.array([w.speed for w in sc.wheels])),
            "gimbal_angle": per_run("gimbal_angle", np.array([c.angle for c in sc.cmgs])),
            "damper_rate": per_run("damper_rate", sc.damper.rate if fuel else np.zeros(3)),
            "J": per_run("damper_inertia", sc.damper.inertia if fuel else 0.0),
            "D": per_run("damper_viscosity", sc.damper.viscosity if fuel else 0.0),
            "inertia": inertia, "devices": _device_runs(sc, arrays, n)}


def _parameter_rows(sc, vary, runs, n):
    """``(fpar, imin)``: one shared parameter row unless something that lives in ``fpar`` is
    varied (then one row per run, each checked), and the smallest principal moment (kg m^2)."""
    model = planning.pack(sc)
    imin = float(np.linalg.eigvalsh(sc.inertia)[0])
    if not any(k in vary for k in ("inertia", "damper_inertia", "damper_viscosity")):
        if runs["devices"] is None:
            return model.fpar[None, :].copy(), imin
        fpar = np.tile(model.fpar, (n, 1))          # only the devices' blocks differ
        _device_rows(sc, model, runs, fpar, n)
        return fpar, imin
    I, J, D = runs["inertia"], runs["J"], runs["D"]
    ok, reasons, moments = check_runs(sc, I, J, D)
    if not np.all(ok):
        i = int(np.argmax(~ok))
        raise ValueError(f"vary: run {i} is not physical ({reasons[i]}); "
                         f"{int((~ok).sum())} of {n} runs are invalid")
    Isym = 0.5 * (I + np.transpose(I, (0, 2, 1)))   # as _validate.inertia_tensor
    fpar = np.tile(model.fpar, (n, 1))
    fuel = sc.damper is not None
    rigid_body.pack_runs(Isym, sc.effective_inertia(Isym, J if fuel else None), fpar, E.F_RIGID)
    if fuel:
        fpar[:, E.F_FUEL_J] = J
        fpar[:, E.F_FUEL_D] = D
    if sc.devices:
        _device_rows(sc, model, dict(runs, inertia=Isym), fpar, n)
    return fpar, float(np.min(moments[:, 0]))     # check_runs' moments are those of Isym


def _initial_states(sc, runs, n):
    """The (N, ny) initial states, laid out by :attr:`Spacecraft.layout`."""
    lay = sc.layout
    y0 = np.tile(sc.initial_state([1.0, 0.0, 0.0, 0.0], np.zeros(3)), (n, 1))
    y0[:, lay.q] = runs["q"]
    y0[:, lay.omega] = runs["omega"]
    y0[:, lay.wheel_speed] = runs["wheel_speed"]
    y0[:, lay.gimbal_angle] = runs["gimbal_angle"]
    if lay.has_fuel:
        y0[:, lay.fuel_rate] = runs["damper_rate"]
    if runs["devices"] is not None:
        y0[:, lay.device_states] = [np.concatenate([np.asarray(d.initial_state(), dtype=float)
                                                    for d in devices])
                                    for devices in runs["devices"]]
    return y0


def _steps(method, sc, t_final, dt, sample_dt, reduce_dt, runs, imin):
    """``(dt, n_steps, last_dt, stride, t_out, keep)``: RK4's fixed steps (``dt`` given or from
    the fastest rate of the runs) and sample times, or DOP853's output times."""
    if method == "rk4":
        dt_given = dt is not None
        fuel = sc.damper is not None
        rules = planning.step_rules(sc, runs["omega"], wheel_speed=runs["wheel_speed"],
                                    fuel_rate=runs["damper_rate"] if fuel else None,
                                    fuel_inertia=runs["J"] if fuel else None,
                                    fuel_viscosity=runs["D"] if fuel else None, imin=imin,
                                    devices=runs["devices"])
        if dt is None:
            dt = planning.default_step(rules, t_final)
        else:
            dt = V.scalar(dt, "dt", positive=True)
            if dt > t_final:
                raise ValueError(f"dt: {dt:g} s is longer than t_final = {t_final:g} s")
            planning.check_step(rules, dt)
        dt, n_steps, last_dt, stride = schedule(t_final, dt, sample_dt, dt_given)
        t_out = (rk4_sample_times(dt, n_steps, last_dt, stride) if stride
                 else np.zeros(0))
        return dt, n_steps, last_dt, stride, t_out, stride > 0
    if dt is not None:
        raise ValueError("dt: dop853 chooses its own steps (give rtol, atol); dt is for rk4")
    grid = sample_dt or reduce_dt or t_final / 1000.0
    return 0.0, 0, 0.0, 0, sample_times(t_final, grid), sample_dt is not None


def _flags(reduce, until_settled, sample_dt):
    """The kernel's reduction flags (``K.RED_*``, ``K.STOP_SETTLED``)."""
    flags = 0
    if {"max_nutation", "nutation", "settle_time"} & set(reduce):
        flags |= K.RED_NUTATION
    if "flips" in reduce:
        flags |= K.RED_FLIPS
    if "drift" in reduce:
        flags |= K.RED_DRIFT
    if "orbit_angle" in reduce:
        flags |= K.RED_ORBIT
    if until_settled:
        if sample_dt is not None:
            raise ValueError("until_settled: runs that stop early have no samples after the "
                             "stop; leave sample_dt out")
        flags |= K.RED_NUTATION | K.STOP_SETTLED
    return flags
