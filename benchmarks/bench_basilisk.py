"""polhode vs Basilisk (AVS Lab, bsk on PyPI): same scenarios, same fixed RK4 step, steps/s and
agreement of the trajectories.

Basilisk is an optional benchmark dependency (``pip install bsk``); without it the section is
skipped with a note. Scenarios (inertia: the full tensor of ``bench_rk4_c``):

* ``rigid``: torque-free rigid body, dt = 0.01 s;
* ``wheel``: the same body with one reaction wheel on body axis 3 (Js = 0.05 kg m^2, 1000 rpm
  relative to the body, no motor torque, no friction), dt = 0.01 s. Basilisk:
  ``reactionWheelStateEffector`` with a ``BalancedWheels`` wheel made by ``rwFactory`` (no
  motor-torque message: u = 0), at the centre of mass; polhode:
  ``Wheel(axis, Js, speed, law="free")``. Mass properties: Basilisk's ``IHubPntBc_B`` is used
  as polhode's whole-vehicle inertia (wheel included) -- with a balanced wheel Basilisk adds only
  the relative spin momentum Js Omega g to the hub's, exactly polhode's model (lecture slides
  33-36: h = I w + I_R Omega e with I the whole-vehicle inertia). The alternatives (adding
  Js g g^T, or also the transverse Jt, to polhode's inertia) were checked to disagree by 1e-2,
  while this mapping agrees to round-off in omega;
* ``gravity_gradient``: circular orbit of radius 7000 km about a point-mass Earth (Basilisk's
  ``gravBodyFactory().createEarth()`` mu, passed to polhode too), Basilisk
  ``GravityGradientEffector``; polhode ``GravityGradient(CircularOrbit(radius, mu))``, dt = 0.1 s.
  Basilisk also integrates the orbit (6 more states, with the same RK4): its steps cost more,
  and its orbit carries RK4 error, polhode's circular orbit is exact. The inertial frame is
  polhode's (N = orbit frame A at t = 0: r = -R n3, v along n1), so both start aligned.
* ``spring_mass_damper`` and ``hinged_panel``: the devices of ``tests/test_basilisk_crosscheck.py``
  (``LinearSpringMassDamper``, ``HingedRigidBodyStateEffector``) on the same hub (mass 100 kg,
  the full tensor), dt = 0.01 s; polhode's :class:`polhode.SpringMassDamper` and
  :class:`polhode.HingedPanel` with ``spacecraft_mass`` = the hub's (Basilisk integrates the
  hub's translation; the reduced mass is the same physics). Target :data:`DEVICE_TARGET`.

Both: identity initial attitude; Basilisk ``svIntegratorRK4`` (its default) at the task rate dt;
polhode ``simulate(..., method="rk4", dt=dt)``. Each keeps a sample every ``sample_every``
steps (Basilisk: message recorders; polhode: ``sample_dt``). Timing: Basilisk's
``ExecuteSimulation`` call (the set-up -- building and initialising the simulation -- is timed
apart, for information), polhode's whole ``simulate`` call (three calls per round, as each
takes only milliseconds); interleaved A B A B with a warm-up round, medians. Both are timed in
steady state: Basilisk's call is a second long, polhode's a few milliseconds, and polhode's
first call after Basilisk's second of work runs 7-33 % slower (caches and branch predictors
refilled), so each round first makes one untimed call (its time is kept as
``first_call_median_s``). polhode integrates
in principal axes (its default, ``axes="principal"``; results rotated back to B, see
``docs/performance-notes.md``), Basilisk in body axes with the full tensor. Agreement: body
rates (max |dw| / max |w|), attitude (max rotation angle
between polhode's R_NB and Basilisk's [BN]^T from its MRP sigma_BN via
``RigidBodyKinematics.MRP2C``), wheel speed (max abs diff, rad/s), at the common sample times.
"""
from __future__ import annotations

import argparse
import gc
import os
import sys
import time
from dataclasses import replace

import numpy as np
from scipy.spatial.transform import Rotation

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:
    sys.path.insert(0, HERE)

from _harness import machine_info, median, print_table, spread  # noqa: E402

INERTIA = np.array([[15.0, 1.0, -0.5],
                    [1.0, 30.0, 2.0],
                    [-0.5, 2.0, 20.0]])
TARGET = 300.0                    # polhode steps/s >= 300 x Basilisk's
#: Devices of the model interface are called through a C function pointer twice per stage
#: (forces, rates) and eliminate their accelerations apart: their target is lower (measured
#: 35x for the spring-mass damper and 17x for the hinged panel on the 2-core AMD EPYC).
DEVICE_TARGET = 10.0
POLHODE_CALLS = 3                 # polhode calls timed per round (each ~1 ms: less timer noise)
WHEEL_AXIS = np.array([0.0, 0.0, 1.0])
WHEEL_JS = 0.05                   # kg m^2
WHEEL_RPM = 1000.0
ORBIT_RADIUS = 7.0e6              # m
HUB_MASS = 100.0                  # kg (the devices' reduced mass uses it)
#: The spring-mass damper of the device scenario: 5 kg at 1 m along body 3, moving along body 1.
SMD = {"axis": (1.0, 0.0, 0.0), "position": (0.0, 0.0, 1.0), "mass": 5.0, "k": 15.0, "c": 1.0,
       "x0": 0.01}
#: The hinged panel: Basilisk frame H turned 180 deg about b3 (its h2 = -b2 is the hinge axis).
PANEL = {"mass": 10.0, "d": 1.2, "k": 8.0, "c": 0.5, "I_S": np.diag([0.8, 3.3, 4.1]),
         "dcm_HB": np.array([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]),
         "r_HB": (0.5, 0.0, 0.2), "theta0": 0.05}
SCENARIOS = {"rigid": {"dt": 0.01, "omega0": [0.2, 0.1, 0.5]},
             "wheel": {"dt": 0.01, "omega0": [0.2, 0.1, 0.5]},
             "gravity_gradient": {"dt": 0.1, "omega0": [0.002, -0.0011, 0.003]},
             "spring_mass_damper": {"dt": 0.01, "omega0": [0.05, 0.0, 1.5]},
             "hinged_panel": {"dt": 0.01, "omega0": [0.05, 0.02, 1.5]}}
#: Scenarios that the plain C loop of ``c_reference/rk4_models.c`` has.
PLAIN_C = ("rigid", "wheel", "gravity_gradient")


def basilisk_available():
    """(True, version) or (False, why not)."""
    try:
        import Basilisk
        from Basilisk.simulation import spacecraft  # noqa: F401
    except Exception as exc:      # noqa: BLE001  (any import failure means: skip)
        return False, f"Basilisk not importable ({type(exc).__name__}: {exc}); pip install bsk"
    return True, getattr(Basilisk, "__version__", "unknown")


def _earth_mu():
    from Basilisk.utilities import simIncludeGravBody
    return float(simIncludeGravBody.gravBodyFactory().createEarth().mu)


def build_basilisk(name, n_steps, sample_every):
    """A ready-to-run Basilisk simulation of scenario ``name``: (sim, recorders dict, keep)."""
    from Basilisk.architecture import bskLogging
    from Basilisk.simulation import spacecraft
    from Basilisk.utilities import SimulationBaseClass, macros

    bskLogging.setDefaultLogLevel(bskLogging.BSK_WARNING)
    p = SCENARIOS[name]
    dt = p["dt"]
    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess("proc")
    proc.addTask(sim.CreateNewTask("task", macros.sec2nano(dt)))
    sc = spacecraft.Spacecraft()
    sc.ModelTag = "sc"
    sc.hub.mHub = HUB_MASS
    sc.hub.r_BcB_B = [[0.0], [0.0], [0.0]]
    sc.hub.IHubPntBc_B = INERTIA.tolist()
    sc.hub.sigma_BNInit = [[0.0], [0.0], [0.0]]
    sc.hub.omega_BN_BInit = [[w] for w in p["omega0"]]
    sim.AddModelToTask("task", sc)
    keep = [sc]
    recs = {}
    if name == "wheel":
        from Basilisk.simulation import reactionWheelStateEffector
        from Basilisk.utilities import simIncludeRW
        rwf = simIncludeRW.rwFactory()
        rwf.create("custom", WHEEL_AXIS.tolist(), Omega=WHEEL_RPM, Js=WHEEL_JS,
                   useMaxTorque=False, RWModel=reactionWheelStateEffector.BalancedWheels)
        rwe = reactionWheelStateEffector.ReactionWheelStateEffector()
        rwe.ModelTag = "rw"
        rwf.addToSpacecraft("rw", rwe, sc)
        sim.AddModelToTask("task", rwe, 2)
        recs["rw"] = rwe.rwSpeedOutMsg.recorder(macros.sec2nano(dt * sample_every))
        keep += [rwf, rwe]
    if name == "gravity_gradient":
        from Basilisk.simulation import GravityGradientEffector
        from Basilisk.utilities import simIncludeGravBody
        grav = simIncludeGravBody.gravBodyFactory()
        earth = grav.createEarth()
        earth.isCentralBody = True
        grav.addBodiesTo(sc)
        v = np.sqrt(earth.mu / ORBIT_RADIUS)
        sc.hub.r_CN_NInit = [[0.0], [0.0], [-ORBIT_RADIUS]]
        sc.hub.v_CN_NInit = [[v], [0.0], [0.0]]
        gg = GravityGradientEffector.GravityGradientEffector()
        gg.ModelTag = "gg"
        gg.addPlanetName(earth.planetName)
        sc.addDynamicEffector(gg)
        sim.AddModelToTask("task", gg)
        keep += [grav, earth, gg]
    if name == "spring_mass_damper":
        from Basilisk.simulation import linearSpringMassDamper
        smd = linearSpringMassDamper.LinearSpringMassDamper()
        smd.k, smd.c, smd.massInit = SMD["k"], SMD["c"], SMD["mass"]
        smd.r_PB_B = [[v] for v in SMD["position"]]
        smd.pHat_B = [[v] for v in SMD["axis"]]
        smd.rhoInit, smd.rhoDotInit = SMD["x0"], 0.0
        sc.addStateEffector(smd)
        sim.AddModelToTask("task", smd)
        keep.append(smd)
    if name == "hinged_panel":
        from Basilisk.simulation import hingedRigidBodyStateEffector
        panel = hingedRigidBodyStateEffector.HingedRigidBodyStateEffector()
        panel.mass, panel.d, panel.k, panel.c = PANEL["mass"], PANEL["d"], PANEL["k"], PANEL["c"]
        panel.IPntS_S = PANEL["I_S"].tolist()
        panel.dcm_HB = PANEL["dcm_HB"].tolist()
        panel.r_HB_B = [[v] for v in PANEL["r_HB"]]
        panel.thetaInit, panel.thetaDotInit = PANEL["theta0"], 0.0
        sc.addStateEffector(panel)
        sim.AddModelToTask("task", panel)
        keep.append(panel)
    recs["sc"] = sc.scStateOutMsg.recorder(macros.sec2nano(dt * sample_every))
    for r in recs.values():
        sim.AddModelToTask("task", r)
    sim.InitializeSimulation()
    sim.ConfigureStopTime(macros.sec2nano(n_steps * dt))
    return sim, recs, keep


def polhode_spacecraft(name, mu=None):
    import polhode
    if name == "rigid":
        return polhode.Spacecraft(INERTIA)
    if name == "wheel":
        wheel = polhode.Wheel(WHEEL_AXIS, WHEEL_JS, polhode.units.rpm(WHEEL_RPM), law="free")
        return polhode.Spacecraft(INERTIA, wheels=[wheel])
    if name == "spring_mass_damper":
        return polhode.Spacecraft(INERTIA, devices=[polhode.SpringMassDamper(
            SMD["axis"], SMD["position"], SMD["mass"], SMD["k"], SMD["c"], x0=SMD["x0"],
            spacecraft_mass=HUB_MASS)])
    if name == "hinged_panel":
        H = PANEL["dcm_HB"]        # hinge axis h2, arm -h1, inertia [HB]^T I_S [HB] (B axes)
        return polhode.Spacecraft(INERTIA, devices=[polhode.HingedPanel(
            PANEL["r_HB"], tuple(H[1]), tuple(-H[0]), PANEL["d"], PANEL["mass"],
            H.T @ PANEL["I_S"] @ H, PANEL["k"], PANEL["c"], spacecraft_mass=HUB_MASS,
            theta0=PANEL["theta0"])])
    return polhode.Spacecraft(INERTIA, torques=[polhode.GravityGradient(
        polhode.CircularOrbit(ORBIT_RADIUS, mu=mu))])


def agreement(traj, recs, dt, sample_every):
    """Compare polhode's trajectory with Basilisk's recorded one at the common sample times."""
    from Basilisk.utilities import RigidBodyKinematics as rbk

    sc = recs["sc"]
    t_b = np.asarray(sc.times(), dtype=np.int64)
    step_b = np.rint(t_b * 1e-9 / dt).astype(np.int64)
    step_p = np.rint(np.asarray(traj.t) / dt).astype(np.int64)
    common, ib, ip = np.intersect1d(step_b, step_p, return_indices=True)
    w_b = np.asarray(sc.omega_BN_B)[ib]
    w_p = np.asarray(traj.omega)[ip]
    c_bn = np.array([rbk.MRP2C(s) for s in np.asarray(sc.sigma_BN)[ib]])
    r_b = Rotation.from_matrix(np.transpose(c_bn, (0, 2, 1)))     # [NB] = [BN]^T
    r_p = Rotation.from_quat(np.asarray(traj.q)[ip], scalar_first=True)
    out = {"samples_compared": int(common.size), "t_last_s": float(common[-1] * dt),
           "omega_rel": float(np.max(np.linalg.norm(w_p - w_b, axis=1))
                              / np.max(np.linalg.norm(w_b, axis=1))),
           "attitude_rad": float(np.max((r_b.inv() * r_p).magnitude())),
           "wheel_speed_abs_rad_s": None}
    if "rw" in recs:
        ws_b = np.asarray(recs["rw"].wheelSpeeds)[:, 0]
        t_rw = np.rint(np.asarray(recs["rw"].times(), dtype=np.int64) * 1e-9 / dt)
        _, jb, jp = np.intersect1d(t_rw.astype(np.int64), step_p, return_indices=True)
        out["wheel_speed_abs_rad_s"] = float(np.max(np.abs(
            np.asarray(traj.wheel_speed)[jp, 0] - ws_b[jb])))
    return out


C_SOURCE = os.path.join(HERE, "c_reference", "rk4_models.c")
C_FLAGS = ["-O3", "-march=native", "-ffp-contract=off"]


class PlainC:
    """The scenario as a plain C RK4 loop (``c_reference/rk4_models.c``: body axes, full tensor,
    final state only), called through ctypes with pre-made arguments; None without a compiler."""

    def __init__(self, name, sc, omega0, dt, build_dir):
        import ctypes

        from _harness import build_shared
        lib_path, self.note = build_shared(C_SOURCE, "rk4_models", C_FLAGS, build_dir)
        self.ok = lib_path is not None
        if not self.ok:
            return
        lib = ctypes.CDLL(lib_path)
        P = ctypes.POINTER(ctypes.c_double)
        def ptr(a):
            return a.ctypes.data_as(P)
        self.y0 = sc.initial_state(np.array([1.0, 0.0, 0.0, 0.0]), np.asarray(omega0, float))
        self.y0 = self.y0[:8 if name == "wheel" else 7].copy()
        self.y = self.y0.copy()
        self.I = np.ascontiguousarray(sc.inertia.ravel())
        self.Ai = np.ascontiguousarray(np.linalg.inv(sc.effective_inertia()).ravel())
        L, D = ctypes.c_long, ctypes.c_double
        if name == "rigid":
            fn, extra, types = lib.rk4_rigid_plain, (), []
        elif name == "wheel":
            self.e = np.ascontiguousarray(sc.wheels[0].axis)
            fn, extra, types = (lib.rk4_wheel_plain, (ptr(self.e), sc.wheels[0].inertia),
                                [P, D])
        else:
            fn, extra, types = lib.rk4_gg_plain, (sc.orbit.mean_motion,), [D]
        fn.restype = None
        fn.argtypes = [P, D, L, P, P, *types]
        self._call = lambda n: fn(ptr(self.y), dt, n, ptr(self.I), ptr(self.Ai), *extra)

    def __call__(self, n):
        self.y[:] = self.y0
        self._call(n)
        return self.y


def run_scenario(name, n_steps, repeats, sample_every, mu, build_dir=None):
    import polhode

    p = SCENARIOS[name]
    dt = p["dt"]
    sc = polhode_spacecraft(name, mu)
    t_final = n_steps * dt
    plain = (PlainC(name, sc, p["omega0"], dt, build_dir or os.path.join(HERE, "_build"))
             if name in PLAIN_C else None)

    def pol(model=sc):
        return polhode.simulate(model, p["omega0"], t_final, method="rk4", dt=dt,
                                sample_dt=dt * sample_every)

    # Basilisk integrates no energy budget: time polhode without its work accumulators too
    lean = None if sc.is_rigid else replace(sc, energy_budget=False)
    t_b, t_p, t_setup, t_c, t_l, t_first = [], [], [], [], [], []
    for i in range(repeats + 1):          # round 0: warm-up, not timed
        gc.collect()
        t0 = time.perf_counter()
        sim, recs, keep = build_basilisk(name, n_steps, sample_every)
        t1 = time.perf_counter()
        sim.ExecuteSimulation()
        t2 = time.perf_counter()
        gc.collect()
        t9 = time.perf_counter()
        pol()                             # refills what Basilisk's second of work evicted
        if i:
            t_first.append(time.perf_counter() - t9)
        for _ in range(POLHODE_CALLS):
            t3 = time.perf_counter()
            traj = pol()
            t4 = time.perf_counter()
            if i:
                t_p.append(t4 - t3)
            if lean is not None:
                t7 = time.perf_counter()
                traj_lean = pol(lean)
                t8 = time.perf_counter()
                if i:
                    t_l.append(t8 - t7)
            if plain is not None and plain.ok:
                t5 = time.perf_counter()
                y_c = plain(n_steps)
                t6 = time.perf_counter()
                if i:
                    t_c.append(t6 - t5)
        if i:
            t_setup.append(t1 - t0)
            t_b.append(t2 - t1)
    res = {"dt_s": dt, "n_steps": n_steps, "t_final_s": t_final, "omega0_rad_s": p["omega0"],
           "sample_every_steps": sample_every,
           "basilisk": {"median_s": median(t_b), "min_max_s": spread(t_b), "times_s": t_b,
                        "steps_per_s": n_steps / median(t_b),
                        "setup_median_s": median(t_setup)},
           "polhode": {"median_s": median(t_p), "min_max_s": spread(t_p), "times_s": t_p,
                       "steps_per_s": n_steps / median(t_p),
                       "first_call_median_s": median(t_first)}}
    if lean is not None:
        res["polhode_no_energy_budget"] = {
            "median_s": median(t_l), "min_max_s": spread(t_l), "steps_per_s": n_steps / median(t_l),
            "ratio": n_steps / median(t_l) / res["basilisk"]["steps_per_s"],
            "omega_bitwise_equal": bool(np.array_equal(traj_lean.omega, traj.omega))}
    if plain is not None and plain.ok:
        scale = np.max(np.abs(traj.omega[-1]))
        res["plain_c"] = {"build": plain.note, "median_s": median(t_c), "min_max_s": spread(t_c),
                          "steps_per_s": n_steps / median(t_c),
                          "final_omega_rel_diff": float(np.max(np.abs(y_c[4:7] - traj.omega[-1]))
                                                        / scale)}
        res["plain_c"]["basilisk_ratio"] = (res["plain_c"]["steps_per_s"]
                                            / res["basilisk"]["steps_per_s"])
        res["polhode_over_plain_c_speed"] = (res["polhode"]["steps_per_s"]
                                             / res["plain_c"]["steps_per_s"])
    res["ratio"] = res["polhode"]["steps_per_s"] / res["basilisk"]["steps_per_s"]
    res["target"] = _target(name)
    res["target_met"] = bool(res["ratio"] >= res["target"])
    res["agreement"] = agreement(traj, recs, dt, sample_every)
    del keep
    return res


def run(n_steps, repeats, sample_every=100):
    """All scenarios; ``{"skipped": why}`` when Basilisk cannot be imported."""
    ok, version = basilisk_available()
    if not ok:
        return {"skipped": version}
    mu = _earth_mu()
    res = {"basilisk_version": version, "inertia_kg_m2": INERTIA.tolist(), "repeats": repeats,
           "earth_mu_m3_s2": mu, "orbit_radius_m": ORBIT_RADIUS,
           "timing": "Basilisk ExecuteSimulation vs polhode.simulate, interleaved, medians",
           "target": f"polhode steps/s >= {TARGET:g} x Basilisk's", "scenarios": {}}
    for name in SCENARIOS:
        res["scenarios"][name] = run_scenario(name, n_steps, repeats, sample_every, mu)
    return res


def _target(name):
    return DEVICE_TARGET if name in ("spring_mass_damper", "hinged_panel") else TARGET


def _t(s):
    return f"{s * 1e3:.1f} ms" if s < 1.0 else f"{s:.2f} s"


def rows(r):
    """Table rows [benchmark, polhode, reference, ratio, target, met]."""
    if "skipped" in r:
        return [["vs Basilisk (RK4, same step)", "-", r["skipped"], "-",
                 f">= {TARGET:g} x", "skipped"]]
    out = []
    labels = {"rigid": "torque-free rigid body", "wheel": "one free reaction wheel",
              "gravity_gradient": "gravity gradient, circular orbit (Basilisk: + orbit)",
              "spring_mass_damper": "spring-mass damper (LinearSpringMassDamper)",
              "hinged_panel": "hinged panel (HingedRigidBodyStateEffector)"}
    for name, s in r["scenarios"].items():
        a = s["agreement"]
        agree = f"agree: dw/|w| {a['omega_rel']:.1e}, att {a['attitude_rad']:.1e} rad"
        if a["wheel_speed_abs_rad_s"] is not None:
            agree += f", wheel {a['wheel_speed_abs_rad_s']:.1e} rad/s"
        out.append([f"vs Basilisk {r['basilisk_version']}: {labels[name]}, RK4 dt "
                    f"{s['dt_s']:g} s, {s['n_steps']:.0e} steps",
                    f"{_t(s['polhode']['median_s'])} "
                    f"({s['polhode']['steps_per_s'] / 1e6:.2f} M steps/s)",
                    f"{_t(s['basilisk']['median_s'])} "
                    f"({s['basilisk']['steps_per_s'] / 1e3:.1f} k steps/s); {agree}",
                    f"{s['ratio']:.0f} x faster", f">= {_target(name):g} x",
                    "yes" if s["target_met"] else "**no**"])
        if "polhode_no_energy_budget" in s:
            lb = s["polhode_no_energy_budget"]
            out.append(["same scenario, polhode with `energy_budget=False` (no work integrals, as "
                        "Basilisk)", f"{_t(lb['median_s'])} ({lb['steps_per_s'] / 1e6:.2f} M "
                        "steps/s)" + ("; w bit for bit equal" if lb["omega_bitwise_equal"]
                                      else ""), "Basilisk, same run",
                        f"{lb['ratio']:.0f} x faster", f">= {_target(name):g} x",
                        "yes" if lb["ratio"] >= _target(name) else "**no**"])
        if "plain_c" in s:
            c = s["plain_c"]
            out.append([f"same scenario, plain C RK4 loop (body axes, {c['build']})",
                        f"polhode {s['polhode_over_plain_c_speed']:.2f} x C's steps/s",
                        f"{_t(c['median_s'])} ({c['steps_per_s'] / 1e6:.2f} M steps/s, "
                        f"{c['basilisk_ratio']:.0f} x Basilisk); final dw/|w| vs polhode "
                        f"{c['final_omega_rel_diff']:.1e}", "-", "-", "-"])
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="tiny runs: checks that it all runs")
    p.add_argument("--steps", type=int, default=None)
    p.add_argument("--repeats", type=int, default=None)
    p.add_argument("--json", default=None)
    a = p.parse_args(argv)
    steps = a.steps or (1000 if a.quick else 100000)
    repeats = a.repeats or (2 if a.quick else 7)
    r = run(steps, repeats)
    info = machine_info()
    print(f"{info['cpu']}, {info['usable_cores']} usable cores, load {info['load_average_start']}")
    print_table(rows(r))
    if a.json:
        import json
        with open(a.json, "w") as f:
            json.dump({"machine": info, "basilisk": r}, f, indent=1)


if __name__ == "__main__":
    main()
