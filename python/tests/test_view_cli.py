"""``attitude run SCENARIO --rerun FILE.rrd``: the command line's 3D view, through
the Python package, read back and compared with the command line's own CSV."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from attitude.view import rerun_quaternion
from support import cli, read_csv

rr = pytest.importorskip("rerun", reason="the view tests need the attitude[view] extra (rerun-sdk[catalog])")

from test_view import CHECKED_ROWS, read_rrd, series  # noqa: E402


def test_the_command_line_writes_the_view_of_its_run(tmp_path, monkeypatch):
    monkeypatch.setenv("ATTITUDE_PYTHON", sys.executable)
    rrd, csv = tmp_path / "explorer1.rrd", tmp_path / "explorer1.csv"
    args = ("run", "explorer1", "--stop-time", "300", "--set", "cd_p=30", "--csv", str(csv), "--rerun", str(rrd))
    cli(*args)
    names, rows = read_csv(csv.read_text())
    frame = read_rrd({"explorer1": rrd})["explorer1"]
    assert len(frame) == len(rows)
    for i, name in enumerate(names[1:], start=1):
        np.testing.assert_array_equal(series(frame, name), rows[:, i], err_msg=name)
    q = rows[:, [names.index(n) for n in ("q1", "q2", "q3", "q4")]]
    logged = frame["/reference/body:Transform3D:quaternion"]
    for row in CHECKED_ROWS:
        row = row % len(rows)
        np.testing.assert_array_equal(np.asarray(logged[row][0]), rerun_quaternion(q[row]).astype(np.float32))


def test_without_the_package_the_command_line_says_what_it_needs(tmp_path, monkeypatch):
    monkeypatch.setenv("ATTITUDE_PYTHON", str(tmp_path / "no-python"))
    done = cli("run", "ex13_2", "--stop-time", "1", "--rerun", str(tmp_path / "x.rrd"), check=False)
    assert done.returncode != 0
    assert "--rerun needs Python with the attitude package" in done.stderr
    assert done.stdout == "", "with --rerun the CSV is not printed unless asked for"
