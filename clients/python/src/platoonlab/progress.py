"""The progress display of :meth:`Study.wait`.

With ``tqdm`` installed, a ``tqdm.auto`` bar (a widget in a notebook, a text bar
on a terminal); otherwise one line on stderr rewritten in place, when stderr is a
terminal or the code runs in a notebook kernel; otherwise nothing.
"""

from __future__ import annotations

import sys
from typing import Any, Optional, TextIO


class Progress:
    """Shows ``iterations_done`` of ``iterations_total`` of one study."""

    def __init__(self, label: str, total: int, stream: Optional[TextIO] = None) -> None:
        self.label = label
        self.total = max(int(total), 0)
        self.stream = stream if stream is not None else sys.stderr
        self._bar: Any = None
        self._line = False
        self._last = ""
        try:
            from tqdm.auto import tqdm  # type: ignore[import-not-found]

            self._bar = tqdm(total=self.total, desc=label, unit="it", leave=True)
        except ImportError:
            isatty = getattr(self.stream, "isatty", lambda: False)
            self._line = bool(isatty()) or "ipykernel" in sys.modules

    def update(self, done: int, status: str) -> None:
        """Shows ``done`` iterations and the study's status word."""
        if self._bar is not None:
            self._bar.n = min(int(done), self.total)
            self._bar.set_postfix_str(status, refresh=False)
            self._bar.refresh()
        elif self._line:
            pct = 100 * done // self.total if self.total else 100
            width = 30
            filled = width * pct // 100
            text = (
                f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] "
                f"{pct:3d}% {done}/{self.total} {status}"
            )
            if text != self._last:
                self.stream.write(text)
                self.stream.flush()
                self._last = text

    def close(self) -> None:
        """Ends the display (the bar or line stays, followed by a newline)."""
        if self._bar is not None:
            self._bar.close()
        elif self._line and self._last:
            self.stream.write("\n")
            self.stream.flush()
