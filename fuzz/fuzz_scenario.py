"""Coverage-guided fuzzing of the scenario parser with atheris (libFuzzer for Python).

Property: for ANY byte string, ``polhode.scenario.loads`` either returns a Scenario whose
spacecraft and initial state pass polhode's own validation, or raises ``ScenarioError`` (a
ValueError naming the key path or the TOML line). Any other exception is a bug and crashes the
fuzzer with the input saved as ``crash-*``.

    python fuzz/fuzz_scenario.py -max_total_time=60 fuzz/corpus
"""
from __future__ import annotations

import inspect
import os
import sys

import atheris

from polhode import _validate, attitude, planning, scenario, spacecraft, units

# Instrument the pure-Python input surface only (its functions and methods): numba kernels
# elsewhere in polhode must keep their original bytecode to stay compilable.
for _mod in (scenario, units, _validate, spacecraft, attitude):
    for _name, _obj in list(vars(_mod).items()):
        if inspect.isfunction(_obj) and _obj.__module__ == _mod.__name__:
            setattr(_mod, _name, atheris.instrument_func(_obj))
        elif inspect.isclass(_obj) and _obj.__module__ == _mod.__name__:
            for _m, _f in list(vars(_obj).items()):
                if inspect.isfunction(_f):
                    setattr(_obj, _m, atheris.instrument_func(_f))


def one_input(data: bytes):
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return
    try:
        scen = scenario.loads(text, "fuzz")
    except scenario.ScenarioError:
        return
    # a scenario that parsed must describe a valid model: building its compiled form and the
    # initial state may not fail
    planning.pack(scen.spacecraft)
    scen.spacecraft.initial_state(scen.q0, scen.omega0)


def main():
    seeds = os.path.join(os.path.dirname(__file__), "..", "examples")
    corpus = [a for a in sys.argv[1:] if not a.startswith("-")]
    if corpus:
        os.makedirs(corpus[0], exist_ok=True)
        for name in os.listdir(seeds):
            if name.endswith(".toml"):
                with open(os.path.join(seeds, name), "rb") as f, \
                        open(os.path.join(corpus[0], name), "wb") as g:
                    g.write(f.read())
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
