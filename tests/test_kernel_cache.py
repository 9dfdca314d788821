"""The kernel cache (polhode._kernel_cache): keyed on the version and every kernel source, so an
edit in one module is seen by a kernel of another module that calls it (numba's own cache stamps
only the caller's file and would load the old machine code)."""
from __future__ import annotations

import ast
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import polhode
from polhode import _kernel_cache as KC

CALLEE = '''
from .._jit import kernel

SCALE = {scale}


@kernel
def scaled(x):
    return SCALE * x
'''

CALLER = '''
from .._jit import kernel
from .probe_callee import scaled


@kernel
def probe(x):
    return scaled(x) + 1.0
'''

RUN = textwrap.dedent('''
    from polhode.core.probe_caller import probe
    from polhode import _kernel_cache
    print(probe(1.0), sum(probe.stats.cache_hits.values()), _kernel_cache.cache_dir())
''')


def _run(root, cache):
    env = dict(os.environ, PYTHONPATH=str(root), POLHODE_CACHE_DIR=str(cache))
    env.pop("NUMBA_DISABLE_JIT", None)
    out = subprocess.run([sys.executable, "-c", RUN], capture_output=True, text=True, env=env,
                         timeout=300, cwd=root, check=True).stdout.split()
    return float(out[0]), int(out[1]), out[2]


def test_an_edit_in_another_module_is_compiled_not_loaded_stale(tmp_path):
    """Caller and callee in two kernel modules of a copy of the package: run, run again (a cache
    hit), edit the callee's constant, run: the new value, from a new cache directory."""
    root = tmp_path / "src"
    shutil.copytree(Path(polhode.__file__).parent, root / "polhode",
                    ignore=shutil.ignore_patterns("__pycache__"))
    core = root / "polhode" / "core"
    (core / "probe_callee.py").write_text(CALLEE.format(scale=2.0))
    (core / "probe_caller.py").write_text(CALLER)
    cache = tmp_path / "cache"

    value, hits, first_dir = _run(root, cache)
    assert value == 3.0 and hits == 0                  # compiled
    value, hits, same_dir = _run(root, cache)
    assert value == 3.0 and hits == 1 and same_dir == first_dir   # loaded from the cache

    (core / "probe_callee.py").write_text(CALLEE.format(scale=5.0))   # only the callee changes
    value, hits, new_dir = _run(root, cache)
    assert value == 6.0 and hits == 0 and new_dir != first_dir

    (core / "probe_callee.py").write_text(CALLEE.format(scale=2.0))   # back: the old key again
    value, hits, back_dir = _run(root, cache)
    assert value == 3.0 and hits == 1 and back_dir == first_dir


def test_the_key_names_the_versions_and_covers_the_kernel_sources_only():
    import numba

    key = KC.source_key()
    assert key.startswith(f"{polhode.__version__}-numba{numba.__version__}-")
    files = {f.relative_to(Path(polhode.__file__).parent).as_posix() for f in KC.kernel_sources()}
    assert {"_jit.py", "_kernel_cache.py", "_validate.py", "constants.py", "core/layout.py",
            "integrators/rk4.py", "models/equations.py", "models/wheel.py"} <= files
    assert not any(f.startswith(("report/", "cli")) for f in files)


PACKAGE = Path(polhode.__file__).parent


def _polhode_imports(rel, tree):
    """The polhode modules that the file ``rel`` (relative to the package) imports, as paths."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name.replace(".", "/")[len("polhode/"):] for a in node.names
                        if a.name.split(".")[0] == "polhode")
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            if node.module.split(".")[0] == "polhode":
                yield node.module.replace(".", "/")[len("polhode/"):]
        elif isinstance(node, ast.ImportFrom):
            parts = list(rel.parent.parts)
            base = parts[:len(parts) - (node.level - 1)] + (node.module.split(".")
                                                              if node.module else [])
            if node.module:
                yield "/".join(base)
                # ``from ..core import layout``: the names may be modules of that package
                yield from ("/".join(base + [a.name]) for a in node.names
                            if (PACKAGE / "/".join(base + [a.name])).with_suffix(".py").is_file())
            else:
                yield from ("/".join(base + [a.name]) for a in node.names)


def test_kernel_sources_import_no_other_polhode_module():
    """A constant a kernel reads is frozen into its machine code: every polhode module a kernel
    source imports must be a kernel source itself (so that it is in the key)."""
    pkg = Path(polhode.__file__).parent
    for f in KC.kernel_sources():
        rel = f.relative_to(pkg)
        for name in _polhode_imports(rel, ast.parse(f.read_text())):
            path = pkg / name / "__init__.py" if (pkg / name).is_dir() else pkg / f"{name}.py"
            assert KC.is_kernel_source(str(path)), (
                f"{rel} imports polhode module {name!r}, which is not a kernel source")


def test_a_kernel_outside_the_kernel_sources_is_refused():
    from numba import njit

    def outside(x):
        return x

    with pytest.raises(ValueError, match="kernels live in polhode"):
        KC.attach(njit(cache=False)(outside))


def test_an_unwritable_root_falls_through_to_the_next(tmp_path, monkeypatch):
    blocked = tmp_path / "file"
    blocked.write_text("not a directory")
    monkeypatch.setenv("POLHODE_CACHE_DIR", str(blocked))
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    KC.cache_dir.cache_clear()
    try:
        assert KC.cache_dir() == tmp_path / "numba" / "polhode" / KC.source_key()
    finally:
        KC.cache_dir.cache_clear()
