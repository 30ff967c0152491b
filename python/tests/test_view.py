"""The 3D views (attitude.view, the attitude[view] extra): the quaternion convention
against the core's kinematics, and the written .rrd read back with the Rerun SDK's
own reader (a catalog server over the files, each file's rows to pandas)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Dict

import numpy as np
import pytest

import attitude
from attitude.view import attitude as attitude_of
from attitude.view import AXIS_LENGTH, VECTOR_LENGTH, axis_tips, dcm, quaternion_from_euler321, rerun_quaternion

rr = pytest.importorskip("rerun", reason="the view tests need the attitude[view] extra (rerun-sdk[catalog])")

#: Rows of each run whose logged transform is checked (first, inside, last).
CHECKED_ROWS = (0, 1, 7, 123, -1)


def read_rrd(files: Dict[str, Path], index: str = "row"):
    """Each .rrd's rows by the ``index`` timeline as a pandas DataFrame, by name, read
    through the SDK's catalog server and dataset reader."""
    import rerun.server

    server = rr.server.Server(datasets={name: [str(path)] for name, path in files.items()})
    try:
        client = server.client()
        frames = {}
        for name in files:
            frame = client.get_dataset(name).reader(index=index).to_pandas()
            frames[name] = frame.sort_values(index).reset_index(drop=True)
        return frames
    finally:
        server.shutdown()


def hamilton_rotate(xyzw: np.ndarray, v: np.ndarray) -> np.ndarray:
    """v rotated by the Hamilton quaternion x, y, z, w (Rerun's convention), written
    independently of the package: v + 2 w (u x v) + 2 u x (u x v)."""
    u, w = xyzw[:3], xyzw[3]
    return v + 2.0 * w * np.cross(u, v) + 2.0 * np.cross(u, np.cross(u, v))


# 90 deg about each reference axis: which reference axis each body axis lies along
# (body -> reference, through Rerun's child-to-parent rotation), and the reference X,
# Y, Z in body components (reference -> body, through our C).
NINETY_DEGREES = {
    "x": (0, {"y": (0, 0, 1), "z": (0, -1, 0)}, {"Y": (0, 0, -1), "Z": (0, 1, 0)}),
    "y": (1, {"z": (1, 0, 0), "x": (0, 0, -1)}, {"Z": (-1, 0, 0), "X": (0, 0, 1)}),
    "z": (2, {"x": (0, 1, 0), "y": (-1, 0, 0)}, {"X": (0, -1, 0), "Y": (1, 0, 0)}),
}
UNIT = {"x": 0, "y": 1, "z": 2, "X": 0, "Y": 1, "Z": 2}


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_a_90_degree_rotation_maps_known_vectors_both_ways(axis):
    k, body_to_reference, reference_to_body = NINETY_DEGREES[axis]
    q = np.zeros(4)
    q[k], q[3] = math.sin(math.pi / 4), math.cos(math.pi / 4)
    xyzw = rerun_quaternion(q)
    c = dcm(q)
    for body_axis, want in body_to_reference.items():
        e = np.eye(3)[UNIT[body_axis]]
        np.testing.assert_allclose(hamilton_rotate(xyzw, e), want, atol=1e-15)
        np.testing.assert_allclose(c.T @ e, want, atol=1e-15)
    for reference_axis, want in reference_to_body.items():
        np.testing.assert_allclose(c @ np.eye(3)[UNIT[reference_axis]], want, atol=1e-15)
    # The rotation axis stays where it is.
    np.testing.assert_allclose(hamilton_rotate(xyzw, np.eye(3)[k]), np.eye(3)[k], atol=1e-15)


def test_the_conversion_agrees_with_the_cores_direction_cosines():
    """Ex. 13.2's run: the core writes the angular momentum in body axes (H) and in
    reference axes (H_ref = C^T H with its own C); Rerun's body-to-reference rotation
    of H must give H_ref."""
    r = attitude.run("ex13_2", stop_time=20.0)
    q = np.stack([r[n] for n in ("q1", "q2", "q3", "q4")], axis=-1)
    xyzw = rerun_quaternion(q)
    h_body = np.stack([r[n] for n in ("H_x", "H_y", "H_z")], axis=-1)
    h_ref = np.stack([r[n] for n in ("H_ref_x", "H_ref_y", "H_ref_z")], axis=-1)
    scale = np.max(np.abs(h_ref))
    for row in range(0, len(r), 97):
        np.testing.assert_allclose(hamilton_rotate(xyzw[row], h_body[row]), h_ref[row], atol=1e-12 * scale)
        np.testing.assert_allclose(dcm(q[row]).T @ h_body[row], h_ref[row], atol=1e-12 * scale)


def test_the_euler_321_quaternion_is_the_cores():
    """The core's 3-2-1 angles of a tumbling run give back its quaternion (up to sign)."""
    r = attitude.run("ex13_2", stop_time=20.0)
    q = np.stack([r[n] for n in ("q1", "q2", "q3", "q4")], axis=-1)
    from_euler = quaternion_from_euler321(r["phi_321"], r["theta_321"], r["psi_321"])
    sign = np.sign(np.sum(q * from_euler, axis=-1))[:, None]
    np.testing.assert_allclose(from_euler * sign, q / np.linalg.norm(q, axis=-1, keepdims=True), atol=1e-12)


def test_a_bad_quaternion_is_refused():
    with pytest.raises(ValueError, match="4 entries"):
        rerun_quaternion([1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        rerun_quaternion([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        rerun_quaternion([float("nan"), 0.0, 0.0, 1.0])


def test_every_model_says_what_its_view_shows():
    for m in attitude.models():
        v = m.view
        assert v["reference_frame"], m.name
        assert v["reference_z"] in ("up", "down"), m.name
        kind, names = v["attitude"]
        assert kind in ("quaternion", "euler321", "pitch"), m.name
        for name in list(names) + [c for _, _, cs in v["vectors"] for c in cs]:
            assert name in m, f"{m.name}: {name}"
    assert attitude.model("GravityGradientSpacecraft").view["reference_frame"] == "orbit frame"
    assert attitude.model("AircraftLongitudinal").view["attitude"] == ("pitch", ["pitch"])
    assert attitude.controllers()[0].view["attitude"] is None


def series(frame, name: str) -> np.ndarray:
    """A logged series' float64 values, one per row."""
    return np.array([v[0] for v in frame[f"/series/{name}:Scalars:scalars"]], dtype=np.float64)


def test_every_scenarios_view_reads_back_as_its_run(tmp_path):
    """Every built-in scenario (each catalog model's examples), shortened: the .rrd's
    transform at a set of rows is the run's attitude (float32, as Rerun stores a
    quaternion, bit for bit; its float64 copy to 1e-12), every column's series equals
    the run's column, and each declared vector is logged."""
    runs, files = {}, {}
    for s in attitude.scenarios():
        r = attitude.run(s.name, stop_time=min(s.stop_time, 200 * s.output_interval))
        runs[s.name] = r
        files[s.name] = tmp_path / f"{s.name}.rrd"
        attitude.view(r, files[s.name])
    models = {r.model for r in runs.values()}
    assert models == {m.name for m in attitude.models()}, "the scenarios cover every catalog model"
    frames = read_rrd(files)
    for name, r in runs.items():
        frame = frames[name]
        assert len(frame) == len(r), name
        np.testing.assert_array_equal(frame["row"].to_numpy(), np.arange(len(r)))
        want = rerun_quaternion(attitude_of(r))
        logged = frame["/reference/body:Transform3D:quaternion"]
        logged64 = frame["/reference/body/quaternion_xyzw:Scalars:scalars"]
        tips = frame["/reference/tips:Points3D:positions"]
        want_tips = (axis_tips(attitude_of(r)) * AXIS_LENGTH).astype(np.float32)
        for row in CHECKED_ROWS:
            row = row % len(r)
            np.testing.assert_array_equal(np.asarray(logged[row][0]), want[row].astype(np.float32), err_msg=name)
            np.testing.assert_allclose(np.asarray(logged64[row], dtype=np.float64), want[row], atol=1e-12, rtol=0)
            np.testing.assert_array_equal(np.stack(tips[row]), want_tips[row], err_msg=name)
        for column in r.columns[1:]:
            np.testing.assert_array_equal(series(frame, column), r[column], err_msg=f"{name}: {column}")
        times = frame["time"].to_numpy().astype("timedelta64[ns]").astype(np.int64)
        np.testing.assert_allclose(times * 1e-9, r.time, atol=1e-9)
        for vector, axes, components in attitude.model(r.model).view["vectors"]:
            entity = f"/reference/body/{vector}" if axes == "body" else f"/reference/{vector}"
            values = np.stack([column_or_parameter(r, c) for c in components], axis=-1)
            longest = np.max(np.linalg.norm(values, axis=-1))
            if longest == 0.0:
                assert f"{entity}:Arrows3D:vectors" not in frame.columns, f"{name}: {vector} is zero, not drawn"
                continue
            arrows = frame[f"{entity}:Arrows3D:vectors"]
            for row in CHECKED_ROWS:
                row = row % len(r)
                want_arrow = (values[row] * (VECTOR_LENGTH / longest)).astype(np.float32)
                np.testing.assert_array_equal(np.asarray(arrows[row][0]), want_arrow, err_msg=f"{name}: {vector}")


def column_or_parameter(r, name):
    """A run's column, or its parameter held over the run."""
    return r[name] if name in r else np.full(len(r), r.parameters[name])


def test_the_ex13_2_series_equal_the_command_lines_csv(tmp_path):
    from support import cli, read_csv

    r = attitude.run("ex13_2")
    path = tmp_path / "ex13_2.rrd"
    attitude.view(r, path)
    names, rows = read_csv(cli("run", "ex13_2").stdout)
    frame = read_rrd({"ex13_2": path})["ex13_2"]
    for i, name in enumerate(names[1:], start=1):
        np.testing.assert_array_equal(series(frame, name), rows[:, i], err_msg=name)


def test_runs_overlay_traces_every_runs_axis_tips_and_marks_the_failed(tmp_path):
    runs = [attitude.run("ex13_2", set={"omega_x": w}, stop_time=5.0) for w in (0.0, 0.1, 0.2)]
    path = tmp_path / "runs.rrd"
    attitude.view_runs(runs, failed={2: "the nutation bound was exceeded"}, full=1, path=path)
    frame = read_rrd({"runs": path})["runs"]
    for i, r in enumerate(runs):
        tips = axis_tips(attitude_of(r)).astype(np.float32)
        logged = frame[f"/runs/{i}/tips:Points3D:positions"]
        for row in CHECKED_ROWS:
            row = row % len(r)
            np.testing.assert_array_equal(np.stack(logged[row]), tips[row])
        for axis, name in enumerate("xyz"):
            strip = frame[f"/runs/{i}/tip_{name}:LineStrips3D:strips"][0][0]
            np.testing.assert_array_equal(np.stack(strip), tips[:, axis, :])
            label = frame[f"/runs/{i}/tip_{name}:LineStrips3D:labels"][0][0]
            assert ("failed" in label) == (i == 2), label
    assert f"/runs/2/failed:Points3D:positions" in frame.columns
    assert f"/runs/0/failed:Points3D:positions" not in frame.columns
    np.testing.assert_array_equal(series(frame.rename(columns=lambda c: c.replace("/run/", "/")), "omega_x"), runs[1]["omega_x"])
