"""attitude.run against the command line: every built-in scenario, overrides and a
scenario file give the CSV's numbers bit for bit, and what the command line refuses
Python refuses with the same sentence."""

import math

import numpy as np
import pytest

import attitude
from support import assert_bits_equal, builtin_names, cli, read_csv


def cli_run(*args):
    """(names, rows) of ``attitude run ARGS --csv -``, or the refusal's sentence."""
    done = cli("run", *args, "--csv", "-", check=False)
    if done.returncode != 0:
        return done.stderr.strip().removeprefix("attitude: ")
    return read_csv(done.stdout)


def python_run(scenario, **kwargs):
    """The run's (names, rows), or the exception's sentence."""
    try:
        r = attitude.run(scenario, **kwargs)
    except (ValueError, KeyError, OSError, attitude.IntegrationError) as e:
        return e.args[0]
    return r.columns, r.data


def assert_same_outcome(got, want, context):
    if isinstance(want, str) or isinstance(got, str):
        assert got == want, context
        return
    assert got[0] == want[0], context
    assert_bits_equal(got[1], want[1], context)


@pytest.mark.parametrize("name", builtin_names())
def test_every_builtin_scenario_equals_the_clis_csv_bit_for_bit(name):
    r = attitude.run(name)
    names, rows = cli_run(name)
    assert r.columns == names
    assert_bits_equal(r.data, rows, name)
    assert_bits_equal(r.time, rows[:, 0], name)
    for j, column in enumerate(names):
        assert_bits_equal(r[column], rows[:, j], f"{name} {column}")


def first_scenario_of_each_model():
    seen = {}
    for s in attitude.scenarios():
        seen.setdefault(s.model, s)
    return list(seen.values())


@pytest.mark.parametrize("scenario", first_scenario_of_each_model(), ids=lambda s: s.model)
def test_overrides_act_as_the_clis_flags(scenario):
    """--set of the first parameter (scaled, or refused where it cannot take that
    value), a shorter stop time, a longer output interval and another tolerance."""
    model = attitude.model(scenario.model)
    p = model.parameters[0]
    value = p.default * 1.01 + 0.01
    stop, interval = scenario.stop_time / 3, scenario.output_interval * 2
    got = python_run(scenario.name, set={p.name: value}, stop_time=stop, output_interval=interval, tolerance=1e-9)
    want = cli_run(
        scenario.name,
        "--set",
        f"{p.name}={value!r}",
        "--stop-time",
        repr(stop),
        "--output-interval",
        repr(interval),
        "--tolerance",
        "1e-9",
    )
    assert_same_outcome(got, want, scenario.name)


@pytest.mark.parametrize("scenario", first_scenario_of_each_model(), ids=lambda s: s.model)
def test_a_scenario_file_runs_as_on_the_command_line(tmp_path, scenario):
    model = attitude.model(scenario.model)
    state = model.states[0]
    path = tmp_path / "scenario.toml"
    path.write_text(
        f'name = "from_file"\nmodel = "{model.name}"\nstop_time = {2 * model.default_experiment.step_size * 7}\n'
        f"output_interval = {model.default_experiment.step_size}\n\n[disturbance]\n{state.name} = 1e-3\n"
    )
    assert_same_outcome(python_run(path), cli_run(str(path)), model.name)
    assert attitude.run(str(path)).scenario == "from_file"


def test_refusals_carry_the_clis_sentences(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nmodel = "RigidSpacecraft"\nstop_time = [1\n')
    unknown_model = tmp_path / "unknown.toml"
    unknown_model.write_text('name = "x"\nmodel = "Nope"\nstop_time = 1.0\noutput_interval = 0.1\n')
    cases = [
        (str(tmp_path / "missing.toml"), {}),
        (str(bad), {}),
        (str(unknown_model), {}),
        ("ex13_2", {"set": {"nope": 1.0}}),
        ("ex13_2", {"set": {"T_rot": 1.0}}),
        ("ex13_2", {"set": {"omega_x": math.nan}}),
        ("ex13_2", {"stop_time": -1.0}),
        ("ex13_2", {"output_interval": 1e-9}),
        ("ex13_2", {"tolerance": 1e-20}),
        ("ex13_2", {"set": {"M_x": 1e300}}),
    ]
    for scenario, kwargs in cases:
        flags = []
        for name, value in kwargs.get("set", {}).items():
            flags += ["--set", f"{name}={value!r}".replace("nan", "NaN")]
        for key in ("stop_time", "output_interval", "tolerance"):
            if key in kwargs:
                flags += [f"--{key.replace('_', '-')}", repr(kwargs[key])]
        want = cli_run(scenario, *flags)
        assert isinstance(want, str), (scenario, kwargs)
        assert python_run(scenario, **kwargs) == want, (scenario, kwargs)


def test_exception_types_say_what_went_wrong(tmp_path):
    with pytest.raises(FileNotFoundError):
        attitude.run(tmp_path / "missing.toml")
    with pytest.raises(KeyError):
        attitude.run("ex13_2", set={"nope": 1.0})
    with pytest.raises(ValueError):
        attitude.run("ex13_2", stop_time=math.inf)
    with pytest.raises(attitude.IntegrationError, match="overflows the range of double precision"):
        attitude.run("ex13_2", set={"M_x": 1e300})


def test_data_frames_hold_the_same_columns_and_numbers():
    r = attitude.run("ex13_4", stop_time=1.0)
    df = r.to_pandas()
    assert list(df.columns) == r.columns and len(df) == len(r)
    assert_bits_equal(df.to_numpy(), r.data, "pandas")
    pl = r.to_polars()
    assert pl.columns == r.columns
    assert_bits_equal(pl.to_numpy(), r.data, "polars")
    assert set(r.units) == set(r.columns) and r.units["time"] == "s"
    assert attitude.run("ex13_2", set={"J_xx": 4500.0}, stop_time=0.1).parameters["J_xx"] == 4500.0
    with pytest.raises(KeyError, match="has no column named nope"):
        r["nope"]


def test_set_takes_booleans_and_integers_as_the_cli_does():
    want = cli_run("rw_spinup", "--set", "n_wheels=2", "--stop-time", "5")
    got = python_run("rw_spinup", set={"n_wheels": 2}, stop_time=5.0)
    assert_same_outcome(got, want, "n_wheels=2")
    assert np.all(np.isfinite(attitude.run("rw_spinup", set={"n_wheels": 2}, stop_time=1.0).data))
