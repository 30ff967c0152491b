//! The flight environment and the chapter's closed forms over arrays: each function
//! takes equally long float64 arrays (the Python side broadcasts and reshapes) and
//! returns one array per quantity. A value the core refuses raises `ValueError` with
//! the core's sentence, after the element's index when there is more than one.

use attitude::analysis::{RestToRest, SpinAxisManeuver};
use attitude::environment::{ZonalGravity, standard_atmosphere};
use attitude::inertia::{check_tensor, principal_axes as core_principal_axes};
use attitude::model::{ParameterError, StateError};
use attitude::{PlantError, format::Short};
use nalgebra::Matrix3;
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The lowest altitude the standard atmosphere covers [m].
const LOWEST_ALTITUDE: f64 = -5000.0;

/// A `ValueError` with `sentence`, after the element's index when `n > 1`.
fn refused(sentence: impl std::fmt::Display, i: usize, n: usize) -> PyErr {
    if n > 1 {
        PyValueError::new_err(format!("element {i}: {sentence}"))
    } else {
        PyValueError::new_err(sentence.to_string())
    }
}

/// One quantity's values, a float64 array.
type Column<'py> = Bound<'py, PyArray1<f64>>;

/// Appends one element's results to their columns.
fn push<const K: usize>(columns: &mut [Vec<f64>; K], row: [f64; K]) {
    for (column, v) in columns.iter_mut().zip(row) {
        column.push(v);
    }
}

/// Columns of results as float64 arrays.
fn arrays<'py, const K: usize>(py: Python<'py>, columns: [Vec<f64>; K]) -> Vec<Bound<'py, PyArray1<f64>>> {
    columns.into_iter().map(|c| PyArray1::from_vec(py, c)).collect()
}

/// The U.S. Standard Atmosphere 1976 at geometric altitudes [m]: temperature [K],
/// pressure [Pa], density [kg/m^3], speed of sound [m/s].
#[pyfunction]
pub fn atmosphere_arrays<'py>(
    py: Python<'py>,
    altitude: PyReadonlyArray1<'py, f64>,
) -> PyResult<Vec<Bound<'py, PyArray1<f64>>>> {
    let z = altitude.as_slice()?;
    let n = z.len();
    let mut out: [Vec<f64>; 4] = std::array::from_fn(|_| Vec::with_capacity(n));
    for (i, &z) in z.iter().enumerate() {
        if !z.is_finite() {
            let e = PlantError::NonFiniteValue {
                name: "the altitude".into(),
                value: z,
            };
            return Err(refused(e, i, n));
        }
        if z < LOWEST_ALTITUDE {
            return Err(refused(StateError::BelowAtmosphere { altitude: z }, i, n));
        }
        let s = standard_atmosphere(z);
        push(&mut out, [s.temperature, s.pressure, s.density, s.speed_of_sound]);
    }
    Ok(arrays(py, out))
}

/// The zonal gravity field called `constants` ("egm96", "tewari", "spherical").
fn zonal(constants: &str) -> PyResult<ZonalGravity> {
    match constants {
        "egm96" => Ok(ZonalGravity::EGM96),
        "tewari" => Ok(ZonalGravity::TEWARI),
        "spherical" => Ok(ZonalGravity::SPHERICAL),
        other => Err(PyValueError::new_err(format!(
            "the gravity constants are \"egm96\", \"tewari\" or \"spherical\", not {other:?}"
        ))),
    }
}

/// Oblate-Earth gravity at radii [m] and geocentric latitudes [rad]: g_c (down),
/// g_delta (north), |g| [m/s^2] and the potential U [m^2/s^2].
#[pyfunction]
pub fn gravity_arrays<'py>(
    py: Python<'py>,
    radius: PyReadonlyArray1<'py, f64>,
    latitude: PyReadonlyArray1<'py, f64>,
    constants: &str,
) -> PyResult<Vec<Bound<'py, PyArray1<f64>>>> {
    let field = zonal(constants)?;
    let (r, lat) = (radius.as_slice()?, latitude.as_slice()?);
    let n = r.len();
    let mut out: [Vec<f64>; 4] = std::array::from_fn(|_| Vec::with_capacity(n));
    for (i, (&r, &lat)) in r.iter().zip(lat).enumerate() {
        if !(r.is_finite() && r > 0.0) {
            let e = ParameterError::NotPositive {
                name: "the radius",
                value: r,
            };
            return Err(refused(e, i, n));
        }
        if !(lat.is_finite() && lat.abs() <= std::f64::consts::FRAC_PI_2) {
            let e = ParameterError::OutOfRange {
                name: "the latitude",
                range: "between -pi/2 and pi/2 rad",
                value: lat,
            };
            return Err(refused(e, i, n));
        }
        let g = field.gravity(r, lat);
        push(&mut out, [g.g_c, g.g_delta, g.magnitude(), field.potential(r, lat)]);
    }
    Ok(arrays(py, out))
}

/// The spin-axis maneuvers of transverse and axial moments [kg m^2], spin rates
/// [rad/s], deflections [rad] and pulse widths [s]: the fields of the CLI's
/// `maneuver spin-axis --json`, in its order (the synchronous deflection NaN where
/// there is none).
#[pyfunction]
pub fn spin_axis_arrays<'py>(
    py: Python<'py>,
    j_xx: PyReadonlyArray1<'py, f64>,
    j_zz: PyReadonlyArray1<'py, f64>,
    spin_rate: PyReadonlyArray1<'py, f64>,
    deflection: PyReadonlyArray1<'py, f64>,
    pulse_width: PyReadonlyArray1<'py, f64>,
) -> PyResult<Vec<Bound<'py, PyArray1<f64>>>> {
    let (j_xx, j_zz, n_spin) = (j_xx.as_slice()?, j_zz.as_slice()?, spin_rate.as_slice()?);
    let (theta, dt) = (deflection.as_slice()?, pulse_width.as_slice()?);
    let n = j_xx.len();
    let mut out: [Vec<f64>; 15] = std::array::from_fn(|_| Vec::with_capacity(n));
    for i in 0..n {
        let d = SpinAxisManeuver::design(j_xx[i], j_zz[i], n_spin[i], theta[i], dt[i]).map_err(|e| refused(e, i, n))?;
        let row = [
            d.j_transverse,
            d.j_axial,
            d.spin_rate,
            d.deflection,
            d.pulse_width,
            d.nutation_angle,
            d.half_spin_time(),
            d.impulse(),
            d.pulse_torque(),
            d.second_pulse_start(),
            d.lateral_rate(),
            d.precession_rate(),
            d.inertial_spin_rate(),
            d.precession_angle(),
            d.synchronous_deflection().unwrap_or(f64::NAN),
        ];
        push(&mut out, row);
    }
    Ok(arrays(py, out))
}

/// How a rest-to-rest maneuver is given, as the CLI's options choose its design.
fn rest_to_rest_one(
    inertia: f64,
    angle: f64,
    torque: Option<f64>,
    time: Option<f64>,
    width: Option<f64>,
) -> Result<RestToRest, String> {
    match (time, width) {
        (Some(t), _) => RestToRest::bang_bang_in_time(inertia, angle, t),
        (None, Some(dt)) => RestToRest::with_pulses(inertia, angle, torque.unwrap_or(1000.0), dt),
        (None, None) => RestToRest::bang_bang(inertia, angle, torque.unwrap_or(1000.0)),
    }
}

/// The values of an optional array argument.
fn optional<'a>(a: &'a Option<PyReadonlyArray1<'_, f64>>) -> PyResult<Option<&'a [f64]>> {
    Ok(a.as_ref().map(|a| a.as_slice()).transpose()?)
}

/// The rest-to-rest maneuvers about principal axes of moments [kg m^2] by angles
/// [rad], with torques [N m], total times [s] or pulse widths [s] (each array, or
/// None): the fields of the CLI's `maneuver rest-to-rest --json`, in its order.
#[pyfunction]
#[pyo3(signature = (inertia, angle, torque=None, time=None, pulse_width=None))]
pub fn rest_to_rest_arrays<'py>(
    py: Python<'py>,
    inertia: PyReadonlyArray1<'py, f64>,
    angle: PyReadonlyArray1<'py, f64>,
    torque: Option<PyReadonlyArray1<'py, f64>>,
    time: Option<PyReadonlyArray1<'py, f64>>,
    pulse_width: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<Vec<Bound<'py, PyArray1<f64>>>> {
    if time.is_some() && (torque.is_some() || pulse_width.is_some()) {
        return Err(PyValueError::new_err(
            "a maneuver time gives the torque of a bang-bang maneuver, so it takes neither a torque nor a pulse width",
        ));
    }
    let (j, theta) = (inertia.as_slice()?, angle.as_slice()?);
    let (torque, time, width) = (optional(&torque)?, optional(&time)?, optional(&pulse_width)?);
    let n = j.len();
    let mut out: [Vec<f64>; 8] = std::array::from_fn(|_| Vec::with_capacity(n));
    for i in 0..n {
        let at = |a: Option<&[f64]>| a.map(|a| a[i]);
        let m = rest_to_rest_one(j[i], theta[i], at(torque), at(time), at(width)).map_err(|e| refused(e, i, n))?;
        let row = [
            m.inertia,
            m.angle,
            m.torque,
            m.pulse_width,
            m.switch_time,
            m.total_time(),
            m.peak_rate(),
            m.impulse(),
        ];
        push(&mut out, row);
    }
    Ok(arrays(py, out))
}

/// Principal moments [kg m^2] (ascending, as `attitude inertia` prints them) and the
/// principal axes C_p (columns, in body components) of a stack of inertia tensors
/// `[N, 3, 3]`; a tensor no body has is refused with the core's sentence.
#[pyfunction]
pub fn principal_axes_arrays<'py>(
    py: Python<'py>,
    tensors: PyReadonlyArray3<'py, f64>,
) -> PyResult<(Column<'py>, Column<'py>)> {
    let t = tensors.as_array();
    let n = t.shape()[0];
    let (mut moments, mut axes) = (Vec::with_capacity(3 * n), Vec::with_capacity(9 * n));
    for i in 0..n {
        let j = Matrix3::from_fn(|r, c| t[[i, r, c]]);
        check_tensor(&j).map_err(|e| refused(e, i, n))?;
        if let Some((r, c)) = (0..3)
            .flat_map(|r| (0..r).map(move |c| (r, c)))
            .find(|&(r, c)| j[(r, c)] != j[(c, r)])
        {
            let sentence = format!(
                "the inertia tensor is not symmetric: entry ({r}, {c}) is {} but ({c}, {r}) is {}",
                Short(j[(r, c)]),
                Short(j[(c, r)])
            );
            return Err(refused(sentence, i, n));
        }
        let p = core_principal_axes(&j);
        moments.extend_from_slice(p.moments.as_slice());
        for r in 0..3 {
            for c in 0..3 {
                axes.push(p.c_p[(r, c)]);
            }
        }
    }
    Ok((PyArray1::from_vec(py, moments), PyArray1::from_vec(py, axes)))
}
