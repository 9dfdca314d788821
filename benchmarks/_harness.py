"""Shared pieces of the benchmarks: interleaved timing, error measures, machine description.

Timing policy (the machine is shared and noisy): every comparison runs its contenders
interleaved, A B A B ..., in the same process, and reports medians of the repeats and the ratio of
the medians. Raw times are kept in the JSON so that spread can be judged afterwards.
"""
from __future__ import annotations

import gc
import os
import platform
import shutil
import subprocess
import sys
import time

import numpy as np
from scipy.spatial.transform import Rotation

from polhode.planning import pack


def interleaved(contenders, repeats):
    """Run each callable of ``contenders`` (name -> zero-argument callable) ``repeats`` times,
    interleaved A B A B ...; return name -> list of wall times (s, ``time.perf_counter``).

    Each callable is called once beforehand (warm-up: JIT dispatch, page faults, caches) and that
    call is not timed. A ``gc.collect()`` precedes every timed call.
    """
    for fn in contenders.values():
        fn()
    times = {name: [] for name in contenders}
    for _ in range(repeats):
        for name, fn in contenders.items():
            gc.collect()
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    return times


def median(values):
    return float(np.median(np.asarray(values, dtype=float)))


def spread(values):
    """(min, max) of the repeats, for the JSON."""
    v = np.asarray(values, dtype=float)
    return [float(v.min()), float(v.max())]


def attitude_error(q, q_ref):
    """Rotation angle (rad) between attitudes, per row; ``q``, ``q_ref`` (n, 4) scalar first.

    Computed as the magnitude of ``R_ref^-1 R`` (scipy: 2 atan2(|v|, |w|)), well conditioned at
    small angles, insensitive to the q / -q ambiguity and to a non-unit ``q``.
    """
    r = Rotation.from_quat(np.asarray(q, float), scalar_first=True)
    r_ref = Rotation.from_quat(np.asarray(q_ref, float), scalar_first=True)
    return (r_ref.inv() * r).magnitude()


def state_error(q, omega, q_ref, omega_ref, extra=None, extra_ref=None):
    """Achieved error of a sampled trajectory against a reference at the same times.

    Returns a dict: ``attitude_rad`` (max rotation angle between attitudes), ``omega_rel``
    (max |w - w_ref| / max |w_ref|), ``extra_rel`` (other physical states, e.g. wheel speeds or
    fuel rates, max abs difference relative to max |w_ref| + max |extra_ref|, or None) and
    ``error`` = the largest of them: a dimensionless global error.
    """
    att = float(np.max(attitude_error(q, q_ref)))
    w_scale = float(np.max(np.linalg.norm(omega_ref, axis=1)))
    om = float(np.max(np.linalg.norm(np.asarray(omega) - omega_ref, axis=1))) / w_scale
    out = {"attitude_rad": att, "omega_rel": om, "extra_rel": None}
    if extra is not None and np.size(extra_ref):
        scale = w_scale + float(np.max(np.abs(extra_ref)))
        out["extra_rel"] = float(np.max(np.abs(np.asarray(extra) - extra_ref))) / scale
    out["error"] = max(v for v in (att, om, out["extra_rel"]) if v is not None)
    return out


def _cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _cpu_flags():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    flags = set(line.split(":", 1)[1].split())
                    return [x for x in ("sse4_2", "avx", "avx2", "fma", "avx512f") if x in flags]
    except OSError:
        pass
    return []


def cc_path():
    """The C compiler to use (``$CC`` or ``cc``), or None."""
    cc = os.environ.get("CC", "cc")
    return shutil.which(cc)


def _cc_version(cc):
    if cc is None:
        return None
    try:
        out = subprocess.run([cc, "--version"], capture_output=True, text=True, timeout=30)
        return out.stdout.splitlines()[0] if out.stdout else None
    except (OSError, subprocess.SubprocessError):
        return None


def machine_info():
    """CPU, cores, load, versions: printed with the table and stored in the JSON."""
    import numba
    import scipy

    import polhode

    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:
        affinity = os.cpu_count()
    return {
        "cpu": _cpu_model(),
        "cpu_flags": _cpu_flags(),
        "logical_cores": os.cpu_count(),
        "usable_cores": affinity,
        "load_average_start": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "polhode": polhode.__version__,
        "cc": _cc_version(cc_path()),
        "executable": sys.executable,
        "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


def compiled_entry(dispatcher, args):
    """Diagnostic: the compiled entry point of ``dispatcher`` for ``args``, bypassing numba's
    dispatch, or None.

    A kernel that makes an argument a compile-time literal (``numba.literally``) is re-typed by
    numba on every call from Python before the cached specialisation runs; calling the
    specialisation's entry point directly measures the machine code alone. Only literal
    positions are matched (by value); returns None when the kernel has no literal argument.
    """
    from numba.core import types

    for sig, cres in dispatcher.overloads.items():
        lits = [(s, a) for s, a in zip(sig, args, strict=False) if isinstance(s, types.Literal)]
        if len(sig) == len(args) and lits and all(s.literal_value == a for s, a in lits):
            return cres.entry_point
    return None


def dop853_machine_code(sc, omega0, q0, t_out, rtol, atol):
    """Diagnostic: a zero-argument callable running polhode's DOP853 kernel for ``sc`` through
    its compiled entry point (see :func:`compiled_entry`), or None. Same arrays as
    ``polhode.simulate``; no validation, no Trajectory."""
    from polhode.integrators.dop853 import dop853

    model = pack(sc)
    y0 = sc.initial_state(np.asarray(q0, float), np.asarray(omega0, float))
    t_out = np.asarray(t_out, float)
    out = np.empty((t_out.shape[0], y0.shape[0]))
    stats = np.zeros(4, dtype=np.int64)
    args = (y0, float(t_out[-1]), t_out, rtol, atol, np.inf, 10**9, *model, out, stats,
            np.zeros(3), 2.0)
    dop853(*args)
    entry = compiled_entry(dop853, args)
    if entry is None:
        return None
    return lambda: entry(*args)


def rk4_machine_code(sc, omega0, q0, dt, n_steps, stride):
    """Diagnostic twin of :func:`dop853_machine_code` for polhode's RK4 kernel (constant step
    ``dt``, ``n_steps`` steps, a sample every ``stride`` steps)."""
    from polhode.integrators.rk4 import rk4

    model = pack(sc)
    y0 = sc.initial_state(np.asarray(q0, float), np.asarray(omega0, float))
    n_out = (n_steps - 1) // stride + 2
    out_t = np.empty(n_out)
    out_y = np.empty((n_out, y0.shape[0]))
    args = (y0, dt, n_steps, dt, stride, *model, out_t, out_y)
    rk4(*args)
    entry = compiled_entry(rk4, args)
    if entry is None:
        return None
    return lambda: entry(*args)


def build_shared(source, stem, flags, build_dir, fail_hint=""):
    """Compile the C file ``source`` with ``flags`` into ``build_dir/lib<stem>-<hash>.so`` (cached
    by a hash of the source and flags; written atomically). Returns (path, the command as text)
    or (None, why not)."""
    import hashlib
    import os
    import subprocess

    cc = cc_path()
    if cc is None:
        return None, "no C compiler (cc / $CC) found: C reference skipped"
    with open(source, "rb") as f:
        digest = hashlib.sha256(f.read() + " ".join(flags).encode()).hexdigest()[:12]
    os.makedirs(build_dir, exist_ok=True)
    lib = os.path.join(build_dir, f"lib{stem}-{digest}.so")
    note = " ".join([os.path.basename(cc), *flags])
    if os.path.exists(lib):
        return lib, note
    tmp = f"{lib}.{os.getpid()}.tmp"
    cmd = [cc, *flags, "-shared", "-fPIC", source, "-o", tmp, "-lm"]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.SubprocessError) as exc:
        return None, f"C compiler failed to run ({exc}): C reference skipped"
    if out.returncode != 0:
        return None, f"C compilation failed{fail_hint}: {out.stderr.strip()[:300]}"
    os.replace(tmp, lib)
    return lib, note


def print_table(rows):
    """Print benchmark rows [benchmark, polhode, reference, ratio, target, met] as markdown."""
    head = ["benchmark", "polhode", "reference", "ratio", "target", "met"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for row in rows:
        print("| " + " | ".join(str(c) for c in row) + " |")
