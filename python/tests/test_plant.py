"""attitude.Plant over every catalog model: stepping equals the scenario runner bit
for bit, a failed call leaves the plant as it was, views follow the steps, snapshots
and pickles continue bit for bit, and the linearisation and modes are the core's."""

import copy
import math
import pickle
import threading

import numpy as np
import pytest

import attitude
from support import assert_bits_equal, builtin_names, catalog_names, cli

MODELS = catalog_names()


def inputs_of(plant, scale=0.01):
    """Small nonzero inputs over the defaults, one per input."""
    d = plant.description
    return np.array([v.default + scale * (i + 1) for i, v in enumerate(d.inputs)])


def snapshot_of(plant):
    """Everything observable of a plant, to compare before and after a call."""
    return (plant.time, plant.all_outputs.copy(), plant.inputs.copy(), plant.parameters.copy(), plant.save())


def assert_unchanged(plant, before, context):
    time, outputs, inputs, parameters, saved = before
    assert plant.time == time, context
    assert_bits_equal(plant.all_outputs, outputs, context)
    assert_bits_equal(plant.inputs, inputs, context)
    assert_bits_equal(plant.parameters, parameters, context)
    assert plant.save() == saved, context


@pytest.mark.parametrize("model", MODELS)
def test_stepping_to_the_output_times_equals_the_scenario_runner(model):
    """A plant at the model's defaults advanced to k dt gives the rows of a run of the
    model's default experiment (simulate_batch runs the scenario runner)."""
    e = attitude.model(model).default_experiment
    stop = min(e.stop_time, 200 * e.step_size)
    rows = attitude.simulate_batch(model, np.zeros((1, 0)), [], stop, e.step_size)[0]
    plant = attitude.Plant(model)
    mine = [plant.all_outputs.copy()]
    for t in attitude.output_times(stop, e.step_size)[1:]:
        plant.advance_to(None, t)
        mine.append(plant.all_outputs.copy())
    assert_bits_equal(np.array(mine), rows, model)


@pytest.mark.parametrize("model", MODELS)
def test_steps_hold_their_inputs_and_steps_in_rust_equal_steps_from_python(model):
    e = attitude.model(model).default_experiment
    a, b = attitude.Plant(model), attitude.Plant(model)
    u = inputs_of(a)
    rows = a.steps(u, e.step_size, 20)
    for k in range(20):
        b.step(u, e.step_size)
        assert_bits_equal(rows[k], b.all_outputs, f"{model} step {k}")
    assert_bits_equal(a.inputs, u, model)
    assert a.time == b.time and a.save() == b.save()


@pytest.mark.parametrize("model", MODELS)
def test_views_are_read_only_and_follow_every_step(model):
    plant = attitude.Plant(model)
    n = len(plant.state_names)
    state, outputs, everything = plant.state, plant.outputs, plant.all_outputs
    assert state.shape == (n,) and outputs.shape == (len(plant.output_names),)
    for view in (state, outputs, everything):
        with pytest.raises(ValueError):
            view[0] = 1.0
    plant.step(None, attitude.model(model).default_experiment.step_size)
    assert_bits_equal(state, everything[:n], model)
    assert_bits_equal(outputs, everything[n:], model)
    for i, name in enumerate(plant.state_names):
        assert plant[name] == state[i]
    for i, name in enumerate(plant.output_names):
        assert plant[name] == outputs[i] or (math.isnan(outputs[i]) and math.isnan(plant[name]))


@pytest.mark.parametrize("model", MODELS)
def test_a_refused_step_leaves_the_plant_as_it_was(model):
    e = attitude.model(model).default_experiment
    plant, twin = attitude.Plant(model), attitude.Plant(model)
    u = inputs_of(plant)
    plant.step(u, e.step_size)
    twin.step(u, e.step_size)
    before = snapshot_of(plant)
    for h in (0.0, -e.step_size, math.nan, math.inf):
        with pytest.raises(ValueError, match="the step must end after the current time"):
            plant.step(u, h)
        assert_unchanged(plant, before, f"{model} h={h}")
    if len(u):
        with pytest.raises(ValueError, match="is not finite"):
            plant.step(np.full(len(u), math.nan), e.step_size)
        assert_unchanged(plant, before, f"{model} NaN inputs")
        with pytest.raises(ValueError, match=f"expected {len(u)} values for the inputs"):
            plant.step(np.zeros(len(u) + 1), e.step_size)
        assert_unchanged(plant, before, f"{model} wrong length")
        try:
            plant.step(np.full(len(u), 1e300), e.step_size)
        except attitude.IntegrationError as overflow:
            assert "at t = " in str(overflow), str(overflow)
            assert_unchanged(plant, before, f"{model} 1e300 inputs")
        else:
            plant.restore(before[4])
            plant.set()
    for h in (0.0, math.nan):
        with pytest.raises(ValueError):
            plant.steps(inputs_of(plant, scale=0.02), h, 10)
        assert_unchanged(plant, before, f"{model} steps with h={h}")
    plant.step(u, e.step_size)
    twin.step(u, e.step_size)
    assert_bits_equal(plant.all_outputs, twin.all_outputs, f"{model} after the refusals")


@pytest.mark.parametrize("model", MODELS)
def test_steps_too_many_to_hold_raise_and_leave_the_plant_as_it_was(model):
    plant = attitude.Plant(model)
    before = snapshot_of(plant)
    u = inputs_of(plant)
    with pytest.raises(MemoryError, match="more than the memory available"):
        plant.steps(u, 0.01, 2**60 // 8)
    assert_unchanged(plant, before, f"{model} steps too many for the memory")
    with pytest.raises(ValueError, match="more values than an array can index"):
        plant.steps(u, 0.01, 2**63)
    assert_unchanged(plant, before, f"{model} steps too many to index")


@pytest.mark.parametrize("model", MODELS)
def test_snapshots_and_pickles_continue_bit_for_bit(model):
    e = attitude.model(model).default_experiment
    plant = attitude.Plant(model)
    u = inputs_of(plant)
    plant.steps(u, e.step_size, 5)
    saved = plant.save()
    pickled = pickle.dumps(plant)
    copied = copy.deepcopy(plant)
    first = plant.steps(u, 1.3 * e.step_size, 5)
    plant.restore(saved)
    assert_bits_equal(plant.steps(u, 1.3 * e.step_size, 5), first, f"{model} restored")
    for other in (pickle.loads(pickled), copied):
        assert other.time == saved.time
        assert_bits_equal(other.steps(u, 1.3 * e.step_size, 5), first, f"{model} {other!r}")
    fresh = attitude.Plant(model)
    fresh.restore(pickle.loads(pickle.dumps(saved)))
    assert_bits_equal(fresh.steps(u, 1.3 * e.step_size, 5), first, f"{model} restored elsewhere")


def test_a_snapshot_of_another_model_or_damaged_is_refused():
    a, b = attitude.Plant(MODELS[0]), attitude.Plant(MODELS[1])
    before = snapshot_of(b)
    with pytest.raises(ValueError):
        b.restore(a.save())
    s = b.save()
    words = s.words.copy()
    words[len(words) // 2] += 1.0
    with pytest.raises(ValueError):
        b.restore(attitude.Snapshot(s.model, s.time, words))
    for model, time in [("Nope", s.time), (s.model, float("nan")), (s.model, s.time + 1.0)]:
        with pytest.raises(ValueError, match="but its words hold"):
            b.restore(attitude.Snapshot(model, time, s.words))
    assert_unchanged(b, before, "refused snapshots")


@pytest.mark.parametrize("model", MODELS)
def test_reset_returns_to_the_plant_as_created(model):
    e = attitude.model(model).default_experiment
    first_state = attitude.model(model).states[0]
    value = first_state.default + 1e-3
    plant = attitude.Plant(model, **{first_state.name: value})
    created = snapshot_of(plant)
    plant.steps(inputs_of(plant), e.step_size, 3)
    plant.reset()
    assert_unchanged(plant, created, model)
    assert plant[first_state.name] == value


def test_set_is_all_or_nothing_and_names_are_checked():
    plant = attitude.Plant(MODELS[0])
    d = plant.description
    p, s, o = d.parameters[0], d.states[0], d.outputs[0]
    before = snapshot_of(plant)
    with pytest.raises(ValueError, match="is not finite"):
        plant.set(**{p.name: p.default * 2, s.name: math.nan})
    assert_unchanged(plant, before, "set with a NaN")
    with pytest.raises(KeyError, match="has no variable named nope"):
        plant.set(nope=1.0)
    with pytest.raises(ValueError, match="is an output of"):
        plant.set(**{o.name: 1.0})
    assert_unchanged(plant, before, "refused names")
    plant[p.name] = p.default * 2
    assert plant[p.name] == p.default * 2 and plant.parameters[0] == p.default * 2
    with pytest.raises(KeyError):
        plant["nope"]
    with pytest.raises(KeyError, match="unknown model Nope"):
        attitude.Plant("Nope")
    with pytest.raises(ValueError, match="the relative tolerance 1e-20 is below"):
        attitude.Plant(MODELS[0], tolerance=1e-20)


@pytest.mark.parametrize("model", MODELS)
def test_the_linearisation_is_the_derivatives_slope(model):
    """A and B equal central differences of dx/dt in each state and input (to the
    differences' own accuracy), C and D those of the outputs."""
    plant = attitude.Plant(model)
    plant.steps(inputs_of(plant), attitude.model(model).default_experiment.step_size, 3)
    lin = plant.linearize()
    A, B, C, D = lin
    d = plant.description
    assert A.shape == (len(d.states),) * 2 and B.shape == (len(d.states), len(d.inputs))
    assert C.shape == (len(d.outputs), len(d.states)) and D.shape == (len(d.outputs), len(d.inputs))
    assert lin.state_names == [v.name for v in d.states] and lin.input_names == [v.name for v in d.inputs]
    saved = plant.save()
    for group, matrix, names in (("state", A, lin.state_names), ("input", B, lin.input_names)):
        for j, name in enumerate(names):
            x = plant[name]
            step = 1e-6 * max(abs(x), d[name].nominal)
            sides = []
            for sign in (1, -1):
                plant.restore(saved)
                plant.set(**{name: x + sign * step})
                sides.append(plant.derivatives())
            plant.restore(saved)
            column = (sides[0] - sides[1]) / (2 * step)
            scale = np.maximum(np.abs(matrix).max(), 1e-12)
            assert np.allclose(matrix[:, j], column, rtol=1e-5, atol=1e-6 * scale), f"{model} d/d{name}"


@pytest.mark.parametrize("name", builtin_names())
def test_modes_of_every_scenario_are_the_clis(name):
    """attitude.modes(scenario) is `attitude modes SCENARIO --json` bit for bit, or the
    same refusal."""
    done = cli("modes", name, "--json", check=False)
    try:
        analysis = attitude.modes(name)
    except (ValueError, KeyError) as e:
        assert done.returncode != 0 and done.stderr.strip() == f"attitude: {e.args[0]}", name
        return
    assert done.returncode == 0, done.stderr
    import json

    want = json.loads(done.stdout)
    assert analysis.to_dict() == want, name
    assert [m.to_dict() for m in analysis] == want["modes"]
    assert len(analysis) == len(want["modes"])


def test_plant_modes_at_an_equilibrium_name_the_states_linearised():
    d = attitude.model(MODELS[0])
    rest = {v.name: 0.0 for v in d.states if v.name.startswith("omega")}
    plant = attitude.Plant(MODELS[0], **rest)
    analysis = plant.modes()
    assert analysis.states == [v.name for v in d.states]
    assert all(isinstance(m.eigenvalue, complex) for m in analysis)
    with pytest.raises(KeyError, match="has no state named nope"):
        plant.modes(["nope"])
    spinning = attitude.Plant(MODELS[0])
    with pytest.raises(ValueError, match="not an equilibrium"):
        spinning.modes()


def test_a_plant_steps_from_another_thread():
    plant = attitude.Plant(MODELS[0])
    errors = []

    def work():
        try:
            plant.steps(None, 0.01, 100)
        except Exception as e:  # reported below
            errors.append(e)

    t = threading.Thread(target=work)
    t.start()
    t.join()
    assert not errors and abs(plant.time - 1.0) < 1e-12


@pytest.mark.parametrize("model", MODELS)
def test_a_non_unit_initial_quaternion_starts_the_plant_normalised(model):
    names = [v.name for v in attitude.model(model).states]
    if not all(q in names for q in ("q1", "q2", "q3", "q4")):
        pytest.skip("no attitude quaternion")
    half = math.pi / 8
    given = dict(q1=0.0, q2=0.0, q3=3 * math.sin(half), q4=3 * math.cos(half))
    norm = math.sqrt(sum(v * v for v in given.values()))
    scaled, unit = attitude.Plant(model, **given), attitude.Plant(model, **{k: v / norm for k, v in given.items()})
    q = np.array([scaled[k] for k in ("q1", "q2", "q3", "q4")])
    assert abs(np.linalg.norm(q) - 1.0) < 1e-15
    np.testing.assert_allclose(scaled.all_outputs, unit.all_outputs, rtol=1e-15, atol=1e-15)


@pytest.mark.parametrize("controller", [c.name for c in attitude.controllers()])
def test_a_controllers_measured_quaternion_is_normalised_and_a_zero_one_carries_no_attitude(controller):
    names = [v.name for v in attitude.model(controller).inputs]
    rates = [0.01, -0.02, 0.03]

    def torque(q):
        plant = attitude.Plant(controller)
        plant.step([q[n] if n in q else rates[i] for i, n in enumerate(names)], 0.01)
        return plant.outputs.copy()

    half = {"q1": 0.5, "q2": 0.5, "q3": 0.5, "q4": 0.5}
    np.testing.assert_allclose(torque({n: 10.0 * v for n, v in half.items()}), torque(half), rtol=1e-12)
    # A zero quaternion (an importer's first step before the plant's outputs arrive)
    # leaves the rate term alone, as at the reference attitude (the identity here).
    at_reference = torque({"q1": 0.0, "q2": 0.0, "q3": 0.0, "q4": 1.0})
    np.testing.assert_array_equal(torque({"q1": 0.0, "q2": 0.0, "q3": 0.0, "q4": 0.0}), at_reference)
