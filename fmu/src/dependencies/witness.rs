//! What one admissible point shows of a model's dependencies: the exact Jacobian's
//! entries above rounding, and the change each known makes when it moves alone.

use attitude::{Linearize, ModelDescription};

use super::Dependencies;
use super::points::{Draw, PARAMETER_SPREADS, restore_parameter, try_parameter};
use crate::variables::Slot;

/// A relative change (of a value, or of a Jacobian term against its row) this small
/// is rounding, not a dependency.
const ROUNDING: f64 = 1e-12;
/// Moves of each parameter at each point.
const PARAMETER_MOVES: usize = 3;

/// The derivatives and outputs at the plant's point, to compare a moved known
/// against; the derivatives are NaN, and not compared, where the model cannot give
/// them.
struct Values {
    derivatives: Vec<f64>,
    derivatives_given: bool,
    outputs: Vec<f64>,
}

impl Values {
    fn at(plant: &mut dyn Linearize, d: &ModelDescription) -> Values {
        let mut derivatives = vec![0.0; d.states.len()];
        let derivatives_given = plant.derivatives(&mut derivatives).is_ok();
        if !derivatives_given {
            derivatives.fill(f64::NAN);
        }
        let mut outputs = vec![0.0; d.outputs.len()];
        plant.peek_outputs(&mut outputs);
        Values {
            derivatives,
            derivatives_given,
            outputs,
        }
    }

    /// Each value, derivatives then outputs.
    fn all(&self) -> impl Iterator<Item = f64> + '_ {
        self.derivatives.iter().chain(&self.outputs).copied()
    }
}

/// One row of the exact Jacobian at a plant's point: a state derivative or a
/// calculated output, and the term of each state and input (an entry of A, B or C, D
/// times the known's scale, the larger of its value and its nominal: what a move of
/// the known's size changes the unknown by, so terms of different units compare).
#[derive(Debug, Clone)]
pub struct JacobianRow {
    /// The derivative or output.
    pub unknown: Slot,
    /// Each state, then each input, with its term (not finite where the unknown has
    /// no derivative there).
    pub terms: Vec<(Slot, f64)>,
    /// The largest finite term.
    pub largest: f64,
}

/// The rows of the exact Jacobian at the plant's point, derivatives then outputs;
/// None where the model gives no Jacobian there.
pub fn jacobian_rows(plant: &mut dyn Linearize) -> Option<Vec<JacobianRow>> {
    let lin = plant.linearize().ok()?;
    let d = plant.description();
    let (x, u) = (plant.state(), plant.inputs());
    let scales: Vec<f64> = (d.states.iter().zip(x))
        .chain(d.inputs.iter().zip(u))
        .map(|(v, value)| value.abs().max(v.nominal))
        .collect();
    let nx = d.states.len();
    let rows = (0..nx).map(|i| (Slot::Derivative(i), lin.a.row(i), lin.b.row(i)));
    let rows = rows.chain((0..d.outputs.len()).map(|i| (Slot::Output(i), lin.c.row(i), lin.d.row(i))));
    let rows = rows.map(|(unknown, of_states, of_inputs)| {
        let entries = of_states.iter().chain(of_inputs.iter());
        JacobianRow::new(unknown, entries.copied(), &scales, nx)
    });
    Some(rows.collect())
}

impl JacobianRow {
    /// The row of `unknown` from its entries (each state's, then each input's) and
    /// the knowns' scales; `nx` states come first.
    fn new(unknown: Slot, entries: impl Iterator<Item = f64>, scales: &[f64], nx: usize) -> Self {
        let known = |j: usize| if j < nx { Slot::State(j) } else { Slot::Input(j - nx) };
        let terms: Vec<(Slot, f64)> = entries
            .zip(scales)
            .enumerate()
            .map(|(j, (e, s))| (known(j), (e * s).abs()))
            .collect();
        let finite = terms.iter().map(|(_, t)| *t).filter(|t| t.is_finite());
        let largest = finite.fold(0.0, f64::max);
        JacobianRow {
            unknown,
            terms,
            largest,
        }
    }
}

/// `a` and `b`, two values of an unknown made of terms of about `size`, differ by
/// more than the rounding of a computation that does not read the known that moved
/// (which can still change the last bits, as (J + j) - j does).
fn changed(a: f64, b: f64, size: f64) -> bool {
    if a.is_nan() || b.is_nan() {
        return a.is_nan() != b.is_nan();
    }
    (a - b).abs() > ROUNDING * a.abs().max(b.abs()).max(size)
}

/// For each derivative, then each output, the index of its unit among the units they
/// use: a value is compared with those of its unit, the quantities it may be computed
/// from and cancel against.
fn unit_groups(d: &ModelDescription) -> Vec<usize> {
    let derivatives = d.states.iter().map(|v| crate::variables::derivative_unit(v.unit));
    let units: Vec<String> = derivatives
        .chain(d.outputs.iter().map(|v| v.unit.to_string()))
        .collect();
    units
        .iter()
        .map(|u| units.iter().position(|w| w == u).expect("itself"))
        .collect()
}

/// What one admissible point shows of a model's dependencies.
pub(super) struct Witness<'a> {
    plant: &'a mut dyn Linearize,
    d: &'static ModelDescription,
    base: Values,
    /// Per derivative, then per output: the size of what it is made of here, its
    /// largest Jacobian term (an entry times its known's scale). A change below
    /// [`ROUNDING`] of it, of the value or of the values of its unit is the rounding
    /// of terms that cancel.
    sizes: Vec<f64>,
    /// [`unit_groups`].
    groups: Vec<usize>,
}

impl<'a> Witness<'a> {
    pub(super) fn new(plant: &'a mut dyn Linearize, d: &'static ModelDescription) -> Self {
        let base = Values::at(plant, d);
        let sizes = vec![0.0; d.states.len() + d.outputs.len()];
        Witness {
            plant,
            d,
            base,
            sizes,
            groups: unit_groups(d),
        }
    }

    /// The largest magnitude of the values of each value's unit, at the base point
    /// and at `moved`.
    fn unit_sizes(&self, moved: &Values) -> Vec<f64> {
        let mut largest = vec![0.0f64; self.groups.len()];
        for values in [self.base.all(), moved.all()] {
            for (v, g) in values.zip(&self.groups).filter(|(v, _)| v.is_finite()) {
                largest[*g] = largest[*g].max(v.abs());
            }
        }
        self.groups.iter().map(|g| largest[*g]).collect()
    }

    /// Records the point's Jacobian and the change each known makes alone.
    pub(super) fn record(mut self, draw: &mut Draw, found: &mut Dependencies) {
        self.jacobian(found);
        self.move_states(draw, found);
        self.move_inputs(draw, found);
        self.move_time(draw, found);
        self.move_parameters(draw, found);
    }

    /// Entries of the exact Jacobian above rounding ([`jacobian_rows`]): a term against
    /// the largest of its row, so a sum that cancels to 1e-20 of its terms (a
    /// rotation's skew part, say) is not a dependency.
    fn jacobian(&mut self, found: &mut Dependencies) {
        let Some(rows) = jacobian_rows(self.plant) else { return };
        for (k, row) in rows.iter().enumerate() {
            self.sizes[k] = row.largest;
            for (known, term) in &row.terms {
                if term.is_finite() && *term > ROUNDING * row.largest {
                    found.mark(row.unknown, *known);
                }
            }
        }
    }

    /// Marks `known` for every value at the plant's point that differs from the
    /// base point's by more than rounding.
    fn mark_changes(&mut self, known: Slot, found: &mut Dependencies) {
        let moved = Values::at(self.plant, self.d);
        let unit_sizes = self.unit_sizes(&moved);
        let size = |k: usize| self.sizes[k].max(unit_sizes[k]);
        let nx = self.d.states.len();
        if moved.derivatives_given && self.base.derivatives_given {
            for (i, (a, b)) in moved.derivatives.iter().zip(&self.base.derivatives).enumerate() {
                if changed(*a, *b, size(i)) {
                    found.mark(Slot::Derivative(i), known);
                }
            }
        }
        for (i, (a, b)) in moved.outputs.iter().zip(&self.base.outputs).enumerate() {
            if changed(*a, *b, size(nx + i)) {
                found.mark(Slot::Output(i), known);
            }
        }
    }

    fn move_states(&mut self, draw: &mut Draw, found: &mut Dependencies) {
        let x = self.plant.state().to_vec();
        for j in 0..x.len() {
            let mut moved = x.clone();
            let spread = draw.spread();
            moved[j] = draw.value(self.d.states, j, spread);
            if self.plant.set_state(&moved).is_ok() && self.plant.check_state().is_ok() {
                self.mark_changes(Slot::State(j), found);
            }
        }
        self.plant.set_state(&x).expect("the point's own state");
    }

    fn move_inputs(&mut self, draw: &mut Draw, found: &mut Dependencies) {
        for j in 0..self.d.inputs.len() {
            let kept = self.plant.inputs()[j];
            let spread = draw.spread();
            if self.plant.set_input(j, draw.value(self.d.inputs, j, spread)).is_ok() {
                self.mark_changes(Slot::Input(j), found);
            }
            self.plant.set_input(j, kept).expect("the point's own input");
        }
    }

    fn move_time(&mut self, draw: &mut Draw, found: &mut Dependencies) {
        let (kept, e) = (self.plant.time(), self.d.default_experiment);
        let t = e.start_time + (e.stop_time - e.start_time) * draw.unit();
        self.plant.set_time(t).expect("a finite time");
        self.mark_changes(Slot::Time, found);
        self.plant.set_time(kept).expect("the point's own time");
    }

    /// Each parameter moved [`PARAMETER_MOVES`] times (a limit matters only where the
    /// state lies between its old and its new value, so one move can miss it).
    fn move_parameters(&mut self, draw: &mut Draw, found: &mut Dependencies) {
        for k in 0..self.d.parameters.len() {
            let kept = self.plant.parameters()[k];
            for _ in 0..PARAMETER_MOVES {
                let moved = PARAMETER_SPREADS
                    .iter()
                    .any(|&spread| try_parameter(self.plant, k, draw.value(self.d.parameters, k, spread)));
                if moved && self.plant.check_state().is_ok() {
                    self.mark_changes(Slot::Parameter(k), found);
                }
                restore_parameter(self.plant, k, kept);
            }
        }
    }
}
