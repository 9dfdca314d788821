"""The right-hand side of polhode's rotational dynamics: every model's contributions added up.

Equations (B components, rates relative to N), whole-vehicle inertia ``I`` as in the lecture:

* Angular momentum (slides 3-6, 33, 35; Rahn & Barba 1991 for the fuel ball)::

      H_B = I w + sum_i e_i I_Ri Omega_i + sum_c h_c s_c(delta_c) + J sigma

* Euler's law ``(dH/dt)_N = M`` in body axes (slide 9)::

      I w' + sum_i e_i I_Ri Omega_i' + sum_c h_c delta_c' (g_c x s_c) + J sigma' + w x H = M

Eliminating the wheel and fuel accelerations leaves the constant matrix
``A = I - J Id - sum_{torque law} I_Ri e_i e_i^T`` (inverted once, when the model is packed)::

      A w' = M - w x (H - J sigma) + Delta sigma - sum_{torque law} e_i u_i
             - sum_c h_c delta_c' (g_c x s_c)

Each term comes from the module of its model, which holds its physics, its parameter slots and
its compiled contributions side by side: :mod:`~polhode.models.rigid_body` (``I w``, the
kinematics), :mod:`~polhode.models.wheel`, :mod:`~polhode.models.cmg`,
:mod:`~polhode.models.fuel_ball`, :mod:`~polhode.models.torques` and
:mod:`~polhode.models.gravity_gradient`. This module adds them up in one fixed order (so every
model structure gives the same floating-point operations wherever it is integrated) and composes
the parameter vector's header, one block per model.

Accumulators (when present): ``W_motor' = sum_i (u_i + c_i Omega_i) Omega_i + sum_c h_c s_c . w'``,
``W_ext' = M . w``, ``E_diss' = sum_i c_i Omega_i^2 + Delta |sigma|^2``, so that
``T(t) - T(0) = W_motor + W_ext - E_diss`` for the kinetic energy of
:func:`polhode.trajectory.Trajectory.energy`.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from numba.extending import overload

from .._jit import KERNEL_OPTIONS, kernel
from ..core import layout as L
from ..core.layout import block, pointer_at
from ..core.specialize import specialize
from . import cmg, coupling, fuel_ball, gravity_gradient, interface, rigid_body, torques, wheel

# ---- the parameter vector ``fpar``: a header of one block per model, then the devices ---------
F_RIGID, F_TORQUES, F_ORBIT, F_FUEL, F_HEADER = block(
    rigid_body=rigid_body.SIZE, torques=torques.SIZE, gravity_gradient=gravity_gradient.SIZE,
    fuel_ball=fuel_ball.SIZE)
F_AINV = F_RIGID + rigid_body.INVERSE_MASS  # (9) inverse of the effective mass matrix, 1/(kg m^2)
F_I = F_RIGID + rigid_body.INERTIA          # (9) whole vehicle's inertia tensor, kg m^2
F_A = F_RIGID + rigid_body.MASS             # (9) the effective mass matrix, kg m^2
F_MB = F_TORQUES + torques.BODY             # (3) constant body-fixed torque, N m, B components
F_MN = F_TORQUES + torques.INERTIAL         # (3) constant inertially fixed torque, N m, N comp.
F_NORB = F_ORBIT + gravity_gradient.MEAN_MOTION     # mean motion of the circular orbit, rad/s
F_FUEL_J = F_FUEL + fuel_ball.INERTIA       # fuel-ball inertia J, kg m^2
F_FUEL_D = F_FUEL + fuel_ball.VISCOSITY     # fuel-ball viscosity coefficient Delta, N m s

# ---- the integer codes ``ipar``: a header of counts, then the devices' codes -----------------
#: ``coupled``: the number k of translating devices coupled through the centre of mass
#: (:mod:`polhode.models.coupling`; 0 for none, one, or a heavy hub), ``coupling``: the offset
#: in ``fpar`` of their masses (``M``, then ``m_i, nu_i`` each; kg: :func:`polhode.models.
#: coupling.kernel_masses`), ``coupling_buffer`` and ``coupling_stride``:
#: where the coupling's scratch starts in the devices' buffer and the length of each device's
#: slot there
(I_NW, I_NC, I_FUEL, I_GG, I_ACC, I_DEVICE_BUFFER, I_COUPLED, I_COUPLING, I_COUPLING_BUFFER,
 I_COUPLING_STRIDE, I_HEADER) = block(
    wheels=1, cmgs=1, fuel=1, gravity_gradient=1, accumulators=1, device_buffer=1, coupled=1,
    coupling=1, coupling_buffer=1, coupling_stride=1)
#: per device of :mod:`polhode.models.interface`, after the CMGs' codes: the index of its entry
#: in the tuple ``fns[1]``, the offsets of its states in ``y`` and of its parameters in
#: ``fpar``, their numbers, its index among the coupled translating devices (-1: not coupled)
D_ENTRY, D_STATE, D_PARAM, D_STATES, D_PARAMS, D_POINT, D_SIZE = block(
    entry=1, state=1, param=1, states=1, params=1, point=1)


def wheel_params(nw, i):
    """Offset of wheel ``i``'s block (:data:`polhode.models.wheel.W_SIZE` floats) in ``fpar``."""
    return F_HEADER + wheel.W_SIZE * i


def cmg_params(nw, c):
    """Offset of CMG ``c``'s block (:data:`polhode.models.cmg.C_SIZE` floats) in ``fpar``."""
    return F_HEADER + wheel.W_SIZE * nw + cmg.C_SIZE * c


def wheel_codes(nw, i):
    """Offset of wheel ``i``'s codes (:data:`polhode.models.wheel.WI_SIZE` integers) in ``ipar``."""
    return I_HEADER + wheel.WI_SIZE * i


def cmg_codes(nw, c):
    """Offset of CMG ``c``'s codes (:data:`polhode.models.cmg.CI_SIZE` integers) in ``ipar``."""
    return I_HEADER + wheel.WI_SIZE * nw + cmg.CI_SIZE * c


def device_codes(nw, nc, d):
    """Offset of device ``d``'s codes (:data:`D_SIZE` integers) in ``ipar``."""
    return I_HEADER + wheel.WI_SIZE * nw + cmg.CI_SIZE * nc + D_SIZE * d


def params_size(nw, nc, nd=0, device_params=0):
    """Lengths of ``fpar`` and ``ipar`` for ``nw`` wheels, ``nc`` CMGs and ``nd`` devices with
    ``device_params`` parameters in all (their blocks follow the CMGs'; with the coupling's
    ``dM``, :func:`device_params_size`)."""
    return (F_HEADER + wheel.W_SIZE * nw + cmg.C_SIZE * nc + device_params,
            I_HEADER + wheel.WI_SIZE * nw + cmg.CI_SIZE * nc + D_SIZE * nd)


def device_params_size(devices, compiled_devices):
    """The devices' share of ``fpar``: their parameters and the coupling's masses
    (:func:`polhode.models.coupling.kernel_masses`)."""
    return sum(c.n_params for c in compiled_devices) + len(coupling.kernel_masses(devices))


def pack_devices(devices, compiled_devices, fpar, ipar, nw, nc, s):
    """Write the codes and parameter blocks of the devices of :mod:`polhode.models.interface`
    (after the CMGs'; their states from ``y[s]`` on), the coupling of the translating ones
    (:mod:`polhode.models.coupling`: ``dM`` after the blocks, each device's index among them)
    and the length of the devices' scratch buffer. Returns their distinct compiled entries, in
    the order of their indices in ``fns[1]``."""
    entries: list = []
    o = cmg_params(nw, nc)
    points = coupling.coupled(devices)
    for d, (dev, cdev) in enumerate(zip(devices, compiled_devices, strict=True)):
        od = device_codes(nw, nc, d)
        if cdev.entry not in entries:
            entries.append(cdev.entry)
        ipar[od + D_ENTRY] = entries.index(cdev.entry)
        ipar[od + D_STATE], ipar[od + D_PARAM] = s, o
        ipar[od + D_STATES], ipar[od + D_PARAMS] = cdev.n_states, cdev.n_params
        ipar[od + D_POINT] = points.index(d) if d in points else -1
        fpar[o:o + cdev.n_params] = dev.parameter_values()
        s, o = s + cdev.n_states, o + cdev.n_params
    k = len(points)
    call = device_buffer_size(compiled_devices)
    ipar[I_COUPLED], ipar[I_COUPLING], ipar[I_COUPLING_BUFFER] = k, o, call
    # a slot per coupled device: its COUPLING numbers, then R_i (6)
    ipar[I_COUPLING_STRIDE] = max(c.n_coupling for c in compiled_devices) + 6 if k else 0
    masses = coupling.kernel_masses(devices)
    fpar[o:o + len(masses)] = masses
    ipar[I_DEVICE_BUFFER] = call + (k * ipar[I_COUPLING_STRIDE] + 42 + 3 * k if k else 0)
    return entries


@kernel
def _device_call(phase, t, y, fpar, ipar, fns, od, w1, w2, w3, wd1, wd2, wd3, buf):
    """Call device ``od``'s compiled entry (:mod:`polhode.models.interface`) on copies of its
    states and parameters in ``buf`` (laid out: states, parameters, w and w', outputs); returns
    the offset of the outputs in ``buf``."""
    nx = ipar[od + D_STATES]
    npr = ipar[od + D_PARAMS]
    s = ipar[od + D_STATE]
    op = ipar[od + D_PARAM]
    # ``.real``: the complex-step specialisation of the right-hand side (linearize) compiles this
    # code too, but never runs it (a model with devices is linearised by real differences)
    for j in range(nx):
        buf[j] = y[s + j].real
    for j in range(npr):
        buf[nx + j] = fpar[op + j]
    wo = nx + npr
    buf[wo] = w1.real
    buf[wo + 1] = w2.real
    buf[wo + 2] = w3.real
    buf[wo + 3] = wd1.real
    buf[wo + 4] = wd2.real
    buf[wo + 5] = wd3.real
    oo = wo + 6
    fns[1][ipar[od + D_ENTRY]](phase, t, pointer_at(buf, 0), pointer_at(buf, nx),
                               pointer_at(buf, wo), pointer_at(buf, oo))
    return oo


def device_buffer_size(compiled_devices):
    """Length of the scratch buffer of :func:`_device_call` for these compiled devices (the
    coupling's scratch follows it: :func:`pack_devices`)."""
    return max([d.n_states + max(d.n_params, 1) + 6
                + max(interface.N_FORCES, d.n_states + 3, d.n_coupling)
                for d in compiled_devices] or [1])


_OFF_DIAGONAL = (1, 2, 3, 5, 6, 7)      # of a row-major 3x3 matrix


def with_diagonal_bits(structure, fpar):
    """``structure`` with its two diagonal bits recomputed for the parameter rows ``fpar`` (n, nf):
    set only when every row's inertia tensor (resp. inverse mass matrix) is exactly diagonal, so
    a batch whose runs vary the inertia never takes the diagonal branch by mistake."""
    fpar = fpar.reshape(-1, fpar.shape[-1])
    structure &= ~(L.DIAGONAL_INERTIA | L.DIAGONAL_MASS)
    if not np.any(fpar[:, [F_I + k for k in _OFF_DIAGONAL]]):
        structure |= L.DIAGONAL_INERTIA
    if not np.any(fpar[:, [F_AINV + k for k in _OFF_DIAGONAL]]):
        structure |= L.DIAGONAL_MASS
    return structure


@kernel
def orbit_direction(fpar, structure, t):
    """``(an1, an3)``, the unit vector to the planet's centre in N components 1 and 3
    (:func:`polhode.models.gravity_gradient.orbit_direction`)."""
    return gravity_gradient.orbit_direction(fpar, F_ORBIT, structure, t)


@kernel
def rhs(t, y, fpar, ipar, tab, fns, structure, dy):
    """``dy = f(t, y)`` for the model ``(fpar, ipar, tab, fns)``: :func:`rhs_orbit` with the
    orbit direction of :func:`orbit_direction`. A convenience for callers off the hot path; the
    integrators call :func:`rhs_orbit` directly (through a second call level LLVM stopped
    inlining the right-hand side of the larger models, which then ran 2-3x slower)."""
    an1, an3 = orbit_direction(fpar, structure, t)
    rhs_orbit(t, an1, an3, y, fpar, ipar, tab, fns, structure, dy)


def rhs_orbit(t, an1, an3, y, fpar, ipar, tab, fns, structure, dy):
    """``dy = f(t, y)`` given the unit vector from the spacecraft to the planet's centre at time
    t, ``a3_N(t) = [an1, 0, an3] = [-sin nt, 0, cos nt]`` (N components; read only with gravity
    gradient). A fixed-step integrator that knows its stage times can supply it by the angle
    addition formulas, with two trigonometric calls per step instead of six.

    ``fns`` is a tuple of compiled torque callables ``tau(t)`` (numba first-class functions), used
    by torque-law wheels whose table length is -1 (the offset is then the index into ``fns``).
    ``structure`` is the model's structure code (:func:`polhode.core.layout.structure_code`); the
    integrators make it a compile-time literal, and each model structure then compiles and runs
    only the code of its own models (:func:`_specialized`).

    Allocation-free: every temporary is a scalar. The equations are :func:`_rhs_orbit`'s.
    """
    _rhs_orbit(t, an1, an3, y, fpar, ipar, tab, fns, structure, dy)


def rhs_orbit_inlined(t, an1, an3, y, fpar, ipar, tab, fns, structure, dy):
    """:func:`rhs_orbit` marked ``alwaysinline`` for LLVM (numba's ``forceinline``), for the
    RK4 loops (four calls each). LLVM's own inliner declined it for the larger model structures:
    with the energy-budget accumulators the call stayed in the loop and RK4 ran 1.3-1.4x slower.
    numba's own inlining (``inline="always"``) did the same at 3x the compile time. DOP853
    (twelve calls) keeps the call."""
    _rhs_orbit(t, an1, an3, y, fpar, ipar, tab, fns, structure, dy)


def _rhs_orbit(t, an1, an3, y, fpar, ipar, tab, fns, structure, dy):
    """The right-hand side of every model structure (:func:`rhs_orbit`): each model's
    contribution behind a test of the structure code, which :func:`_specialized` folds away."""
    nw = L.structure_wheels(structure)
    nc = L.structure_cmgs(structure)
    nd = L.structure_devices(structure)
    q0, q1, q2, q3 = y[0], y[1], y[2], y[3]
    w1, w2, w3 = y[4], y[5], y[6]
    diagonal = L.structure_diagonal_inertia(structure)
    iw = L.WHEELS               # the devices' states and parameter blocks, in order
    ic = iw + nw
    isg = ic + nc
    wb = F_HEADER
    cb = wb + wheel.W_SIZE * nw
    wi = I_HEADER
    ci = wi + wheel.WI_SIZE * nw

    # angular momentum without the fuel (B components)
    h1, h2, h3 = rigid_body.mat3_times(fpar, F_I, diagonal, w1, w2, w3)
    if nw != 0:
        h1, h2, h3, _ = wheel.add_momentum_energy(y, fpar, structure, wb, iw, w1, w2, w3,
                                                  h1, h2, h3, 0.0)
    if nc != 0:
        h1, h2, h3, _ = cmg.add_momentum_energy(y, fpar, structure, cb, ic, w1, w2, w3,
                                                h1, h2, h3, 0.0)

    # external torque, B components
    m1, m2, m3 = torques.body_torque(fpar, F_TORQUES)
    if L.structure_rotating(structure) != 0:
        # C_BN = R(q)^T
        r00 = 1.0 - 2.0 * (q2 * q2 + q3 * q3)
        r01 = 2.0 * (q1 * q2 - q0 * q3)
        r02 = 2.0 * (q1 * q3 + q0 * q2)
        r10 = 2.0 * (q1 * q2 + q0 * q3)
        r11 = 1.0 - 2.0 * (q1 * q1 + q3 * q3)
        r12 = 2.0 * (q2 * q3 - q0 * q1)
        r20 = 2.0 * (q1 * q3 - q0 * q2)
        r21 = 2.0 * (q2 * q3 + q0 * q1)
        r22 = 1.0 - 2.0 * (q1 * q1 + q2 * q2)
        if L.structure_inertial(structure) != 0:
            m1, m2, m3 = torques.add_inertial(fpar, F_TORQUES, r00, r01, r02, r10, r11, r12,
                                              r20, r21, r22, m1, m2, m3)
        if L.structure_gg(structure) != 0:
            if L.structure_j2(structure) != 0:
                m1, m2, m3 = gravity_gradient.add_torque_j2(
                    fpar, F_ORBIT, F_I, diagonal, r00, r01, r02, r10, r11, r12, r20, r21, r22, t,
                    m1, m2, m3)
            else:
                m1, m2, m3 = gravity_gradient.add_torque(fpar, F_ORBIT, F_I, diagonal, r00,
                                                         r01, r02, r20, r21, r22, an1, an3,
                                                         m1, m2, m3)

    # right-hand side of A w' = b
    b1 = m1 - (w2 * h3 - w3 * h2)
    b2 = m2 - (w3 * h1 - w1 * h3)
    b3 = m3 - (w1 * h2 - w2 * h1)
    if nw != 0:
        b1, b2, b3 = wheel.add_reaction(t, y, fpar, ipar, tab, fns[0], structure, wb, wi, iw,
                                        b1, b2, b3)
    if nc != 0:
        b1, b2, b3 = cmg.add_reaction(t, y, fpar, ipar, tab, structure, cb, ci, ic, dy,
                                      b1, b2, b3)
    if L.structure_fuel(structure) != 0:
        b1, b2, b3 = fuel_ball.add_reaction(y, isg, fpar, F_FUEL, b1, b2, b3)
    if nd == 0:
        wd1, wd2, wd3 = rigid_body.mat3_times(fpar, F_AINV, L.structure_diagonal_mass(structure),
                                              b1, b2, b3)
        pd_motor = 0.0
        pd_ext = 0.0
        pd_diss = 0.0
    else:
        wd1, wd2, wd3, pd_motor, pd_ext, pd_diss = _devices(
            t, y, fpar, ipar, fns, ci + cmg.CI_SIZE * nc, nd, w1, w2, w3, b1, b2, b3, dy)

    rigid_body.quaternion_rate(q0, q1, q2, q3, w1, w2, w3, dy)
    dy[4] = wd1
    dy[5] = wd2
    dy[6] = wd3

    p_motor = 0.0
    p_diss = 0.0
    if nw != 0:
        p_motor, p_diss = wheel.rates(t, y, fpar, ipar, tab, fns[0], structure, wb, wi, iw,
                                      wd1, wd2, wd3, dy, p_motor, p_diss)
    if nc != 0:
        p_motor = cmg.add_power(y, fpar, structure, cb, ic, wd1, wd2, wd3, p_motor)
    if L.structure_fuel(structure) != 0:
        p_diss = fuel_ball.rates(y, isg, fpar, F_FUEL, w1, w2, w3, wd1, wd2, wd3, dy, p_diss)
    if nd != 0:
        p_motor += pd_motor
        p_diss += pd_diss
    if L.structure_acc(structure) != 0:
        ia = L.structure_work(structure)
        dy[ia] = p_motor
        dy[ia + 1] = m1 * w1 + m2 * w2 + m3 * w3
        if nd != 0:
            dy[ia + 1] += pd_ext
        dy[ia + 2] = p_diss


#: the structure accessors that :func:`_specialized` evaluates (each ``structure_x(structure)``)
_ACCESSORS = tuple(getattr(L, name) for name in dir(L)
                   if name.startswith("structure_") and name not in (
                       "structure_code", "structure_fields", "structure_acc_live"))


@lru_cache(maxsize=None)
def _specialize(template, code):
    return specialize(template, "structure", code, _ACCESSORS)


def _specialized(template, structure):
    """The implementation of ``template`` for the numba type of ``structure``: with a literal
    structure code, ``template`` specialised on it (:func:`polhode.core.specialize.specialize`:
    every test of the code folded, so a rigid body compiles none of the wheels', CMGs', fuel
    ball's or devices' code, though numba types every branch it is given); otherwise
    ``template`` itself, for any structure at run time."""
    value = getattr(structure, "literal_value", None)
    if value is None:
        return template
    return _specialize(template, int(value))


@overload(rhs_orbit, prefer_literal=True, jit_options=KERNEL_OPTIONS)
def _rhs_orbit_overload(t, an1, an3, y, fpar, ipar, tab, fns, structure, dy):
    return _specialized(_rhs_orbit, structure)


@overload(rhs_orbit_inlined, prefer_literal=True,
          jit_options={**KERNEL_OPTIONS, "forceinline": True})
def _rhs_orbit_inlined_overload(t, an1, an3, y, fpar, ipar, tab, fns, structure, dy):
    return _specialized(_rhs_orbit, structure)


@kernel(inline="always")
def _sym(buf, o, r, c):
    """``S[r, c]`` of the symmetric 3x3 stored at ``buf[o:o+6]`` as (xx, yy, zz, xy, xz, yz)."""
    if r == c:
        return buf[o + r]
    return buf[o + r + c + 2]       # (0, 1) -> 3, (0, 2) -> 4, (1, 2) -> 5


@kernel
def _coupled(t, y, fpar, ipar, fns, di, nd, ncp, w1, w2, w3, a00, a11, a22, a01, a02, a12,
             b1, b2, b3, buf):
    """``w'`` of ``ncp`` >= 2 translating devices coupled through the centre of mass
    (:mod:`polhode.models.coupling`): each one's COUPLING numbers into its slot of the
    coupling's scratch with ``R_i = (Id + nu_i C_i)^-1``, the 6x6 system of ``(w', g)``
    assembled and solved, and ``phi_i = -nu_i a_i - m_i g`` (N) left in the scratch for
    :func:`_devices`. ``a..`` and ``b..``: the body's rows ``(A - sum_d A_d) w' = b`` of the
    devices' own eliminations."""
    cb = ipar[I_COUPLING_BUFFER]
    st = ipar[I_COUPLING_STRIDE]
    om = ipar[I_COUPLING]
    zo = cb + ncp * st          # Z (6x6, row-major), then the right side (6), then the phi
    ro = zo + 36
    fo = ro + 6
    mtot = fpar[om]
    for j in range(36):
        buf[zo + j] = 0.0
    # ``.real``: see _device_call (the complex-step specialisation never runs this)
    buf[zo], buf[zo + 1], buf[zo + 2] = a00.real, a01.real, a02.real
    buf[zo + 6], buf[zo + 7], buf[zo + 8] = a01.real, a11.real, a12.real
    buf[zo + 12], buf[zo + 13], buf[zo + 14] = a02.real, a12.real, a22.real
    buf[zo + 21], buf[zo + 28], buf[zo + 35] = mtot, mtot, mtot
    buf[ro], buf[ro + 1], buf[ro + 2] = b1.real, b2.real, b3.real
    buf[ro + 3], buf[ro + 4], buf[ro + 5] = 0.0, 0.0, 0.0
    for d in range(nd):
        od = di + D_SIZE * d
        k = ipar[od + D_POINT]
        if k < 0:
            continue
        oo = _device_call(interface.COUPLING, t, y, fpar, ipar, fns, od, w1, w2, w3,
                          0.0, 0.0, 0.0, buf)
        sl = cb + k * st
        for j in range(interface.N_COUPLING + 3 * ipar[od + D_STATES]):
            buf[sl + j] = buf[oo + j]
        m = fpar[om + 1 + 2 * k]
        nu = fpar[om + 2 + 2 * k]
        oc = sl + interface.CP_COMPLIANCE
        orr = sl + st - 6       # R = (Id + nu C)^-1, symmetric (adjugate over determinant)
        s00, s11, s22 = 1.0 + nu * buf[oc], 1.0 + nu * buf[oc + 1], 1.0 + nu * buf[oc + 2]
        s01, s02, s12 = nu * buf[oc + 3], nu * buf[oc + 4], nu * buf[oc + 5]
        c00 = s11 * s22 - s12 * s12
        c01 = s02 * s12 - s01 * s22
        c02 = s01 * s12 - s02 * s11
        det = s00 * c00 + s01 * c01 + s02 * c02
        buf[orr] = c00 / det
        buf[orr + 1] = (s00 * s22 - s02 * s02) / det
        buf[orr + 2] = (s00 * s11 - s01 * s01) / det
        buf[orr + 3] = c01 / det
        buf[orr + 4] = c02 / det
        buf[orr + 5] = (s01 * s02 - s00 * s12) / det
        ok = sl + interface.CP_K
        oa = sl + interface.CP_ACCELERATION
        for r in range(3):
            # row r of K^T R and of R C, and (R c)_r, (K^T R c)_r
            kr0 = (buf[ok + r] * _sym(buf, orr, 0, 0) + buf[ok + 3 + r] * _sym(buf, orr, 1, 0)
                   + buf[ok + 6 + r] * _sym(buf, orr, 2, 0))
            kr1 = (buf[ok + r] * _sym(buf, orr, 0, 1) + buf[ok + 3 + r] * _sym(buf, orr, 1, 1)
                   + buf[ok + 6 + r] * _sym(buf, orr, 2, 1))
            kr2 = (buf[ok + r] * _sym(buf, orr, 0, 2) + buf[ok + 3 + r] * _sym(buf, orr, 1, 2)
                   + buf[ok + 6 + r] * _sym(buf, orr, 2, 2))
            buf[ro + r] -= nu * (kr0 * buf[oa] + kr1 * buf[oa + 1] + kr2 * buf[oa + 2])
            buf[ro + 3 + r] -= m * (_sym(buf, orr, r, 0) * buf[oa]
                                    + _sym(buf, orr, r, 1) * buf[oa + 1]
                                    + _sym(buf, orr, r, 2) * buf[oa + 2])
            for c in range(3):
                # P += nu K^T R K;  B += m K^T R (and its transpose);  Q -= m^2 R C
                buf[zo + 6 * r + c] += nu * (kr0 * buf[ok + c] + kr1 * buf[ok + 3 + c]
                                             + kr2 * buf[ok + 6 + c])
                kc = kr0 if c == 0 else (kr1 if c == 1 else kr2)
                buf[zo + 6 * r + 3 + c] += m * kc
                buf[zo + 6 * (3 + c) + r] += m * kc
                buf[zo + 6 * (3 + r) + 3 + c] -= m * m * (
                    _sym(buf, orr, r, 0) * _sym(buf, oc, 0, c)
                    + _sym(buf, orr, r, 1) * _sym(buf, oc, 1, c)
                    + _sym(buf, orr, r, 2) * _sym(buf, oc, 2, c))
    coupling.solve_dense(buf, zo, ro, 6)
    wd1, wd2, wd3 = buf[ro], buf[ro + 1], buf[ro + 2]
    g1, g2, g3 = buf[ro + 3], buf[ro + 4], buf[ro + 5]
    for k in range(ncp):
        sl = cb + k * st
        m = fpar[om + 1 + 2 * k]
        nu = fpar[om + 2 + 2 * k]
        ok = sl + interface.CP_K
        oc = sl + interface.CP_COMPLIANCE
        orr = sl + st - 6
        # a = R (c + K w' - m C g), phi = -nu a - m g
        z1 = buf[sl + interface.CP_ACCELERATION] + buf[ok] * wd1 + buf[ok + 1] * wd2 \
            + buf[ok + 2] * wd3 - m * (_sym(buf, oc, 0, 0) * g1 + _sym(buf, oc, 0, 1) * g2
                                       + _sym(buf, oc, 0, 2) * g3)
        z2 = buf[sl + interface.CP_ACCELERATION + 1] + buf[ok + 3] * wd1 + buf[ok + 4] * wd2 \
            + buf[ok + 5] * wd3 - m * (_sym(buf, oc, 1, 0) * g1 + _sym(buf, oc, 1, 1) * g2
                                       + _sym(buf, oc, 1, 2) * g3)
        z3 = buf[sl + interface.CP_ACCELERATION + 2] + buf[ok + 6] * wd1 + buf[ok + 7] * wd2 \
            + buf[ok + 8] * wd3 - m * (_sym(buf, oc, 2, 0) * g1 + _sym(buf, oc, 2, 1) * g2
                                       + _sym(buf, oc, 2, 2) * g3)
        gs = (g1, g2, g3)
        for r in range(3):
            a = _sym(buf, orr, r, 0) * z1 + _sym(buf, orr, r, 1) * z2 + _sym(buf, orr, r, 2) * z3
            buf[fo + 3 * k + r] = -nu * a - m * gs[r]
    return wd1, wd2, wd3


@kernel(forceinline=True)
def _devices(t, y, fpar, ipar, fns, di, nd, w1, w2, w3, b1, b2, b3, dy):
    """The devices of :mod:`polhode.models.interface` in the right-hand side: their shares of
    ``A w' = b`` (which depend on the state, so the 3x3 system is solved here; the built-in
    devices' ``A`` is the constant ``F_A``), then their state derivatives into ``dy``. Returns
    ``(w', p_motor, p_ext, p_diss)`` of the devices. Two or more translating devices on a hub
    of finite mass are coupled through the centre of mass (:func:`_coupled`, the 6x6 system of
    :mod:`polhode.models.coupling`): their state derivatives gain ``D_i phi_i`` and the motor
    power ``pi_i . phi_i``; otherwise the 3x3 solve alone, as without coupling.

    Kept out of :func:`rhs_orbit`'s own scope: there its scratch array would be a variable of
    every model structure, and numba's reference counting of the (never allocated) array cost
    25 runtime calls per right-hand side without devices (1.8x on a three-wheel model)."""
    buf = np.empty(ipar[I_DEVICE_BUFFER])
    a00, a11, a22 = fpar[F_A], fpar[F_A + 4], fpar[F_A + 8]
    a01, a02, a12 = fpar[F_A + 1], fpar[F_A + 2], fpar[F_A + 5]
    for d in range(nd):
        oo = _device_call(interface.FORCES, t, y, fpar, ipar, fns, di + D_SIZE * d,
                          w1, w2, w3, 0.0, 0.0, 0.0, buf)
        om = oo + interface.OUT_MASS
        a00 -= buf[om]
        a11 -= buf[om + 1]
        a22 -= buf[om + 2]
        a01 -= buf[om + 3]
        a02 -= buf[om + 4]
        a12 -= buf[om + 5]
        ob = oo + interface.OUT_REACTION
        b1 += buf[ob]
        b2 += buf[ob + 1]
        b3 += buf[ob + 2]
    ncp = ipar[I_COUPLED]
    if ncp == 0:
        wd1, wd2, wd3 = rigid_body.solve_symmetric(a00, a11, a22, a01, a02, a12, b1, b2, b3)
    else:
        wd1, wd2, wd3 = _coupled(t, y, fpar, ipar, fns, di, nd, ncp, w1, w2, w3,
                                 a00, a11, a22, a01, a02, a12, b1, b2, b3, buf)
    p_motor = 0.0
    p_ext = 0.0
    p_diss = 0.0
    for d in range(nd):
        od = di + D_SIZE * d
        oo = _device_call(interface.RATES, t, y, fpar, ipar, fns, od, w1, w2, w3,
                          wd1, wd2, wd3, buf)
        s = ipar[od + D_STATE]
        nx = ipar[od + D_STATES]
        for j in range(nx):
            dy[s + j] = buf[oo + j]
        p_motor += buf[oo + nx]
        p_ext += buf[oo + nx + 1]
        p_diss += buf[oo + nx + 2]
        if ncp != 0:
            k = ipar[od + D_POINT]
            if k >= 0:      # its share of phi: D_k phi_k, pi_k . phi_k
                sl = ipar[I_COUPLING_BUFFER] + k * ipar[I_COUPLING_STRIDE]
                fo = ipar[I_COUPLING_BUFFER] + ncp * ipar[I_COUPLING_STRIDE] + 42 + 3 * k
                f1, f2, f3 = buf[fo], buf[fo + 1], buf[fo + 2]
                for j in range(nx):
                    o = sl + interface.CP_STATES_D + 3 * j
                    dy[s + j] += buf[o] * f1 + buf[o + 1] * f2 + buf[o + 2] * f3
                o = sl + interface.CP_POWER
                p_motor += buf[o] * f1 + buf[o + 1] * f2 + buf[o + 2] * f3
    return wd1, wd2, wd3, p_motor, p_ext, p_diss


def momentum(y, fpar, ipar, fns, structure):
    """Total angular momentum ``H_B`` (N m s) and kinetic energy ``T`` (J): ``(h1, h2, h3, T)``.

    ``H_B = I w + sum_i e_i I_Ri Omega_i + sum_c h_c s_c + J sigma`` (slides 3-6, 33; Rahn &
    Barba 1991) and ``T = 1/2 w.I w + sum_i I_Ri Omega_i (e_i.w + Omega_i / 2) + sum_c h_c s_c.w
    + J w.sigma + J |sigma|^2 / 2``, the same quantities as
    :meth:`polhode.trajectory.Trajectory.angular_momentum` and ``energy``. For models packed
    without ``LAW_ABSOLUTE`` wheels (every model the batch engine and DOP853 integrate).
    Compiled, it is :func:`_momentum` specialised on the literal structure code (LLVM inlines
    it; numba's IR inlining of an overload with loops failed its own scope checks).
    """
    return _momentum(y, fpar, ipar, fns, structure)


def _momentum(y, fpar, ipar, fns, structure):
    """:func:`momentum` of every model structure, each model behind a test of the code."""
    nw = L.structure_wheels(structure)
    nc = L.structure_cmgs(structure)
    nd = L.structure_devices(structure)
    w1, w2, w3 = y[4], y[5], y[6]
    iw = L.WHEELS
    ic = iw + nw
    wb = F_HEADER
    cb = wb + wheel.W_SIZE * nw
    # the hub's H = I w (with the diagonal bit only its three products: the same numbers but
    # for the sign of a zero) and T = 1/2 w . I w
    h1, h2, h3 = rigid_body.mat3_times(fpar, F_I, L.structure_diagonal_inertia(structure),
                                       w1, w2, w3)
    T = 0.5 * (w1 * h1 + w2 * h2 + w3 * h3)
    if nw != 0:
        h1, h2, h3, T = wheel.add_momentum_energy(y, fpar, structure, wb, iw, w1, w2, w3,
                                                  h1, h2, h3, T)
    if nc != 0:
        h1, h2, h3, T = cmg.add_momentum_energy(y, fpar, structure, cb, ic, w1, w2, w3,
                                                h1, h2, h3, T)
    if L.structure_fuel(structure) != 0:
        h1, h2, h3, T = fuel_ball.add_momentum_energy(y, ic + nc, fpar, F_FUEL, w1, w2, w3,
                                                      h1, h2, h3, T)
    if nd != 0:     # h_d and E_d depend on the state only (the interface's rule): t = 0
        h1, h2, h3, T = _devices_momentum(y, fpar, ipar, fns, I_HEADER + wheel.WI_SIZE * nw
                                          + cmg.CI_SIZE * nc, nd, w1, w2, w3, h1, h2, h3, T)
    return h1, h2, h3, T


@overload(momentum, prefer_literal=True, jit_options={**KERNEL_OPTIONS, "forceinline": True})
def _momentum_overload(y, fpar, ipar, fns, structure):
    return _specialized(_momentum, structure)


@kernel(forceinline=True)
def _devices_momentum(y, fpar, ipar, fns, di, nd, w1, w2, w3, h1, h2, h3, T):
    """The devices' shares of ``H_B`` and ``T`` added (out of :func:`momentum`'s scope for the
    reason given at :func:`_devices`)."""
    buf = np.empty(ipar[I_DEVICE_BUFFER])
    for d in range(nd):
        oo = _device_call(interface.FORCES, 0.0, y, fpar, ipar, fns, di + D_SIZE * d,
                          w1, w2, w3, 0.0, 0.0, 0.0, buf)
        h1 += buf[oo + interface.OUT_MOMENTUM]
        h2 += buf[oo + interface.OUT_MOMENTUM + 1]
        h3 += buf[oo + interface.OUT_MOMENTUM + 2]
        T += buf[oo + interface.OUT_ENERGY]
    ncp = ipar[I_COUPLED]
    if ncp != 0:
        dh1, dh2, dh3, dT = _coupled_momentum(y, fpar, ipar, fns, di, nd, ncp, w1, w2, w3, buf)
        h1 += dh1
        h2 += dh2
        h3 += dh3
        T += dT
    return h1, h2, h3, T


@kernel
def _coupled_momentum(y, fpar, ipar, fns, di, nd, ncp, w1, w2, w3, buf):
    """The coupling's shares ``dH = sum_i nu_i rho_i x u_i - (sum_i m_i rho_i) x (sum_i m_i
    u_i) / M`` (N m s) and ``dT = 1/2 sum_i nu_i |u_i|^2 - |sum_i m_i u_i|^2 / (2 M)`` (J) of
    :mod:`polhode.models.coupling`, from each coupled device's ``rho`` and ``u`` (its COUPLING
    phase)."""
    om = ipar[I_COUPLING]
    mtot = fpar[om]
    dh1 = 0.0
    dh2 = 0.0
    dh3 = 0.0
    dT = 0.0
    s1, s2, s3, p1, p2, p3 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    for d in range(nd):
        od = di + D_SIZE * d
        k = ipar[od + D_POINT]
        if k < 0:
            continue
        oo = _device_call(interface.COUPLING, 0.0, y, fpar, ipar, fns, od, w1, w2, w3,
                          0.0, 0.0, 0.0, buf)
        r1, r2, r3 = (buf[oo + interface.CP_POSITION], buf[oo + interface.CP_POSITION + 1],
                      buf[oo + interface.CP_POSITION + 2])
        u1, u2, u3 = (buf[oo + interface.CP_VELOCITY], buf[oo + interface.CP_VELOCITY + 1],
                      buf[oo + interface.CP_VELOCITY + 2])
        m = fpar[om + 1 + 2 * k]
        nu = fpar[om + 2 + 2 * k]
        dh1 += nu * (r2 * u3 - r3 * u2)
        dh2 += nu * (r3 * u1 - r1 * u3)
        dh3 += nu * (r1 * u2 - r2 * u1)
        dT += 0.5 * nu * (u1 * u1 + u2 * u2 + u3 * u3)
        s1, s2, s3 = s1 + m * r1, s2 + m * r2, s3 + m * r3
        p1, p2, p3 = p1 + m * u1, p2 + m * u2, p3 + m * u3
    dh1 -= (s2 * p3 - s3 * p2) / mtot
    dh2 -= (s3 * p1 - s1 * p3) / mtot
    dh3 -= (s1 * p2 - s2 * p1) / mtot
    dT -= 0.5 * (p1 * p1 + p2 * p2 + p3 * p3) / mtot
    return dh1, dh2, dh3, dT


@kernel(inline="always")
def momentum_energy(y, fpar, ipar, fns, structure, H):
    """:func:`momentum` with ``H_B`` written to ``H`` (3,); returns ``T``."""
    h1, h2, h3, T = momentum(y, fpar, ipar, fns, structure)
    H[0] = h1
    H[1] = h2
    H[2] = h3
    return T
