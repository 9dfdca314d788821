"""Benchmark 1: polhode's fixed-step RK4 kernel vs a plain C RK4 loop of the same problem.

Problem: torque-free rigid body with a full (non-diagonal) inertia tensor, quaternion attitude,
7 states, ``n_steps`` steps of ``dt``; the quaternion is renormalised after every step in both.
The C code (``c_reference/rk4_rigid.c``) is compiled here and called through ctypes, in two
builds:

* ``c_reference``: ``cc -O3 -march=native -ffp-contract=off``. ``-ffp-contract=off`` forbids
  fusing a*b+c into one FMA, which numba (``fastmath=False``) does not do either: the two then
  perform the same IEEE operations and must end **bit for bit** on the same state (checked).
* ``c_reference_novec``: the same plus ``-fno-tree-vectorize``. With gcc 12 this build is about
  1.4x faster on this problem (vectorising 7-element loops costs more than it saves), so it is the
  fairer "best plain C"; the target is judged against the faster of the two builds.

Fairness: every contender is timed the same way, from Python around the whole call
(``time.perf_counter``), interleaved A B A B; the C loop also times itself internally
(CLOCK_MONOTONIC), reported for information. All write only the initial and final states.
The fixed cost of one call (a single step) is measured separately for each contender, so that a
large per-call overhead is visible as such.

Both sides run the problem twice: in body axes (full tensor: ``rk4_rigid`` and polhode's kernel
on ``pack(Spacecraft)``) and in principal axes (diagonal tensor: ``rk4_rigid_principal`` and
the kernel on ``Spacecraft.in_principal_axes()``), each pair bit for bit, and a third time in
the per-axis form of ``polhode.integrators.rk4_rigid`` (``rk4_rigid_axes``; bit for bit with that
kernel). ``polhode.simulate`` takes that rigid-body kernel in principal axes by default and
rotates the results back; it is compared with the per-axis C loop, and with the body-axes
kernel to round-off.
"""
from __future__ import annotations

import ctypes
import os

import numpy as np
from _harness import build_shared, compiled_entry, interleaved, median, spread

import polhode
from polhode._jit import call
from polhode.integrators.rk4 import rk4
from polhode.integrators.rk4_rigid import parameters as rk4_rigid_parameters
from polhode.integrators.rk4_rigid import rk4_rigid
from polhode.planning import pack, principal_form
from polhode.planning import rotate_state as _rotate_state

HERE = os.path.dirname(os.path.abspath(__file__))
C_SOURCE = os.path.join(HERE, "c_reference", "rk4_rigid.c")
BUILDS = {"c_reference": ["-O3", "-march=native", "-ffp-contract=off"],
          "c_reference_novec": ["-O3", "-march=native", "-ffp-contract=off",
                                "-fno-tree-vectorize"]}

#: Full inertia tensor (kg m^2) with products of inertia: principal moments about 14.85, 19.71,
#: 30.44 kg m^2, so the body frame is not principal and every tensor entry is exercised.
INERTIA = np.array([[15.0, 1.0, -0.5],
                    [1.0, 30.0, 2.0],
                    [-0.5, 2.0, 20.0]])
#: Spin of 60 rpm near the intermediate axis plus a transverse rate: the body tumbles.
OMEGA0 = np.array([0.2, 0.1, 2.0 * np.pi])
Q0 = np.array([1.0, 0.0, 0.0, 0.0])


def build(build_dir, flags):
    """Compile the C reference with ``flags`` into ``build_dir``; return (path to the .so, the
    command as text) or (None, why not)."""
    lib, note = build_shared(C_SOURCE, "rk4_rigid", flags, build_dir)
    return lib, (note + ' -shared -fPIC') if lib else note


def _load(lib_path, symbol):
    lib = ctypes.CDLL(lib_path)
    P = ctypes.POINTER(ctypes.c_double)
    fn = getattr(lib, symbol)
    fn.restype = ctypes.c_long
    fn.argtypes = [P, ctypes.c_double, ctypes.c_long, ctypes.c_double, ctypes.c_long, P, P, P, P, P]
    return fn


def _ptr(a):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


class _CRun:
    """One C build, called with pre-made pointers (ctypes conversions are not timed).

    ``principal``: the body described in principal axes (``rk4_rigid_principal``: diagonal
    inertia, state ``y0`` already in those axes), else the full tensor in body axes;
    ``per_axis``: in principal axes with the per-axis Euler equations of
    ``polhode.integrators.rk4_rigid`` (``rk4_rigid_axes``)."""

    def __init__(self, lib_path, y0, dt, inertia, principal=False, per_axis=False):
        self.fn = _load(lib_path, "rk4_rigid_axes" if per_axis else
                        "rk4_rigid_principal" if principal else "rk4_rigid")
        self.dt = dt
        self.y0 = np.ascontiguousarray(y0)
        if per_axis:        # rk4_rigid.parameters of the principal moments (s_i first)
            self.I = rk4_rigid_parameters(inertia.diagonal(), np.zeros(3), 0.0)
            A = np.zeros(9)
        else:
            self.I = np.ascontiguousarray(inertia.ravel())
            A = (np.diag(1.0 / inertia.diagonal()) if principal else np.linalg.inv(inertia))
        self.Ai = np.ascontiguousarray(A.ravel())
        self.out_t = np.empty(2)
        self.out_y = np.empty((2, 7))
        self.loop = ctypes.c_double()
        self.loop_times = []
        self._args = (_ptr(self.y0), _ptr(self.I), _ptr(self.Ai), _ptr(self.out_t),
                      _ptr(self.out_y), ctypes.byref(self.loop))

    def __call__(self, n):
        p_y0, p_I, p_Ai, p_ot, p_oy, p_loop = self._args
        self.fn(p_y0, self.dt, n, self.dt, n, p_I, p_Ai, p_ot, p_oy, p_loop)
        self.loop_times.append(self.loop.value)


def run(n_steps, dt, repeats, build_dir):
    """Time ``n_steps`` RK4 steps in polhode and in C; check the final states agree."""
    sc = polhode.Spacecraft(INERTIA)
    model = pack(sc)
    y0 = sc.initial_state(Q0, OMEGA0)
    t_final = n_steps * dt
    res = {"problem": "torque-free rigid body, full 3x3 inertia tensor, quaternion, 7 states",
           "inertia_kg_m2": INERTIA.tolist(), "omega0_rad_s": OMEGA0.tolist(),
           "n_steps": n_steps, "dt_s": dt, "t_final_s": t_final, "repeats": repeats,
           "timing": "whole call from Python (perf_counter), interleaved A B A B; medians",
           "c_builds": {}}

    p_t = np.empty(2)
    p_y = np.empty((2, 7))
    sc_p, C_BP = sc.in_principal_axes()
    model_p = pack(sc_p)
    Q = principal_form(sc).Q
    y0_p = _rotate_state(sc, y0, Q, C_BP)
    pp_t = np.empty(2)
    pp_y = np.empty((2, 7))

    def kernel(n):
        rk4(y0, dt, n, dt, n, *model, p_t, p_y)

    def kernel_principal(n):
        rk4(y0_p, dt, n, dt, n, *model_p, pp_t, pp_y)

    par = rk4_rigid_parameters(sc_p.inertia.diagonal(), np.zeros(3), 0.0)
    pa_t = np.empty(2)
    pa_y = np.empty((2, 7))

    def kernel_axes(n):
        call(rk4_rigid, y0_p, dt, n, dt, n, par, 0, pa_t, pa_y)

    def public(n, axes="principal"):
        return polhode.simulate(sc, OMEGA0, n * dt, q0=Q0, method="rk4", dt=dt, sample_dt=n * dt,
                                axes=axes)

    calls = {"polhode_kernel": kernel, "polhode_kernel_principal": kernel_principal,
             "polhode_kernel_axes": kernel_axes, "polhode_simulate": public}
    kernel(n_steps)
    kernel_principal(n_steps)
    kernel_axes(n_steps)
    entry = compiled_entry(rk4, (y0, dt, n_steps, dt, n_steps, *model, p_t, p_y))
    if entry is not None:    # diagnostic: numba's per-call re-typing excluded
        calls["polhode_machine_code"] = lambda n: entry(y0, dt, n, dt, n, *model, p_t, p_y)
    c_runs = {}
    for name, flags in BUILDS.items():
        lib_path, note = build(build_dir, flags)
        res["c_builds"][name] = note
        if lib_path is not None:
            c_runs[name] = _CRun(lib_path, y0, dt, INERTIA)
            c_runs[name + "_principal"] = _CRun(lib_path, y0_p, dt, sc_p.inertia,
                                                principal=True)
            c_runs[name + "_axes"] = _CRun(lib_path, y0_p, dt, sc_p.inertia, per_axis=True)
    calls = {**c_runs, **calls}

    # fixed cost of one call (a single step): dispatch, argument unboxing, set-up
    one = interleaved({k: (lambda f=f: f(1)) for k, f in calls.items()}, max(repeats, 5))
    times = interleaved({k: (lambda f=f: f(n_steps)) for k, f in calls.items()}, repeats)
    for name, ts in times.items():
        res[name] = {"median_s": median(ts), "min_max_s": spread(ts), "times_s": ts,
                     "steps_per_s": n_steps / median(ts), "one_step_call_s": median(one[name])}
    kernel(n_steps)
    kernel_principal(n_steps)
    kernel_axes(n_steps)
    res["public_equals_kernel"] = bool(np.array_equal(public(n_steps, "body").omega[-1],
                                                      p_y[-1, 4:7]))
    traj = public(n_steps)
    res["principal_axes_max_abs_diff"] = float(np.max(np.abs(traj.omega[-1] - p_y[-1, 4:7])))

    # accuracy of the RK4 solution itself, against the closed-form solution if available
    try:
        exact = polhode.simulate(sc, OMEGA0, t_final, q0=Q0, method="exact", sample_dt=t_final)
        res["rk4_truncation_error_omega_rad_s"] = float(np.max(np.abs(exact.omega[-1]
                                                                      - p_y[-1, 4:7])))
    except Exception as exc:                     # noqa: BLE001  (closed form not available)
        res["rk4_truncation_error_omega_rad_s"] = None
        res["exact_note"] = f"closed-form reference unavailable: {exc}"

    # round-off bound: n_steps * eps * |y|, the worst-case linear growth of rounding errors
    res["roundoff_bound"] = n_steps * np.finfo(float).eps * float(np.max(np.abs(y0)))
    res["principal_axes_agree"] = bool(res["principal_axes_max_abs_diff"]
                                       <= res["roundoff_bound"])
    for name, c in c_runs.items():      # out_y holds the last timed n_steps run
        ref = pp_y if name.endswith("_principal") else pa_y if name.endswith("_axes") else p_y
        diff = float(np.max(np.abs(ref[-1] - c.out_y[-1])))
        res[name]["loop_only_median_s"] = median(c.loop_times[-repeats:])
        res[name]["final_state_max_abs_diff"] = diff
        res[name]["bitwise_equal"] = bool(np.array_equal(ref[-1], c.out_y[-1]))
        res[name]["agree"] = bool(diff <= res["roundoff_bound"])
    if c_runs:
        body = [k for k in c_runs if not k.endswith(("_principal", "_axes"))]
        princ = [k for k in c_runs if k.endswith("_principal")]
        axes = [k for k in c_runs if k.endswith("_axes")]
        best = min(body, key=lambda k: res[k]["median_s"])
        best_p = min(princ, key=lambda k: res[k]["median_s"])
        best_a = min(axes, key=lambda k: res[k]["median_s"])
        res["fastest_c"] = best
        res["fastest_c_principal"] = best_p
        res["fastest_c_axes"] = best_a
        t_c = res[best]["median_s"]
        t_cp = res[best_p]["median_s"]
        t_ca = res[best_a]["median_s"]
        res["ratio_axes_over_c_axes"] = res["polhode_kernel_axes"]["median_s"] / t_ca
        res["ratio_simulate_over_c_axes"] = res["polhode_simulate"]["median_s"] / t_ca
        res["agree"] = all(res[k]["agree"] for k in c_runs) and res["principal_axes_agree"]
        res["ratio_polhode_over_c"] = res["polhode_kernel"]["median_s"] / t_c
        res["ratio_principal_over_c_principal"] = (res["polhode_kernel_principal"]["median_s"]
                                                   / t_cp)
        res["ratio_simulate_over_c"] = res["polhode_simulate"]["median_s"] / t_c
        res["ratio_simulate_over_c_principal"] = res["polhode_simulate"]["median_s"] / t_cp
        if entry is not None:
            res["ratio_machine_code_over_c"] = res["polhode_machine_code"]["median_s"] / t_c
    res["target"] = "polhode kernel time <= 2 x the faster C build's time"
    return res
