"""Writing the CLI's output files: directories and JSON, atomically."""
from __future__ import annotations

import json
import os


def out_dir(path):
    os.makedirs(path, exist_ok=True)
    return path


def write_json(path, obj):
    from ..trajectory import atomic_write

    def write(p):
        with open(p, "w") as f:
            json.dump(obj, f, indent=2, sort_keys=False)
            f.write("\n")
    atomic_write(path, write)
