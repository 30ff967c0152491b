"""Checks an attitude FMU with FMPy: validation, then a co-simulation compared with
the library's in-process run.

Called by fmu/tests/fmpy.rs, which builds the .fmu and writes the reference CSV
(Dopri5 at the same tolerance, the same communication points, every output).

usage: fmpy_check.py FMU REFERENCE_CSV --stop-time T --output-interval H
           --tolerance TOL [--start NAME=VALUE ...] [--ramp NAME=V0,V1 ...]
           [--fmi-type CoSimulation|ModelExchange] [--max-rel R]

A ramp is an input signal linear from V0 at t = 0 to V1 at the stop time (V0 = V1
for a constant input). Model Exchange runs FMPy's CVODE at the tolerance given.
Prints one summary line of key=value pairs; exits 0 when FMPy finds no problems
and every value agrees to --max-rel (default 1e-12) relative to the variable's
largest magnitude or its nominal value (1 unless the model says otherwise), whichever
is larger: a quantity that stays near zero, such as a conserved momentum component
of 0, has no scale of its own.
"""

import argparse
import csv
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

REL_TOL = 1e-12


def main():
    p = argparse.ArgumentParser()
    p.add_argument("fmu")
    p.add_argument("reference")
    p.add_argument("--stop-time", type=float, required=True)
    p.add_argument("--output-interval", type=float, required=True)
    p.add_argument("--tolerance", type=float, required=True)
    p.add_argument("--start", action="append", default=[])
    p.add_argument("--ramp", action="append", default=[])
    p.add_argument("--fmi-type", default="CoSimulation", choices=["CoSimulation", "ModelExchange"])
    p.add_argument("--max-rel", type=float, default=REL_TOL)
    a = p.parse_args()

    problems = validate_fmu(a.fmu)
    for problem in problems:
        print("validation problem:", problem, file=sys.stderr)
    if problems:
        print(f"problems={len(problems)}")
        return 1

    start_values = {k: float(v) for k, v in (s.split("=", 1) for s in a.start)}
    ramps = [(k, [float(x) for x in v.split(",")]) for k, v in (r.split("=", 1) for r in a.ramp)]
    signals = None
    if ramps:
        dtype = [("time", np.float64)] + [(k, np.float64) for k, _ in ramps]
        rows = [tuple([0.0] + [v[0] for _, v in ramps]), tuple([a.stop_time] + [v[1] for _, v in ramps])]
        signals = np.array(rows, dtype=dtype)

    with open(a.reference, newline="") as f:
        outputs = [name for name in next(csv.reader(f))[1:]]

    result = simulate_fmu(
        a.fmu,
        fmi_type=a.fmi_type,
        solver="CVode",
        start_time=0.0,
        stop_time=a.stop_time,
        output_interval=a.output_interval,
        relative_tolerance=a.tolerance,
        start_values=start_values,
        input=signals,
        output=outputs,
    )

    with open(a.reference, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        reference = [[float(x) for x in row] for row in reader]

    if len(reference) != len(result):
        print(f"rows differ: reference {len(reference)} FMPy {len(result)}", file=sys.stderr)
        print(f"problems=0 rows_reference={len(reference)} rows_fmpy={len(result)}")
        return 1

    nominal = {v.name: float(v.nominal) if v.nominal is not None else 1.0 for v in read_model_description(a.fmu).modelVariables}
    worst = 0.0
    inexact = 0
    worst_name = ""
    for j, name in enumerate(header):
        ours = np.array([row[j] for row in reference])
        theirs = np.asarray(result[name], dtype=np.float64)
        floor = nominal.get(name, 1.0) if j > 0 else 0.0
        scale = max(np.max(np.abs(ours)), floor, np.finfo(float).tiny)
        rel = float(np.max(np.abs(ours - theirs)) / scale)
        inexact += int(np.count_nonzero(ours != theirs))
        if rel > worst:
            worst, worst_name = rel, name
    print(
        f"problems=0 rows={len(result)} variables={len(header) - 1} "
        f"max_rel={worst:.3e} worst={worst_name or '-'} inexact={inexact}"
    )
    return 0 if worst <= a.max_rel else 1


if __name__ == "__main__":
    sys.exit(main())
