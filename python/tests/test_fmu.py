"""attitude.Plant against the model's FMU (FMI 2.0 Co-Simulation, the library the
command line packages) stepped by FMPy with the same communication steps and inputs:
every state and output equal bit for bit after every step."""

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

import attitude
from support import assert_bits_equal, catalog_names

TYPES = ("Real", "Integer", "Boolean")


@pytest.mark.parametrize("model", catalog_names())
def test_the_fmu_stepped_by_fmpy_equals_the_plant_bit_for_bit(fmus, tmp_path, model):
    path = str(fmus / f"{model}.fmu")
    md = read_model_description(path)
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(path, unzipdir=str(tmp_path / "fmu")),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="pytest",
    )
    plant = attitude.Plant(model)
    d = plant.description
    n_inputs, n_all = len(d.inputs), len(d.states) + len(d.outputs)
    first_input = len(d.parameters)
    input_refs = list(range(first_input, first_input + n_inputs))
    outputs = d.states + d.outputs
    refs = {ty: [first_input + n_inputs + k for k, v in enumerate(outputs) if v.type == ty] for ty in TYPES}

    def fmu_outputs():
        """Every state and output of the FMU, in order, as floats."""
        values = np.empty(n_all)
        for ty, get in (("Real", fmu.getReal), ("Integer", fmu.getInteger), ("Boolean", fmu.getBoolean)):
            if refs[ty]:
                values[[r - first_input - n_inputs for r in refs[ty]]] = np.array(get(refs[ty]), dtype=np.float64)
        return values

    u = [v.default + 0.01 * (i + 1) for i, v in enumerate(d.inputs)]
    e = d.default_experiment
    fmu.instantiate()
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        assert_bits_equal(fmu_outputs(), plant.all_outputs, f"{model} at t = 0")
        t = 0.0
        for k in range(min(100, round(e.stop_time / e.step_size))):
            if n_inputs:
                fmu.setReal(input_refs, u)
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=e.step_size)
            t += e.step_size
            plant.step(u, e.step_size)
            assert_bits_equal(fmu_outputs(), plant.all_outputs, f"{model} step {k}")
        assert plant.time == t
    finally:
        fmu.terminate()
        fmu.freeInstance()
