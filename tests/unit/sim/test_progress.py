"""simreg_drake.sim.progress: Progress, a tqdm bar on a terminal and plain lines otherwise."""

import io
import re

import pytest
import tqdm

from simreg_drake.sim.progress import Progress


class FakeStream(io.StringIO):
    """A text stream that says whether it is a terminal."""

    def __init__(self, tty):
        super().__init__()
        self._tty = tty

    def isatty(self):
        return self._tty


def _numbers(line):
    return [float(x) for x in re.findall(r"\d+(?:\.\d+)?", line)]


def test_plain_lines_off_a_terminal():
    """Not a terminal: one line at the start and one at the end (every_s long), each with done / total."""
    stream = FakeStream(tty=False)
    with Progress(10.0, "run", "s", stream=stream, every_s=1e9) as p:
        for t in (1.0, 2.5, 5.0):
            p(t)
        p(10.0)
    lines = stream.getvalue().splitlines()
    assert len(lines) == 2 and "\r" not in stream.getvalue()
    assert _numbers(lines[0])[:2] == [0.0, 10.0] and _numbers(lines[1])[:2] == [10.0, 10.0]


def test_plain_lines_every_period_and_at_an_early_close():
    """With every_s = 0 each call prints a line; closing before the total prints the last state once."""
    stream = FakeStream(tty=False)
    p = Progress(4, "trials", "trials", stream=stream, every_s=0.0, integer=True)
    p(1)
    p(2)
    p.close()
    p.close()
    lines = stream.getvalue().splitlines()
    assert len(lines) == 4
    assert [_numbers(line)[:2] for line in lines] == [[0, 4], [1, 4], [2, 4], [2, 4]]


def test_a_stream_without_isatty_gets_plain_lines():
    """A stream with no isatty() at all is treated as not a terminal."""
    class Bare:
        def __init__(self):
            self.text = ""

        def write(self, s):
            self.text += s

        def flush(self):
            pass
    s = Bare()
    Progress(1.0, "x", stream=s)(1.0)
    assert len(s.text.splitlines()) == 2


def test_tqdm_bar_on_a_terminal(monkeypatch):
    """On a terminal a tqdm bar on that stream gets the progress as increments and is closed at the end."""
    made = []

    class Recorder:
        def __init__(self, **kwargs):
            self.kwargs, self.n, self.updates, self.closed = kwargs, 0.0, [], False
            made.append(self)

        def update(self, delta):
            self.updates.append(delta)
            self.n += delta

        def close(self):
            self.closed = True
    monkeypatch.setattr(tqdm, "tqdm", Recorder)
    stream = FakeStream(tty=True)
    with Progress(3.0, "run", "s", stream=stream) as p:
        p(1.0)
        p(2.5)
        p(3.0)
    (bar,) = made
    assert bar.kwargs["total"] == 3.0 and bar.kwargs["file"] is stream
    assert bar.updates == pytest.approx([1.0, 1.5, 0.5]) and bar.closed
    assert stream.getvalue() == ""


def test_real_tqdm_draws_in_place_on_a_terminal():
    """The real tqdm redraws its bar in place (carriage returns) on the terminal stream, ending at 100 %."""
    stream = FakeStream(tty=True)
    with Progress(2.0, "run", "s", stream=stream) as p:
        p(1.0)
        p(2.0)
    text = stream.getvalue()
    assert "\r" in text and "100%" in text
