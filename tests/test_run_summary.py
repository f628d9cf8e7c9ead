"""The run summary's per-topic line: MISMATCH only where a finished run's bag lacks a message."""

from spacecraft_sim_nodes.run_report import RunResult


def _line(summary: str, topic: str) -> str:
    return next(line for line in summary.splitlines() if line.strip().startswith(topic))


def test_a_finished_run_that_lost_a_message_says_mismatch():
    r = RunResult(True, "", "multi", 10.0, 100, 1.0, "bag", counts={"/a": 100, "/b": 101},
                  sent={"/a": 101, "/b": 101})
    assert _line(r.summary(), "/a").endswith("100 / 101  MISMATCH")
    assert _line(r.summary(), "/b").endswith("101 / 101")


def test_a_stopped_run_counts_the_messages_in_flight_instead():
    """Stopped by a signal (or a fault): the nodes published on while the recorder closed; that is
    not a lost message of the recorded part, so no MISMATCH -- but more recorded than sent is."""
    r = RunResult(False, "stopped by SIGINT at t = 3.0 s", "multi", 3.0, 30, 1.0, "bag",
                  counts={"/a": 28, "/b": 31, "/c": 30}, sent={"/a": 30, "/b": 30, "/c": 30}, exit_code=130)
    s = r.summary()
    assert _line(s, "/a").endswith("28 / 30  (2 in flight when the run stopped)")
    assert _line(s, "/b").endswith("31 / 30  MISMATCH")
    assert _line(s, "/c").endswith("30 / 30")


def test_progress_lines_for_a_log_give_time_factor_and_time_left():
    """Stderr not a terminal: one line per interval of wall time, with the simulated time, the
    real-time factor and the time left at that factor."""
    import io

    from spacecraft_sim_nodes.run_report import ProgressLines

    wall = [0.0]
    out = io.StringIO()
    p = ProgressLines(1000.0, interval=10.0, stream=out, clock=lambda: wall[0])
    for _ in range(4):  # 100 simulated s every 3 wall s
        wall[0] += 3.0
        p.update(100.0)
    assert out.getvalue().splitlines() == [
        "progress: t = 400.0 / 1000.0 s (40 %), 33.3x real time, about 18 s left"]
