"""The one assessment of a design: its operating mode, its verdicts ranked by fidelity, each
with the model and the motion it is about, its margin, its time constant and its confirming
simulations (:mod:`.verdict` for the ranking and the confirmation rule, :mod:`.analyses` for
the analyses of each mode). The report, ``polhode assess`` and the notebook render it.

* :mod:`.description`: the spacecraft description TOML (mass properties or parts, spin, rotor,
  damper, devices, orbit, thruster), checked key by key.
* :mod:`.simulations`: the confirming runs of the full nonlinear model.
* :mod:`.margins`: margins and time constants.
"""
from __future__ import annotations

from .analyses import assess, mode_of
from .verdict import FIDELITY, MODES, Assessment, Confirmation, Verdict

__all__ = ["assess", "mode_of", "Assessment", "Verdict", "Confirmation", "FIDELITY", "MODES"]
