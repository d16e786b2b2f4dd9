"""A bake from Python reports progress, can be stopped, and lets other threads run."""

import signal
import threading
import time

import overcast
import pytest

from conftest import QUICK, SAMPLE

SLOW = {"rays": 1024, "occlusion_rays": 256, "threads": 2}  # long enough to be stopped midway


def test_progress_covers_every_phase_in_order(tmp_path):
    seen = []
    overcast.bake(str(SAMPLE), str(tmp_path / "a.ovc"), **QUICK, progress=lambda phase, f: seen.append((phase, f)))
    phases = [p for i, (p, _) in enumerate(seen) if i == 0 or seen[i - 1][0] != p]
    assert phases == ["estimate", "probes", "occlusion", "vertices", "mesh tests"]
    for phase in phases[1:]:
        fractions = [f for p, f in seen if p == phase]
        assert fractions == sorted(fractions) and fractions[-1] == 1.0


def test_returning_false_cancels_and_writes_nothing(tmp_path):
    out = tmp_path / "c.ovc"
    calls = []

    def stop_soon(phase, fraction):
        calls.append(phase)
        return len(calls) < 3

    t0 = time.monotonic()
    with pytest.raises(overcast.Cancelled) as info:
        overcast.bake(str(SAMPLE), str(out), **SLOW, progress=stop_soon)
    stopped = time.monotonic() - t0
    assert info.value.code == "cancelled" and "returned False" in str(info.value)
    assert not out.exists()
    # Stopped in its first phase, not after it: later phases never began.
    assert set(calls) <= {"estimate", "probes"}
    full = time.monotonic()
    overcast.bake(str(SAMPLE), str(out), **SLOW)
    assert stopped < (time.monotonic() - full)


def test_an_exception_in_the_callback_stops_the_bake_and_propagates(tmp_path):
    out = tmp_path / "e.ovc"

    def boom(phase, fraction):
        if phase == "probes":
            raise ValueError("from the callback")

    with pytest.raises(ValueError, match="from the callback"):
        overcast.bake(str(SAMPLE), str(out), **SLOW, progress=boom)
    assert not out.exists()


def test_ctrl_c_stops_the_bake(tmp_path):
    out = tmp_path / "k.ovc"
    sent = []

    def interrupt_once(phase, fraction):
        if phase == "probes" and not sent:
            sent.append(1)
            signal.raise_signal(signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        overcast.bake(str(SAMPLE), str(out), **SLOW, progress=interrupt_once)
    assert not out.exists()


def test_other_threads_run_while_it_bakes(tmp_path):
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    worker = threading.Thread(target=count)
    worker.start()
    try:
        t0 = time.monotonic()
        overcast.bake(str(SAMPLE), str(tmp_path / "t.ovc"), **SLOW)  # no callback: the GIL stays released
        t1 = time.monotonic()
    finally:
        done.set()
        worker.join()
    during = [t for t in ticks if t0 < t < t1]
    assert t1 - t0 > 0.1 and len(during) > 10


def test_the_thread_count_does_not_change_the_bytes(tmp_path):
    one, two = tmp_path / "1.ovc", tmp_path / "2.ovc"
    overcast.bake(str(SAMPLE), str(one), **{**QUICK, "threads": 1})
    overcast.bake(str(SAMPLE), str(two), **{**QUICK, "threads": 2})
    assert one.read_bytes() == two.read_bytes()
