"""A verdict and the assessment that ranks them: the data every face renders.

A :class:`Verdict` says what one analysis concludes about one motion of one model: the motion
(in words), the model (in words), the verdict, its margin, its time constant with its sense, the
formula's source, and the simulations that confirm it or not. An :class:`Assessment` holds the
design's operating mode and its verdicts ranked by fidelity (:data:`FIDELITY`); its first verdict
is *the* verdict of the design. The report's summary, ``polhode assess`` and the notebook render
an assessment and decide nothing themselves.

Ranking (docs/report.md, "How the verdict is chosen"): the full model with every device of the
design, on its actual orbit, with the rotor at its speed, linearised or by Floquet theory, first
(:data:`FULL`); quasi-rigid estimates (the energy-sink method) next (:data:`ESTIMATE`); the rigid
closed forms of the lecture after (:data:`CLOSED_FORM`); anything about a device the design does
not have last (:data:`HYPOTHETICAL`), never first. Within a rank the order is that of the
analyses' list.

Confirmation rule: a simulation of the full nonlinear model from a small perturbation of the
motion (and from the design's own initial state where that differs) has an outcome ("decays",
"bounded", "grows", or for a periodic motion "bounded" / "departed"); a verdict predicts one
(asymptotically stable: decays; marginally stable: bounded; unstable: grows or departed), and
``confirms`` is True exactly when they agree, False when they contradict, None when the run
could not tell (a bounded run under a slow predicted growth or decay).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .._json import jsonable

#: Fidelity ranks, best first.
FULL = 0
ESTIMATE = 1
CLOSED_FORM = 2
HYPOTHETICAL = 3
FIDELITY = {FULL: "full model as specified", ESTIMATE: "quasi-rigid estimate",
            CLOSED_FORM: "closed form (rigid, linear)", HYPOTHETICAL: "hypothetical device"}

#: The operating modes an assessment recognises, and their words.
MODES = {
    "inertial_spin": "spinning in inertial space (torque-free)",
    "dual_spin": "dual spin (a rotor on the spin axis)",
    "earth_pointing": "Earth-pointing under gravity gradient",
    "momentum_bias": "momentum-bias Earth pointer (a wheel under gravity gradient)",
    "spinning_in_orbit": "spinning satellite in gravity gradient",
    "none": "no operating point (neither a spin nor an orbit)",
}

#: What each verdict word predicts a simulation does.
PREDICTS = {"asymptotically stable": "decays", "stable": "decays",
            "marginally stable": "bounded", "unstable": "grows",
            "stable (periodic)": "bounded", "unstable (periodic)": "departed",
            "no libration": "departed"}


def stable_word(verdict):
    """True for a stable verdict, False for an unstable one, None otherwise."""
    if verdict in ("asymptotically stable", "stable", "marginally stable", "stable (periodic)"):
        return True
    if verdict in ("unstable", "unstable (periodic)", "no libration"):
        return False
    return None


def agrees(predicted, outcome):
    """``confirms``: True when a run's ``outcome`` is the ``predicted`` one, False when it
    contradicts it, None when it cannot tell (nothing predicted, an inconclusive run, or a
    bounded run under a predicted growth, departure or decay slower than the run).

    >>> agrees("grows", "grows"), agrees("bounded", "grows"), agrees("decays", "bounded")
    (True, False, None)
    """
    if predicted is None or outcome in (None, "inconclusive"):
        return None
    if outcome == predicted:
        return True
    if outcome == "bounded" and predicted in ("grows", "decays", "departed"):
        return None
    return False


@dataclass
class Confirmation:
    """A nonlinear simulation run to confirm a verdict: ``what`` it started from (words),
    ``outcome`` ("decays", "bounded", "grows", "departed", "inconclusive"), ``predicted`` (the
    verdict's), ``confirms`` (:func:`agrees`), ``detail`` (numbers in words) and ``numbers``
    (JSON-able)."""

    what: str
    outcome: str
    predicted: str | None
    detail: str = ""
    numbers: dict = field(default_factory=dict)
    view: str | None = None

    @property
    def confirms(self):
        return agrees(self.predicted, self.outcome)

    def to_dict(self):
        return {"what": self.what, "outcome": self.outcome, "predicted": self.predicted,
                "confirms": self.confirms, "detail": self.detail, "numbers": self.numbers,
                "view": self.view}


@dataclass
class Verdict:
    """One analysis' conclusion (module docstring).

    ``time_constant`` in s: positive for a motion that decays as ``exp(-t / tau)``, negative
    for one that grows, None for neither (undamped, or not a linear mode)."""

    key: str
    verdict: str
    motion: str
    model: str
    fidelity: int
    source: str
    margin: float | None = None
    margin_text: str | None = None
    time_constant: float | None = None
    hypothetical: bool = False
    confirmations: list = field(default_factory=list)
    details: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    @property
    def stable(self):
        return stable_word(self.verdict)

    @property
    def predicts(self):
        return PREDICTS.get(self.verdict)

    @property
    def time_constant_text(self):
        tau = self.time_constant
        if tau is None or not math.isfinite(tau):
            return None
        return f"{'decays' if tau > 0 else 'grows'}, e-folding time {abs(tau):.4g} s"

    @property
    def confirms(self):
        """True when every confirming run that could tell agrees (and one did), False when
        one contradicts, None when none could tell or none ran."""
        c = [x.confirms for x in self.confirmations]
        if any(v is False for v in c):
            return False
        return True if any(v is True for v in c) else None

    def confirm(self, what, outcome, detail="", numbers=None, view=None):
        """Add a confirming run's outcome (module docstring)."""
        self.confirmations.append(Confirmation(what, outcome, self.predicts, detail,
                                               dict(numbers or {}), view))

    def line(self):
        """The verdict in one line: verdict, margin, time constant."""
        parts = [self.verdict]
        if self.margin_text:
            parts.append(f"margin {self.margin_text}")
        if self.time_constant_text:
            parts.append(self.time_constant_text)
        return "; ".join(parts)

    def to_dict(self):
        return {"key": self.key, "verdict": self.verdict, "stable": self.stable,
                "motion": self.motion, "model": self.model, "fidelity": self.fidelity,
                "fidelity_text": FIDELITY[self.fidelity], "source": self.source,
                "margin": self.margin, "margin_text": self.margin_text,
                "time_constant_s": self.time_constant,
                "time_constant_text": self.time_constant_text,
                "hypothetical": self.hypothetical, "predicts": self.predicts,
                "confirms": self.confirms,
                "confirmations": [c.to_dict() for c in self.confirmations],
                "details": self.details, "notes": list(self.notes)}


@dataclass
class Assessment:
    """The design's operating ``mode`` (a key of :data:`MODES`), its ``verdicts`` ranked
    (module docstring), ``other`` analyses of motions that are not the design's (an
    Earth-pointing attitude of a spinner, say: shown, never its verdict), the
    ``disagreements`` between verdicts on the same motion (words: which to trust and why) and
    ``notes``."""

    name: str
    mode: str
    verdicts: list
    other: list = field(default_factory=list)
    disagreements: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    timing_s: dict = field(default_factory=dict)
    #: what the faces draw beside the verdicts (the analyses' own results, the confirming
    #: runs by key, the description judged): not part of the JSON
    extras: dict = field(default_factory=dict)
    runs: dict = field(default_factory=dict)
    description: object = None

    def __post_init__(self):
        self.verdicts = sorted(self.verdicts, key=lambda v: v.fidelity)   # stable sort

    @property
    def mode_text(self):
        return MODES[self.mode]

    @property
    def top(self):
        """The design's verdict: the first of the ranking (None without an operating point)."""
        return self.verdicts[0] if self.verdicts else None

    def to_dict(self):
        """Strict JSON (numbers, lists, dicts; None for non-finite values)."""
        top = self.top
        return jsonable({"name": self.name, "mode": self.mode, "mode_text": self.mode_text,
                         "verdict": None if top is None else top.to_dict(),
                         "verdicts": [v.to_dict() for v in self.verdicts],
                         "other": [v.to_dict() for v in self.other],
                         "disagreements": list(self.disagreements),
                         "notes": list(self.notes)})

    def text(self):
        """A few lines for the command line: the verdict, its margin and time constant, the
        motion and model it is about, its confirmation and any disagreement."""
        top = self.top
        lines = [f"{self.name}: {self.mode_text}"]
        if top is None:
            lines.append("no verdict: " + "; ".join(self.notes))
            return "\n".join(lines)
        lines.append(f"verdict: {top.line()}")
        lines.append(f"  motion: {top.motion}")
        lines.append(f"  model:  {top.model} ({FIDELITY[top.fidelity]})")
        conf = {True: "confirmed", False: "CONTRADICTED", None: "not confirmed"}[top.confirms]
        runs = "; ".join(f"{c.what}: {c.outcome}" for c in top.confirmations)
        lines.append(f"  simulation: {conf}" + (f" ({runs})" if runs else ""))
        lines += [f"  disagreement: {d}" for d in self.disagreements]
        return "\n".join(lines)

    def __repr__(self):
        return self.text()
