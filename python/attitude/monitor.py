"""A live 3D view of a plant server's telemetry in Rerun (the ``attitude[view]``
extra): ``python -m attitude.monitor --rerun`` (and ``attitude-plant-monitor
--rerun``, which runs it).

Two threads and a bounded queue between them, so the plant server's loop is never
slowed: the receiver drains :class:`attitude.TelemetryFeed` as fast as samples come
(the server itself never waits for a subscriber; samples it overwrote show as gaps
in their numbers, counted as ``lost``), and the logger sends to Rerun. When the
logger (a slow viewer, a slow disk) falls behind, the queue drops its oldest
samples, counted as ``dropped``.

Each sample is drawn as :func:`attitude.view` draws a run (the body by its model's
declared attitude, its declared vectors, every state and output as a series), under
``plants/<plant>/``, on the ``time`` timeline (plant time) and ``sample`` (the
topic's sample number). A view that names a parameter (a wheel axis, an equilibrium
angle) takes the model's default value, and a vector of inputs (a torque) is not
drawn: telemetry carries states and outputs only.
"""

from __future__ import annotations

import collections
import sys
import threading
import time
from typing import Any, Deque, Dict, Optional, Sequence, Tuple

import numpy as np

from . import _native
from .view import AXIS_COLORS, AXIS_LENGTH, VECTOR_COLORS, _rerun, quaternion_from_euler321, rerun_quaternion


class _ModelLayout:
    """Where a model's view finds its values in a telemetry sample (states then
    outputs), or in its default parameters."""

    def __init__(self, name: str) -> None:
        info = _native.model(name)
        self.view = info.view
        self.names = [v.name for v in info.states] + [v.name for v in info.outputs]
        self.index = {n: i for i, n in enumerate(self.names)}
        self.defaults = {v.name: v.default for v in info.parameters}
        known = set(self.index) | set(self.defaults)
        #: The declared vectors telemetry can draw (an input's is not in a sample).
        self.vectors = [v for v in self.view["vectors"] if all(c in known for c in v[2])]

    def value(self, outputs: np.ndarray, name: str) -> float:
        i = self.index.get(name)
        return float(outputs[i]) if i is not None else float(self.defaults[name])

    def quaternion(self, outputs: np.ndarray) -> Optional[np.ndarray]:
        """Our quaternion (q1, q2, q3, q4) of a sample, or None for a model without one."""
        declared = self.view["attitude"]
        if declared is None:
            return None
        kind, names = declared
        values = [self.value(outputs, n) for n in names]
        if kind == "quaternion":
            return np.array(values)
        if kind == "euler321":
            return quaternion_from_euler321(*values)
        return quaternion_from_euler321(0.0, values[0], 0.0)


class Counts:
    """What a monitor saw: samples received, lost on the topic (gaps in their
    numbers) and dropped by the logger's queue, and samples logged."""

    def __init__(self) -> None:
        self.received = 0
        self.lost = 0
        self.dropped = 0
        self.logged = 0

    def __repr__(self) -> str:
        return f"received {self.received}, lost on the topic {self.lost}, dropped by the viewer {self.dropped}, logged {self.logged}"


class Monitor:
    """Streams a plant server's telemetry into Rerun (see the module's documentation).

    ``rec`` is a ``rerun.RecordingStream``; ``plant`` keeps one plant's samples
    only; ``queue`` is how many samples may wait for the logger before the oldest is
    dropped.
    """

    def __init__(self, feed: Any, rec: Any, plant: Optional[int] = None, queue: int = 256) -> None:
        self.feed = feed
        self.rec = rec
        self.plant = plant
        self.counts = Counts()
        self._queue: Deque[Tuple[int, int, float, str, np.ndarray]] = collections.deque()
        self._capacity = queue
        self._lock = threading.Lock()
        self._ready = threading.Condition(self._lock)
        self._layouts: Dict[str, _ModelLayout] = {}
        self._drawn: set = set()
        self._last_sample: Optional[int] = None
        self._receiving = True
        self._failure: Optional[BaseException] = None

    def receive_until(self, stop: "threading.Event", count: Optional[int] = None) -> None:
        """The receiver: drains the feed until ``stop`` is set, ``count`` samples came
        or the logger failed."""
        while not stop.is_set() and (count is None or self.counts.received < count) and self._failure is None:
            s = self.feed.receive()
            if s is None:
                time.sleep(0.0005)
                continue
            if self._last_sample is not None and s.sample > self._last_sample + 1:
                self.counts.lost += s.sample - self._last_sample - 1
            self._last_sample = s.sample
            if self.plant is not None and s.plant != self.plant:
                continue
            self.counts.received += 1
            with self._lock:
                if len(self._queue) >= self._capacity:
                    self._queue.popleft()
                    self.counts.dropped += 1
                self._queue.append((s.plant, s.sample, s.time, s.model, np.array(s.outputs)))
                self._ready.notify()
        with self._lock:
            self._receiving = False
            self._ready.notify()

    def log_until_done(self) -> None:
        """The logger: sends queued samples to Rerun until the receiver has stopped
        and the queue is empty (a failure is kept for :meth:`run` to raise)."""
        try:
            self._log_queued()
        except BaseException as failure:  # raised again by run(), in the caller's thread
            self._failure = failure
            with self._lock:
                self._receiving = False

    def _log_queued(self) -> None:
        rr = _rerun()
        while True:
            with self._lock:
                while not self._queue and self._receiving:
                    self._ready.wait(0.1)
                if not self._queue:
                    return
                item = self._queue.popleft()
            self._log(rr, *item)
            self.counts.logged += 1

    def _layout(self, model: str) -> _ModelLayout:
        if model not in self._layouts:
            self._layouts[model] = _ModelLayout(model)
        return self._layouts[model]

    def _log(self, rr: Any, plant: int, sample: int, t: float, model: str, outputs: np.ndarray) -> None:
        layout = self._layout(model)
        root = f"plants/{plant}"
        if plant not in self._drawn:
            self._draw_static(rr, root, layout)
            self._drawn.add(plant)
        self.rec.set_time("time", duration=t)
        self.rec.set_time("sample", sequence=sample)
        q = layout.quaternion(outputs)
        if q is not None:
            self.rec.log(f"{root}/reference/body", rr.Transform3D(quaternion=rerun_quaternion(q)))
        for i, (name, frame, components) in enumerate(layout.vectors):
            v = np.array([layout.value(outputs, c) for c in components])
            entity = f"{root}/reference/body/{name}" if frame == "body" else f"{root}/reference/{name}"
            self.rec.log(entity, rr.Arrows3D(vectors=[v], colors=[VECTOR_COLORS[i % len(VECTOR_COLORS)]], labels=[name]))
        for name, value in zip(layout.names, outputs):
            self.rec.log(f"{root}/series/{name}", rr.Scalars(float(value)))

    def _draw_static(self, rr: Any, root: str, layout: _ModelLayout) -> None:
        up = layout.view["reference_z"] == "up"
        coordinates = rr.ViewCoordinates.RIGHT_HAND_Z_UP if up else rr.ViewCoordinates.RIGHT_HAND_Z_DOWN
        self.rec.log(f"{root}/reference", coordinates, static=True)
        self.rec.log(f"{root}/reference/body/box", rr.Boxes3D(half_sizes=[[1.0, 0.6, 0.4]]), static=True)
        self.rec.log(
            f"{root}/reference/body/axes",
            rr.Arrows3D(vectors=np.eye(3) * AXIS_LENGTH, colors=AXIS_COLORS, labels=["x", "y", "z"]),
            static=True,
        )

    def run(self, duration: float = float("inf"), count: Optional[int] = None) -> Counts:
        """Receives for ``duration`` seconds or ``count`` samples, logging as it goes;
        returns the counts."""
        stop = threading.Event()
        logger = threading.Thread(target=self.log_until_done, name="attitude-monitor-logger", daemon=True)
        logger.start()
        timer = threading.Timer(duration, stop.set) if np.isfinite(duration) else None
        if timer is not None:
            timer.start()
        try:
            self.receive_until(stop, count)
        except KeyboardInterrupt:
            stop.set()
            with self._lock:
                self._receiving = False
                self._ready.notify()
        finally:
            if timer is not None:
                timer.cancel()
        logger.join()
        if self._failure is not None:
            raise self._failure
        self.rec.flush()
        return self.counts


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m attitude.monitor --rerun [--service S] [--plant N] [--duration T]
    [--count N] [--rrd FILE.rrd] [--queue N]``: streams a plant server's telemetry
    into a spawned Rerun viewer (or an .rrd file) and prints what it counted."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m attitude.monitor", description=main.__doc__)
    parser.add_argument("--rerun", action="store_true", required=True, help="view the telemetry in Rerun")
    parser.add_argument("--service", default="attitude/plant")
    parser.add_argument("--iox2-prefix", default=None)
    parser.add_argument("--plant", type=int, default=None, help="keep this plant's samples only")
    parser.add_argument("--duration", type=float, default=float("inf"), help="seconds to watch")
    parser.add_argument("--count", type=int, default=None, help="samples to receive, then stop")
    parser.add_argument("--connect-timeout", type=float, default=10.0)
    parser.add_argument("--rrd", default=None, help="write to this .rrd file instead of a viewer")
    parser.add_argument("--queue", type=int, default=256, help="samples that may wait for the viewer")
    args = parser.parse_args(argv)
    if not args.duration > 0.0 or args.queue < 1:
        parser.error("--duration must be positive and --queue at least 1")
    rr = _rerun()
    feed = _native.TelemetryFeed(args.service, prefix=args.iox2_prefix, connect_timeout=args.connect_timeout)
    rec = rr.RecordingStream("attitude", recording_id=None)
    if args.rrd is not None:
        rec.save(args.rrd)
    else:
        rr.spawn(connect=False)
        rec.set_sinks(rr.GrpcSink())
    counts = Monitor(feed, rec, args.plant, args.queue).run(args.duration, args.count)
    print(counts, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
