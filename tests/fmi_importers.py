"""Drives this project's FMUs and SSP packages through importers nobody here wrote:
libcosim (libcosimpy, Open Simulation Platform) and FMPy's SSP and cross-check
support. Called by fmu/tests/importers.rs, one subcommand per check; each prints one
line of key=value pairs and exits 0 only when its check passed.

  validate FMU...                              fmpy.validation.validate_fmu on each
  libcosim-loops PLANT_FMU CONTROLLER_FMU      two loops wired by hand in one execution
  libcosim-ssp SSP                             a loop loaded from an .ssp
  libcosim-ssp-binding SSP                     the package's parameter value reaches the
                                               plant: a copy with one changed runs apart
  fmpy-ssp SSP                                 the same package through fmpy.ssp
  cross-check VENDOR_DIR                       FMPy's vendor-repository validation, and a
                                               simulation of every FMU against its _ref.csv

A loop converges when it has settled near the controller's reference: over the last
5 s of the experiment the attitude error (the principal angle of the quaternion
relative to the identity reference) and the body rates no longer change, and the
error is small. (A gravity-gradient plant settles rotating with its orbit, a little
off the reference, where the controller's damping and the gravity torque balance.)
"""

import math
import os
import shutil
import sys
import tempfile
import zipfile

STEP_NS = 10_000_000  # 10 ms
STOP_S = 60.0
SETTLE_S = 55.0
ERROR_MAX_RAD = 1e-2
ERROR_DRIFT_MAX_RAD = 1e-5
RATE_DRIFT_MAX_RAD_S = 1e-6


def attitude_error(q):
    n = math.sqrt(sum(v * v for v in q))
    vec = math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2) / n
    return 2.0 * math.atan2(vec, abs(q[3]) / n)


def converged(prefix, before, after):
    """`before` and `after` are (q, w) at SETTLE_S and STOP_S."""
    (q0, w0), (q1, w1) = before, after
    err, err0 = attitude_error(q1), attitude_error(q0)
    rate = math.sqrt(sum(v * v for v in w1))
    drift = math.sqrt(sum((a - b) ** 2 for a, b in zip(w0, w1)))
    ok = err < ERROR_MAX_RAD and abs(err - err0) < ERROR_DRIFT_MAX_RAD and drift < RATE_DRIFT_MAX_RAD_S
    print(f"{prefix}error_rad={err:.3e} {prefix}rate_rad_s={rate:.3e} {prefix}rate_drift_rad_s={drift:.3e}", end=" ")
    return ok


def plant_of(ssp):
    """The plant's component name: packages are named <Plant>_<Controller>.ssp."""
    return os.path.basename(ssp).split("_")[0]


def quiet_libcosim():
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)


def variables(execution, index):
    return {v.name.decode(): v.reference for v in execution.slave_variables(index)}


def libcosim_loops(plant_fmu, controller_fmu):
    """Two plants of one FMU and two controllers of another in one execution, each pair
    connected output to input by name; the second plant starts from other body rates,
    small enough for any actuator here (a reaction wheel holds some 30 N m s)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    quiet_libcosim()
    ex = CosimExecution.from_step_size(step_size=STEP_NS)
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    loops = []
    for k in range(2):
        p = ex.add_local_slave(CosimLocalSlave(fmu_path=plant_fmu, instance_name=f"plant{k}"))
        c = ex.add_local_slave(CosimLocalSlave(fmu_path=controller_fmu, instance_name=f"controller{k}"))
        pv, cv = variables(ex, p), variables(ex, c)
        inputs_c = [v.name.decode() for v in ex.slave_variables(c) if v.causality == 0]
        outputs_c = [v.name.decode() for v in ex.slave_variables(c) if v.causality == 2]
        for name in inputs_c:
            ex.connect_real_variables(p, pv[name], c, cv[name])
        for name in outputs_c:
            ex.connect_real_variables(c, cv[name], p, pv[name])
        loops.append((p, pv))
    # The second loop starts from other rates.
    p1, pv1 = loops[1]
    for name, value in [("omega_x", -1e-3), ("omega_y", 8e-4), ("omega_z", 5e-4)]:
        ex.real_initial_value(p1, pv1[name], value)
    def sample(p, pv):
        q = observer.last_real_values(p, [pv[n] for n in ["q1", "q2", "q3", "q4"]])
        w = observer.last_real_values(p, [pv[n] for n in ["omega_x", "omega_y", "omega_z"]])
        return q, w

    ex.simulate_until(int(SETTLE_S * 1e9))
    settling = [sample(p, pv) for p, pv in loops]
    ex.simulate_until(int(STOP_S * 1e9))
    ok = True
    finals = []
    for k, (p, pv) in enumerate(loops):
        end = sample(p, pv)
        ok &= converged(f"loop{k}_", settling[k], end)
        finals.append(end[1])
    print(f"instances={ex.num_slaves()} distinct={int(finals[0] != finals[1])}")
    return 0 if ok and finals[0] != finals[1] else 1


def libcosim_ssp(ssp):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    quiet_libcosim()
    ex = CosimExecution.from_ssp_file(ssp_path=ssp, step_size=STEP_NS)
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    index = ex.slave_index_from_instance_name(plant_of(ssp))
    pv = variables(ex, index)

    def sample():
        q = observer.last_real_values(index, [pv[n] for n in ["q1", "q2", "q3", "q4"]])
        w = observer.last_real_values(index, [pv[n] for n in ["omega_x", "omega_y", "omega_z"]])
        return q, w

    ex.simulate_until(int(SETTLE_S * 1e9))
    settling = sample()
    ex.simulate_until(int(STOP_S * 1e9))
    ok = converged("", settling, sample())
    print(f"instances={ex.num_slaves()}")
    return 0 if ok else 1


def libcosim_ssp_binding(ssp):
    """Runs the package for 1 s as it is and as a copy whose plant's first nonzero
    parameter (an inertia, say) is doubled in the .ssd's ParameterBindings: the two
    runs differ only if libcosim applied the binding."""
    import re
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    quiet_libcosim()
    plant = plant_of(ssp)

    def final_state(path):
        ex = CosimExecution.from_ssp_file(ssp_path=path, step_size=STEP_NS)
        observer = CosimObserver.create_last_value()
        ex.add_observer(observer)
        index = ex.slave_index_from_instance_name(plant)
        pv = variables(ex, index)
        ex.simulate_until(1_000_000_000)
        names = ["omega_x", "omega_y", "omega_z", "q1", "q2", "q3", "q4"]
        return observer.last_real_values(index, [pv[n] for n in names if n in pv])

    with zipfile.ZipFile(ssp) as z:
        ssd = z.read("SystemStructure.ssd").decode()
        members = {n: z.read(n) for n in z.namelist()}
    own = ssd[ssd.index(f'<ssv:ParameterSet version="1.0" name="{plant}">'):]
    own = own[: own.index("</ssv:ParameterSet>")]
    # States come after parameters in every package; the first nonzero value is a
    # parameter of the plant.
    name, value = next((n, float(v)) for n, v in re.findall(r'<ssv:Parameter name="([^"]+)"><ssv:Real value="([^"]+)"/>', own) if float(v) != 0.0)
    pattern = r'(<ssv:Parameter name="' + re.escape(name) + r'"><ssv:Real value=")[^"]+"'
    changed = ssd.replace(own, re.sub(pattern, lambda m: f'{m.group(1)}{2.0 * value!r}"', own, count=1), 1)
    assert changed != ssd
    tmp = tempfile.mkdtemp(prefix="ssp-binding-")
    try:
        copy = os.path.join(tmp, os.path.basename(ssp))
        with zipfile.ZipFile(copy, "w") as z:
            for n, data in members.items():
                z.writestr(n, changed.encode() if n == "SystemStructure.ssd" else data)
        a, b = final_state(ssp), final_state(copy)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    distance = math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))
    print(f"parameter={name} value={value!r} doubled_state_distance={distance:.3e}")
    return 0 if distance > 0.0 else 1


def fmpy_ssp(ssp):
    import numpy as np
    from fmpy.ssp.simulation import simulate_ssp

    r = simulate_ssp(ssp, stop_time=STOP_S, step_size=STEP_NS * 1e-9)
    plant = plant_of(ssp)
    def sample(row):
        return [row[f"{plant}.q{i}"] for i in range(1, 5)], [row[f"{plant}.omega_{a}"] for a in "xyz"]

    settle_row = r[int(np.argmin(np.abs(r["time"] - SETTLE_S)))]
    ok = converged("", sample(settle_row), sample(r[-1]))
    print(f"rows={len(r)}")
    return 0 if ok else 1


def cross_check(vendor_dir):
    """FMPy's own validation of the vendor repository, then every FMU simulated as a
    cross-check importer would, compared with its reference by the rules' signal test."""
    import numpy as np
    from fmpy import simulate_fmu
    from fmpy.cross_check import validate_result
    from fmpy.cross_check.validate_vendor_repo import read_csv, validate_repo, validate_test_fmu
    from fmpy.util import read_ref_opt_file

    _fmus, _results, problems = validate_repo(vendor_dir)
    checked = 0
    for root, _dirs, files in os.walk(os.path.join(vendor_dir, "fmus")):
        model = os.path.basename(root)
        if model + ".fmu" not in files:
            continue
        problems += validate_test_fmu(root)
        opt = read_ref_opt_file(os.path.join(root, model + "_ref.opt"))
        reference = read_csv(os.path.join(root, model + "_ref.csv"))
        in_csv = os.path.join(root, model + "_in.csv")
        signals = read_csv(in_csv) if os.path.isfile(in_csv) else None
        kind = "ModelExchange" if os.sep + "me" + os.sep in root else "CoSimulation"
        result = simulate_fmu(
            os.path.join(root, model + ".fmu"),
            fmi_type=kind,
            start_time=opt["StartTime"],
            stop_time=opt["StopTime"],
            output_interval=opt["StepSize"],
            relative_tolerance=opt["RelTol"],
            input=signals,
            output=list(reference.dtype.names[1:]),
        )
        problem = validate_result(result=result, reference=reference, t_start=opt["StartTime"], t_stop=opt["StopTime"])
        if problem is not None:
            problems.append(f"{root}: {problem}")
        checked += 1
    for p in problems:
        print("problem:", p, file=sys.stderr)
    print(f"problems={len(problems)} simulated={checked}")
    return 0 if not problems and checked > 0 else 1


def validate(*fmus):
    from fmpy.validation import validate_fmu

    problems = 0
    for fmu in fmus:
        found = validate_fmu(fmu)
        for p in found:
            print(f"problem in {fmu}: {p}", file=sys.stderr)
        problems += len(found)
    print(f"problems={problems} fmus={len(fmus)}")
    return 0 if problems == 0 else 1


def main():
    command, args = sys.argv[1], sys.argv[2:]
    return {
        "validate": validate,
        "libcosim-loops": libcosim_loops,
        "libcosim-ssp": libcosim_ssp,
        "libcosim-ssp-binding": libcosim_ssp_binding,
        "fmpy-ssp": fmpy_ssp,
        "cross-check": cross_check,
    }[command](*args)


if __name__ == "__main__":
    sys.exit(main())
