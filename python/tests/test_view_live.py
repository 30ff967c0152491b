"""The live view: ``python -m attitude.monitor --rerun`` over a plant server's
telemetry, read back from its .rrd, and the monitor's counts when its viewer is slow."""

from __future__ import annotations

import subprocess
import sys
import time
from types import SimpleNamespace

import numpy as np
import pytest

import attitude
from attitude.monitor import Monitor
from attitude.view import rerun_quaternion
from support import binary

rr = pytest.importorskip("rerun", reason="the view tests need the attitude[view] extra (rerun-sdk[catalog])")

from test_view import read_rrd  # noqa: E402  (after the extra is known to be there)


def monitor_command(which: str, service: str, path) -> list:
    """The Python monitor, or the plant server's monitor with --rerun (which runs it)."""
    if which == "python":
        return [sys.executable, "-m", "attitude.monitor", "--rerun", "--service", service, "--count", "40", "--rrd", str(path)]
    return [str(binary("attitude-plant-monitor")), "--service", service, "--count", "40", f"--rerun={path}"]


@pytest.mark.parametrize("which", ["python", "attitude-plant-monitor"])
def test_the_monitor_streams_a_plants_telemetry_into_a_recording(server, tmp_path, monkeypatch, which):
    monkeypatch.setenv("ATTITUDE_PYTHON", sys.executable)
    client = attitude.PlantClient(server.service)
    plant = client.create("RigidSpacecraft", omega_x=0.3, omega_y=0.1, omega_z=0.05)
    path = tmp_path / "live.rrd"
    monitor = subprocess.Popen(monitor_command(which, server.service, path), stderr=subprocess.PIPE, text=True)
    stepped = {}
    deadline = time.monotonic() + 60
    while monitor.poll() is None and time.monotonic() < deadline:
        plant.step(None, 0.01)
        stepped[plant.time] = np.array(plant.all_outputs)
        time.sleep(0.002)
    _, stderr = monitor.communicate(timeout=30)
    assert monitor.returncode == 0, stderr
    assert "received 40" in stderr, stderr
    frame = read_rrd({"live": path}, index="sample")["live"].dropna(subset=["sample"])
    names = [v.name for v in attitude.model("RigidSpacecraft").states] + [
        v.name for v in attitude.model("RigidSpacecraft").outputs
    ]
    q_index = [names.index(n) for n in ("q1", "q2", "q3", "q4")]
    checked = 0
    for _, row in frame.iterrows():
        t = row["time"].value * 1e-9
        nearest = min(stepped, key=lambda s: abs(s - t))
        assert abs(nearest - t) < 1e-9
        outputs = stepped[nearest]
        logged_q = row["/plants/1/reference/body:Transform3D:quaternion"]
        np.testing.assert_array_equal(np.asarray(logged_q[0]), rerun_quaternion(outputs[q_index]).astype(np.float32))
        for i, name in enumerate(names):
            assert row[f"/plants/1/series/{name}:Scalars:scalars"][0] == outputs[i], name
        checked += 1
    assert checked == 40


class SlowRecording:
    """A recording whose viewer takes 2 ms per logged sample (time series only)."""

    def __init__(self) -> None:
        self.samples = 0

    def set_time(self, timeline, **kwargs) -> None:
        if timeline == "sample":
            self.samples += 1
            time.sleep(0.002)

    def log(self, *args, **kwargs) -> None:
        pass

    def flush(self) -> None:
        pass


class InstantFeed:
    """A telemetry feed with 300 samples at once, every fifth sample number skipped
    (as when the topic overwrote them)."""

    def __init__(self) -> None:
        numbers = [n for n in range(1, 376) if n % 5 != 0][:300]
        names = len(attitude.model("RigidSpacecraft").states) + len(attitude.model("RigidSpacecraft").outputs)
        outputs = np.zeros(names)
        outputs[6] = 1.0  # q4
        self.samples = [SimpleNamespace(plant=1, sample=n, time=0.01 * n, model="RigidSpacecraft", outputs=outputs) for n in numbers]
        self.lost = numbers[-1] - numbers[0] + 1 - len(numbers)

    def receive(self):
        return self.samples.pop(0) if self.samples else None


def test_a_slow_viewer_loses_samples_and_they_are_counted():
    feed = InstantFeed()
    lost = feed.lost
    rec = SlowRecording()
    counts = Monitor(feed, rec, queue=8).run(count=300)
    assert counts.received == 300
    assert counts.lost == lost
    assert counts.dropped > 0, "2 ms a sample cannot keep up with 300 samples at once through 8 places"
    assert counts.logged + counts.dropped == counts.received
    assert rec.samples == counts.logged
