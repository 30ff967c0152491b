"""The catalog as Python objects: every model and controller with its variables by
group in the one group order, checked against the command line's list and against
the FMUs' model descriptions, which the FMU library writes from the same core."""

import math

import pytest
from fmpy import read_model_description

import attitude
from support import catalog_names, cli

GROUPS = ("parameter", "input", "state", "output")


def test_models_are_the_command_lines_list_with_its_counts():
    listed = {}
    models_part = cli("list").stdout.split("Models:")[1]
    for line in models_part.strip().splitlines():
        name, rest = line.split(None, 1)
        counts = dict((kind, int(n)) for n, kind in (part.split() for part in rest.split(", ")))
        listed[name] = counts
    assert [m.name for m in attitude.models()] == list(listed)
    for m in attitude.models():
        want = listed[m.name]
        assert (len(m.states), len(m.inputs), len(m.parameters), len(m.outputs)) == (
            want["states"],
            want["inputs"],
            want["parameters"],
            want["outputs"],
        ), m.name


def test_variables_come_in_the_one_group_order_with_their_index():
    for m in attitude.models() + attitude.controllers():
        by_group = [m.parameters, m.inputs, m.states, m.outputs]
        assert [v.name for v in m.variables] == [v.name for group in by_group for v in group]
        for group_name, group in zip(GROUPS, by_group):
            assert [v.group for v in group] == [group_name] * len(group)
            assert [v.index for v in group] == list(range(len(group)))
        for v in m.variables:
            assert m[v.name].name == v.name and v.name in m
            assert v.type in ("Real", "Integer", "Boolean") and v.description
            assert v.range == (v.min, v.max) and v.min <= v.max


@pytest.mark.parametrize("name", catalog_names())
def test_each_model_matches_its_fmus_model_description(fmus, name):
    """Names, types, units, defaults, ranges and descriptions equal the FMU's, whose
    value references count parameters, inputs, states and outputs in that order."""
    md = read_model_description(str(fmus / f"{name}.fmu"))
    by_reference = {v.valueReference: v for v in md.modelVariables}
    m = attitude.model(name)
    for k, v in enumerate(m.variables):
        fmu_var = by_reference[k]
        assert fmu_var.name == v.name, (name, k)
        assert fmu_var.type == v.type, v.name
        assert fmu_var.description == v.description, v.name
        if v.unit != "1":
            assert fmu_var.unit == v.unit, v.name
        if v.group != "output":
            assert float(fmu_var.start) == v.default, v.name
        for bound, value in (("min", v.min), ("max", v.max)):
            declared = getattr(fmu_var, bound)
            assert (float(declared) if declared is not None else (-math.inf if bound == "min" else math.inf)) == value, (
                v.name,
                bound,
            )
    e = m.default_experiment
    assert (e.start_time, e.stop_time, e.step_size, e.tolerance) == (
        float(md.defaultExperiment.startTime),
        float(md.defaultExperiment.stopTime),
        float(md.defaultExperiment.stepSize),
        float(md.defaultExperiment.tolerance),
    )


def test_controllers_and_models_are_found_by_name_and_unknown_names_are_key_errors():
    for m in attitude.models():
        assert attitude.model(m.name).kind == "model"
    for c in attitude.controllers():
        assert attitude.model(c.name).kind == "controller" and not c.states
    with pytest.raises(KeyError, match="unknown model Nope; the models are RigidSpacecraft"):
        attitude.model("Nope")
    with pytest.raises(KeyError, match="has no variable named nope"):
        attitude.models()[0]["nope"]


def test_scenarios_are_the_command_lines_list():
    listed = []
    for line in cli("list").stdout.split("Models:")[0].splitlines()[1:]:
        name, title = line.strip().split(None, 1)
        listed.append((name, title))
    assert [(s.name, s.title) for s in attitude.scenarios()] == listed
    models = {m.name for m in attitude.models()}
    for s in attitude.scenarios():
        assert s.model in models and s.stop_time > 0 and s.output_interval > 0
