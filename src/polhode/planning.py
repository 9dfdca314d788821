"""From a :class:`~polhode.Spacecraft` to the arrays and the call of a compiled kernel, and back.

The planner stands between the domain (spacecraft, devices, torques: physics and checks) and the
kernels of :mod:`polhode.core` (float arrays, a structure code). It

* packs a spacecraft into the :class:`CompiledModel` the kernels read (:func:`pack`; the layout
  of ``fpar``/``ipar`` is :mod:`polhode.core.layout`'s, by name);
* chooses the variables RK4 integrates (:func:`principal_form`: principal axes, free wheels by
  their absolute axial rate, accumulators left out where they vanish; cached per spacecraft);
* chooses the fixed step from the models' own time scales and refuses a step that RK4 cannot
  keep stable (:func:`step_rules`, :func:`default_step`, :func:`check_step`: the one step
  chooser of :func:`polhode.simulate`, :func:`polhode.batch.simulate` and the maps);
* chooses the kernel and its arguments for a run (:func:`rk4`, :func:`dop853`: a
  :class:`KernelPlan`) and maps the kernel's states back to the body axes and the spacecraft's
  state layout (:meth:`KernelPlan.to_body`).

:func:`polhode.simulate`, :func:`polhode.batch.simulate` and
:func:`polhode.stability.linearize` all take their models from here; nothing else knows the
kernels' argument lists or the change of variables.
"""
from __future__ import annotations

import weakref
from dataclasses import replace
from typing import Any, Callable, NamedTuple, cast

import numpy as np

from .core import layout as L
from .integrators import dop853 as _dop
from .integrators import rk4_rigid as _rigid
from .integrators.rk4 import rk4 as _rk4
from .mass.principal_axes import eigenframe
from .models import cmg, fuel_ball, gravity_gradient, rigid_body, torques, wheel
from .models import equations as E
from .models.gravity_gradient import GravityGradient
from .models.interface import no_device
from .models.time_scales import STEP_FRACTION, TimeScales, largest_stable_step, rk4_unstable_modes
from .spacecraft import Spacecraft

__all__ = ["CompiledModel", "PrincipalForm", "KernelPlan", "pack", "principal_form", "rk4",
           "dop853", "rotate_state", "step_rules", "default_step", "check_step"]


class CompiledModel(NamedTuple):
    """What the kernels read: ``rhs(t, y, *model, dy)``."""

    fpar: np.ndarray
    ipar: np.ndarray
    tab: np.ndarray
    fns: tuple          #: (torque callables, device entries): compiled functions, never empty
    structure: int      #: the structure code (:func:`polhode.core.layout.structure_code`)


class PrincipalForm(NamedTuple):
    """The variables of :func:`polhode.simulate`'s RK4 fast path (:func:`principal_form`)."""

    model: CompiledModel    #: the spacecraft in the axes P, free wheels absolute
    C_BP: np.ndarray        #: (3, 3) v_B = C_BP v_P
    Q: np.ndarray           #: (4, 4) q_NP = q_NB @ Q
    Qt: np.ndarray          #: (4, 4) q_NB = q_NP @ Qt
    free: list              #: indices of the wheels carried by their absolute axial rate
    E: np.ndarray           #: (3, len(free)) their axes, B components
    zero_budget: bool       #: the energy-budget integrands vanish identically: model packed
    #:                         without them, the three accumulators stay exactly 0


class KernelPlan(NamedTuple):
    """One kernel call: ``kernel(y0, <schedule>, *params, <outputs>)``, and the way back.

    ``name`` is ``"rigid"`` or ``"general"`` for RK4 (``Trajectory.info["kernel"]``), ``axes``
    ``"principal"`` or ``"body"``; ``to_body`` maps the kernel's state rows (n, ny_kernel) to
    the spacecraft's state layout in body axes (n, ny)."""

    kernel: Any
    params: tuple
    y0: np.ndarray
    name: str
    axes: str
    to_body: Callable[[np.ndarray], np.ndarray]


def pack(sc: Spacecraft, absolute_inertia=None) -> CompiledModel:
    """The :class:`CompiledModel` the kernels read; see :mod:`polhode.core.layout`.

    When the inertia tensor or the effective mass matrix is exactly diagonal (a body given in
    principal axes), the structure code says so and the kernels skip the zero products: the
    same numbers, since ``a x + 0 y = a x`` in IEEE arithmetic for finite values.

    ``absolute_inertia`` (3x3, kg m^2; no gravity gradient): pack the free wheels
    (:meth:`Spacecraft.free_wheels`) by their absolute axial rate (``layout.LAW_ABSOLUTE``; the
    state then holds ``e . w + Omega``), with this matrix, ``I - sum_free I_R e e^T`` computed by
    the caller in its exact form, as the inertia and in the effective mass matrix.
    """
    nw, nc, nd = len(sc.wheels), len(sc.cmgs), len(sc.devices)
    compiled = [d.compiled() for d in sc.devices]
    nf, ni = E.params_size(nw, nc, nd, E.device_params_size(sc.devices, compiled))
    fpar = np.zeros(nf)
    ipar = np.zeros(ni, dtype=np.int64)
    tab: list = []
    fns: list = []
    free: set = set()
    if absolute_inertia is None:
        rigid_body.pack(sc.inertia, sc.effective_inertia(), fpar, E.F_RIGID)
    else:
        if sc.orbit is not None:
            raise ValueError("absolute_inertia: gravity gradient needs the inertia itself")
        free = set(sc.free_wheels())
        rigid_body.pack(absolute_inertia, sc._mass_matrix(absolute_inertia, free), fpar,
                        E.F_RIGID)
    inertial = torques.pack(sc.torques, fpar, E.F_TORQUES)
    gravity_gradient.pack(next((tq for tq in sc.torques if isinstance(tq, GravityGradient)), None),
                          fpar, E.F_ORBIT)
    fuel_ball.pack(sc.damper, fpar, E.F_FUEL)
    ipar[E.I_NW], ipar[E.I_NC] = nw, nc
    ipar[E.I_FUEL], ipar[E.I_GG] = sc.damper is not None, sc.orbit is not None
    ipar[E.I_ACC] = int(sc.accumulates)

    def add_table(t):
        off = len(tab)
        tab.extend(np.asarray(t, dtype=float).ravel().tolist())
        return off, len(t)

    for i, w in enumerate(sc.wheels):
        wheel.pack(w, fpar, E.wheel_params(nw, i), ipar, E.wheel_codes(nw, i), add_table, fns,
                   absolute=i in free)
    for c, g in enumerate(sc.cmgs):
        cmg.pack(g, fpar, E.cmg_params(nw, c), ipar, E.cmg_codes(nw, c), add_table)
    lay = sc.layout
    entries = E.pack_devices(sc.devices, compiled, fpar, ipar, nw, nc, lay.device_states.start)
    table = np.array(tab if tab else [0.0], dtype=float)
    if not fns:
        fns = [wheel.no_torque]
    structure = L.structure_code(
        nw, nc, sc.damper is not None, sc.orbit is not None, sc.accumulates, inertial,
        any(callable(w.torque) for w in sc.wheels), any(w.has_torque for w in sc.wheels),
        motor_power=bool(sc.cmgs) or any(w.has_motor_power for w in sc.wheels) or nd > 0,
        dissipation=sc.damper is not None or any(w.friction for w in sc.wheels) or nd > 0,
        devices=nd, device_states=lay.n_device_states,
        elliptic=sc.orbit is not None and sc.orbit.eccentricity > 0.0,
        j2=sc.orbit is not None and getattr(sc.orbit, "j2", 0.0) > 0.0)
    structure = E.with_diagonal_bits(structure, fpar)
    return CompiledModel(fpar, ipar, table, (tuple(fns), tuple(entries or [no_device])),
                         structure)


_FORMS: dict = {}       # id(spacecraft) -> (weak reference, PrincipalForm or None)


def principal_form(sc: Spacecraft) -> PrincipalForm | None:
    """The variables of :func:`polhode.simulate`'s RK4 fast path (cached per spacecraft): a
    :class:`PrincipalForm`, or ``None`` when the model is integrated as it is.

    The model is the spacecraft in the principal axes P of ``I' = I - sum_free I_R e e^T``
    (``C_BP`` as in :meth:`Spacecraft.in_principal_axes`; ``I' = I`` without free wheels), with
    each free wheel carried by its constant absolute axial rate ``e . w + Omega``
    (``layout.LAW_ABSOLUTE``): ``H = I' w + sum_free I_R (e . w + Omega) e``, so I' and the
    effective mass matrix are both diagonal and the free wheels leave the chain of dependent
    operations. Gravity gradient reads the inertia, so with it free wheels keep Omega and P
    are the principal axes of I. ``Q`` (4x4) is the right multiplication by ``q_BP``
    (``q_NP = q_NB (x) q_BP`` as ``q_NB @ Q``), ``Qt`` its inverse.
    """
    key = id(sc)
    found = _FORMS.get(key)
    if found is not None and found[0]() is sc:
        return found[1]
    form = _principal_form(sc)
    def forget(_ref, key=key):
        _FORMS.pop(key, None)

    _FORMS[key] = (weakref.ref(sc, forget), form)
    return form


def _principal_form(sc):
    if sc.devices:      # devices of the model interface: integrated in body axes
        return None
    free = [] if sc.orbit is not None else sc.free_wheels()
    E = np.array([sc.wheels[i].axis for i in free]).reshape(-1, 3).T
    wheel_inertia = sum(sc.wheels[i].inertia * np.outer(sc.wheels[i].axis, sc.wheels[i].axis)
                        for i in free) if free else np.zeros((3, 3))
    reduced = sc.inertia - wheel_inertia
    if not free and not np.any(reduced - np.diag(reduced.diagonal())):
        return None
    moments, C_BP = eigenframe(reduced)
    E_P = C_BP.T @ E
    sc_p = sc._rotated(C_BP, np.diag(moments) + sum(
        sc.wheels[i].inertia * np.outer(E_P[:, k], E_P[:, k]) for k, i in enumerate(free)))
    from .attitude import dcm_to_quat, quat_conjugate, quat_multiply

    q_BP = dcm_to_quat(C_BP.T)
    Q = quat_multiply(np.eye(4), q_BP)                      # row k: e_k (x) q_BP
    Qt = quat_multiply(np.eye(4), quat_conjugate(q_BP))
    # free wheels only (no other device, no torque): motor power, external power and
    # dissipation are all identically 0, so RK4 leaves the accumulators at exactly 0
    zero_budget = sc.accumulates and len(free) == len(sc.wheels) and not (
        sc.cmgs or sc.damper is not None or sc.torques)
    if zero_budget:
        sc_p = replace(sc_p, energy_budget=False)
    model = pack(sc_p, absolute_inertia=np.diag(moments) if free else None)
    return PrincipalForm(model, C_BP, Q, Qt, free, E, zero_budget)


def rotate_state(sc: Spacecraft, y, Q, C):
    """State vector(s) ``y`` (..., ny) expressed in other body-fixed axes: the quaternion times
    ``Q`` (a right multiplication ``q (x) p`` as a 4x4 matrix), body vectors (rate, fuel rate)
    as rows times ``C``; scalars unchanged. B -> P with ``(Q(q_BP), C_BP)`` (``v_P = C_BP^T
    v_B``, ``q_NP = q_NB (x) q_BP``), P -> B with ``(Q(q_BP*), C_BP^T)``."""
    lay = sc.layout
    y = np.array(y, dtype=float)
    y[..., lay.q] = y[..., lay.q] @ Q
    y[..., lay.omega] = y[..., lay.omega] @ C
    if lay.has_fuel:
        y[..., lay.fuel_rate] = y[..., lay.fuel_rate] @ C
    return y


def _same(y):
    return y


def rk4(sc: Spacecraft, q0, omega0, principal: bool = True) -> KernelPlan:
    """The RK4 kernel for a run of ``sc`` from ``(q0, omega0)``: the per-axis rigid-body kernel
    (:func:`polhode.integrators.rk4_rigid.plan`) where it applies, else the general one; in the
    principal-axes variables of :func:`principal_form` unless ``principal`` is false (then
    the body-axes arithmetic of :func:`polhode.batch.simulate`, bit for bit)."""
    y0 = sc.initial_state(q0, omega0)
    form = principal_form(sc) if principal else None
    if form is None:
        model = pack(sc)
        to_body = _same
    else:
        model, C_BP, Q, Qt, free, E, zero_budget = form
        lay = sc.layout
        wheel = lay.wheel_speed.start + np.asarray(free, dtype=int)
        y0 = rotate_state(sc, y0, Q, C_BP)
        y0[wheel] += omega0 @ E     # absolute axial rates e.w + Omega
        if zero_budget:
            y0 = y0[:lay.work.start]

        def to_body(y):
            y = rotate_state(sc, y, Qt, C_BP.T)
            y[:, wheel] -= y[:, lay.omega] @ E
            if zero_budget:
                y = np.hstack([y, np.zeros((y.shape[0], lay.size - lay.work.start))])
            return y
    axes = "body" if form is None else "principal"
    rigid = _rigid.plan(model, y0) if principal else None
    if rigid is not None:
        return KernelPlan(_rigid.rk4_rigid, tuple(rigid), y0, "rigid", axes, to_body)
    return KernelPlan(_rk4, tuple(model), y0, "general", axes, to_body)


def dop853(sc: Spacecraft, q0, omega0) -> KernelPlan:
    """The DOP853 kernel for a run of ``sc`` from ``(q0, omega0)``, in body axes (its error
    norm is not invariant under a change of axes), without the stopping rule."""
    return KernelPlan(_dop.dop853, tuple(pack(sc)), sc.initial_state(q0, omega0), "dop853",
                      "body", _same)


# ------------------------------------------------------------------------------ step rules
def step_rules(sc: Spacecraft, omega, *, wheel_speed=None, fuel_rate=None, fuel_inertia=None,
               fuel_viscosity=None, imin=None, devices=None) -> TimeScales:
    """The spacecraft's time scales, collected from its models' own ``time_scales``
    (:mod:`polhode.models.time_scales`) over one run or N runs.

    ``omega`` (3,) or (N, 3) are the initial body rates (rad/s); the optional per-run arrays
    (wheel speeds (N, n_wheels) rad/s, fuel rates (N, 3) rad/s, fuel inertias (N,) kg m^2 and
    viscosities (N,) N m s) replace the models' own values, ``devices`` (N sequences) each
    run's devices, and ``imin`` the smallest principal moment (kg m^2; default: that of
    ``sc.inertia``). The rate is the largest over the runs of the body's own (its rate plus what
    the wheels, CMGs and the fuel ball add, and the orbit frame's) and of each device's fastest
    mode (at the fastest body rate of the runs; each distinct device once); the modes are all
    the models'.
    """
    omega = np.atleast_2d(np.asarray(omega, dtype=float))
    if imin is None:
        imin = float(np.linalg.eigvalsh(cast(np.ndarray, sc.inertia))[0])    # an ndarray
    A = sc.effective_inertia()
    rate = np.linalg.norm(omega, axis=1)
    modes: list = []
    for i, w in enumerate(sc.wheels):
        ts = w.time_scales(imin, float(w.axis @ A @ w.axis),
                           None if wheel_speed is None else wheel_speed[:, i])
        rate = rate + ts.rate
        modes.extend(ts.modes)
    for c in sc.cmgs:
        rate = rate + c.time_scales(imin).rate
    if sc.damper is not None:
        ts = sc.damper.time_scales(omega[0], A, fuel_rate, fuel_inertia, fuel_viscosity)
        rate = rate + ts.rate
        modes.extend(ts.modes)
    if sc.orbit is not None:
        rate = rate + sc.orbit.time_scales().rate
    rate = float(np.max(rate))
    if sc.devices:
        fastest = omega[int(np.argmax(np.linalg.norm(omega, axis=1)))]
        distinct: dict = {}
        for run in ([sc.devices] if devices is None else devices):
            for d in run:
                key = (type(d), np.asarray(d.parameter_values(), dtype=float).tobytes(),
                       np.asarray(d.initial_state(), dtype=float).tobytes())
                distinct.setdefault(key, d)
        for d in distinct.values():
            ts = d.time_scales(fastest, A)
            rate = max(rate, float(ts.rate))
            modes.extend(ts.modes)
    return TimeScales(rate, tuple(modes))


def default_step(rules: TimeScales, t_final: float) -> float:
    """The default fixed step (s): ``STEP_FRACTION / rate`` (0.02 rad of the fastest motion per
    step), at most ``t_final`` and half the largest step RK4 keeps stable for the models' modes
    (``t_final / 1000`` for a model at rest)."""
    dt = STEP_FRACTION / rules.rate if rules.rate > 0 else t_final / 1000.0
    return min(dt, t_final, 0.5 * largest_stable_step(rules.modes))


def check_step(rules: TimeScales, dt: float) -> None:
    """Refuse a fixed RK4 step ``dt`` (s) that makes a decaying mode of the models grow
    (``|R(h lambda)| > 1``, :func:`polhode.models.time_scales.rk4_unstable_modes`): the error
    names the mode's time constant or period and the largest stable step."""
    bad = rk4_unstable_modes(dt, rules.modes)
    if bad.size == 0:
        return
    lam = bad[int(np.argmax(np.abs(bad)))]
    what = (f"time constant {1.0 / abs(lam.real):.3g} s" if abs(lam.imag) <= 1e-9 * abs(lam)
            else f"a mode of period {2.0 * np.pi / abs(lam.imag):.3g} s decaying at "
                 f"{-lam.real:.3g} 1/s")
    raise ValueError(f"dt: {dt:g} s is beyond RK4's stability limit for this model's damping "
                     f"and stiffness ({what}); use dt <= {largest_stable_step(rules.modes):.3g} s "
                     "or method='dop853'")
