"""Long calls release the GIL and stop cleanly on Ctrl-C."""

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import cellflow


def test_stepping_releases_the_gil():
    """Another Python thread keeps running while a simulation steps: the longest
    pause it sees is a small part of the stepping call."""
    sim = cellflow.Simulation.default()
    started = time.perf_counter()
    sim.step(500)
    per_step = (time.perf_counter() - started) / 500
    n = max(2000, int(1.0 / per_step))  # about one second of stepping
    worker = threading.Thread(target=sim.step, args=(n,))
    ticks = []
    call_started = time.perf_counter()
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.002)
    call = time.perf_counter() - call_started
    worker.join()
    assert call > 0.3
    gaps = [b - a for a, b in zip(ticks, ticks[1:])]
    assert len(ticks) > 20 and max(gaps) < 0.25 * call, (len(ticks), max(gaps), call)


def interrupted(script, wait=1.5):
    """Runs `script` in a new Python, sends it SIGINT after `wait` seconds and
    returns its exit code, output and how long it took to end after the signal."""
    proc = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(script)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    # The script says when it enters the long call.
    assert proc.stdout.readline().strip() == "started"
    time.sleep(wait)
    sent = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    return proc.returncode, out, err, time.perf_counter() - sent


def test_ctrl_c_stops_stepping_after_the_current_step():
    code, out, err, took = interrupted(
        """
        import cellflow
        sim = cellflow.Simulation.default()
        print("started", flush=True)
        try:
            sim.run_until(1e6)
        except KeyboardInterrupt:
            t, steps = sim.time, sim.steps
            sim.step(5)  # the state is whole: it steps on
            print("interrupted", t > 0, sim.steps == steps + 5)
        """
    )
    assert code == 0, err
    assert out.split() == ["interrupted", "True", "True"]
    assert took < 5.0


def test_ctrl_c_stops_a_run_and_keeps_its_outputs(tmp_path):
    out_dir = tmp_path / "run"
    code, out, err, took = interrupted(
        f"""
        import json, cellflow
        print("started", flush=True)
        try:
            cellflow.run(t_end=1e6, out={str(out_dir)!r}, set={{"run.sample_interval": 1e3}})
        except KeyboardInterrupt:
            s = json.load(open({str(out_dir / "summary.json")!r}))
            print("interrupted", s["interrupted"], s["final_time"] > 0)
        """
    )
    assert code == 0, err
    assert out.split() == ["interrupted", "True", "True"]
    assert (out_dir / "final.ron").is_file()
    assert took < 10.0
