//! The random admissible points a model's dependencies are read at: a generator
//! that is the same everywhere, the values it draws for a variable, and the
//! parameter sets and points of time, state and inputs of one model.

use attitude::model::VariableType;
use attitude::models::CatalogEntry;
use attitude::{Linearize, Variable};

/// Parameter sets per model: the defaults, then sets moved as far as admitted.
const PARAMETER_SETS: usize = 12;
/// Points of time, state and inputs per parameter set.
const POINTS: usize = 16;
/// Draws per point before the model is given up on (each admissible point is found
/// within a few in practice).
const ATTEMPTS: usize = 200;
/// How far a parameter is moved, relative to its scale: the first the model admits.
pub(crate) const PARAMETER_SPREADS: [f64; 6] = [1.0, 0.3, 1e-2, 1e-4, 1e-6, 1e-9];
/// Points are spread about the defaults by 10^u of each variable's scale, u uniform
/// in this range.
const SPREAD_DECADES: (f64, f64) = (-2.0, 2.0);

/// A small generator that is the same everywhere: splitmix64.
pub struct Draw(u64);

impl Draw {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Draw(seed)
    }

    /// The next 64 random bits.
    pub fn bits(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.bits() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [-1, 1).
    fn signed(&mut self) -> f64 {
        2.0 * self.unit() - 1.0
    }

    /// A spread of 10^u, u uniform in `SPREAD_DECADES`.
    pub fn spread(&mut self) -> f64 {
        let (lo, hi) = SPREAD_DECADES;
        10f64.powf(lo + (hi - lo) * self.unit())
    }

    /// A value of variable `k` of `group` about its start: a Real moved by `spread`
    /// times its [`scale`], reflected back into its range where it leaves it (so a
    /// coefficient that starts at its bound, a friction of 0, moves off it as often
    /// as any other); an Integer or a Boolean anywhere in its range.
    pub fn value(&mut self, group: &[Variable], k: usize, spread: f64) -> f64 {
        let v = &group[k];
        match v.ty {
            VariableType::Real => {
                let x = v.start + scale(group, k) * spread * self.signed();
                let x = if x < v.min { 2.0 * v.min - x } else { x };
                let x = if x > v.max { 2.0 * v.max - x } else { x };
                x.clamp(v.min, v.max)
            }
            _ => {
                let values = discrete_values(v);
                values[(self.bits() % values.len() as u64) as usize]
            }
        }
    }
}

/// The scale of variable `k` of `group`: the largest of |start|, its nominal and the
/// |start| of the variables of the group in the same unit, so a product of inertia
/// that starts at 0 moves as far as the inertias beside it, not by 1 kg m^2 beside
/// 1e8.
pub fn scale(group: &[Variable], k: usize) -> f64 {
    let v = &group[k];
    group
        .iter()
        .filter(|w| w.unit == v.unit)
        .map(|w| w.start.abs())
        .fold(v.start.abs().max(v.nominal), f64::max)
}

/// The values an Integer (its range, or within 3 of its start) or a Boolean takes.
fn discrete_values(v: &Variable) -> Vec<f64> {
    match v.ty {
        VariableType::Boolean => vec![0.0, 1.0],
        _ => {
            let lo = if v.min.is_finite() { v.min } else { v.start - 3.0 };
            let hi = if v.max.is_finite() { v.max } else { v.start + 3.0 };
            (0..=(hi - lo) as usize).map(|k| lo + k as f64).collect()
        }
    }
}

/// The admissible points of one model: `PARAMETER_SETS` parameter sets, each with
/// `POINTS` points of time, state and inputs.
pub struct Points {
    draw: Draw,
    entry: &'static CatalogEntry,
    plant: Box<dyn Linearize>,
    set: usize,
    point: usize,
}

impl Points {
    /// The points of `entry`, drawn with `seed` mixed with the model's fingerprint.
    pub fn new(entry: &'static CatalogEntry, seed: u64) -> Self {
        Points {
            draw: Draw::new(seed ^ entry.description.fingerprint()),
            plant: fresh(entry),
            entry,
            set: 0,
            point: 0,
        }
    }

    /// Moves the plant to the next admissible point (its parameters in effect);
    /// false after the last.
    ///
    /// # Panics
    /// If the model admits none of `ATTEMPTS` draws.
    pub fn advance(&mut self) -> bool {
        if self.point == POINTS {
            self.point = 0;
            self.set += 1;
            if self.set == PARAMETER_SETS {
                return false;
            }
            self.plant = fresh(self.entry);
            spread_parameters(self.plant.as_mut(), &mut self.draw, self.set);
        }
        self.point += 1;
        for attempt in 0..ATTEMPTS {
            // Far points first, nearer ones where the model refuses them.
            let shrink = 0.8f64.powi(attempt as i32);
            if set_point(self.plant.as_mut(), &mut self.draw, shrink) {
                return true;
            }
        }
        panic!(
            "{}: no admissible point in {ATTEMPTS} draws",
            self.entry.description.name
        )
    }

    /// The plant at the current point.
    pub fn plant(&mut self) -> &mut dyn Linearize {
        self.plant.as_mut()
    }

    /// The plant at the current point and the generator, to draw moves from it.
    pub fn plant_and_draw(&mut self) -> (&mut dyn Linearize, &mut Draw) {
        (self.plant.as_mut(), &mut self.draw)
    }
}

fn fresh(entry: &CatalogEntry) -> Box<dyn Linearize> {
    (entry.create)().unwrap_or_else(|e| panic!("{} cannot be created at its defaults: {e}", entry.description.name))
}

/// Moves the parameters for parameter set `set` (1, 2, ...): first each Integer and
/// Boolean to the `set`-th of its values in turn (they choose the model's structure,
/// a number of wheels, so every one is visited), then every Real, in a random order,
/// as far as the model admits it given the others (the first of
/// [`PARAMETER_SPREADS`] it accepts); a parameter the model admits at no new value
/// keeps its own.
fn spread_parameters(plant: &mut dyn Linearize, draw: &mut Draw, set: usize) {
    let d = plant.description();
    for (k, v) in d
        .parameters
        .iter()
        .enumerate()
        .filter(|(_, v)| v.ty != VariableType::Real)
    {
        let values = discrete_values(v);
        let kept = plant.parameters()[k];
        if !try_parameter(plant, k, values[set % values.len()]) {
            restore_parameter(plant, k, kept);
        }
    }
    let mut order: Vec<usize> = (0..d.parameters.len())
        .filter(|&k| d.parameters[k].ty == VariableType::Real)
        .collect();
    for i in (1..order.len()).rev() {
        order.swap(i, (draw.bits() % (i as u64 + 1)) as usize);
    }
    for k in order {
        let kept = plant.parameters()[k];
        let admitted = PARAMETER_SPREADS
            .iter()
            .any(|&spread| try_parameter(plant, k, draw.value(d.parameters, k, spread)));
        if !admitted {
            restore_parameter(plant, k, kept);
        }
    }
}

/// Sets parameter `k` to `value` if the model admits the whole set with it.
pub(crate) fn try_parameter(plant: &mut dyn Linearize, k: usize, value: f64) -> bool {
    let kept = plant.parameters()[k];
    if plant.set_parameter(k, value).is_ok() && plant.apply_parameters().is_ok() {
        return true;
    }
    restore_parameter(plant, k, kept);
    false
}

/// Puts parameter `k` back to a value the model admitted with the others.
pub(crate) fn restore_parameter(plant: &mut dyn Linearize, k: usize, value: f64) {
    plant.set_parameter(k, value).expect("a value it held");
    plant.apply_parameters().expect("the set it admitted");
}

/// Draws a time, a state and inputs (spread by `shrink` times the usual) and sets
/// them; true if the model can be evaluated there.
fn set_point(plant: &mut dyn Linearize, draw: &mut Draw, shrink: f64) -> bool {
    let d = plant.description();
    let e = d.default_experiment;
    let t = e.start_time + (e.stop_time - e.start_time) * draw.unit();
    let mut spread_value = |group: &[Variable], k: usize| {
        let spread = shrink * draw.spread();
        draw.value(group, k, spread)
    };
    let x: Vec<f64> = (0..d.states.len()).map(|k| spread_value(d.states, k)).collect();
    let u: Vec<f64> = (0..d.inputs.len()).map(|k| spread_value(d.inputs, k)).collect();
    plant.set_time(t).is_ok()
        && plant.set_state(&x).is_ok()
        && plant.set_inputs(&u).is_ok()
        && plant.check_state().is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_generator_is_fixed_and_values_stay_in_range() {
        let mut a = Draw::new(7);
        let mut b = Draw::new(7);
        let first: Vec<u64> = (0..4).map(|_| a.bits()).collect();
        assert_eq!(first, (0..4).map(|_| b.bits()).collect::<Vec<_>>());
        // splitmix64's published first output for seed 0.
        assert_eq!(Draw::new(0).bits(), 0xe220_a839_7b1d_cdaf);
        let n = [Variable::integer(3, "n").with_range(1.0, 4.0)];
        for _ in 0..100 {
            let x = a.value(&n, 0, 1.0);
            assert!((1.0..=4.0).contains(&x) && x.fract() == 0.0, "{x}");
        }
        let m = [Variable::real("kg", 2.0, "m").with_range(0.0, f64::INFINITY)];
        assert!((0..100).all(|_| a.value(&m, 0, 100.0) >= 0.0));
        // A zero start moves as far as its siblings of the same unit.
        let j = [
            Variable::real("kg.m2", 4000.0, "J_xx"),
            Variable::real("kg.m2", 0.0, "J_xy"),
        ];
        assert_eq!(scale(&j, 1), 4000.0);
    }
}
