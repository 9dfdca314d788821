"""A bounded run of the coverage-guided scenario fuzzer (atheris), when atheris is installed."""
import os
import subprocess
import sys

import pytest

FUZZ = os.path.join(os.path.dirname(__file__), "..", "fuzz", "fuzz_scenario.py")


@pytest.mark.slow
def test_scenario_parser_survives_fuzzing(tmp_path):
    pytest.importorskip("atheris")
    seconds = int(os.environ.get("POLHODE_FUZZ_SECONDS", "60"))
    r = subprocess.run([sys.executable, FUZZ, f"-max_total_time={seconds}",
                        "-print_final_stats=1", str(tmp_path / "corpus")],
                       capture_output=True, text=True, timeout=seconds + 240, cwd=tmp_path)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-3000:]
    runs = [ln for ln in out.splitlines() if ln.startswith("stat::number_of_executed_units")]
    assert runs and int(runs[0].split(":")[-1]) > 1000, out[-2000:]
