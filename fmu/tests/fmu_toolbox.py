"""Drives this project's FMUs and SSP packages through fmu-manipulation-toolbox
(PyPI fmu-manipulation-toolbox, Renault's FMU tools): its checker, and its
containers, which set inputs and read outputs before each step to resolve the
feed-through between the FMUs they hold. Called by fmu/tests/fmu_toolbox.rs, one
subcommand per check; each prints one line of key=value pairs and exits 0 only when
its check passed.

  check FMU...      `fmutool -input FMU -check` (the standard's XSD and the
                    toolbox's semantic checks) on each
  container SSP     `fmucontainer -container SSP:STEP` as a user runs it, then FMPy
                    runs the container to the package's stop time; and the same
                    package as a container built through the toolbox's Python API
                    with the plant's states exposed as outputs, run by FMPy to the
                    same time beside libcosim's run of the package: the loop must
                    settle at the controller's reference and end where libcosim's
                    does
"""

import math
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile

# The helpers the other importer checks use (packages are <Plant>_<Controller>.ssp).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
import fmi_importers  # noqa: E402

STEP_S = 0.01
QUATERNION = ["q1", "q2", "q3", "q4"]
RATES = ["omega_x", "omega_y", "omega_z"]
# The loop has settled: attitude error and body rates at the stop time.
ERROR_MAX_RAD = 1e-2
RATE_MAX_RAD_S = 1e-4
# The container and libcosim step the same FMUs with the same step and scheme.
AGREEMENT = 1e-9


def toolbox(tool, *args):
    """Runs one of the toolbox's command-line tools as a user does; (status, output)."""
    run = subprocess.run(
        [sys.executable, "-m", f"fmu_manipulation_toolbox.cli.{tool}", *args],
        capture_output=True,
        text=True,
    )
    return run.returncode, run.stdout + run.stderr


def check(*fmus):
    problems = 0
    for fmu in fmus:
        status, out = toolbox("fmutool", "-input", fmu, "-check")
        compliant = "seems to be compliant" in out and "No semantic error" in out
        if status != 0 or not compliant:
            problems += 1
            print(f"problem in {fmu} (status {status}):\n{out}", file=sys.stderr)
    print(f"problems={problems} fmus={len(fmus)}")
    return 0 if problems == 0 else 1


def stop_time(ssp):
    """The package's DefaultExperiment stop time [s]."""
    ssd = zipfile.ZipFile(ssp).read("SystemStructure.ssd").decode()
    return float(re.search(r'<ssd:DefaultExperiment [^>]*stopTime="([^"]+)"', ssd).group(1))


def as_a_user_would(ssp, work, stop):
    """fmucontainer on the package as it is, then FMPy to the stop time: the rows."""
    from fmpy import simulate_fmu

    os.makedirs(work)
    shutil.copy(ssp, work)
    name = os.path.basename(ssp)
    status, out = toolbox("fmucontainer", "-container", f"{name}:{STEP_S}", "-fmu-directory", work)
    container = os.path.join(work, name.replace(".ssp", ".fmu"))
    if status != 0 or not os.path.isfile(container):
        print(f"fmucontainer failed (status {status}):\n{out}", file=sys.stderr)
        return None
    return simulate_fmu(container, stop_time=stop, output_interval=STEP_S)


def with_plant_states(ssp, work, stop):
    """The package as a container whose outputs are the plant's states, run by FMPy to
    the stop time: the final (q, w)."""
    from fmpy import simulate_fmu
    from fmu_manipulation_toolbox.assembly import Assembly

    os.makedirs(work)
    shutil.copy(ssp, work)
    name = os.path.basename(ssp)
    assembly = Assembly(name, default_step_size=STEP_S, fmu_directory=pathlib.Path(work))
    plant = next(n for n in assembly.root.fmu_names_list if n.endswith(fmi_importers.plant_of(ssp) + ".fmu"))
    for state in RATES + QUATERNION:
        assembly.root.add_output(plant, state, state)
    assembly.make_fmu(fmi_version=2)
    r = simulate_fmu(os.path.join(work, name.replace(".ssp", ".fmu")), stop_time=stop, output_interval=STEP_S)
    end = r[-1]
    return [float(end[n]) for n in QUATERNION], [float(end[n]) for n in RATES], len(r)


def libcosim(ssp, stop):
    """libcosim's run of the package to the stop time: the final (q, w)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    fmi_importers.quiet_libcosim()
    ex = CosimExecution.from_ssp_file(ssp_path=ssp, step_size=int(round(STEP_S * 1e9)))
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    index = ex.slave_index_from_instance_name(fmi_importers.plant_of(ssp))
    pv = fmi_importers.variables(ex, index)
    ex.simulate_until(int(round(stop * 1e9)))
    q = observer.last_real_values(index, [pv[n] for n in QUATERNION])
    w = observer.last_real_values(index, [pv[n] for n in RATES])
    return q, w


def container(ssp):
    stop = stop_time(ssp)
    steps = int(round(stop / STEP_S))
    work = tempfile.mkdtemp(prefix="fmu-container-")
    try:
        rows = as_a_user_would(ssp, os.path.join(work, "as-is"), stop)
        if rows is None:
            return 1
        q, w, observed_rows = with_plant_states(ssp, os.path.join(work, "observed"), stop)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    ql, wl = libcosim(ssp, stop)
    error, rate = fmi_importers.attitude_error(q), math.sqrt(sum(v * v for v in w))
    apart = max(abs(a - b) for a, b in zip(q + w, list(ql) + list(wl)))
    reached = float(rows["time"][-1])
    print(
        f"stop_s={stop!r} steps={steps} rows={len(rows)} reached_s={reached!r} observed_rows={observed_rows} "
        f"error_rad={error:.3e} rate_rad_s={rate:.3e} libcosim_error_rad={fmi_importers.attitude_error(ql):.3e} "
        f"apart={apart:.3e}"
    )
    ok = (
        len(rows) == steps + 1
        and abs(reached - stop) <= 1e-9 * stop
        and error < ERROR_MAX_RAD
        and rate < RATE_MAX_RAD_S
        and apart <= AGREEMENT
    )
    return 0 if ok else 1


def main():
    command, args = sys.argv[1], sys.argv[2:]
    return {"check": check, "container": container}[command](*args)


if __name__ == "__main__":
    sys.exit(main())
