"""The Python package's benchmark, every figure side by side in one run.

1. One communication step of RigidSpacecraft (Ex. 13.2, 10 ms, DP5(4) at 1e-10)
   with its inputs set and every state and output readable afterwards:
   - from Python: ``plant.step(u, 0.01); y = plant.all_outputs``;
   - in Rust, the same work (``plant.steps(u, 0.01, n)``: step, then every state
     and output written, n times in one call);
   - FMPy on the model's own FMU (FMI 2.0 CS): ``setReal`` of the inputs,
     ``doStep``, ``getReal`` of every state and output.
   Batches of each interleaved, so that the machine's noise hits all alike; p50
   (min-max) ns per step over the batches.
2. ``simulate_batch`` of N runs of Ex. 13.2 (40 s, rows every 10 ms, omega_x
   dispersed, three columns kept) on every core, beside the same N runs one after
   the other in Rust on one thread (``threads=1``) divided by the cores.

    target/venv/bin/python python/benchmarks/bench.py [--runs 10000] [--batches 31]

Needs the package installed (``pip install ./python``), FMPy, and the release
build (``target/release/attitude`` packages the FMU).
"""

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

import attitude

WORKSPACE = Path(__file__).resolve().parents[2]
H = 0.01
MODEL = "RigidSpacecraft"


def fmu_slave(directory):
    """The RigidSpacecraft FMU, packaged by the command line and instantiated by FMPy."""
    cli = Path(os.environ.get("CARGO_TARGET_DIR", WORKSPACE / "target")) / "release" / "attitude"
    subprocess.run([str(cli), "fmu", "--out", directory, "--fmi", "2"], check=True, capture_output=True)
    path = os.path.join(directory, f"{MODEL}.fmu")
    md = read_model_description(path)
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(path, unzipdir=os.path.join(directory, "unzipped")),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="bench",
    )
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    return fmu


def python_steps(plant, u, n):
    """n steps from Python, every output read; ns per step."""
    step = plant.step
    t0 = time.perf_counter_ns()
    for _ in range(n):
        step(u, H)
        y = plant.all_outputs
    t1 = time.perf_counter_ns()
    assert y.shape[0] == 24
    return (t1 - t0) / n


def rust_steps(plant, u, n):
    """The same work in Rust; ns per step."""
    t0 = time.perf_counter_ns()
    plant.steps(u, H, n)
    return (time.perf_counter_ns() - t0) / n


def fmpy_steps(fmu, state, u, n):
    """n FMPy steps (setReal, doStep, getReal of every output); ns per step."""
    inputs, outputs = state["inputs"], state["outputs"]
    set_real, do_step, get_real = fmu.setReal, fmu.doStep, fmu.getReal
    t = state["time"]
    t0 = time.perf_counter_ns()
    for _ in range(n):
        set_real(inputs, u)
        do_step(t, H)
        t += H
        y = get_real(outputs)
    t1 = time.perf_counter_ns()
    state["time"] = t
    assert len(y) == 24
    return (t1 - t0) / n


def summary(values):
    return statistics.median(values), min(values), max(values)


def step_benchmark(batches, per_batch):
    d = attitude.model(MODEL)
    u = np.zeros(len(d.inputs))
    python_plant, rust_plant = attitude.Plant(MODEL), attitude.Plant(MODEL)
    with tempfile.TemporaryDirectory() as directory:
        fmu = fmu_slave(directory)
        n_params = len(d.parameters)
        state = {
            "time": 0.0,
            "inputs": list(range(n_params, n_params + len(d.inputs))),
            "outputs": list(range(n_params + len(d.inputs), n_params + len(d.inputs) + len(d.states) + len(d.outputs))),
        }
        results = {"python": [], "rust": [], "fmpy": []}
        for _ in range(batches):
            results["python"].append(python_steps(python_plant, u, per_batch))
            results["rust"].append(rust_steps(rust_plant, u, per_batch))
            results["fmpy"].append(fmpy_steps(fmu, state, list(u), per_batch))
        fmu.terminate()
        fmu.freeInstance()
    return {k: summary(v) for k, v in results.items()}


def batch_benchmark(runs):
    rng = np.random.default_rng(2)
    values = (0.1 + 0.01 * rng.standard_normal(runs)).reshape(-1, 1)
    keep = ["omega_x", "omega_y", "omega_z"]
    cores = os.cpu_count() or 1
    t0 = time.perf_counter()
    batch = attitude.simulate_batch("ex13_2", values, ["omega_x"], outputs=keep)
    t_batch = time.perf_counter() - t0
    t0 = time.perf_counter()
    single = attitude.simulate_batch("ex13_2", values, ["omega_x"], outputs=keep, threads=1)
    t_single = time.perf_counter() - t0
    assert np.array_equal(batch, single), "the batch differs from its runs one at a time"
    return {"runs": runs, "rows": batch.shape[1], "cores": cores, "batch": t_batch, "single": t_single}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=10_000, help="runs of the batch benchmark")
    ap.add_argument("--batches", type=int, default=31, help="interleaved batches of the step benchmark")
    ap.add_argument("--steps", type=int, default=5_000, help="steps per batch")
    a = ap.parse_args()
    print(f"# {platform.platform()}, Python {platform.python_version()}, attitude {attitude.__version__}, "
          f"{os.cpu_count()} cores, load average before {os.getloadavg()}")
    steps = step_benchmark(a.batches, a.steps)
    rust = steps["rust"][0]
    print(f"\nOne step of {MODEL} (10 ms, inputs set, every output readable), ns per step, p50 (min-max) "
          f"over {a.batches} interleaved batches of {a.steps}:\n")
    print("| how | ns per step | beside Rust |")
    print("|---|---|---|")
    for key, label in (("rust", "Rust, the same work (`Plant.steps`)"), ("python", "`Plant.step` from Python"),
                       ("fmpy", "FMPy: `setReal` + `doStep` + `getReal`, our FMU")):
        p50, lo, hi = steps[key]
        print(f"| {label} | {p50:,.0f} ({lo:,.0f}-{hi:,.0f}) | {p50 - rust:+,.0f} ns, {p50 / rust:.2f}x |")
    print(f"\nPython beside Rust: +{steps['python'][0] - rust:.0f} ns (target within 500 ns); FMPy / Python: "
          f"{steps['fmpy'][0] / steps['python'][0]:.2f}x (target at least 5x)")
    b = batch_benchmark(a.runs)
    ideal = b["single"] / b["cores"]
    print(f"\nsimulate_batch of {b['runs']:,} Ex. 13.2 runs (40 s, {b['rows']} rows each, 3 columns kept):")
    print(f"  batch on {b['cores']} cores: {b['batch']:.2f} s; the {b['runs']:,} runs one at a time on one thread: "
          f"{b['single']:.2f} s, / {b['cores']} cores = {ideal:.2f} s; ratio {b['batch'] / ideal:.3f} (target at most 1.15)")
    print(f"# load average after {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
