"""passivewalk.infra.progress: rate-limited progress reports (points, rate, time left)."""

from __future__ import annotations

import logging
import math
import threading
import time

import pytest

from passivewalk.infra import progress as P


class Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def test_reports_are_rate_limited_and_carry_rate_and_eta():
    clock, lines = Clock(), []
    p = P.Progress(10, lines.append, interval=10.0, label="col=3", clock=clock).start()
    for _ in range(4):                      # 4 points in 8 s: no report yet
        clock.t += 2.0
        p.advance()
    assert lines == []
    clock.t += 2.0                          # 10 s since the start: report
    p.advance()
    assert lines == ["progress col=3: 5/10 points (50 %), 0.5 points/s, 10 s elapsed, "
                     "about 10 s left"]
    clock.t += 9.0
    p.advance()                             # 9 s since the last report: none
    assert len(lines) == 1
    for _ in range(4):                      # 10 s since the last report, then the end
        clock.t += 1.0
        p.advance()
    assert lines[1:] == [
        "progress col=3: 7/10 points (70 %), 0.35 points/s, 20 s elapsed, about 9 s left",
        "progress col=3: 10/10 points (100 %), 0.435 points/s, 23 s elapsed, done"]
    assert p.finished and p.remaining() == 0.0
    p.advance()                             # after the end: nothing more
    p.finish()
    assert len(lines) == 3


def test_rate_and_remaining():
    clock = Clock()
    p = P.Progress(40, lambda m: None, clock=clock).start()
    assert p.rate() == 0.0 and math.isinf(p.remaining())
    assert "about unknown left" in p.message()
    clock.t += 4.0
    p.advance(8)
    assert p.rate() == pytest.approx(2.0)
    assert p.remaining() == pytest.approx(16.0)


def test_finish_reports_once_and_logger_is_accepted(caplog):
    clock = Clock()
    logger = logging.getLogger("test_progress")
    with caplog.at_level(logging.INFO, logger="test_progress"):
        with P.Progress(5, logger, clock=clock) as p:
            clock.t += 1.0
            p.advance(2)
        p.finish()
    msgs = [r.getMessage() for r in caplog.records]
    assert msgs == ["progress: 2/5 points (40 %), 2 points/s, 1 s elapsed, done"]


def test_heartbeat_reports_while_no_point_finishes():
    """A slow point: the heartbeat thread reports at least every interval."""
    lines: list[str] = []
    with P.Progress(3, lines.append, interval=0.05, heartbeat=True) as p:
        time.sleep(0.32)
        n_before = len(lines)
        p.advance(3)
    assert n_before >= 3                    # ~6 expected; at least every 0.05 s
    assert all("0/3 points" in m and "about unknown left" in m for m in lines[:n_before])
    assert lines[-1].startswith("progress: 3/3 points (100 %)") and lines[-1].endswith("done")
    time.sleep(0.12)
    assert len(lines) == n_before + 1       # stopped after the final line
    assert not any(t.name == "progress" and t.is_alive() for t in threading.enumerate())


def test_threads_count_every_point():
    lines: list[str] = []
    p = P.Progress(400, lines.append, interval=1e9).start()
    workers = [threading.Thread(target=lambda: [p.advance() for _ in range(100)])
               for _ in range(4)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    assert p.done == 400 and p.finished and len(lines) == 1


def test_track_and_tick():
    lines: list[str] = []
    P.tick()                                # no current reporter yet, or a finished one
    p = P.track(2, lines.append, interval=1e9, label="spine")
    assert P.current() is p
    P.tick()
    P.tick()
    assert p.finished and lines[-1].startswith("progress spine: 2/2 points")
    q = P.track(5, lines.append, interval=1e9)
    P.tick()
    r = P.track(1, lines.append, interval=1e9)      # finishes the previous one
    assert q.finished and lines[-1].startswith("progress: 1/5 points")
    P.tick()
    assert r.finished
    empty = P.track(0, lines.append)
    assert empty.finished


@pytest.mark.parametrize("seconds, text", [(0.4, "0 s"), (42, "42 s"), (185, "3 min 5 s"),
                                           (7620, "2 h 7 min"), (math.inf, "unknown")])
def test_format_seconds(seconds, text):
    assert P.format_seconds(seconds) == text


def test_bad_arguments():
    with pytest.raises(ValueError):
        P.Progress(-1, print)
    with pytest.raises(ValueError):
        P.Progress(1, print, interval=0)


def test_a_spine_job_logs_its_progress(caplog):
    """The study's continuation jobs report through the current reporter: the
    spine of the CI study's tiny grid logs a final progress line of its 3 points."""
    from passivewalk.study import fanout as S
    from passivewalk.study.plan import load_studies
    from conftest import ci_config
    tiny = load_studies(ci_config())["tiny"]
    seed = S.solve_seed(tiny)
    with caplog.at_level(logging.INFO):
        S.solve_spine(tiny, seed)
    lines = [r.getMessage() for r in caplog.records if r.getMessage().startswith("progress")]
    assert lines[-1].startswith("progress from the seed: 3/3 points (100 %)"), lines
    assert lines[-1].endswith("done")
