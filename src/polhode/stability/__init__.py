"""Analytic stability criteria of the lecture (slides 25-59).

* :func:`principal_spin`: torque-free spin about a principal axis, rigid body (slide 26) and
  energy sink / major-axis rule (slides 27-29, 33-35).
* :func:`dual_spin`: spin with a rotor at constant relative speed; stable rotor-speed ranges,
  rigid (slide 32) and energy sink (slides 33-38, the lecture's Examples I and II).
* :func:`gravity_gradient`, :func:`gravity_gradient_orientations` and the ``k_plane_*`` helpers:
  gravity-gradient stability on a circular orbit (slides 47-59, Fig. 6.9).
* :func:`linearize`: complex-step Jacobian of the full simulation model at any (relative)
  equilibrium, which confirms every analytic verdict above numerically.
* :func:`constant_torque`: axisymmetric spinner under a constant transverse torque, the
  epicycloid of slides 40-46.
* :func:`tune_damper`: the nutation time constant against one parameter of a damper (a device
  of the model interface), and the value that makes it shortest.
* :func:`energy_sink_time_constant`: the nutation time constant by the quasi-rigid energy-sink
  method for the spacecraft's own dampers, beside the linearised full model's.
* :func:`floquet`: the Floquet multipliers of a periodic motion of the full model (a damper on
  a dual spinner's rotor; a gravity-gradient satellite on an elliptic orbit, with its attitude
  in the state), where :func:`linearize` needs an equilibrium.
* :func:`pitch_libration`, :func:`pitch_periodic_solutions`, :func:`pitch_chart`: the periodic
  pitch librations on an elliptic orbit, their Floquet multipliers and the (e, K) stability
  chart (:mod:`~polhode.stability.elliptic_pitch`); :func:`roll_yaw_elliptic`,
  :func:`roll_yaw_chart`: roll and yaw about that libration, the (k1, k3) chart for a given
  eccentricity (:mod:`~polhode.stability.elliptic_roll_yaw`).
* :func:`momentum_bias`, :func:`minimum_bias`, :func:`momentum_bias_stable`,
  :func:`momentum_bias_orientations`: gravity-gradient stability with a constant-speed pitch
  wheel (:mod:`~polhode.stability.momentum_bias`).
* :func:`spinning_satellite`, :func:`spinning_satellite_stable`: an axisymmetric satellite
  spinning about the orbit normal (Thomson 1962; :mod:`~polhode.stability.spinning_satellite`).

Every function takes principal moments (kg m^2) and SI rates, validates its input, and returns a
frozen dataclass with a readable ``repr``, ``_repr_markdown_`` and ``to_dict()``.
See ``docs/models/stability.md``.
"""
from __future__ import annotations

from .damper_tuning import DamperTuning, nutation_time_constant, tune_damper
from .dual_spin_criteria import DualSpinPoint, DualSpinResult, dual_spin
from .elliptic_pitch import (
    AlignedRelease,
    NoPitchLibration,
    PitchChart,
    PitchSolution,
    aligned_release,
    monodromy_verdict,
    pitch_chart,
    pitch_libration,
    pitch_periodic_solutions,
)
from .elliptic_roll_yaw import RollYawChart, RollYawElliptic, roll_yaw_chart, roll_yaw_elliptic
from .energy_sink import EnergySinkResult, energy_sink_time_constant
from .floquet import FloquetResult, floquet
from .gravity_gradient_regions import (
    CONDITIONS,
    MU_EARTH,
    REGION_DEBRA_DELP,
    REGION_LAGRANGE,
    REGION_NAMES,
    REGION_UNSTABLE,
    GravityGradientOrientation,
    GravityGradientOrientations,
    GravityGradientResult,
    gravity_gradient,
    gravity_gradient_orientations,
    k_plane_admissible,
    k_plane_boundaries,
    k_plane_conditions,
    k_plane_region,
    moments_from_k,
    roll_yaw_matrix,
    roll_yaw_roots,
)
from .gyroscopic_stiffness import ConstantTorqueResult, constant_torque, gyroscopic_amplitudes
from .linearization import Linearization, linearize
from .momentum_bias import (
    MinimumBias,
    MomentumBiasOrientation,
    MomentumBiasResult,
    minimum_bias,
    momentum_bias,
    momentum_bias_orientations,
    momentum_bias_stable,
)
from .principal import PrincipalSpinResult, principal_spin, transverse_stiffness
from .spinning_satellite import (
    SpinningSatelliteResult,
    spinning_satellite,
    spinning_satellite_stable,
)

__all__ = [
    "CONDITIONS", "MU_EARTH", "REGION_DEBRA_DELP", "REGION_LAGRANGE", "REGION_NAMES",
    "REGION_UNSTABLE",
    "ConstantTorqueResult", "DualSpinPoint", "DualSpinResult", "GravityGradientOrientation",
    "GravityGradientOrientations", "GravityGradientResult", "PrincipalSpinResult",
    "constant_torque", "dual_spin", "gravity_gradient", "gravity_gradient_orientations",
    "gyroscopic_amplitudes", "k_plane_admissible", "k_plane_boundaries", "k_plane_conditions",
    "k_plane_region", "moments_from_k", "principal_spin", "roll_yaw_matrix", "roll_yaw_roots",
    "transverse_stiffness", "Linearization", "linearize", "DamperTuning", "tune_damper",
    "nutation_time_constant", "EnergySinkResult", "energy_sink_time_constant",
    "FloquetResult", "floquet", "PitchChart", "PitchSolution", "pitch_chart", "pitch_libration",
    "AlignedRelease", "NoPitchLibration", "aligned_release", "monodromy_verdict",
    "pitch_periodic_solutions", "MinimumBias", "MomentumBiasOrientation", "MomentumBiasResult",
    "minimum_bias", "momentum_bias", "momentum_bias_orientations", "momentum_bias_stable",
    "SpinningSatelliteResult", "spinning_satellite", "spinning_satellite_stable",
    "RollYawChart", "RollYawElliptic", "roll_yaw_chart", "roll_yaw_elliptic",
]
