"""The environment and closed forms over numpy arrays equal the command line's JSON bit
for bit, element by element, keep the shape they are given, and refuse with the
core's sentences."""

import math

import numpy as np
import pytest

import attitude
from support import cli, cli_json

ALTITUDES = [-5000.0, 0.0, 1234.5, 11000.0, 25000.0, 47000.0, 80250.0, 86000.0, 100000.0]


def test_atmosphere_equals_the_cli_at_every_layer():
    want = cli_json("atmosphere", *map(repr, ALTITUDES), "--airspeed", "300")
    got = attitude.atmosphere(np.array(ALTITUDES), airspeed=300.0)
    for i, row in enumerate(want):
        for field in ("temperature", "pressure", "density", "speed_of_sound", "mach", "dynamic_pressure"):
            assert getattr(got, field)[i] == row[field], (ALTITUDES[i], field)
    plain = attitude.atmosphere(ALTITUDES)
    assert plain.mach is None and np.array_equal(plain.density, got.density)


def test_atmosphere_keeps_the_shape_it_is_given_and_refuses_the_standards_outside():
    grid = np.linspace(0.0, 20000.0, 12).reshape(3, 4)
    a = attitude.atmosphere(grid)
    assert a.temperature.shape == (3, 4)
    assert a.pressure[1, 2] == attitude.atmosphere(grid[1, 2]).pressure
    assert isinstance(attitude.atmosphere(0.0).density, float)
    with pytest.raises(ValueError, match=r"^element 1: the altitude -6000 m is below the standard atmosphere's -5 km$"):
        attitude.atmosphere([0.0, -6000.0])
    with pytest.raises(ValueError, match=r"^the value NaN for the altitude is not finite$"):
        attitude.atmosphere(math.nan)


@pytest.mark.parametrize("constants", ["egm96", "tewari", "spherical"])
def test_gravity_equals_the_cli(constants):
    points = [(6378136.3, 45.0), (7000e3, 0.0), (6400e3, -90.0), (42164e3, 12.5)]
    g = attitude.gravity([r for r, _ in points], [math.radians(lat) for _, lat in points], constants=constants)
    for i, (r, lat) in enumerate(points):
        want = cli_json("gravity", repr(r), repr(lat), "--constants", constants)
        assert (g.g_c[i], g.g_delta[i], g.magnitude[i], g.potential[i]) == (
            want["g_c"],
            want["g_delta"],
            want["g_magnitude"],
            want["potential"],
        ), (constants, r, lat)


def test_gravity_refuses_what_is_no_point_outside_the_earths_centre():
    with pytest.raises(ValueError, match="the radius must be positive but is -1"):
        attitude.gravity(-1.0, 0.0)
    with pytest.raises(ValueError, match="the latitude must be between -pi/2 and pi/2 rad but is 2"):
        attitude.gravity(7e6, 2.0)
    with pytest.raises(ValueError, match="the gravity constants are"):
        attitude.gravity(7e6, 0.0, constants="moon")


SPIN_AXIS_CASES = [
    {},
    {"j_xx": 1500.0, "j_zz": 500.0, "spin_rate": 1.0, "deflection": 90.0, "pulse_width": 0.01},
    {"j_xx": 2000.0, "j_zz": 300.0, "spin_rate": 2.5, "deflection": 30.0, "pulse_width": 0.05},
]


def test_spin_axis_designs_equal_the_cli():
    for case in SPIN_AXIS_CASES:
        flags = []
        for key, value in case.items():
            flag = "--deflection-deg" if key == "deflection" else f"--{key.replace('_', '-')}"
            flags += [flag, repr(value)]
        want = cli_json("maneuver", "spin-axis", *flags)
        kwargs = {k: (math.radians(v) if k == "deflection" else v) for k, v in case.items()}
        got = attitude.spin_axis_maneuver(**kwargs)._asdict()
        for field, value in want.items():
            if value is None:
                assert math.isnan(got[field]), field
            else:
                assert got[field] == value, (case, field)


REST_TO_REST_CASES = [
    {},
    {"inertia": 850.0, "angle": 90.0, "torque": 1000.0},
    {"time": 4.0},
    {"torque": 2000.0, "pulse_width": 0.05},
    {"inertia": 4000.0, "angle": -30.0, "torque": 150.0},
]


def test_rest_to_rest_designs_equal_the_cli():
    for case in REST_TO_REST_CASES:
        flags = []
        for key, value in case.items():
            flag = "--angle-deg" if key == "angle" else f"--{key.replace('_', '-')}"
            flags += [flag, repr(value)]
        want = cli_json("maneuver", "rest-to-rest", *flags)
        kwargs = {k: (math.radians(v) if k == "angle" else v) for k, v in case.items()}
        assert attitude.rest_to_rest(**kwargs)._asdict() == want, case


def test_maneuvers_broadcast_and_refuse_with_the_cores_sentence():
    design = attitude.rest_to_rest(inertia=[[850.0], [1700.0]], angle=[0.5, 1.0, 1.5])
    assert design.switch_time.shape == (2, 3)
    assert design.switch_time[1, 2] == attitude.rest_to_rest(inertia=1700.0, angle=1.5).switch_time
    with pytest.raises(ValueError, match="^element 1: the rotation angle must be finite and not zero but is 0$"):
        attitude.rest_to_rest(angle=[1.0, 0.0])
    with pytest.raises(ValueError, match="takes neither a torque nor a pulse width"):
        attitude.rest_to_rest(time=4.0, torque=10.0)
    spin = attitude.spin_axis_maneuver(spin_rate=np.array([0.5, 1.0, 2.0]))
    assert spin.impulse.shape == (3,)


def test_principal_axes_are_the_clis():
    # Example 13.1's tensor, as `attitude inertia` prints it to four decimals.
    text = cli("inertia").stdout
    moments_line = next(l for l in text.splitlines() if l.startswith("principal moments"))
    want = [float(x) for x in moments_line.split(":")[1].split()]
    j = np.array([[100.0, 10.0, 35.0], [10.0, 250.0, 50.0], [35.0, 50.0, 300.0]])
    p = attitude.principal_axes(j)
    assert [round(m, 4) for m in p.moments] == want
    assert np.allclose(p.axes.T @ j @ p.axes, np.diag(p.moments), atol=1e-9)
    assert abs(np.linalg.det(p.axes) - 1.0) < 1e-12
    stack = attitude.principal_axes(np.stack([j, 2 * j]))
    assert stack.moments.shape == (2, 3) and np.allclose(stack.moments[1], 2 * p.moments)
    with pytest.raises(ValueError, match="not symmetric"):
        attitude.principal_axes(j + np.triu(np.ones((3, 3)), 1))
    with pytest.raises(ValueError, match="positive definite|positive"):
        attitude.principal_axes(-j)
