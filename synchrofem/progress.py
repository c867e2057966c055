"""Progress of long runs on stderr (tqdm): done/total, elapsed, estimated time left and a short
note. Quiet when stderr is not a terminal (CI logs get no carriage-return lines); pass
``stream`` to force output to a given file."""

from __future__ import annotations

from tqdm import tqdm


class Progress:
    """``advance(n, note)`` after each finished item; closes itself at ``total``."""

    def __init__(self, total: int, label: str = "", stream=None):
        self.total = max(int(total), 0)
        self._bar = tqdm(total=self.total, desc=label, file=stream, leave=True,
                         disable=None if stream is None else False, mininterval=0.5,
                         dynamic_ncols=True, unit="item")

    @property
    def done(self) -> int:
        return int(self._bar.n)

    def advance(self, n: int = 1, note: str = "") -> None:
        if note:
            self._bar.set_postfix_str(note[:40], refresh=False)
        self._bar.update(n)
        if self._bar.n >= self.total:
            self._bar.close()

    def close(self) -> None:
        self._bar.close()
