"""The flight environment and the chapter's closed forms over numpy arrays.

Each function broadcasts its arguments as numpy does and returns a named tuple of
arrays of the broadcast shape (floats for scalar arguments), computed by the core
exactly as the command line's ``attitude atmosphere``, ``gravity`` and ``maneuver``
compute them. SI units and radians. A value the core refuses raises ``ValueError``
with its sentence (after ``element i:``, the flat index, for arrays).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, Optional, Tuple, Union

import numpy as np

from . import _native

#: A number or an array of numbers.
ArrayLike = Union[float, "np.typing.ArrayLike"]


def _flat(*args: Any) -> Tuple[Tuple[int, ...], list]:
    """The broadcast shape of ``args`` and each as a flat contiguous float64 array."""
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in args))
    shape = arrays[0].shape
    return shape, [np.ascontiguousarray(a).reshape(-1) for a in arrays]


def _shaped(shape: Tuple[int, ...], columns: list) -> list:
    """Each column in ``shape``, a float where the shape is that of a scalar."""
    if shape == ():
        return [float(c[0]) for c in columns]
    return [c.reshape(shape) for c in columns]


class Atmosphere(NamedTuple):
    """The U.S. Standard Atmosphere 1976 at geometric altitudes."""

    #: Kinetic temperature [K].
    temperature: ArrayLike
    #: Pressure [Pa].
    pressure: ArrayLike
    #: Density [kg/m^3].
    density: ArrayLike
    #: Speed of sound [m/s].
    speed_of_sound: ArrayLike
    #: Mach number at the airspeed given (None without one).
    mach: Optional[ArrayLike] = None
    #: Dynamic pressure rho v^2 / 2 [Pa] at the airspeed given (None without one).
    dynamic_pressure: Optional[ArrayLike] = None


def atmosphere(altitude: ArrayLike = 0.0, airspeed: Optional[ArrayLike] = None) -> Atmosphere:
    """The U.S. Standard Atmosphere 1976 at geometric ``altitude`` [m] above mean sea
    level (from -5 km; above 86 km the isothermal continuation at T_M = 186.946 K),
    as ``attitude atmosphere`` gives it; with ``airspeed`` [m/s] also the Mach number
    and the dynamic pressure."""
    if airspeed is None:
        shape, (z,) = _flat(altitude)
        return Atmosphere(*_shaped(shape, _native.atmosphere_arrays(z)))
    shape, (z, v) = _flat(altitude, airspeed)
    t, p, rho, a = _native.atmosphere_arrays(z)
    if not np.all(np.isfinite(v)):
        raise ValueError(f"the airspeed {v[~np.isfinite(v)][0]} m/s is not finite")
    return Atmosphere(*_shaped(shape, [t, p, rho, a, v / a, rho * v * v * 0.5]))


class Gravity(NamedTuple):
    """Oblate-Earth gravity (zonal harmonics J2-J4) in the local horizon frame."""

    #: Radial component, down [m/s^2].
    g_c: ArrayLike
    #: Latitudinal component, north [m/s^2].
    g_delta: ArrayLike
    #: Magnitude [m/s^2].
    magnitude: ArrayLike
    #: The potential U [m^2/s^2] (acceleration = grad U).
    potential: ArrayLike


def gravity(radius: ArrayLike = 6378136.3, latitude: ArrayLike = math.pi / 4, constants: str = "egm96") -> Gravity:
    """Gravity at ``radius`` [m] from the Earth's centre and geocentric ``latitude``
    [rad], as ``attitude gravity`` gives it; ``constants`` is ``"egm96"`` (the
    default), ``"tewari"`` (the book's ``gravity.m``) or ``"spherical"``."""
    shape, (r, lat) = _flat(radius, latitude)
    return Gravity(*_shaped(shape, _native.gravity_arrays(r, lat, constants)))


class SpinAxisManeuver(NamedTuple):
    """Two torque pulses about body y, half an inertial spin apart, that deflect the
    spin axis of an axisymmetric body (eq. 13.60-13.64); the fields of ``attitude
    maneuver spin-axis --json``."""

    #: Transverse moment J_xx = J_yy [kg m^2].
    j_xx: ArrayLike
    #: Axial moment J_zz [kg m^2].
    j_zz: ArrayLike
    #: Spin rate about +z [rad/s].
    spin_rate: ArrayLike
    #: Desired deflection of the spin axis [rad].
    deflection: ArrayLike
    #: Duration of each pulse [s].
    pulse_width: ArrayLike
    #: The nutation angle beta between the pulses [rad].
    nutation_angle: ArrayLike
    #: Half an inertial spin, t_1/2 of eq. 13.63 [s].
    half_spin_time: ArrayLike
    #: Impulse J_zz n tan(beta) of each pulse (eq. 13.60) [N m s].
    impulse: ArrayLike
    #: Torque of each pulse [N m].
    pulse_torque: ArrayLike
    #: Start of the second pulse [s].
    second_pulse_start: ArrayLike
    #: Lateral rate after the first pulse [rad/s].
    lateral_rate: ArrayLike
    #: Precession rate [rad/s].
    precession_rate: ArrayLike
    #: Inertial spin rate [rad/s].
    inertial_spin_rate: ArrayLike
    #: Precession angle swept between the pulses [rad].
    precession_angle: ArrayLike
    #: The largest (synchronous) deflection of eq. 13.64 [rad]; NaN where there is none.
    synchronous_deflection: ArrayLike


def spin_axis_maneuver(
    j_xx: ArrayLike = 1500.0,
    j_zz: ArrayLike = 500.0,
    spin_rate: ArrayLike = 1.0,
    deflection: ArrayLike = math.radians(120.0),
    pulse_width: ArrayLike = 0.01,
) -> SpinAxisManeuver:
    """Designs the spin-axis maneuver of an axisymmetric body (default: Ex. 13.3) for
    the smallest nutation angle that deflects the spin axis by ``deflection`` [rad],
    as ``attitude maneuver spin-axis`` does."""
    shape, flat = _flat(j_xx, j_zz, spin_rate, deflection, pulse_width)
    return SpinAxisManeuver(*_shaped(shape, _native.spin_axis_arrays(*flat)))


class RestToRest(NamedTuple):
    """Two equal and opposite torque pulses that turn a body at rest about a
    principal axis and stop it (eq. 13.53-13.59); the fields of ``attitude maneuver
    rest-to-rest --json``."""

    #: Moment of inertia about the rotation axis [kg m^2].
    inertia: ArrayLike
    #: Rotation angle, signed [rad].
    angle: ArrayLike
    #: Torque of the first pulse, signed like the angle; the second is its opposite [N m].
    torque: ArrayLike
    #: Duration of each pulse [s].
    pulse_width: ArrayLike
    #: Start of the braking pulse, the switching time [s].
    switch_time: ArrayLike
    #: Total maneuver time [s].
    total_time: ArrayLike
    #: Peak rate [rad/s].
    peak_rate: ArrayLike
    #: Impulse of each pulse [N m s].
    impulse: ArrayLike


def rest_to_rest(
    inertia: ArrayLike = 850.0,
    angle: ArrayLike = math.pi / 2,
    torque: Optional[ArrayLike] = None,
    time: Optional[ArrayLike] = None,
    pulse_width: Optional[ArrayLike] = None,
) -> RestToRest:
    """Designs a rest-to-rest maneuver about a principal axis of moment ``inertia``
    [kg m^2] by ``angle`` [rad], as ``attitude maneuver rest-to-rest`` does:
    bang-bang with ``torque`` [N m] (default 1000), bang-bang in ``time`` [s] (the
    torque follows), or two pulses of ``pulse_width`` [s] with ``torque``."""
    given = [a for a in (torque, time, pulse_width) if a is not None]
    shape, flat = _flat(inertia, angle, *given)
    extra = iter(flat[2:])
    optional = [next(extra) if a is not None else None for a in (torque, time, pulse_width)]
    columns = _native.rest_to_rest_arrays(flat[0], flat[1], *optional)
    return RestToRest(*_shaped(shape, columns))


class PrincipalAxes(NamedTuple):
    """Principal moments and axes of inertia tensors (eq. 13.27-13.31)."""

    #: The principal moments, ascending [kg m^2], shape ``[..., 3]``.
    moments: np.ndarray
    #: C_p: its columns are the principal axes in body components (omega = C_p
    #: omega_p, J_p = C_p^T J C_p), a proper rotation, shape ``[..., 3, 3]``.
    axes: np.ndarray


def principal_axes(tensor: "np.typing.ArrayLike") -> PrincipalAxes:
    """The principal moments and axes of a symmetric inertia tensor ``[3, 3]`` (or a
    stack ``[..., 3, 3]``) [kg m^2], as ``attitude inertia`` gives them; a tensor no
    body has (not positive definite, not finite, not symmetric) raises ``ValueError``."""
    j = np.asarray(tensor, dtype=np.float64)
    if j.shape[-2:] != (3, 3):
        raise ValueError(f"an inertia tensor is a [3, 3] array (or a stack of them), not of shape {j.shape}")
    stack = np.ascontiguousarray(j.reshape(-1, 3, 3))
    moments, axes = _native.principal_axes_arrays(stack)
    return PrincipalAxes(moments.reshape(j.shape[:-2] + (3,)), axes.reshape(j.shape))
