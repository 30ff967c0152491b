"""``attitude.campaign.view``: a campaign's runs flown again and overlaid in Rerun, the
failing ones marked, one opened in full; written to ``.rrd`` and read back with the
SDK's reader, the full run's series compared with ``attitude campaign rerun``'s CSV."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import attitude.campaign
from attitude.view import attitude as attitude_of
from attitude.view import axis_tips
from support import WORKSPACE, cli, read_csv

rr = pytest.importorskip("rerun", reason="the view tests need the attitude[view] extra (rerun-sdk[catalog])")

from test_view import CHECKED_ROWS, read_rrd, series  # noqa: E402

RUNS = 4
#: The run opened in full.
FULL = 1


@pytest.fixture(scope="module")
def campaign(tmp_path_factory) -> Path:
    """The repository's PD campaign cut to a few 20 s runs at a 50 ms step (a few
    hundred rows a run: the SDK's reader slows with rows), too short to settle, so its
    settling requirement is swapped for a bound on the final error that some runs
    meet and some miss."""
    spec = (WORKSPACE / "campaigns/pd_dispersed.toml").read_text()
    cut = (
        spec.replace("runs = 1000", f"runs = {RUNS}")
        .replace("stop_time = 60.0", "stop_time = 20.0")
        .replace("step = 0.01", "step = 0.05")
        .replace('metric = "settling_time"\nmax = 30.0', f'metric = "final_error"\nmax = {FINAL_ERROR_BOUND}')
    )
    assert cut.count("runs = ") == 1 and "step = 0.05" in cut and f"max = {FINAL_ERROR_BOUND}" in cut
    tmp = tmp_path_factory.mktemp("campaign")
    (tmp / "campaign.toml").write_text(cut)
    attitude.campaign.run(tmp / "campaign.toml", out=tmp / "out")
    return tmp / "out"


#: Bound on the final attitude error [rad], between the runs' final errors at 20 s
#: (0.013 to 0.024 for this seed), so that runs pass and fail.
FINAL_ERROR_BOUND = 0.02


def test_the_records_are_the_journals_with_pass_and_reason(campaign):
    recorded = attitude.campaign.records(campaign)
    assert [k for k, _, _ in recorded] == list(range(RUNS))
    failing = [k for k, passes, _ in recorded if not passes]
    assert 0 < len(failing) < RUNS, f"the bound {FINAL_ERROR_BOUND} should split the runs: {recorded}"
    for _, passes, why in recorded:
        assert passes == (why == ""), why
        if not passes:
            assert why.startswith("final_error = "), why


def test_a_campaigns_overlay_traces_each_run_and_marks_the_failing(campaign, tmp_path):
    path = tmp_path / "campaign.rrd"
    attitude.campaign.view(campaign, full=FULL, path=path)
    shell = tmp_path / "shell.rrd"
    assert attitude.campaign.main(["view", str(campaign), "--full", str(FULL), "--rrd", str(shell)]) == 0
    frames = read_rrd({"campaign": path, "shell": shell})
    frame = frames["campaign"]
    assert sorted(frames["shell"].columns) == sorted(frame.columns)
    trace = re.compile(r"/runs/(\d+)/tip_x:LineStrips3D:strips")
    traced = {int(m.group(1)) for m in map(trace.fullmatch, frame.columns) if m}
    assert traced == set(range(RUNS)), "one trace per run"
    why = {k: reason for k, passes, reason in attitude.campaign.records(campaign) if not passes}
    flown = attitude.campaign.rerun(campaign, range(RUNS))
    for k, (r, failure) in enumerate(flown):
        assert failure is None, failure
        tips = axis_tips(attitude_of(r)).astype(np.float32)
        logged = frame[f"/runs/{k}/tips:Points3D:positions"]
        for row in CHECKED_ROWS:
            np.testing.assert_array_equal(np.stack(logged[row % len(r)]), tips[row % len(r)])
        for axis, name in enumerate("xyz"):
            strip = frame[f"/runs/{k}/tip_{name}:LineStrips3D:strips"][0][0]
            np.testing.assert_array_equal(np.stack(strip), tips[:, axis, :])
            label = frame[f"/runs/{k}/tip_{name}:LineStrips3D:labels"][0][0]
            assert (f"failed, {why[k]}" in label) if k in why else ("failed" not in label), label
        assert (f"/runs/{k}/failed:Points3D:positions" in frame.columns) == (k in why)


def test_the_full_runs_series_equal_the_command_lines_rerun_csv(campaign, tmp_path):
    path = tmp_path / "full.rrd"
    attitude.campaign.view(campaign, runs=[0, 3], full=FULL, path=path)
    frame = read_rrd({"full": path})["full"]
    rerun = cli("campaign", "rerun", str(campaign), "--run", str(FULL), "--csv", "-", "--plot", str(tmp_path / "k.png"))
    names, rows = read_csv(rerun.stdout)
    traced = {c.split("/")[2] for c in frame.columns if re.fullmatch(r"/runs/\d+/tip_x:LineStrips3D:strips", c)}
    assert traced == {"0", "1", "3"}, "the full run is flown beside the runs asked for"
    full = frame.rename(columns=lambda c: c.replace("/run/", "/"))
    assert len(rows) > 100
    for i, name in enumerate(names[1:], start=1):
        np.testing.assert_array_equal(series(full, name), rows[:, i], err_msg=name)
    (r, _), = attitude.campaign.rerun(campaign, [FULL])
    assert r.columns == names
    np.testing.assert_array_equal(r.data, rows)


def test_a_run_the_campaign_does_not_have_is_refused(campaign):
    with pytest.raises(ValueError, match=f"runs 0 to {RUNS - 1}, not {RUNS}"):
        attitude.campaign.rerun(campaign, [RUNS])
