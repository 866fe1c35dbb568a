"""Progress of a long command on stderr: a bar in a terminal, a line per stage otherwise.

In a terminal the user sees a :mod:`tqdm` bar whose description is the last finished
stage.  When the stream is not a terminal (CI logs, ``nohup``, a pipe) a bar would be
one line rewritten with carriage returns -- unreadable, or nothing for minutes -- so
each finished stage prints one line with the elapsed time::

    [  12.3 s] figure 9b done (4.1 s)
"""

from __future__ import annotations

import sys
import time

__all__ = ["StageProgress"]


class StageProgress:
    """Report ``total`` stages as they finish.

    Parameters
    ----------
    total : int
        Number of stages expected.
    stream : file, optional
        Where to write (default ``sys.stderr``).
    mode : "auto", "bar", "lines" or "off"
        ``"auto"``: a bar if ``stream.isatty()``, else lines.
    """

    MODES = ("auto", "bar", "lines", "off")

    def __init__(self, total: int, *, stream=None, mode: str = "auto", unit: str = "stage"):
        if mode not in self.MODES:
            raise ValueError(f"`mode` must be one of {self.MODES}, got {mode!r}.")
        self.stream = sys.stderr if stream is None else stream
        if mode == "auto":
            isatty = getattr(self.stream, "isatty", None)
            mode = "bar" if isatty is not None and isatty() else "lines"
        self.mode = mode
        self.total = int(total)
        self.done = 0
        self.t0 = time.perf_counter()
        self._bar = None
        if mode == "bar":
            from tqdm import tqdm

            self._bar = tqdm(total=self.total, unit=unit, file=self.stream, leave=True, dynamic_ncols=True)

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def stage(self, label: str, seconds: float | None = None, *, failed: bool = False) -> None:
        """One stage finished (``seconds`` it took, if known)."""
        self.done += 1
        took = "" if seconds is None else f" ({seconds:.1f} s)"
        what = "FAILED" if failed else "done"
        if self._bar is not None:
            self._bar.set_description_str(f"{label} {what}", refresh=False)
            self._bar.update(1)
        elif self.mode == "lines":
            print(f"[{self.elapsed:6.1f} s] {label} {what}{took}", file=self.stream, flush=True)

    def note(self, text: str) -> None:
        """A line that is not a stage (start-up, summary)."""
        if self._bar is not None:
            self._bar.write(text, file=self.stream)
        elif self.mode == "lines":
            print(f"[{self.elapsed:6.1f} s] {text}", file=self.stream, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
