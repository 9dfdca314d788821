"""Progress of a long batch: a bar with rate and time left, on an interactive stderr only.

Uses tqdm when it is installed, else a one-line ``\\r`` status on stderr. ``enabled=None``
(the default of every batch call) shows it only when stderr is a terminal; ``False`` (the CLI's
``--quiet``) never does.
"""
from __future__ import annotations

import sys
import time


def wanted(enabled, stream=None):
    """Whether to show progress: ``enabled`` if given, else only on an interactive stream."""
    if enabled is not None:
        return bool(enabled)
    stream = sys.stderr if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty and isatty())
    except (ValueError, OSError):       # closed or detached stream
        return False


def _clock(seconds):
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h:d}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


class Progress:
    """Count finished runs out of ``total``; ``update(n)`` after each chunk; ``close()``."""

    def __init__(self, total, *, enabled=None, desc="batch", initial=0, stream=None,
                 unit="run"):
        self.total = int(total)
        self.done = int(initial)
        self.stream = sys.stderr if stream is None else stream
        self.enabled = wanted(enabled, self.stream)
        self.desc = desc
        self.unit = unit
        self._t0 = time.perf_counter()
        self._start_done = self.done
        self._bar = None
        if self.enabled:
            try:
                from tqdm import tqdm
            except ImportError:
                tqdm = None
            if tqdm is not None:
                self._bar = tqdm(total=self.total, initial=self.done, desc=desc, unit=unit,
                                 file=self.stream, dynamic_ncols=True, smoothing=0.1)
            else:
                self._line()

    def update(self, n):
        self.done += int(n)
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.update(int(n))
        else:
            self._line()

    def _line(self):
        elapsed = time.perf_counter() - self._t0
        new = self.done - self._start_done
        rate = new / elapsed if elapsed > 0 and new > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else float("nan")
        pct = 100.0 * self.done / self.total if self.total else 100.0
        eta = _clock(left) if left == left else "--:--"
        self.stream.write(f"\r{self.desc}: {self.done}/{self.total} {self.unit}s ({pct:5.1f}%), "
                          f"{f'{rate:,.0f}' if rate >= 100 else f'{rate:.3g}'} {self.unit}s/s, "
                          f"{eta} left ")
        self.stream.flush()

    def close(self):
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.close()
        else:
            self.stream.write(f"\r{self.desc}: {self.done}/{self.total} runs in "
                              f"{_clock(time.perf_counter() - self._t0)}\n")
            self.stream.flush()
