"""Progress of a fit made of several optimisations (body parts): one bar, one time left for the whole fit.

On a terminal a tqdm bar redrawn in place; elsewhere (stderr redirected to a file, a SLURM log) one plain
line per update, at most every ``interval`` seconds and at the end of each part, so a log holds each
update once.
"""
from __future__ import annotations

import sys
import threading
import time
from typing import IO, Sequence

__all__ = ["FitProgress"]


def _clock(seconds: float) -> str:
    seconds = max(0, int(round(seconds)))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:d}:{s:02d}"


class FitProgress:
    """Iterations of every part of a fit against their total; thread-safe (parts may be fitted concurrently).

    :param parts: the parts' names, in order (``part k/n`` counts in this order).
    :param iterations: each part's iteration budget (the bar's total is their sum).
    :param label: what is being fitted, e.g. ``"fit"``.
    :param file: where to write (default ``sys.stderr``).
    :param interval: seconds between two plain lines when ``file`` is not a terminal.
    :param tty: force the terminal (``True``) or plain-line (``False``) form; default: ``file.isatty()``.
    """

    def __init__(self, parts: Sequence[str], iterations: int | Sequence[int], label: str = "fit",
                 file: IO[str] | None = None, interval: float = 10.0, tty: bool | None = None):
        self.parts = list(parts)
        per = [int(iterations)] * len(self.parts) if isinstance(iterations, int) else [int(i) for i in iterations]
        self.budget = dict(zip(self.parts, per))
        self.total = sum(per)
        self.label = label
        self.file = file if file is not None else sys.stderr
        self.interval = float(interval)
        self.tty = bool(getattr(self.file, "isatty", lambda: False)()) if tty is None else bool(tty)
        self.done = {p: 0 for p in self.parts}
        self.finished: set[str] = set()
        self.running: list[str] = []
        self.nll: dict[str, float] = {}
        self._lock = threading.Lock()
        self._start = time.perf_counter()
        self._last_line = -float("inf")
        self._bar = None
        if self.tty:
            from tqdm.auto import tqdm

            self._bar = tqdm(total=self.total, desc=label, file=self.file, leave=False, dynamic_ncols=True)

    # ------------------------------------------------------------------ what parts report
    def start(self, part: str) -> None:
        """``part`` begins its optimisation."""
        with self._lock:
            self.running.append(part)
            self._show(force=not self.tty and self._last_line < 0)  # the first line says the fit began

    def update(self, part: str, n: int = 1, nll: float | None = None) -> None:
        """``part`` made ``n`` more iterations (never counted past its budget)."""
        with self._lock:
            n = max(0, min(int(n), self.budget[part] - self.done[part]))
            self.done[part] += n
            if nll is not None:
                self.nll[part] = float(nll)
            if self._bar is not None and n:
                self._bar.update(n)
            self._show()

    def finish(self, part: str) -> None:
        """``part`` is done: the rest of its budget (stopped early) is counted as done."""
        with self._lock:
            rest = self.budget[part] - self.done[part]
            self.done[part] = self.budget[part]
            if self._bar is not None and rest:
                self._bar.update(rest)
            self.finished.add(part)
            if part in self.running:
                self.running.remove(part)
            if self.tty:
                self._show()
            else:
                k, n = self.parts.index(part) + 1, len(self.parts)
                what = self.description() if n == 1 else f"{self.label} part {k}/{n} {part}".strip()
                self._print(self.line(f"{what} done"))

    def close(self) -> None:
        with self._lock:
            if self._bar is not None:
                self._bar.close()
                self._bar = None

    # ------------------------------------------------------------------ text
    def description(self) -> str:
        """``fit part 2/3 right_arm`` (or ``parts 1,2/3 left_arm, right_arm`` while several run)."""
        n = len(self.parts)
        if n == 1:
            return f"{self.label} {self.parts[0]}".strip()
        shown = self.running or [p for p in self.parts if p not in self.finished][:1] or self.parts[-1:]
        index = ",".join(str(self.parts.index(p) + 1) for p in shown)
        word = "part" if len(shown) == 1 else "parts"
        return f"{self.label} {word} {index}/{n} {', '.join(shown)}"

    def seconds_left(self) -> float | None:
        done = sum(self.done.values())
        if not done:
            return None
        elapsed = time.perf_counter() - self._start
        return elapsed * (self.total - done) / done

    def line(self, description: str | None = None) -> str:
        """The plain-line form: description, iterations, elapsed and time left for the whole fit."""
        done = sum(self.done.values())
        elapsed = time.perf_counter() - self._start
        left = self.seconds_left()
        nll = [f"{p} {self.nll[p]:.1f}" for p in self.running if p in self.nll]
        return (f"{description or self.description()}: {done}/{self.total} iterations ({100.0 * done / max(self.total, 1):.0f}%), "
                f"{_clock(elapsed)} elapsed, {'?' if left is None else _clock(left)} left"
                + (f", nll {'; '.join(nll)}" if nll else ""))

    def _show(self, force: bool = False) -> None:
        if self._bar is not None:
            self._bar.set_description(self.description(), refresh=False)
            nll = [f"{self.nll[p]:.1f}" for p in self.running if p in self.nll]
            if nll:
                self._bar.set_postfix_str(f"nll {' '.join(nll)}", refresh=False)
            return
        if force or time.perf_counter() - self._last_line >= self.interval:
            self._print(self.line())

    def _print(self, text: str) -> None:
        self._last_line = time.perf_counter()
        print(text, file=self.file, flush=True)
