"""Progress of long commands on stderr: a live bar on a terminal, plain lines on a pipe.

The library reports progress through a callback that takes one line of text
(``fit(progress=...)``, ``cross_validate(progress=...)``, ...).  A line that
starts with ``<what> <k>/<n>`` (``fold 3/10: ...``, ``step 4/21: ...``,
``task 7/40: ...``) is a step of a counted loop: on a terminal it moves a
:mod:`tqdm` bar named ``<what>`` (one bar per name, the rest of the line as
its postfix); other lines are printed above the bars.  On a pipe or a file
every line is printed as it is, with the command's prefix; with ``-q``
nothing is.
"""

from __future__ import annotations

import re
import sys
import time
from collections.abc import Callable
from typing import Any, TextIO

__all__ = ["ProgressDisplay"]

_COUNTED = re.compile(r"^(?P<what>[A-Za-z_]+) (?P<k>\d+)/(?P<n>\d+)\b[:,]?\s*(?P<rest>.*)$")


class ProgressDisplay:
    """The progress callback of one command; use as a context manager.

    Parameters
    ----------
    prefix : str or None
        Put before each plain line (``"evaluate: "``); ``None`` puts the
        seconds since the start (``"[   1.2s] "``).
    quiet : bool
        Print nothing.
    stream : file, optional
        Where to write (default ``sys.stderr``).
    bars : bool, optional
        Force bars on or off; by default, bars exactly when ``stream`` is a
        terminal.

    Examples
    --------
    >>> import io
    >>> out = io.StringIO()
    >>> with ProgressDisplay("fit: ", stream=out) as progress:
    ...     progress("fold 1/2: done")
    ...     progress("wrote model.json")
    >>> print(out.getvalue(), end="")
    fit: fold 1/2: done
    fit: wrote model.json
    """

    def __init__(
        self,
        prefix: str | None = None,
        *,
        quiet: bool = False,
        stream: TextIO | None = None,
        bars: bool | None = None,
    ) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.prefix = prefix
        self.quiet = quiet
        if bars is None:
            isatty = getattr(self.stream, "isatty", None)
            bars = bool(isatty and isatty())
        self.bars = bars and not quiet
        self._bars: dict[str, Any] = {}
        self._t0 = time.perf_counter()

    @property
    def callback(self) -> Callable[[str], None] | None:
        """What to hand to the library: ``None`` when quiet (the library then skips the work)."""
        return None if self.quiet else self

    def __call__(self, line: str) -> None:
        """Show one progress line."""
        if self.quiet:
            return
        m = _COUNTED.match(line) if self.bars else None
        if m is None:
            self._write(line)
            return
        bar = self._bar(m["what"], int(m["n"]))
        bar.n = min(int(m["k"]), bar.total)
        bar.set_postfix_str(m["rest"][:60], refresh=False)
        bar.refresh()

    def _bar(self, what: str, total: int) -> Any:
        from tqdm import tqdm

        bar = self._bars.get(what)
        if bar is None or bar.total != total:
            if bar is not None:
                bar.close()
            bar = tqdm(
                total=total,
                desc=what,
                file=self.stream,
                position=len(self._bars),
                leave=True,
                dynamic_ncols=True,
            )
            self._bars[what] = bar
        return bar

    def _write(self, line: str) -> None:
        head = f"[{time.perf_counter() - self._t0:7.1f}s] " if self.prefix is None else self.prefix
        text = f"{head}{line}"
        if self._bars:
            from tqdm import tqdm

            tqdm.write(text, file=self.stream)
        else:
            self.stream.write(text + "\n")
            self.stream.flush()

    def close(self) -> None:
        """Close the bars (they stay on screen at their last state)."""
        for bar in self._bars.values():
            bar.close()
        self._bars.clear()

    def __enter__(self) -> ProgressDisplay:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
