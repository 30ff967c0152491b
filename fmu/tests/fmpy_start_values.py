"""Start values of inputs through FMPy, the way a user gives them: simulate_fmu with
start_values={input: value}, which FMPy sets in Instantiated before initialisation.
Called by fmu/tests/fmpy.rs with the FMUs to check; for each one the run must
succeed and equal the run with the same values given as a constant input signal.
Prints one line of key=value pairs and exits 0 only when every FMU passed.

  python fmpy_start_values.py STOP INTERVAL FMU...
"""

import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu


def start_values(path):
    """Each input a tenth of its scale away from its start value."""
    inputs = [v for v in read_model_description(path).modelVariables if v.causality == "input"]
    return {v.name: float(v.start) + 0.1 * max(abs(float(v.start)), 1.0) for v in inputs}


def check(path, stop, interval):
    values = start_values(path)
    given = simulate_fmu(path, stop_time=stop, output_interval=interval, start_values=values)
    signal = np.array(
        [(0.0, *values.values()), (stop, *values.values())],
        dtype=[("time", np.float64)] + [(name, np.float64) for name in values],
    )
    held = simulate_fmu(path, stop_time=stop, output_interval=interval, input=signal)
    for name in given.dtype.names:
        if not np.array_equal(given[name], held[name]):
            raise AssertionError(f"{path}: {name} differs between start values and a held input signal")
    return len(values)


def main():
    stop, interval, fmus = float(sys.argv[1]), float(sys.argv[2]), sys.argv[3:]
    inputs = sum(check(path, stop, interval) for path in fmus)
    print(f"fmus={len(fmus)} inputs={inputs}")


if __name__ == "__main__":
    main()
