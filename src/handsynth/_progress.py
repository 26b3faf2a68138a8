"""A small progress bar for long runs, written to standard error.

It draws only when the stream is a terminal (or when forced), so logs and tests stay
clean. No dependency: enumeration and synthesis both use it.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO


class ProgressBar:
    """Progress of a long computation.

    Parameters
    ----------
    total : int or None
        Expected number of steps; ``None`` shows a counter without a bar.
    description : str
        Short label drawn before the bar.
    stream : file, optional
        Where to draw; standard error by default.
    enabled : bool or None
        ``None`` draws only when ``stream`` is a terminal.
    """

    def __init__(
        self,
        total: float | None = None,
        description: str = "",
        *,
        stream: TextIO | None = None,
        enabled: bool | None = None,
        unit: str = "",
    ) -> None:
        self.total = total
        self.description = description
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = enabled
        self.unit = unit
        self.count: float = 0
        self.postfix = ""
        self._start = time.monotonic()
        self._last_draw = 0.0

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def update(self, n: float = 1, *, postfix: str | None = None) -> None:
        """Advance by ``n`` steps and redraw at most ten times a second."""
        self.count += n
        if postfix is not None:
            self.postfix = postfix
        now = time.monotonic()
        if self.enabled and now - self._last_draw > 0.1:
            self._last_draw = now
            self._draw()

    def set(self, count: float, *, postfix: str | None = None) -> None:
        """Set the absolute progress."""
        self.update(count - self.count, postfix=postfix)

    def _draw(self) -> None:
        elapsed = time.monotonic() - self._start
        head = f"{self.description}: " if self.description else ""
        if self.total:
            frac = min(1.0, self.count / self.total)
            width = 24
            filled = int(frac * width)
            bar = "#" * filled + "-" * (width - filled)
            body = f"[{bar}] {frac * 100:5.1f}% {self.count:g}/{self.total:g}{self.unit}"
        else:
            body = f"{self.count:g}{self.unit}"
        tail = f" {self.postfix}" if self.postfix else ""
        self.stream.write(f"\r{head}{body} {elapsed:6.1f}s{tail}\033[K")
        self.stream.flush()

    def close(self) -> None:
        """Draw the final state and end the line."""
        if self.enabled:
            self._draw()
            self.stream.write("\n")
            self.stream.flush()
