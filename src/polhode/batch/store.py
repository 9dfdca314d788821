"""A campaign store: a directory of finished chunks and a manifest, so campaigns resume.

Layout of ``store/``::

    manifest.json        format, campaign digest (SHA-256 of all inputs), runs, chunk size
    chunk-000000.npz     per-run arrays of runs [start, stop), with the digest and the range
    chunk-000001.npz     ...

Every file is written to a temporary name in the same directory and renamed onto its final name
(``os.replace``, atomic on POSIX), so a kill at any moment leaves either the complete file or
none. On resume a chunk is used only if it opens, carries the campaign's digest and covers the
expected range; anything else is recomputed. A store holding another campaign is refused.
"""
from __future__ import annotations

import json
import os
from typing import Any

import numpy as np

from ..trajectory import atomic_write

FORMAT = "polhode-batch-store/1"
MANIFEST = "manifest.json"


def chunk_path(root, index):
    return os.path.join(root, f"chunk-{index:06d}.npz")


class Store:
    """The store directory ``root`` for the campaign with ``digest`` (see module docstring)."""

    def __init__(self, root, digest, n_runs, chunk_size, description=None):
        self.root = os.fspath(root)
        self.digest = digest
        self.n_runs = int(n_runs)
        self.chunk_size = int(chunk_size)
        self.description = description or {}

    @classmethod
    def open(cls, root, digest, n_runs, chunk_size=None, description=None, *, default_chunk):
        """Open (or create) the store at ``root`` for this campaign.

        ``chunk_size=None`` takes the size recorded by an existing store (``default_chunk`` for a
        new one). Raises ``ValueError`` naming ``store`` if the directory holds a different
        campaign, another chunk size, or something that is not a polhode store.
        """
        root = os.fspath(root)
        if os.path.exists(root) and not os.path.isdir(root):
            raise ValueError(f"store: {root!r} exists and is not a directory")
        path = os.path.join(root, MANIFEST)
        if os.path.exists(path):
            try:
                with open(path) as f:
                    man = json.load(f)
            except (OSError, ValueError) as exc:
                raise ValueError(f"store: cannot read {path!r} ({exc}); not a polhode campaign "
                                 "store") from None
            if man.get("format") != FORMAT:
                raise ValueError(f"store: {root!r} is not a polhode campaign store "
                                 f"(format {man.get('format')!r}, expected {FORMAT!r})")
            if man.get("campaign") != digest:
                raise ValueError(
                    f"store: {root!r} holds a different campaign (inputs hash "
                    f"{str(man.get('campaign'))[:16]}..., this campaign {digest[:16]}...: "
                    f"{_differences(man.get('inputs', {}), description or {})}); use another "
                    "directory, or delete it to start over")
            if man.get("n_runs") != n_runs:
                raise ValueError(f"store: {root!r} has {man.get('n_runs')} runs, this campaign "
                                 f"{n_runs}")
            stored = int(man["chunk_size"])
            if chunk_size is not None and int(chunk_size) != stored:
                raise ValueError(f"store: {root!r} was made with chunk_size={stored}; resume with "
                                 f"that chunk size (or chunk_size=None), not {chunk_size}")
            return cls(root, digest, n_runs, stored, man.get("inputs"))
        if os.path.isdir(root) and any(n.startswith("chunk-") for n in os.listdir(root)):
            raise ValueError(f"store: {root!r} has chunk files but no {MANIFEST}; not resuming "
                             "from it")
        store = cls(root, digest, n_runs, chunk_size or default_chunk, description)
        os.makedirs(root, exist_ok=True)
        man = {"format": FORMAT, "campaign": digest, "n_runs": store.n_runs,
               "chunk_size": store.chunk_size, "n_chunks": store.n_chunks,
               "inputs": store.description}
        _write_json(path, man)
        return store

    @property
    def n_chunks(self):
        return -(-self.n_runs // self.chunk_size)

    def bounds(self, index):
        start = index * self.chunk_size
        return start, min(start + self.chunk_size, self.n_runs)

    def load(self, index):
        """The arrays of chunk ``index``, or None if it is missing, unreadable or foreign."""
        path = chunk_path(self.root, index)
        if not os.path.exists(path):
            return None
        try:
            with np.load(path, allow_pickle=False) as z:
                if (str(z["campaign"]) != self.digest
                        or (int(z["start"]), int(z["stop"])) != self.bounds(index)):
                    return None
                return {k: z[k] for k in z.files if k not in ("campaign", "start", "stop")}
        except (OSError, ValueError, KeyError, EOFError):
            return None

    def save(self, index, arrays):
        """Write chunk ``index`` atomically (temporary file + ``os.replace``)."""
        start, stop = self.bounds(index)
        # (Any: mypy matches the values of a ** dict against savez's allow_pickle too)
        payload: dict[str, Any] = dict(arrays, campaign=np.array(self.digest),
                                       start=np.array(start), stop=np.array(stop))
        atomic_write(chunk_path(self.root, index), lambda p: np.savez(p, **payload))

    def done(self):
        """Indices of the chunks already stored and valid."""
        return [i for i in range(self.n_chunks) if self.load(i) is not None]


def _write_json(path, obj):
    def write(p):
        with open(p, "w") as f:
            json.dump(obj, f, indent=2)
            f.write("\n")
    atomic_write(path, write)


def _differences(old, new):
    keys = [k for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)]
    if not keys:
        return "the inputs differ in their arrays"
    return "differs in " + ", ".join(keys[:6])
