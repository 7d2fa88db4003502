"""Progress of long runs and sweeps: a tqdm bar on a terminal, plain lines otherwise."""

import sys
import time


class Progress:
    """Reports ``done`` of ``total`` (in ``unit``) on ``stream`` (stderr).

    On a terminal a ``tqdm`` bar; otherwise (a pipe, a log file, CI) one
    plain line ``label: done/total unit (p %), wall s`` at the start, at
    most every ``every_s`` seconds of wall time, and at the end.  Call it
    with the absolute progress; :meth:`close` at the end (or use ``with``).
    ``rate``: the plain lines add the rate, ``unit`` per minute of wall.
    """

    def __init__(self, total: float, label: str, unit: str = "s", *, stream=None, every_s: float = 10.0,
                 integer: bool = False, rate: bool = False):
        self.total, self.label, self.unit = float(total), label, unit
        self._stream = stream if stream is not None else sys.stderr
        self._every = every_s
        self._integer = integer
        self._rate = rate
        self._start = time.perf_counter()
        self._last = -float("inf")
        self._done = 0.0
        self._closed = False
        self._bar = None
        if getattr(self._stream, "isatty", lambda: False)():
            from tqdm import tqdm
            self._bar = tqdm(total=self.total, desc=label, unit=unit, file=self._stream, leave=True,
                             bar_format=None if integer else "{desc}: {percentage:3.0f}%|{bar}| "
                             "{n:.2f}/{total:.2f} " + unit + " [{elapsed}<{remaining}]")
        else:
            self._line()

    def _fmt(self, v):
        return f"{int(round(v))}" if self._integer else f"{v:.2f}"

    def _line(self):
        frac = self._done / self.total if self.total > 0 else 1.0
        wall = time.perf_counter() - self._start
        rate = f", {60.0 * self._done / wall:.1f} {self.unit}/min" if self._rate and wall > 0 else ""
        print(f"{self.label}: {self._fmt(self._done)}/{self._fmt(self.total)} {self.unit} ({100 * frac:.0f} %), "
              f"{wall:.1f} s of wall{rate}", file=self._stream, flush=True)
        self._last = time.perf_counter()

    def __call__(self, done: float, *_):
        self._done = min(float(done), self.total)
        if self._bar is not None:
            self._bar.update(self._done - self._bar.n)
        elif self._done >= self.total or time.perf_counter() - self._last >= self._every:
            self._line()
        if self._done >= self.total:
            self.close()

    def close(self):
        if self._closed:
            return
        self._closed = True
        if self._bar is not None:
            self._bar.close()
        elif self._done < self.total:
            self._line()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
