//! Linear modes of a plant about an equilibrium: the exact Jacobian (dual numbers),
//! its eigenvalues, and per mode the natural frequency, damping ratio, period, time
//! constant and settling time, named by the model where it can tell.
//!
//! Definitions (the chapter's, section 13.9): for an eigenvalue λ = σ ± iω_d,
//! ω_n = |λ|, ζ = −σ/ω_n, period 2π/ω_d, time constant 1/|σ| and settling time
//! 4/(ζ ω_n) = −4/σ (to 2 % of the initial amplitude; only for a decaying mode). A
//! real eigenvalue has no period and ζ = ±1; a zero eigenvalue (a neutral direction,
//! such as a quaternion's norm or a free heading) has neither a time constant nor a
//! settling time.

use nalgebra::{Complex, DMatrix, DVector};

use crate::format::Short;
use crate::model::ModeShape;
use crate::simulator::{Linearize, Plant, PlantError};

/// Eigenvalues closer to the origin than this (relative to the largest |λ|) are taken
/// as neutral: about 7 sqrt(eps), the split rounding gives a defective double root.
const NEUTRAL_TOLERANCE: f64 = 1e-7;

/// Eigenvalues closer to the real axis than this (relative to |λ|) are taken as real.
const REAL_AXIS_TOLERANCE: f64 = 1e-9;

/// One mode: a real eigenvalue, or a complex pair (given by the member with ω_d > 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// The model's name for it ("nutation", "phugoid" ...), if it has one.
    pub name: Option<&'static str>,
    /// Real part σ of the eigenvalue [1/s].
    pub re: f64,
    /// Imaginary part ω_d >= 0 of the eigenvalue [rad/s].
    pub im: f64,
    /// Natural frequency |λ| [rad/s].
    pub omega_n: f64,
    /// Damping ratio −σ/|λ| (negative for a growing mode); None for λ = 0.
    pub zeta: Option<f64>,
    /// Period of oscillation 2π/ω_d \[s\]; None for a real eigenvalue.
    pub period: Option<f64>,
    /// Time constant 1/|σ| \[s\]; None where σ = 0.
    pub time_constant: Option<f64>,
    /// Settling time 4/(ζ ω_n) \[s\]; None unless the mode decays.
    pub settling_time: Option<f64>,
}

impl Mode {
    fn of(re: f64, im: f64) -> Mode {
        let omega_n = re.hypot(im);
        // `+ 0.0` turns the −0 of an undamped mode into 0.
        let zeta = (omega_n > 0.0).then(|| -re / omega_n + 0.0);
        Mode {
            name: None,
            re,
            im,
            omega_n,
            zeta,
            period: (im > 0.0).then(|| std::f64::consts::TAU / im),
            time_constant: (re != 0.0).then(|| 1.0 / re.abs()),
            settling_time: (re < 0.0).then(|| -4.0 / re),
        }
    }
}

/// The result of [`analyse`].
#[derive(Debug, Clone, PartialEq)]
pub struct ModalAnalysis {
    /// Names of the states linearised, in description order.
    pub states: Vec<&'static str>,
    /// Every eigenvalue (re, im), conjugates included, sorted by real part then by
    /// imaginary part.
    pub eigenvalues: Vec<(f64, f64)>,
    /// One entry per real eigenvalue or complex pair, fastest-decaying last.
    pub modes: Vec<Mode>,
}

/// Why a plant cannot be analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModesError {
    /// A state name given to linearise is not a state of the model.
    #[error("{model} has no state named {name}; its states are {known}")]
    UnknownState {
        /// Model name.
        model: &'static str,
        /// The name given.
        name: String,
        /// The model's state names.
        known: String,
    },
    /// A state name was given twice, so the selection is not what was meant.
    #[error("the state {name} is named twice in the states to linearise")]
    DuplicateState {
        /// The name given twice.
        name: String,
    },
    /// The point is not an equilibrium of the states linearised.
    #[error(
        "the point is not an equilibrium of the states linearised: d{name}/dt = {} {} is the largest derivative; \
         linearise only the states that are steady (--states), or start from a trim",
        Short(*value),
        per_second(unit)
    )]
    NotAnEquilibrium {
        /// The state with the largest derivative (relative to its scale).
        name: &'static str,
        /// Its derivative.
        value: f64,
        /// The state's unit.
        unit: &'static str,
    },
    /// The plant refused an evaluation.
    #[error("{0}")]
    Plant(#[from] PlantError),
}

/// The unit of a rate of change of a quantity in `unit`: `rad/s` becomes `rad/s2`.
fn per_second(unit: &str) -> String {
    match unit {
        "1" => "1/s".to_string(),
        u if u.ends_with("/s") => format!("{u}2"),
        u => format!("{u}/s"),
    }
}

/// A derivative this small against its state's scale counts as zero [1/s]: trims are
/// computed to rounding, and a steady spin's rates are constant to rounding.
const EQUILIBRIUM_TOLERANCE: f64 = 1e-9;

/// The modes of `plant` about its current point, linearising the states at
/// `states` (indices into the description's states; all of them when None) and
/// holding the others.
pub fn analyse(plant: &mut dyn Linearize, states: Option<&[usize]>) -> Result<ModalAnalysis, ModesError> {
    let d = plant.description();
    let all: Vec<usize> = (0..d.states.len()).collect();
    let selected = states.unwrap_or(&all);
    check_equilibrium(plant, selected)?;
    let lin = plant.linearize()?;
    let n = selected.len();
    let a = DMatrix::from_fn(n, n, |i, j| lin.a[(selected[i], selected[j])]);
    let raw = a.complex_eigenvalues();
    // Rounding leaves a neutral root at about 1e-15 of the scale, and splits a
    // defective double one (a free heading and its rate) by about sqrt(eps) of it:
    // call both 0. The scale is the matrix's as well as its spectrum's: a spacecraft
    // at rest has only zero roots, so its spectrum is nothing but that split (1e-9
    // beside A's 0.5 per rad/s), which would otherwise pass for modes of 1e9 s.
    let row_sum = (0..n)
        .map(|i| a.row(i).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let scale = raw.iter().map(|z| z.norm()).fold(row_sum, f64::max);
    let mut eigenvalues: Vec<(f64, f64)> = raw
        .iter()
        .map(|z| snap_to_zero(snap_to_real_axis(z.re, z.im), scale))
        .collect();
    eigenvalues.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
    let mut modes: Vec<Mode> = Vec::new();
    for &(re, im) in eigenvalues.iter().filter(|(_, im)| *im >= 0.0) {
        let mut mode = Mode::of(re, im);
        // A repeated eigenvalue (two neutral directions, say) gets one direction of
        // its eigenspace per occurrence.
        let occurrence = modes.iter().filter(|m| m.re == re && m.im == im).count();
        let participation = participation(&a, re, im, occurrence, selected, d.states.len());
        mode.name = plant.mode_name(&ModeShape {
            re,
            im,
            participation: &participation,
        });
        modes.push(mode);
    }
    modes.reverse();
    Ok(ModalAnalysis {
        states: selected.iter().map(|&i| d.states[i].name).collect(),
        eigenvalues,
        modes,
    })
}

/// Indices of the states called `names` in description order, or the sentence naming
/// the unknown one or the one named twice.
pub fn state_indices(plant: &dyn Plant, names: &[&str]) -> Result<Vec<usize>, ModesError> {
    let d = plant.description();
    if let Some((_, name)) = names.iter().enumerate().find(|(k, n)| names[..*k].contains(n)) {
        return Err(ModesError::DuplicateState { name: name.to_string() });
    }
    let mut indices: Vec<usize> = names
        .iter()
        .map(|name| {
            d.states
                .iter()
                .position(|v| v.name == *name)
                .ok_or_else(|| ModesError::UnknownState {
                    model: d.name,
                    name: name.to_string(),
                    known: d.states.iter().map(|v| v.name).collect::<Vec<_>>().join(", "),
                })
        })
        .collect::<Result<_, _>>()?;
    indices.sort_unstable();
    Ok(indices)
}

/// Refuses a point whose selected states are not steady, naming the worst one.
fn check_equilibrium(plant: &mut dyn Plant, selected: &[usize]) -> Result<(), ModesError> {
    let d = plant.description();
    let mut dx = vec![0.0; d.states.len()];
    plant.derivatives(&mut dx)?;
    let x = plant.state();
    let worst = selected
        .iter()
        .map(|&i| (i, dx[i].abs() / x[i].abs().max(d.states[i].nominal)))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    match worst {
        Some((i, relative)) if relative > EQUILIBRIUM_TOLERANCE => Err(ModesError::NotAnEquilibrium {
            name: d.states[i].name,
            value: dx[i],
            unit: d.states[i].unit,
        }),
        _ => Ok(()),
    }
}

/// An eigenvalue within rounding of the origin (relative to the largest), put on it.
fn snap_to_zero((re, im): (f64, f64), scale: f64) -> (f64, f64) {
    let tiny = NEUTRAL_TOLERANCE * scale;
    (
        if re.abs() <= tiny { 0.0 } else { re },
        if im.abs() <= tiny { 0.0 } else { im },
    )
}

/// An eigenvalue whose imaginary part is rounding noise, put on the real axis.
fn snap_to_real_axis(re: f64, im: f64) -> (f64, f64) {
    if im.abs() <= REAL_AXIS_TOLERANCE * re.hypot(im).max(f64::MIN_POSITIVE) {
        (re, 0.0)
    } else {
        (re, im)
    }
}

/// |v_i| of an eigenvector of `a` for λ = re + i im, scaled so the largest is 1,
/// spread over all `n_states` of the model (0 for the states held).
///
/// The eigenvector is the right singular vector of A − λI for its smallest singular
/// value (the `occurrence`-th smallest for the further occurrences of a repeated
/// eigenvalue), which stays well defined for repeated and defective eigenvalues.
fn participation(
    a: &DMatrix<f64>,
    re: f64,
    im: f64,
    occurrence: usize,
    selected: &[usize],
    n_states: usize,
) -> Vec<f64> {
    let n = a.nrows();
    let lambda = Complex::new(re, im);
    let shifted = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(a[(i, j)], 0.0) - if i == j { lambda } else { Complex::new(0.0, 0.0) }
    });
    let mut out = vec![0.0; n_states];
    let svd = shifted.svd(false, true);
    let Some(v_t) = svd.v_t else { return out };
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]));
    let smallest = order.get(occurrence).copied().unwrap_or(order[0]);
    let v: DVector<f64> = DVector::from_fn(n, |k, _| v_t[(smallest, k)].norm());
    let largest = v.amax();
    if largest > 0.0 {
        for (k, &i) in selected.iter().enumerate() {
            out[i] = v[k] / largest;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mode_is_described_by_the_chapters_definitions() {
        // λ = −0.5 ± 2i: ω_n = √4.25, ζ = 0.5/ω_n, settling 4/(ζ ω_n) = 8 s.
        let m = Mode::of(-0.5, 2.0);
        assert!((m.omega_n - 4.25f64.sqrt()).abs() < 1e-15);
        assert!((m.zeta.unwrap() - 0.5 / 4.25f64.sqrt()).abs() < 1e-15);
        assert!((m.period.unwrap() - std::f64::consts::PI).abs() < 1e-15);
        assert_eq!((m.time_constant, m.settling_time), (Some(2.0), Some(8.0)));
        // A growing real mode: ζ = −1, no period, no settling time.
        let m = Mode::of(0.25, 0.0);
        assert_eq!(
            (m.zeta, m.period, m.time_constant, m.settling_time),
            (Some(-1.0), None, Some(4.0), None)
        );
        // A neutral direction.
        let m = Mode::of(0.0, 0.0);
        assert_eq!(
            (m.omega_n, m.zeta, m.time_constant, m.settling_time),
            (0.0, None, None, None)
        );
    }

    #[test]
    fn an_eigenvector_shows_which_states_move() {
        // Two decoupled oscillators and a decay: the pair at ±2i lives in states 0, 1.
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 4.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -3.0]);
        let p = participation(&a, 0.0, 2.0, 0, &[0, 1, 2], 4);
        assert!((p[0] - 1.0).abs() < 1e-12 && (p[1] - 0.5).abs() < 1e-12, "{p:?}");
        assert!(p[2] < 1e-12 && p[3] == 0.0);
        let p = participation(&a, -3.0, 0.0, 0, &[0, 1, 2], 4);
        assert!(p[0] < 1e-12 && p[1] < 1e-12 && (p[2] - 1.0).abs() < 1e-12, "{p:?}");
    }
}
