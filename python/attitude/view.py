"""3D views of runs with Rerun (the ``attitude[view]`` extra: ``pip install
'./python[view]'``).

:func:`view` logs one run: the body as a box with its body axes (x red, y green, z
blue) turning by the run's attitude in the model's reference frame, the model's
vectors, and every column of the run as a time series on the same ``time``
timeline (and a ``row`` timeline counting output rows). :func:`view_runs` overlays
many runs: every run's body-axis tips as traces, the failed ones marked, and one
run in full. What is drawn comes from the model's declaration
(``attitude.model(name).view``), so a new model gets a view with no code here.

Conventions: our quaternion (q1, q2, q3, q4), q4 scalar, rotates the reference frame
into the body (the reference-to-body direction cosines C of eq. 13.71); Rerun's
quaternion is xyzw and rotates a child frame (the body) into its parent (the
reference frame). :func:`rerun_quaternion` is the one place that converts.

Rerun stores a transform's quaternion and arrows in float32; the float64 values of
the logged quaternion are logged beside it as the time series
``reference/body/quaternion_xyzw``.
"""

from __future__ import annotations

import os
import sys
from typing import TYPE_CHECKING, Any, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _native
from .result import RunResult

if TYPE_CHECKING:  # the Rerun SDK is an optional extra
    import rerun

#: Body-axis colours: x red, y green, z blue (RGB).
AXIS_COLORS = np.array([[230, 40, 40], [40, 190, 40], [40, 90, 230]], dtype=np.uint8)
#: Colour of the vectors the model declares, in declaration order (cycled).
VECTOR_COLORS = np.array(
    [[250, 200, 40], [200, 80, 220], [40, 200, 210], [240, 130, 40], [150, 150, 150], [120, 60, 20]], dtype=np.uint8
)
#: Length of the drawn body axes and of each vector at its largest over a run.
AXIS_LENGTH = 1.5
VECTOR_LENGTH = 2.0


def rerun_quaternion(q: Any) -> np.ndarray:
    """Rerun's xyzw quaternion (rotation from the body, the child frame, to the
    reference frame, its parent) of our (q1, q2, q3, q4), reference to body, for one
    quaternion ``[4]`` or many ``[T, 4]``; normalised.

    Our C = (q4^2 - q.q) I + 2 q q^T - 2 q4 S(q) maps reference components to body
    components; the child-to-parent rotation maps body components to reference ones,
    C^T = (q4^2 - q.q) I + 2 q q^T + 2 q4 S(q), which is the Hamilton rotation matrix
    of x, y, z, w = q1, q2, q3, q4. The two inversions (reference into body versus
    child to parent; our sign of S versus Hamilton's) cancel: the numbers keep their
    order and sign.
    """
    q = np.asarray(q, dtype=np.float64)
    if q.shape[-1] != 4:
        raise ValueError(f"a quaternion has 4 entries (q1, q2, q3, q4), not {q.shape[-1]}")
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if not np.all(np.isfinite(norm)) or np.any(norm < 1e-6):
        raise ValueError("a quaternion to view must be finite and not near zero")
    return q / norm


def dcm(q: Any) -> np.ndarray:
    """The reference-to-body direction cosines C (eq. 13.71) of our quaternions
    ``[..., 4]`` (normalised first): ``v_body = C @ v_reference``."""
    q = rerun_quaternion(q)
    v, s = q[..., :3], q[..., 3]
    eye = np.eye(3)
    skew = np.zeros(q.shape[:-1] + (3, 3))
    skew[..., 0, 1], skew[..., 0, 2], skew[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    skew[..., 1, 0], skew[..., 2, 0], skew[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    vv = v[..., :, None] * v[..., None, :]
    return (s * s - np.sum(v * v, axis=-1))[..., None, None] * eye + 2.0 * vv - 2.0 * s[..., None, None] * skew


def quaternion_from_euler321(phi: Any, theta: Any, psi: Any) -> np.ndarray:
    """Our quaternion (q1, q2, q3, q4), reference to body, of the 3-2-1 angles: yaw psi
    about z, then pitch theta about the new y, then roll phi about the new x [rad]
    (C = C1(phi) C2(theta) C3(psi)); ``[T, 4]`` for arrays of angles."""
    h = [np.asarray(a, dtype=np.float64) / 2.0 for a in (phi, theta, psi)]
    (cf, sf), (ct, st), (cp, sp) = [(np.cos(a), np.sin(a)) for a in h]
    return np.stack(
        [
            sf * ct * cp - cf * st * sp,
            cf * st * cp + sf * ct * sp,
            cf * ct * sp - sf * st * cp,
            cf * ct * cp + sf * st * sp,
        ],
        axis=-1,
    )


def _values(result: RunResult, name: str) -> np.ndarray:
    """The column ``name`` of a run, or its parameter of that name held over the run."""
    if name in result:
        return result[name]
    if name in result.parameters:
        return np.full(len(result), float(result.parameters[name]))
    raise KeyError(f"the run of {result.model} has no column or parameter named {name}")


def _description(result: RunResult) -> Dict[str, Any]:
    return _native.model(result.model).view


def attitude(result: RunResult) -> np.ndarray:
    """The run's attitude as our quaternion (q1, q2, q3, q4), reference to body,
    ``[T, 4]``, from what its model declares: its quaternion, its 3-2-1 Euler angles
    (an aircraft without a quaternion) or its pitch alone (a longitudinal model)."""
    declared = _description(result)["attitude"]
    if declared is None:
        raise ValueError(f"the model {result.model} declares no attitude to view")
    kind, names = declared
    columns = [_values(result, n) for n in names]
    if kind == "quaternion":
        return np.stack(columns, axis=-1)
    if kind == "euler321":
        return quaternion_from_euler321(*columns)
    zero = np.zeros(len(result))
    return quaternion_from_euler321(zero, columns[0], zero)


def _rerun():
    try:
        import rerun
    except ImportError:
        raise ImportError(
            "attitude.view needs the Rerun SDK: pip install 'attitude[view]' (rerun-sdk)"
        ) from None
    return rerun


def blueprint(result: RunResult, root: str = "") -> Any:
    """The layout a view opens with: the body in its reference frame on the left; the
    states, and the outputs and inputs (tabs), as time series of the whole run on the
    right; the time cursor following the latest row (the end of a run)."""
    import rerun.blueprint as rrb

    info = _native.model(result.model)
    whole = rrb.VisibleTimeRange("time", start=rrb.TimeRangeBoundary.infinite(), end=rrb.TimeRangeBoundary.infinite())

    def plot(name: str, variables: Sequence[Any]) -> Any:
        contents = [f"/{root}series/{v.name}" for v in variables]
        span = rrb.TimeAxis(view_range=rrb.TimeRange(start=rrb.TimeRangeBoundary.infinite(), end=rrb.TimeRangeBoundary.infinite()))
        return rrb.TimeSeriesView(origin=f"/{root}series", contents=contents, name=name, axis_x=span, time_ranges=whole)

    frame = info.view["reference_frame"] or "reference frame"
    others = [plot("outputs", info.outputs)] + ([plot("inputs", info.inputs)] if info.inputs else [])
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin=f"/{root}reference", name=f"{result.model} in the {frame}"),
            rrb.Vertical(plot("states", info.states), rrb.Tabs(*others)),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline="time", play_state="following"),
        collapse_panels=True,
    )


def _recording(
    name: str, path: Optional[Union[str, "os.PathLike[str]"]], spawn: bool, layout: Any = None
) -> "rerun.RecordingStream":
    """A recording writing to ``path`` and/or a spawned viewer (a viewer when neither),
    opening with ``layout`` (a blueprint) when given."""
    rr = _rerun()
    rec = rr.RecordingStream("attitude", recording_id=None)
    rec.send_recording_name(name)
    sinks: List[Any] = []
    if spawn or path is None:
        rr.spawn(connect=False)
        sinks.append(rr.GrpcSink())
    if path is not None:
        sinks.append(rr.FileSink(os.fspath(path)))
    rec.set_sinks(*sinks, default_blueprint=layout)
    return rec


def _times(rr: Any, result: RunResult) -> List[Any]:
    return [
        rr.TimeColumn("time", duration=result.time),
        rr.TimeColumn("row", sequence=np.arange(len(result), dtype=np.int64)),
    ]


def _half_sizes(result: RunResult) -> np.ndarray:
    """The box drawn for the body: the uniform cuboid with the body's principal
    moments J_xx, J_yy, J_zz when the model has them (half sizes proportional to
    sqrt(J_yy + J_zz - J_xx) ...), largest half size 1; a flat box otherwise."""
    p = result.parameters
    if all(k in p for k in ("J_xx", "J_yy", "J_zz")):
        j = np.array([p["J_xx"], p["J_yy"], p["J_zz"]], dtype=np.float64)
        squares = j.sum() - 2.0 * j
        if np.all(squares > 0.0):
            sizes = np.sqrt(squares)
            return sizes / sizes.max()
    return np.array([1.0, 0.6, 0.25])


def _log_body(rr: Any, rec: Any, result: RunResult, root: str) -> np.ndarray:
    """The reference frame, the body box and axes turning by the run's attitude;
    returns our quaternions [T, 4]."""
    description = _description(result)
    up = description["reference_z"] == "up"
    coordinates = rr.ViewCoordinates.RIGHT_HAND_Z_UP if up else rr.ViewCoordinates.RIGHT_HAND_Z_DOWN
    rec.log(f"{root}reference", coordinates, static=True)
    frame = description["reference_frame"]
    rec.log(
        f"{root}reference/axes",
        rr.Arrows3D(
            vectors=np.eye(3) * AXIS_LENGTH * 1.3,
            colors=[[120, 120, 120]] * 3,
            labels=list("XYZ"),
        ),
        static=True,
    )
    q = attitude(result)
    xyzw = rerun_quaternion(q)
    body = f"{root}reference/body"
    rec.send_columns(body, indexes=_times(rr, result), columns=rr.Transform3D.columns(quaternion=xyzw))
    rec.send_columns(
        f"{body}/quaternion_xyzw", indexes=_times(rr, result), columns=rr.Scalars.columns(scalars=xyzw)
    )
    rec.log(f"{body}/box", rr.Boxes3D(half_sizes=[_half_sizes(result)], colors=[[180, 180, 200]]), static=True)
    rec.log(
        f"{body}/axes",
        rr.Arrows3D(vectors=np.eye(3) * AXIS_LENGTH, colors=AXIS_COLORS, labels=["x", "y", "z"]),
        static=True,
    )
    return q


def _log_vectors(rr: Any, rec: Any, result: RunResult, root: str) -> None:
    """Each declared vector as an arrow from the body's centre, labelled with its name,
    in body axes (turning with the body) or reference axes, scaled so its longest is
    VECTOR_LENGTH (its components are series of their own)."""
    for i, (name, frame, components) in enumerate(_description(result)["vectors"]):
        v = np.stack([_values(result, c) for c in components], axis=-1)
        longest = float(np.max(np.linalg.norm(v, axis=-1))) if len(v) else 0.0
        if not np.isfinite(longest) or longest == 0.0:
            continue
        entity = f"{root}reference/body/{name}" if frame == "body" else f"{root}reference/{name}"
        color = VECTOR_COLORS[i % len(VECTOR_COLORS)]
        rec.send_columns(
            entity,
            indexes=_times(rr, result),
            columns=rr.Arrows3D.columns(
                vectors=v * (VECTOR_LENGTH / longest),
                colors=np.tile(color, (len(v), 1)),
                labels=[name] * len(v),
            ),
        )


def _log_series(rr: Any, rec: Any, result: RunResult, root: str) -> None:
    """Every column but time as a time series ``series/<name>``, float64 as the CSV."""
    for name in result.columns[1:]:
        rec.send_columns(
            f"{root}series/{name}", indexes=_times(rr, result), columns=rr.Scalars.columns(scalars=result[name])
        )


def _log_tip_trails(rr: Any, rec: Any, result: RunResult, q: np.ndarray, root: str) -> None:
    """Each body axis's tip (at AXIS_LENGTH) in the reference frame at every row,
    ``reference/tips`` (x, y, z in the axes' colours): the view shows those at the
    time cursor; giving the 3D view a visible time range in the viewer draws the
    trail they leave."""
    tips = axis_tips(q) * AXIS_LENGTH
    rec.send_columns(
        f"{root}reference/tips",
        indexes=_times(rr, result),
        columns=rr.Points3D.columns(
            positions=tips.reshape(-1, 3), colors=np.tile(AXIS_COLORS, (len(q), 1)), radii=np.full(3 * len(q), 0.03)
        ).partition([3] * len(q)),
    )


def log_run(rec: "rerun.RecordingStream", result: RunResult, root: str = "") -> None:
    """Logs one run into ``rec`` under the entity path ``root`` (empty, or ending in
    ``/``): ``reference`` (the model's reference frame and its axes),
    ``reference/body`` (the attitude as a transform; the box, the body axes, the
    body-axis vectors beneath it), ``reference/<vector>`` (reference-axis vectors),
    ``reference/tips`` (each body axis's tip at every row) and ``series/<column>``."""
    rr = _rerun()
    q = _log_body(rr, rec, result, root)
    _log_tip_trails(rr, rec, result, q, root)
    _log_vectors(rr, rec, result, root)
    _log_series(rr, rec, result, root)


def view(
    result: RunResult,
    path: Optional[Union[str, "os.PathLike[str]"]] = None,
    spawn: bool = False,
) -> "rerun.RecordingStream":
    """Shows one run in Rerun: writes it to ``path`` (an ``.rrd`` file, ``rerun
    FILE.rrd`` opens it) and/or streams it to a viewer it spawns (``spawn=True``, or
    when no ``path`` is given). Returns the recording, flushed."""
    rec = _recording(f"{result.scenario} ({result.model})", path, spawn, blueprint(result))
    log_run(rec, result)
    rec.flush()
    return rec


def axis_tips(q: Any) -> np.ndarray:
    """The tips of the unit body axes x, y, z in reference components, ``[T, 3, 3]``
    (``[t, axis, component]``): the rows of C, since a body axis e_i has reference
    components C^T e_i."""
    return dcm(q)


def view_runs(
    results: Sequence[RunResult],
    failed: Optional[Mapping[int, str]] = None,
    full: Optional[int] = None,
    path: Optional[Union[str, "os.PathLike[str]"]] = None,
    spawn: bool = False,
    indices: Optional[Sequence[int]] = None,
) -> "rerun.RecordingStream":
    """Overlays many runs of one reference frame: every run's body-axis tips as
    traces ``runs/<i>/tip_<axis>`` (x red, y green, z blue), the run's current tips
    as points on the timeline; the failed ones (``failed``: run index -> why) drawn in
    grey, labelled with why, with a marker at their last row. ``full`` logs that run
    in full (as :func:`view`) under ``run/``. ``path`` and ``spawn`` as in :func:`view`.

    A run's index is its position in ``results``, or ``indices[position]`` when
    given (a campaign's run numbers: ``attitude.campaign.view`` passes them), in the
    entity paths, the labels and the keys of ``failed`` and ``full``. A run that
    failed before its first row is given as an empty result or left out.
    """
    rr = _rerun()
    failed = dict(failed or {})
    names = list(range(len(results))) if indices is None else [int(i) for i in indices]
    if len(names) != len(results):
        raise ValueError(f"{len(results)} runs but {len(names)} indices")
    rec = _recording(f"{len(results)} runs", path, spawn)
    for i, result in zip(names, results):
        if len(result) == 0:
            continue
        tips = axis_tips(attitude(result))
        why = failed.get(i)
        for axis, name in enumerate("xyz"):
            color = [130, 130, 130] if why is not None else AXIS_COLORS[axis]
            label = f"run {i} {name}" + (f": failed, {why}" if why is not None else "")
            rec.log(
                f"runs/{i}/tip_{name}",
                rr.LineStrips3D([tips[:, axis, :]], colors=[color], labels=[label]),
                static=True,
            )
        rec.send_columns(
            f"runs/{i}/tips",
            indexes=_times(rr, result),
            columns=rr.Points3D.columns(positions=tips.reshape(-1, 3)).partition([3] * len(result)),
        )
        if why is not None:
            rec.log(
                f"runs/{i}/failed",
                rr.Points3D(tips[-1], colors=[[255, 0, 0]] * 3, radii=[0.05] * 3, labels=[f"run {i} failed: {why}"] * 3),
                static=True,
            )
    if full is not None:
        if indices is not None and full not in names:
            raise ValueError(f"run {full} to open in full is not among the runs given")
        log_run(rec, results[full if indices is None else names.index(full)], "run/")
    rec.flush()
    return rec


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m attitude.view SCENARIO [--set NAME=VALUE ...] [--stop-time T]
    [--output-interval DT] [--tolerance TOL] [--rrd FILE.rrd] [--spawn]``: runs the
    scenario as ``attitude run`` does (the same engine, the same numbers) and views it;
    ``attitude run SCENARIO --rerun FILE.rrd`` calls this."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m attitude.view", description=main.__doc__)
    parser.add_argument("scenario", help="built-in scenario name or scenario TOML file")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    parser.add_argument("--stop-time", type=float)
    parser.add_argument("--output-interval", type=float)
    parser.add_argument("--tolerance", type=float)
    parser.add_argument("--rrd", help="write the recording to this .rrd file")
    parser.add_argument("--spawn", action="store_true", help="show it in a viewer (the default without --rrd)")
    parser.add_argument(
        "--screenshot",
        metavar="FILE.png",
        help="save the viewer's picture of it (Rerun's native viewer; needs a display, e.g. xvfb-run)",
    )
    parser.add_argument("--window-size", default="1600x900", help="the viewer's size for --screenshot")
    args = parser.parse_args(argv)
    overrides: Dict[str, Union[float, bool]] = {}
    for assignment in args.set:
        name, sep, value = assignment.partition("=")
        if not sep:
            parser.error(f"--set {assignment}: expected NAME=VALUE")
        text = value.strip()
        try:
            overrides[name.strip()] = text == "true" if text in ("true", "false") else float(text)
        except ValueError:
            parser.error(f"--set {assignment}: {text} is not a number, true or false")
    from .result import run

    result = run(args.scenario, overrides or None, args.stop_time, args.output_interval, args.tolerance)
    if args.screenshot and not args.rrd:
        parser.error("--screenshot needs --rrd (the viewer opens that file)")
    view(result, args.rrd, args.spawn)
    if args.rrd:
        print(f"wrote {len(result)} rows of {result.scenario} to {args.rrd}", file=sys.stderr)
    if args.screenshot:
        return screenshot(args.rrd, args.screenshot, args.window_size)
    return 0


def screenshot(rrd: str, png: str, window_size: str = "1600x900") -> int:
    """Opens ``rrd`` in Rerun's native viewer, saves its window to ``png`` and quits
    (the viewer's own ``--screenshot-to``); returns the viewer's exit status."""
    import subprocess

    command = [sys.executable, "-m", "rerun", rrd, "--window-size", window_size, "--screenshot-to", png]
    return subprocess.run(command, check=False).returncode


if __name__ == "__main__":
    sys.exit(main())
