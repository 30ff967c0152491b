"""The Dask campaign against the local engine:
``python python/benchmarks/campaign_dask.py [RUNS]`` (default: all of
campaigns/benchmark.toml's 10,000).

Starts a scheduler and two single-threaded workers on 127.0.0.1, runs the benchmark
campaign once on every core of this machine and once on the cluster (chunks of
about a second of work), checks the two wrote the same files, and prints the wall
times, the chunks' number and size, and the cluster's cost per chunk beyond the
runs (what a larger cluster's sizing is computed from).
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import attitude.campaign
from distributed import Client

ROOT = Path(__file__).resolve().parents[2]


def load_average() -> str:
    return " ".join(Path("/proc/loadavg").read_text().split()[:3])


def main() -> None:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 10000
    text = (ROOT / "campaigns/benchmark.toml").read_text().replace("runs = 10000", f"runs = {runs}")
    tmp = Path(tempfile.mkdtemp(prefix="campaign-dask-"))
    spec = tmp / "benchmark.toml"
    spec.write_text(text)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    dask = str(Path(sys.executable).parent / "dask")
    log = open(tmp / "dask.log", "w")
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=log, stderr=subprocess.STDOUT)]
    procs += [subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--no-dashboard",
                                "--local-directory", str(tmp / f"w{i}")], stdout=log, stderr=subprocess.STDOUT)
              for i in range(2)]
    try:
        client = Client(address, timeout=60)
        client.wait_for_workers(2, timeout=60)
        print(f"{runs} runs, {os.cpu_count()} cores, load average {load_average()}")
        started = time.perf_counter()
        attitude.campaign.run(spec, out=tmp / "local")
        local = time.perf_counter() - started
        print(f"local engine: {local:.3f} s, load average {load_average()}")
        chunks = []
        started = time.perf_counter()
        attitude.campaign.run(spec, out=tmp / "dask", client=client, progress=chunks.append)
        on_dask = time.perf_counter() - started
        same = all((tmp / "local" / f).read_bytes() == (tmp / "dask" / f).read_bytes()
                   for f in ("runs.parquet", "summary.json"))
        sizes = [b.done - a.done for a, b in zip(chunks, chunks[1:])]
        print(f"Dask, 2 workers: {on_dask:.3f} s, {on_dask / local:.3f}x the local engine; "
              f"{len(chunks)} appends, chunks of {max(sizes, default=0)} runs; same files: {same}; "
              f"load average {load_average()}")
        # The cluster's own cost per task: empty tasks through the same scheduler.
        n = 2000
        started = time.perf_counter()
        client.gather(client.map(lambda k: k, range(n), pure=False))
        print(f"scheduler round trip per task: {1e6 * (time.perf_counter() - started) / n:.0f} us ({n} empty tasks)")
        client.close()
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(timeout=30)
        log.close()


if __name__ == "__main__":
    main()
