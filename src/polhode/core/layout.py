"""The compiled kernels' state layout and model structure code.

A model is ``(fpar, ipar)``: ``fpar`` float64 parameters, ``ipar`` int64 counts and codes. The
state vector ``y`` is

=========================  ==========================================================
``y[0:4]``                 attitude quaternion q_NB (scalar first)
``y[4:7]``                 omega_BN_B, body rate (rad/s)
``y[7 : 7+nw]``            wheel speeds relative to the body, Omega_i (rad/s)
``... nc``                 CMG gimbal angles delta_i (rad)
``... 3 if fuel``          fuel-ball rate relative to the body, sigma_B (rad/s)
``... 3 if accumulate``    running integrals: motor work, external work, dissipated energy (J)
=========================  ==========================================================

Commanded torques given as compiled callables travel beside the arrays as a tuple ``fns`` of
numba first-class functions ``float64(float64)``; a model without any carries one placeholder.

Here: the state's blocks by name (:class:`StateLayout`), the structure code that names which
devices a model has, and :func:`block`, with which every model declares its parameter slots by
name. Each model's own slots live in its module of :mod:`polhode.models`; the parameter vector's
header (one block per model, in order) is composed in :mod:`polhode.models.equations`.
"""
from __future__ import annotations

import collections
import ctypes

import numpy as np
from numba import types
from numba.core import cgutils, config

from .._jit import intrinsic, kernel

ATT = 0
RATE = 4
WHEELS = 7


class StateLayout(collections.namedtuple(
        "StateLayout", "n_wheels n_cmgs has_fuel has_work n_device_states",
        defaults=(0,))):
    """Where each block of the state vector ``y`` lies, by name (the table above), for a model
    with ``n_wheels`` wheels, ``n_cmgs`` CMGs, a fuel ball (``has_fuel``), the energy-budget
    accumulators (``has_work``) and ``n_device_states`` states of the models defined with
    :class:`polhode.models.interface.Model`. Every slice is into the last axis of ``y``; an
    absent block is an empty slice. The one place outside the kernels where the state's offsets
    are known."""

    __slots__ = ()

    @classmethod
    def of(cls, code):
        """The layout of a model's structure code (:func:`structure_code`)."""
        return cls(code & 0xFF, (code >> CMG_SHIFT) & 0xFF, bool((code >> BIT_FUEL) & 1),
                   bool((code >> BIT_ACCUMULATORS) & 1), (code >> DEVICE_STATES_SHIFT) & 0xFF)

    @property
    def q(self):
        """Attitude quaternion q_NB, scalar first."""
        return slice(ATT, ATT + 4)

    @property
    def omega(self):
        """Body rate omega_BN_B, rad/s."""
        return slice(RATE, RATE + 3)

    @property
    def wheel_speed(self):
        """Wheel speeds relative to the body, rad/s (or the absolute axial rates, see
        :data:`polhode.models.wheel.LAW_ABSOLUTE`)."""
        return slice(WHEELS, WHEELS + self.n_wheels)

    @property
    def gimbal_angle(self):
        """CMG gimbal angles, rad."""
        start = WHEELS + self.n_wheels
        return slice(start, start + self.n_cmgs)

    @property
    def fuel_rate(self):
        """Fuel-ball rate relative to the body sigma_B, rad/s (empty without a fuel ball)."""
        start = WHEELS + self.n_wheels + self.n_cmgs
        return slice(start, start + 3 * self.has_fuel)

    @property
    def device_states(self):
        """The states of the devices defined with :class:`polhode.models.interface.Model`, in
        the order of ``Spacecraft.devices`` (empty without)."""
        start = self.fuel_rate.stop
        return slice(start, start + self.n_device_states)

    @property
    def work(self):
        """The accumulators: motor work, external work, dissipated energy, J (empty without)."""
        start = self.device_states.stop
        return slice(start, start + 3 * self.has_work)

    @property
    def size(self):
        """Length of the state vector."""
        return self.work.stop

    def without_work(self):
        """The same model without the accumulators (the state ``y[..., :work.start]``)."""
        return self._replace(has_work=False)


def block(**sizes):
    """Offsets of consecutive named fields of the given sizes, then the block's length.

    ``AXIS, INERTIA, FRICTION, SIZE = block(axis=3, inertia=1, friction=1)`` gives
    ``(0, 3, 4, 5)``: each model declares its parameter slots by name (keyword order), never by
    counting. The results are plain integers, which numba folds into the index arithmetic."""
    offsets, at = [], 0
    for name, size in sizes.items():
        if not (isinstance(size, int) and size > 0):
            raise ValueError(f"block: field {name!r} needs a positive integer size, got {size!r}")
        offsets.append(at)
        at += size
    return (*offsets, at)


# ---- structure code: which devices a model has, one integer, a compile-time literal in kernels ---
#: bits 0-7: the number of wheels; bits 8-15: the number of CMGs; then one bit each (the bit's
#: index, so that kernels decode ``(structure >> BIT) & 1``, a constant for a literal structure)
WHEEL_COUNT_MASK = 0xFF
CMG_SHIFT = 8
BIT_FUEL = 16               #: a fuel ball
BIT_GRAVITY_GRADIENT = 17   #: gravity gradient on a circular orbit
BIT_ACCUMULATORS = 18       #: the energy-budget accumulators are in the state
BIT_INERTIAL_TORQUE = 19    #: a constant inertially fixed torque
BIT_CALLABLES = 20          #: some wheel's torque is a compiled callable
BIT_DIAGONAL_INERTIA = 21   #: the inertia tensor is exactly diagonal
BIT_DIAGONAL_MASS = 22      #: the inverse effective mass matrix is exactly diagonal
BIT_WHEEL_TORQUES = 23      #: some torque-law wheel has friction or a commanded torque
BIT_NO_MOTOR_POWER = 24     #: the motor-work integrand is identically 0
BIT_NO_DISSIPATION = 25     #: the dissipation integrand is identically 0
BIT_DEVICES = 26            #: devices of polhode.models.interface (an effective mass matrix
#:                             that depends on the state: solved at every evaluation)
BIT_ELLIPTIC = 27           #: the gravity gradient's orbit is elliptic (Kepler in the kernel)
BIT_J2 = 28                 #: the gravity gradient's orbit drifts under J2 (3-D nadir in the rhs)
#: bits 32-39: the number of device states; bits 40-47: the number of devices
DEVICE_STATES_SHIFT = 32
DEVICES_SHIFT = 40

DIAGONAL_INERTIA = 1 << BIT_DIAGONAL_INERTIA
DIAGONAL_MASS = 1 << BIT_DIAGONAL_MASS
NO_MOTOR_POWER = 1 << BIT_NO_MOTOR_POWER
NO_DISSIPATION = 1 << BIT_NO_DISSIPATION


def structure_code(nw, nc, fuel, gg, acc, inertial=False, callables=False, wheel_torques=True,
                   motor_power=True, dissipation=True, devices=0, device_states=0,
                   elliptic=False, j2=False):
    """Encode the model structure: wheels (< 256), CMGs (< 256), fuel ball, gravity gradient,
    accumulators, constant inertial torque, compiled torque callables (an indirect call in the
    right-hand side costs a factor ~2 even when not taken, so it is compiled in only when used),
    wheel motor torques or friction (without them every torque-law wheel is free and its motor
    torque, zero, drops out of the chain of dependent operations), and whether the motor-work
    and dissipation integrands can be non-zero (without, RK4 leaves those accumulators at exactly
    0 and skips their updates); :func:`polhode.models.equations.with_diagonal_bits` adds a diagonal
    inertia tensor and a
    diagonal effective mass matrix ``A`` (principal axes: the six zero products of each
    matrix-vector product are dropped). Kernels receive it as a numba literal, so each structure
    is compiled (and cached) once and the branches for absent devices vanish. :func:`describe`
    decodes it."""
    if not (0 <= nw < 256 and 0 <= nc < 256):
        raise ValueError("at most 255 wheels and 255 CMGs per spacecraft")
    if not (0 <= devices < 256 and 0 <= device_states < 256):
        raise ValueError("at most 255 devices with 255 states in all per spacecraft")
    return (nw | (nc << CMG_SHIFT) | (int(bool(fuel)) << BIT_FUEL)
            | (int(bool(gg)) << BIT_GRAVITY_GRADIENT) | (int(bool(acc)) << BIT_ACCUMULATORS)
            | (int(bool(inertial)) << BIT_INERTIAL_TORQUE)
            | (int(bool(callables)) << BIT_CALLABLES)
            | (int(bool(wheel_torques)) << BIT_WHEEL_TORQUES)
            | (int(not motor_power) << BIT_NO_MOTOR_POWER)
            | (int(not dissipation) << BIT_NO_DISSIPATION) | (int(devices > 0) << BIT_DEVICES)
            | (int(bool(gg) and bool(elliptic)) << BIT_ELLIPTIC)
            | (int(bool(gg) and bool(j2)) << BIT_J2)
            | (device_states << DEVICE_STATES_SHIFT) | (devices << DEVICES_SHIFT))


def describe(structure):
    """A structure code decoded: ``{"wheels": n, "cmgs": n, "fuel": bool, ...}`` (one entry per
    field of :func:`structure_code`, plus the two diagonal bits)."""
    bits = {name[4:].lower(): bool((structure >> value) & 1) for name, value in globals().items()
            if name.startswith("BIT_")}
    return {"wheels": structure & 0xFF, "cmgs": (structure >> CMG_SHIFT) & 0xFF,
            "device_count": (structure >> DEVICES_SHIFT) & 0xFF,
            "device_states": (structure >> DEVICE_STATES_SHIFT) & 0xFF, **bits}


@kernel
def structure_wheels(structure):
    return structure & 0xFF


@kernel
def structure_cmgs(structure):
    return (structure >> CMG_SHIFT) & 0xFF


@kernel
def structure_fuel(structure):
    return (structure >> BIT_FUEL) & 1


@kernel
def structure_gg(structure):
    return (structure >> BIT_GRAVITY_GRADIENT) & 1


@kernel
def structure_elliptic(structure):
    return (structure >> BIT_ELLIPTIC) & 1


@kernel
def structure_j2(structure):
    return (structure >> BIT_J2) & 1


@kernel
def structure_orbit(structure):
    """0 without gravity gradient, 1 on a circular orbit, 2 on an elliptic one, 3 with the J2
    drift (the right-hand side then computes the nadir itself)."""
    if (structure >> BIT_J2) & 1:
        return 3 * ((structure >> BIT_GRAVITY_GRADIENT) & 1)
    return ((structure >> BIT_GRAVITY_GRADIENT) & 1) * (1 + ((structure >> BIT_ELLIPTIC) & 1))


@kernel
def structure_acc(structure):
    return (structure >> BIT_ACCUMULATORS) & 1


@kernel
def structure_inertial(structure):
    return (structure >> BIT_INERTIAL_TORQUE) & 1


@kernel
def structure_rotating(structure):
    """1 if the right-hand side needs C_BN (an inertial torque or the gravity gradient)."""
    return ((structure >> BIT_GRAVITY_GRADIENT) & 1) | ((structure >> BIT_INERTIAL_TORQUE) & 1)


@kernel
def structure_work(structure):
    """Index of the first energy-budget accumulator (:attr:`StateLayout.work`; the state's
    length without the accumulators)."""
    return (WHEELS + (structure & 0xFF) + ((structure >> CMG_SHIFT) & 0xFF)
            + 3 * ((structure >> BIT_FUEL) & 1) + ((structure >> DEVICE_STATES_SHIFT) & 0xFF))


@kernel
def structure_size(structure):
    """Length of the state vector of a model structure (a compile-time constant in the kernels)."""
    return (WHEELS + (structure & 0xFF) + ((structure >> CMG_SHIFT) & 0xFF)
            + 3 * ((structure >> BIT_FUEL) & 1) + ((structure >> DEVICE_STATES_SHIFT) & 0xFF)
            + 3 * ((structure >> BIT_ACCUMULATORS) & 1))


def size_of_structure(structure):
    """:func:`structure_size` in plain Python (for code generation at compile time)."""
    return StateLayout.of(structure).size


@intrinsic
def state_alloca(typingctx, structure):
    """A pointer to ``structure_size(structure)`` uninitialised float64 on the calling kernel's
    stack, for a literal ``structure`` only.

    Wrapped as ``numba.carray(state_alloca(structure), (ny,))`` it is a scratch array with a
    compile-time length in the entry block, which LLVM keeps in registers (SROA) where a heap
    array (``np.empty``) stays in memory: RK4 on the rigid body in principal axes ran 10 %
    faster. Valid only in the function that calls it (never return the array).
    """
    if not isinstance(structure, types.IntegerLiteral):
        return None
    n = size_of_structure(structure.literal_value)

    def codegen(context, builder, signature, args):
        return cgutils.alloca_once(builder, context.get_value_type(types.float64), size=n)

    return types.CPointer(types.float64)(structure), codegen


# (ignore: numba.config sets its options at import, by name, unseen by mypy)
if config.DISABLE_JIT:  # type: ignore[attr-defined]  # NUMBA_DISABLE_JIT=1: plain Python kernels
    # the latest scratch buffers, kept alive
    _SCRATCH: collections.deque[np.ndarray] = collections.deque(maxlen=256)

    def state_alloca(structure):                    # noqa: F811  (the pure-Python twin)
        buf = np.empty(size_of_structure(structure))
        _SCRATCH.append(buf)
        return buf.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


@kernel
def structure_callables(structure):
    """1 if some wheel's torque is a compiled callable."""
    return (structure >> BIT_CALLABLES) & 1


@kernel
def structure_wheel_torques(structure):
    """1 if some torque-law wheel has friction or a commanded torque (0: all are free)."""
    return (structure >> BIT_WHEEL_TORQUES) & 1


@kernel
def structure_diagonal_inertia(structure):
    """1 if the inertia tensor is diagonal (the model is in principal axes)."""
    return (structure >> BIT_DIAGONAL_INERTIA) & 1


@kernel
def structure_diagonal_mass(structure):
    """1 if the inverse effective mass matrix is diagonal."""
    return (structure >> BIT_DIAGONAL_MASS) & 1


@kernel
def structure_acc_live(structure, j):
    """0 if state ``j`` is an accumulator whose integrand is identically 0 in this model structure
    (motor work without powered devices, dissipation without friction or fuel), else 1; with a
    literal structure and unrolled loops a compile-time constant."""
    if (structure >> BIT_ACCUMULATORS) & 1 == 0:
        return 1
    acc = structure_size(structure) - 3
    if j == acc and (structure >> BIT_NO_MOTOR_POWER) & 1 != 0:
        return 0
    if j == acc + 2 and (structure >> BIT_NO_DISSIPATION) & 1 != 0:
        return 0
    return 1


@kernel
def structure_devices(structure):
    """The number of devices of :mod:`polhode.models.interface` (0: none, the mass matrix is
    constant)."""
    return (structure >> DEVICES_SHIFT) & 0xFF


@intrinsic
def pointer_at(typingctx, array, index):
    """A pointer to ``array[index]`` of a contiguous float64 array (no bounds check), to hand a
    buffer to a compiled device function (:mod:`polhode.models.interface`)."""
    if not (isinstance(array, types.Array) and array.dtype == types.float64
            and array.layout == "C"):
        return None

    def codegen(context, builder, signature, args):
        arr = cgutils.create_struct_proxy(signature.args[0])(context, builder, value=args[0])
        return builder.gep(arr.data, [args[1]])

    return types.CPointer(types.float64)(array, index), codegen
