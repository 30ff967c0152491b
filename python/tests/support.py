"""Helpers shared by the tests: the workspace's binaries (the command line, the plant
server), a plant server on a service of its own, and float arrays compared bit for bit.

The binaries are those of ``cargo build --release --workspace`` in the workspace's
target directory (``$CARGO_TARGET_DIR`` if set); ``tests/run.sh`` builds them before
it runs pytest. A missing binary fails the tests that need it, never skips them.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path
from typing import List, Sequence

import numpy as np
import pytest

import attitude

WORKSPACE = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", WORKSPACE / "target")) / "release"
PYTHON_DIR = WORKSPACE / "python"


def binary(name: str) -> Path:
    """A binary of the release build, or a failure saying how to build it."""
    path = TARGET / name
    if not path.exists():
        pytest.fail(f"{path} is missing; build it with `cargo build --release --workspace` (tests/run.sh does)")
    return path


def cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Runs the ``attitude`` command line with ``args``."""
    done = subprocess.run([str(binary("attitude")), *args], capture_output=True, text=True, timeout=300)
    if check and done.returncode != 0:
        pytest.fail(f"attitude {' '.join(args)} failed: {done.stderr}")
    return done


def cli_json(*args: str):
    """The JSON the command line prints for ``args`` (with ``--json``)."""
    return json.loads(cli(*args, "--json").stdout)


def read_csv(text: str):
    """Header names and a float64 array of a CSV the command line wrote."""
    lines = [l for l in text.splitlines() if l.strip()]
    names = [h.strip().strip('"') for h in lines[0].split(",")]
    rows = np.array([[float(x) for x in l.split(",")] for l in lines[1:]], dtype=np.float64)
    return names, rows


def assert_bits_equal(got, want, context: str = "") -> None:
    """Two float arrays equal bit for bit (NaN equal to NaN of the same bits), naming
    the first difference."""
    got = np.ascontiguousarray(got, dtype=np.float64)
    want = np.ascontiguousarray(want, dtype=np.float64)
    assert got.shape == want.shape, f"{context}: shapes {got.shape} and {want.shape}"
    differ = got.view(np.uint64) != want.view(np.uint64)
    if differ.any():
        at = tuple(int(i) for i in np.argwhere(differ)[0])
        pytest.fail(f"{context}: first difference at {at}: {got[at]!r} against {want[at]!r} ({int(differ.sum())} differ)")


def catalog_names() -> List[str]:
    """Every model of the catalog."""
    return [m.name for m in attitude.models()]


def builtin_names() -> List[str]:
    """Every built-in scenario."""
    return [s.name for s in attitude.scenarios()]


def unique_service(tag: str) -> str:
    """A service name no other test or run uses."""
    return f"attitude/pytest/{tag}/{os.getpid()}-{uuid.uuid4().hex[:12]}"


class Server:
    """A plant server process on a service of its own, stopped with SIGTERM (so it
    removes its iceoryx2 resources) when the test ends; it also exits by itself
    after 60 s idle."""

    def __init__(self, service: str, extra: Sequence[str] = ()) -> None:
        self.service = service
        self.process = subprocess.Popen(
            [str(binary("attitude-plant-server")), "--service", service, "--exit-after-idle", "60", *extra],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
        )

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


def python_command(*args: str, timeout: float = 120, env=None) -> subprocess.CompletedProcess:
    """Runs this Python (the venv the package is installed in) with ``args``, in
    ``env`` (None: this process's environment)."""
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=timeout, env=env)


def wait_until(predicate, timeout: float = 5.0) -> bool:
    """Polls ``predicate`` until it holds or ``timeout`` seconds pass."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.01)
    return predicate()
