"""attitude.simulate_batch: every run equals attitude.run of the same settings bit for
bit, whatever the thread count; failures are raised or recorded per run; the GIL is
released while the runs go on."""

import math
import threading
import time

import numpy as np
import pytest

import attitude
from support import assert_bits_equal


def first_scenario_of_each_model():
    seen = {}
    for s in attitude.scenarios():
        seen.setdefault(s.model, s)
    return list(seen.values())


def dispersed(scenario, n, seed=1):
    """``n`` values of the scenario model's first state, dispersed around its default
    (an equilibrium state the run adds the scenario's disturbance to)."""
    state = attitude.model(scenario.model).states[0]
    rng = np.random.default_rng(seed)
    return state.name, state.default + 1e-3 * max(abs(state.default), state.nominal) * rng.standard_normal(n)


@pytest.mark.parametrize("scenario", first_scenario_of_each_model(), ids=lambda s: s.model)
def test_each_run_of_a_batch_is_attitude_run_with_its_values(scenario):
    name, values = dispersed(scenario, 3)
    stop, dt = min(scenario.stop_time, 40 * scenario.output_interval), scenario.output_interval
    batch = attitude.simulate_batch(scenario.name, values, [name], stop, dt)
    d = attitude.model(scenario.model)
    assert batch.shape == (3, len(attitude.output_times(stop, dt)), len(d.states) + len(d.outputs))
    for i, value in enumerate(values):
        r = attitude.run(scenario.name, set={name: float(value)}, stop_time=stop, output_interval=dt)
        first = 1 + len(d.inputs)
        assert_bits_equal(batch[i], r.data[:, first:], f"{scenario.name} run {i}")
        assert_bits_equal(attitude.output_times(stop, dt), r.time, "times")


def test_the_numbers_are_the_same_whatever_the_thread_count():
    scenario = first_scenario_of_each_model()[0]
    name, values = dispersed(scenario, 13)
    runs = [attitude.simulate_batch(scenario.name, values, [name], 2.0, 0.1, threads=t) for t in (1, 2, 3, 8)]
    for other in runs[1:]:
        assert_bits_equal(other, runs[0], "threads")


def test_outputs_choose_columns_and_names_are_checked_before_any_run():
    m = attitude.models()[0]
    picked = [m.states[0].name, m.outputs[-1].name, m.inputs[0].name]
    values = np.array([[m.parameters[0].default], [m.parameters[0].default * 1.1]])
    full = attitude.simulate_batch(m.name, values, [m.parameters[0].name], 1.0, 0.1)
    some = attitude.simulate_batch(m.name, values, [m.parameters[0].name], 1.0, 0.1, outputs=picked)
    assert some.shape == full.shape[:2] + (3,)
    assert_bits_equal(some[:, :, 0], full[:, :, 0], "state column")
    assert_bits_equal(some[:, :, 1], full[:, :, -1], "output column")
    assert_bits_equal(some[:, :, 2], np.full(some.shape[:2], m.inputs[0].default), "input column")
    with pytest.raises(KeyError, match="has no input, state or output named nope"):
        attitude.simulate_batch(m.name, values, [m.parameters[0].name], 1.0, 0.1, outputs=["nope"])
    with pytest.raises(KeyError, match="has no variable named nope"):
        attitude.simulate_batch(m.name, values, ["nope"], 1.0, 0.1)
    with pytest.raises(ValueError, match="is an output of"):
        attitude.simulate_batch(m.name, values, [m.outputs[0].name], 1.0, 0.1)
    with pytest.raises(ValueError, match="values has 1 columns but 2 names"):
        attitude.simulate_batch(m.name, values, [m.parameters[0].name, m.parameters[1].name], 1.0, 0.1)
    with pytest.raises(ValueError, match="stop time must be a positive finite number but is -1"):
        attitude.simulate_batch(m.name, values, [m.parameters[0].name], -1.0, 0.1)
    with pytest.raises(ValueError, match="is named twice in names"):
        attitude.simulate_batch(m.name, np.hstack([values, values]), [m.parameters[0].name] * 2, 1.0, 0.1)
    with pytest.raises(ValueError, match="at least one thread"):
        attitude.simulate_batch(m.name, values, [m.parameters[0].name], 1.0, 0.1, threads=0)


def test_a_failed_run_raises_at_its_index_or_is_recorded_and_the_others_go_on():
    m = attitude.models()[0]
    p = m.parameters[0]
    values = np.array([p.default, -p.default, p.default * 1.1, -p.default]).reshape(-1, 1)
    for threads in (1, 2):
        with pytest.raises(ValueError, match=r"^run 1: "):
            attitude.simulate_batch(m.name, values, [p.name], 1.0, 0.1, threads=threads)
    array, errors = attitude.simulate_batch(m.name, values, [p.name], 1.0, 0.1, on_error="record")
    assert errors[0] is None and errors[2] is None and errors[1] and errors[1] == errors[3]
    with pytest.raises(ValueError) as single:
        attitude.Plant(m.name, **{p.name: -p.default})
    assert errors[1] == single.value.args[0]
    assert np.isnan(array[1]).all() and np.isnan(array[3]).all()
    good = attitude.simulate_batch(m.name, values[[0, 2]], [p.name], 1.0, 0.1)
    assert_bits_equal(array[[0, 2]], good, "the runs that succeeded")
    with pytest.raises(ValueError, match="on_error must be"):
        attitude.simulate_batch(m.name, values, [p.name], 1.0, 0.1, on_error="ignore")


def test_the_gil_is_released_while_the_runs_go_on():
    """A Python thread keeps running while a batch of a few tenths of a second runs."""
    m = attitude.models()[0]
    values = np.full((400, 1), m.parameters[0].default)
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    try:
        start = time.monotonic()
        attitude.simulate_batch(m.name, values, [m.parameters[0].name], 20.0, 0.01, threads=1)
        end = time.monotonic()
    finally:
        done.set()
        t.join()
    assert end - start > 0.2, "the batch was too short to tell"
    inside = [x for x in ticks if start + 0.05 < x < end - 0.05]
    assert len(inside) >= 10, f"{len(inside)} ticks while the batch ran for {end - start:.2f} s"


def test_a_batch_of_no_runs_and_of_no_names():
    m = attitude.models()[0]
    empty = attitude.simulate_batch(m.name, np.zeros((0, 1)), [m.parameters[0].name], 1.0, 0.5)
    assert empty.shape == (0, 3, len(m.states) + len(m.outputs))
    same = attitude.simulate_batch(m.name, np.zeros((2, 0)), [], 1.0, 0.5)
    assert_bits_equal(same[0], same[1], "two runs of the defaults")
    assert not math.isnan(same[0, -1, 0])


def test_a_batch_too_large_to_hold_raises_before_any_run():
    m = attitude.models()[0]
    name = m.parameters[0].name
    with pytest.raises(MemoryError, match="more than the memory available"):
        attitude.simulate_batch(m.name, np.full((2**20, 1), m.parameters[0].default), [name], 999.0, 1e-3)

