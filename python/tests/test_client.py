"""attitude.PlantClient over a real plant server: every catalog model steps as the
same plant in process, bit for bit; snapshots continue bit for bit, also across the
server and this process; refusals carry the server's status and sentence; the
telemetry follows; the example controller closes its loop and plots it."""

import math

import numpy as np
import pytest

import attitude
from support import PYTHON_DIR, Server, assert_bits_equal, catalog_names, python_command, unique_service, wait_until


def inputs_of(plant):
    return [0.01 * (i + 1) for i in range(len(plant.input_names))]


def test_every_model_steps_on_the_server_as_in_process(server):
    client = attitude.PlantClient(server.service)
    for model in catalog_names():
        remote = client.create(model)
        local = attitude.Plant(model)
        assert remote.state_names == local.state_names and remote.output_names == local.output_names
        assert remote.input_names == local.input_names and remote.parameter_names == local.parameter_names
        assert_bits_equal(remote.all_outputs, local.all_outputs, f"{model} created")
        u = inputs_of(remote)
        h = attitude.model(model).default_experiment.step_size
        for k in range(5):
            remote.step(u, h)
            local.step(u, h)
            assert remote.time == local.time
            assert_bits_equal(remote.all_outputs, local.all_outputs, f"{model} step {k}")
        assert_bits_equal(remote.state, local.state, model)
        assert_bits_equal(remote.outputs, local.outputs, model)
        remote.destroy()


def test_snapshots_continue_bit_for_bit_on_the_server_and_across_to_this_process(server):
    client = attitude.PlantClient(server.service)
    for model in catalog_names():
        h = attitude.model(model).default_experiment.step_size
        remote = client.create(model)
        u = inputs_of(remote)
        for _ in range(5):
            remote.step(u, h)
        saved = remote.save()
        first = []
        for _ in range(5):
            remote.step(u, 0.7 * h)
            first.append(remote.all_outputs.copy())
        remote.restore(saved)
        again = []
        for _ in range(5):
            remote.step(u, 0.7 * h)
            again.append(remote.all_outputs.copy())
        assert_bits_equal(np.array(again), np.array(first), f"{model} restored on the server")
        local = attitude.Plant(model)
        local.restore(saved)
        here = []
        for _ in range(5):
            local.step(u, 0.7 * h)
            here.append(local.all_outputs.copy())
        assert_bits_equal(np.array(here), np.array(first), f"{model} restored in process")
        remote.restore(local.save())
        remote.step(u, h)
        local.step(u, h)
        assert_bits_equal(remote.all_outputs, local.all_outputs, f"{model} restored back on the server")
        remote.destroy()


def test_refusals_carry_the_servers_status_and_leave_the_plant_as_it_was(server):
    client = attitude.PlantClient(server.service)
    plant = client.create(catalog_names()[0], tolerance=1e-9)
    before = (plant.time, plant.all_outputs.copy())
    with pytest.raises(attitude.PlantServerError) as refused:
        plant.step(inputs_of(plant), math.nan)
    assert refused.value.status == "InvalidArgument" and "the server refused the request" in str(refused.value)
    assert plant.time == before[0]
    assert_bits_equal(plant.all_outputs, before[1], "after a refused step")
    with pytest.raises(attitude.PlantServerError) as unknown:
        client.create("Nope")
    assert unknown.value.status == "UnknownModel"
    with pytest.raises(attitude.PlantServerError) as bad:
        client.create(catalog_names()[0], nope=1.0)
    assert bad.value.status == "UnknownVariable"
    saved = plant.save()
    with pytest.raises(ValueError, match="but its words hold"):
        plant.restore(attitude.Snapshot(saved.model, saved.time + 1.0, saved.words))
    assert plant.time == before[0]
    with pytest.raises(ValueError, match="longer than the protocol"):
        client.create("M" * 40)
    plant.destroy()
    with pytest.raises(ValueError, match="destroyed"):
        plant.step(None, 0.01)
    with pytest.raises(ConnectionError):
        attitude.PlantClient(server.service + "/nobody", connect_timeout=0.2)


def test_batch_reset_describe_and_inputs(server):
    client = attitude.PlantClient(server.service)
    model = catalog_names()[0]
    plants = [client.create(model) for _ in range(3)]
    twins = [attitude.Plant(model) for _ in range(3)]
    inputs = [[0.1 * k] * len(plants[0].input_names) for k in range(3)]
    client.batch(plants, inputs, 0.01)
    for p, t, u in zip(plants, twins, inputs):
        t.step(u, 0.01)
        assert_bits_equal(p.all_outputs, t.all_outputs, "batch")
    client.batch(plants, None, 0.01)
    for p, t in zip(plants, twins):
        t.step(None, 0.01)
        assert_bits_equal(p.all_outputs, t.all_outputs, "batch with the inputs kept")
    plants[0].reset()
    assert plants[0].time == 0.0
    assert_bits_equal(plants[0].all_outputs, attitude.Plant(model).all_outputs, "reset")
    plants[1].set_inputs([0.0] * len(plants[1].input_names))
    plants[1].refresh()
    d = client.describe(model, 0)
    v = attitude.model(model).variables[0]
    assert (d["name"], d["unit"], d["group"], d["type"], d["start"]) == (v.name, v.unit, v.group, v.type, v.default)
    for p in plants:
        p.destroy()


def test_telemetry_follows_the_steps(server):
    client = attitude.PlantClient(server.service)
    feed = attitude.TelemetryFeed(server.service)
    plant = client.create(catalog_names()[0])
    for _ in range(3):
        plant.step(None, 0.01)
    samples = []
    assert wait_until(lambda: samples.append(feed.receive()) or len([s for s in samples if s]) >= 3)
    received = [s for s in samples if s]
    assert received[-1].model == plant.model and received[-1].time == plant.time
    assert_bits_equal(received[-1].outputs, plant.all_outputs, "telemetry")
    assert [s.sample for s in received] == sorted(s.sample for s in received)


def test_the_example_controller_closes_its_loop_and_plots_it(server, tmp_path):
    png = tmp_path / "slew.png"
    done = python_command(
        str(PYTHON_DIR / "examples" / "example_controller.py"),
        "--service",
        server.service,
        "--duration",
        "20",
        "--plot",
        str(png),
    )
    assert done.returncode == 0, done.stdout + done.stderr
    last = done.stdout.strip().splitlines()[-1]
    error = float(last.removeprefix("final attitude error: ").split(" ")[0])
    assert error < 1e-3, last
    assert "steps: 2000" in last, last
    data = png.read_bytes()
    assert data.startswith(b"\x89PNG\r\n\x1a\n") and len(data) > 10_000, "not a real PNG"


def test_each_plant_states_its_work_budget_and_a_step_beyond_it_is_refused_unstepped():
    budget = 20
    server = Server(unique_service("budget"), ["--max-request-steps", str(budget)])
    try:
        client = attitude.PlantClient(server.service)
        refused = 0
        for model in catalog_names():
            plant = client.create(model)
            assert plant.work_budget_steps == budget, model
            before = (plant.time, plant.all_outputs.copy())
            try:
                plant.step(inputs_of(plant), 2.0)
            except attitude.PlantServerError as e:
                assert e.status == "TooMuchWork", f"{model}: {e}"
                assert client.last_work_steps >= budget, model
                assert plant.time == before[0], model
                assert_bits_equal(plant.all_outputs, before[1], f"{model} after a step beyond its budget")
                refused += 1
            else:
                assert 0 < client.last_work_steps <= budget, model
            plant.destroy()
        assert refused > 0, "no model needed more than 20 internal steps for a step of 2 s"
    finally:
        server.stop()
