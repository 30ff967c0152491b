"""attitude.campaign: the same files as ``attitude campaign``, byte for byte, from
the local engine and from a real Dask cluster on 127.0.0.1 (a scheduler and two
worker processes), also when a worker is killed mid-campaign."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Dict, Iterator, List

import pytest

import attitude.campaign
from support import WORKSPACE, cli

# A short campaign of the repository's closed loop (catalog PD law, dispersed
# inertia, rates and attitude): 20 s runs, so a few seconds of work in all.
SPEC = (WORKSPACE / "campaigns/pd_dispersed.toml").read_text()


def spec_file(tmp_path: Path, runs: int) -> Path:
    """The repository's PD campaign cut to ``runs`` runs of 20 s."""
    text = SPEC.replace("runs = 1000", f"runs = {runs}").replace("stop_time = 60.0", "stop_time = 20.0")
    assert text != SPEC
    path = tmp_path / "spec" / "campaign.toml"
    path.parent.mkdir(exist_ok=True)
    path.write_text(text)
    return path


def outputs(out: Path) -> Dict[str, bytes]:
    """Every file a campaign wrote but the journal (whose frames come in the order
    runs finished)."""
    files = {str(p.relative_to(out)): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    files.pop("journal.bin")
    return files


def assert_same_files(a: Path, b: Path) -> None:
    fa, fb = outputs(a), outputs(b)
    assert sorted(fa) == sorted(fb)
    assert {"runs.parquet", "summary.json", "spec.toml"} <= set(fa)
    for name in fa:
        assert fa[name] == fb[name], f"{name} differs"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_the_local_engine_writes_what_the_command_line_writes(tmp_path):
    spec = spec_file(tmp_path, 40)
    done = cli("campaign", str(spec), "--out", str(tmp_path / "cli"))
    result = attitude.campaign.run(spec, out=tmp_path / "python")
    assert_same_files(tmp_path / "cli", tmp_path / "python")
    assert result.text + f"wrote {tmp_path / 'cli'}\n" == done.stdout
    assert result.summary["runs_done"] == 40 and not result.stopped


def test_a_campaign_that_is_not_valid_is_refused_with_its_sentence(tmp_path):
    with pytest.raises(ValueError, match="runs must be 1"):
        attitude.campaign.run(SPEC.replace("runs = 1000", "runs = 0"), out=tmp_path / "bad")
    with pytest.raises(FileNotFoundError):
        attitude.campaign.run(tmp_path / "missing.toml", out=tmp_path / "bad")


class Cluster:
    """A Dask scheduler and two single-threaded worker processes (no nanny, so a
    killed worker stays dead) on 127.0.0.1."""

    def __init__(self, tmp: Path) -> None:
        self.address = f"tcp://127.0.0.1:{free_port()}"
        bin_dir = Path(sys.executable).parent
        # The script run by this interpreter, not by its shebang's (a venv copied from
        # elsewhere keeps the shebang of where it was made, and that one's package).
        dask = [sys.executable, str(bin_dir / "dask")]
        env = dict(os.environ, PATH=f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}")
        self.log = open(tmp / "dask.log", "w")
        port = self.address.rsplit(":", 1)[1]
        self.scheduler = subprocess.Popen(
            [*dask, "scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard"],
            stdout=self.log, stderr=subprocess.STDOUT, env=env, cwd=tmp,
        )
        self.workers: List[subprocess.Popen] = [
            subprocess.Popen(
                [*dask, "worker", self.address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                 "--name", f"w{i}", "--local-directory", str(tmp / f"w{i}")],
                stdout=self.log, stderr=subprocess.STDOUT, env=env, cwd=tmp,
            )
            for i in range(2)
        ]
        from distributed import Client

        self.client = Client(self.address, timeout=60)
        self.client.wait_for_workers(2, timeout=60)

    def stop(self) -> None:
        self.client.close()
        for p in [*self.workers, self.scheduler]:
            if p.poll() is None:
                p.terminate()
        for p in [*self.workers, self.scheduler]:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
        self.log.close()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory) -> Iterator[Cluster]:
    c = Cluster(tmp_path_factory.mktemp("dask"))
    try:
        yield c
    finally:
        c.stop()


def test_dask_writes_what_the_local_engine_writes(tmp_path, cluster):
    spec = spec_file(tmp_path, 60)
    attitude.campaign.run(spec, out=tmp_path / "local")
    result = attitude.campaign.run(spec, out=tmp_path / "dask", client=cluster.client, chunk_runs=7)
    assert_same_files(tmp_path / "local", tmp_path / "dask")
    assert result.summary["runs_done"] == 60
    # The command line's --dask goes through the same driver.
    env = dict(os.environ, ATTITUDE_PYTHON=sys.executable)
    done = subprocess.run(
        [str(WORKSPACE / "target/release/attitude"), "campaign", str(spec), "--out", str(tmp_path / "cli"),
         "--dask", cluster.address],
        capture_output=True, text=True, env=env, timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert_same_files(tmp_path / "local", tmp_path / "cli")


def test_a_worker_killed_mid_campaign_loses_no_run(tmp_path, cluster):
    spec = spec_file(tmp_path, 400)
    attitude.campaign.run(spec, out=tmp_path / "local")
    chunks_done = threading.Event()
    seen = []

    def progress(p):
        seen.append(p.done)
        if len(seen) == 2:
            chunks_done.set()

    outcome = {}

    def drive():
        outcome["result"] = attitude.campaign.run(
            spec, out=tmp_path / "dask", client=cluster.client, chunk_runs=5, progress=progress
        )

    driver = threading.Thread(target=drive)
    driver.start()
    assert chunks_done.wait(timeout=120)
    victim = cluster.workers[0]
    victim.send_signal(signal.SIGKILL)
    victim.wait(timeout=20)
    driver.join(timeout=300)
    assert not driver.is_alive()
    assert seen[-1] == 400 and seen[-1] > seen[1], "the kill came after the campaign ended"
    assert outcome["result"].summary["runs_done"] == 400
    assert_same_files(tmp_path / "local", tmp_path / "dask")


def test_dask_flies_the_external_controller_process_as_the_local_engine_does(tmp_path, cluster):
    # Each worker starts the controller processes of its chunk itself, from the same path.
    pd = WORKSPACE / "target/release/attitude-pd-controller"
    text = (WORKSPACE / "campaigns/external_pd.toml").read_text()
    cut = (text.replace("runs = 200", "runs = 12").replace("stop_time = 60.0", "stop_time = 2.0")
           .replace("../target/release/attitude-pd-controller", str(pd)))
    assert cut.count(str(pd)) == 1 and "runs = 12" in cut
    spec = tmp_path / "spec" / "campaign.toml"
    spec.parent.mkdir(exist_ok=True)
    spec.write_text(cut)
    attitude.campaign.run(spec, out=tmp_path / "local")
    result = attitude.campaign.run(spec, out=tmp_path / "dask", client=cluster.client, chunk_runs=5)
    assert_same_files(tmp_path / "local", tmp_path / "dask")
    assert result.summary["runs_done"] == 12
    assert result.summary["failed_to_run"] == 0


def test_a_python_controller_process_flies_the_catalog_laws_runs_bit_for_bit(tmp_path):
    # campaigns/external_python.toml, short, with this interpreter; and the same
    # campaign with the catalog law in process in its place.
    text = (WORKSPACE / "campaigns/external_python.toml").read_text()
    example = WORKSPACE / "python/examples/campaign_controller.py"
    short = text.replace("runs = 100", "runs = 6").replace("stop_time = 60.0", "stop_time = 3.0")
    external = short.replace("python3 ../python/examples/campaign_controller.py", f"{sys.executable} {example}")
    start, end = short.index("[controller]"), short.index("[[dispersion]]")
    catalog = (short[:start] + '[controller]\ncatalog = "AttitudePdController"\n'
               'parameters = { omega_n = 0.3, zeta = 0.9 }\n\n' + short[end:])
    assert external.count(str(example)) == 1 and "runs = 6" in catalog
    spec = tmp_path / "spec"
    spec.mkdir()
    (spec / "external.toml").write_text(external)
    (spec / "catalog.toml").write_text(catalog)
    a = attitude.campaign.run(spec / "external.toml", out=tmp_path / "external")
    b = attitude.campaign.run(spec / "catalog.toml", out=tmp_path / "catalog")
    assert a.summary["runs_done"] == 6 and a.summary["failed_to_run"] == 0, a.text
    import pandas as pd

    ra, rb = pd.read_parquet(tmp_path / "external/runs.parquet"), pd.read_parquet(tmp_path / "catalog/runs.parquet")
    assert list(ra.columns) == list(rb.columns)
    for column in ra.columns:
        if ra[column].dtype.kind == "f":
            bits_a, bits_b = ra[column].to_numpy().view("u8"), rb[column].to_numpy().view("u8")
            assert (bits_a == bits_b).all(), f"{column}: {ra[column].tolist()} != {rb[column].tolist()}"
        else:
            assert ra[column].tolist() == rb[column].tolist(), column


def test_a_python_controller_that_fails_fails_its_run_with_its_stderr(tmp_path):
    text = (WORKSPACE / "campaigns/external_python.toml").read_text()
    example = WORKSPACE / "python/examples/campaign_controller.py"
    bad = (text.replace("runs = 100", "runs = 2").replace("stop_time = 60.0", "stop_time = 1.0")
           .replace("python3 ../python/examples/campaign_controller.py",
                    f"{sys.executable} {example} --parameter no_such_gain=1"))
    spec = tmp_path / "bad.toml"
    spec.write_text(bad)
    result = attitude.campaign.run(spec, out=tmp_path / "bad")
    assert result.summary["failed_to_run"] == 2, result.text
    reasons = [reason for _, _, reason in attitude.campaign.records(tmp_path / "bad")]
    assert len(reasons) == 2 and all(
        "exited with status 1 after 0 of 100 steps" in r and "no_such_gain" in r for r in reasons
    ), reasons


DESTROY_THEN_FLY = '''
import os, attitude
env = os.environ
client = attitude.PlantClient(env["ATTITUDE_SERVICE"], prefix=env["ATTITUDE_IOX2_PREFIX"], wait="hybrid")
plant = client.attach(int(env["ATTITUDE_PLANT"]), env["ATTITUDE_MODEL"])
try:
    plant.destroy()
    raise SystemExit("the run's service destroyed its plant")
except attitude.PlantServerError:
    pass
h, stop = float(env["ATTITUDE_STEP"]), float(env["ATTITUDE_STOP"])
for _ in range(round(stop / h)):
    plant.step([0.0] * len(plant.input_names), h)
'''


def test_a_refused_destroy_leaves_the_plant_reachable(tmp_path):
    # The run's plant service refuses Destroy; the Python object must still step the
    # plant (it dropped its handle before the reply, so every later call said
    # "the plant was destroyed").
    script = tmp_path / "destroy_then_fly.py"
    script.write_text(DESTROY_THEN_FLY)
    text = (WORKSPACE / "campaigns/external_python.toml").read_text()
    start, end = text.index("[controller]"), text.index("[[dispersion]]")
    spec = (text[:start] + f'[controller]\ncommand = "{sys.executable} {script}"\n\n' + text[end:])
    spec = spec.replace("runs = 100", "runs = 2").replace("stop_time = 60.0", "stop_time = 1.0")
    (tmp_path / "spec.toml").write_text(spec)
    result = attitude.campaign.run(tmp_path / "spec.toml", out=tmp_path / "out")
    assert result.summary["runs_done"] == 2 and result.summary["failed_to_run"] == 0, result.text
