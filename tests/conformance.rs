//! The conformance suite of the core: every promise of the engine, checked for every
//! model of the catalog. A model gets these checks by being in `CATALOG`; none of
//! them names a model. (The FMU and the plant server have their own suites over the
//! catalog in `fmu/tests` and `ipc/tests`.)

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::collections::HashSet;
use std::f64::consts::{PI, TAU};

use attitude::integrator::Method;
use attitude::model::{ModelDescription, VariableGroup, VariableType};
use attitude::models::{CATALOG, CatalogEntry};
use attitude::simulator::{Advance, Linearize, Plant, PlantError};
use attitude::units::{DIMENSIONLESS, base_unit};

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            COUNT.with(|n| n.set(n.get() + 1));
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Allocations made on this thread while `f` runs.
fn allocations_during(f: impl FnOnce()) -> u64 {
    COUNT.with(|n| n.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    COUNT.with(|n| n.get())
}

fn plant(e: &CatalogEntry) -> Box<dyn Linearize> {
    (e.create)().unwrap_or_else(|err| panic!("{} cannot be created at its defaults: {err}", e.description.name))
}

/// Inputs a little off their defaults, different for each `k`: enough to change the
/// derivative (and so the first-same-as-last stage) without upsetting any model.
fn nudged_inputs(d: &ModelDescription, k: usize) -> Vec<f64> {
    d.inputs
        .iter()
        .map(|v| match v.ty {
            VariableType::Real => v.start + 1e-6 * v.nominal * ((k % 7) as f64 - 3.0),
            _ => v.start,
        })
        .collect()
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// States and calculated outputs of a plant now.
fn all_outputs(p: &mut dyn Plant) -> Vec<f64> {
    let d = p.description();
    let mut y = vec![0.0; d.states.len() + d.outputs.len()];
    p.all_outputs(&mut y);
    y
}

#[test]
fn the_catalog_holds_models_with_unique_names() {
    assert!(!CATALOG.is_empty());
    let names: HashSet<_> = CATALOG.iter().map(|e| e.description.name).collect();
    assert_eq!(names.len(), CATALOG.len(), "two models share a name");
    for e in CATALOG {
        let name = e.description.name;
        assert!(
            name.chars().all(|c| c.is_ascii_alphanumeric()) && name.starts_with(|c: char| c.is_ascii_uppercase()),
            "{name} is not a C identifier in CamelCase"
        );
        assert!(attitude::models::find(name).is_some());
    }
}

#[test]
fn every_variable_is_declared_well() {
    for e in CATALOG {
        let d = e.description;
        assert!(
            !d.description.is_empty() && !d.documentation.trim().is_empty(),
            "{}: a description and a documentation text",
            d.name
        );
        let mut names = HashSet::new();
        for p in d.variables() {
            let v = p.variable;
            let at = format!("{}.{}", d.name, v.name);
            assert!(names.insert(v.name), "{at} is declared twice");
            assert!(
                !v.name.is_empty() && v.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'),
                "{at}: an ASCII identifier"
            );
            assert!(!v.description.is_empty(), "{at} has no description");
            assert!(
                v.unit == DIMENSIONLESS || base_unit(v.unit).is_some(),
                "{at} has the unknown unit {}",
                v.unit
            );
            assert!(v.nominal.is_finite() && v.nominal > 0.0, "{at}: nominal {}", v.nominal);
            assert!(v.min <= v.max, "{at}: empty range");
            if p.group != VariableGroup::Output {
                assert!(
                    v.check_value(v.start).is_ok(),
                    "{at}: the start value {} is not admissible",
                    v.start
                );
            }
            if p.group == VariableGroup::State {
                assert_eq!(v.ty, VariableType::Real, "{at}: states are Real");
            }
            if v.ty != VariableType::Real {
                assert_eq!(v.unit, DIMENSIONLESS, "{at}: an Integer or Boolean has no unit");
                assert!(!v.unwrapped_angle);
            }
            assert_eq!(d.locate(p.index).map(|q| q.variable.name), Some(v.name));
            assert_eq!(d.index_of(p.group, p.index_in_group), p.index);
        }
        let x = &d.default_experiment;
        assert!(
            x.start_time.is_finite() && x.stop_time > x.start_time && x.step_size > 0.0 && x.tolerance > 0.0,
            "{}",
            d.name
        );
    }
}

#[test]
fn the_default_experiment_runs_to_its_stop_time_with_no_settings() {
    for e in CATALOG {
        let mut p = plant(e);
        let x = p.description().default_experiment;
        assert_eq!(p.time(), x.start_time);
        let steps = ((x.stop_time - x.start_time) / x.step_size).round() as u64;
        for k in 1..=steps {
            let t = if k == steps {
                x.stop_time
            } else {
                x.start_time + k as f64 * x.step_size
            };
            p.advance_to(t)
                .unwrap_or_else(|err| panic!("{}: the default experiment failed: {err}", e.description.name));
        }
        assert_eq!(p.time(), x.stop_time);
        let y = all_outputs(p.as_mut());
        assert!(
            y.iter().all(|v| v.is_finite()),
            "{}: non-finite outputs {y:?}",
            e.description.name
        );
    }
}

#[test]
fn stepping_and_reading_outputs_allocate_nothing() {
    for e in CATALOG {
        for method in [Method::Dopri5 { rtol: 1e-10 }, Method::Rk4 { max_step: 1e-3 }] {
            let mut p = plant(e);
            let d = p.description();
            p.set_method(method).unwrap();
            let h = d.default_experiment.step_size;
            let inputs: Vec<Vec<f64>> = (0..7).map(|k| nudged_inputs(d, k)).collect();
            let mut y = all_outputs(p.as_mut());
            p.step(h).unwrap();
            let n = allocations_during(|| {
                for k in 0..200 {
                    p.set_inputs(&inputs[k % 7]).unwrap();
                    p.step(h).unwrap();
                    p.all_outputs(&mut y);
                }
            });
            assert_eq!(n, 0, "{} {method:?}: {n} allocations in 200 steps", d.name);
            let seeds = (vec![1.0; d.states.len()], vec![1.0; d.inputs.len()]);
            let (mut dx, mut dy) = (vec![0.0; d.states.len()], vec![0.0; d.outputs.len()]);
            let n = allocations_during(|| {
                p.derivatives(&mut dx).unwrap();
                p.directional_derivative(&seeds.0, &seeds.1, &mut dx, &mut dy).unwrap();
            });
            assert_eq!(n, 0, "{}: derivatives and directional derivatives allocate", d.name);
        }
    }
    // The counter works: a Vec allocates.
    assert_eq!(allocations_during(|| drop(std::hint::black_box(vec![1u8; 10]))), 1);
}

/// Points to linearise at: the default initial state, and the state part way into
/// the default experiment.
fn linearisation_points(e: &CatalogEntry) -> Vec<Box<dyn Linearize>> {
    let at_start = plant(e);
    let mut later = plant(e);
    let x = later.description().default_experiment;
    later.set_inputs(&nudged_inputs(later.description(), 1)).unwrap();
    later
        .advance_to(x.start_time + 0.37 * (x.stop_time - x.start_time))
        .unwrap();
    vec![at_start, later]
}

/// A central difference of `f` (writing a vector) in direction k of (x, u).
fn central_difference(
    p: &mut dyn Plant,
    x: &[f64],
    u: &[f64],
    k: usize,
    h: f64,
    wrap: &[bool],
) -> (Vec<f64>, Vec<f64>) {
    let d = p.description();
    let nx = x.len();
    let mut eval = |sign: f64| {
        let (mut xs, mut us) = (x.to_vec(), u.to_vec());
        if k < nx {
            xs[k] += sign * h
        } else {
            us[k - nx] += sign * h
        }
        p.set_state(&xs).unwrap();
        p.set_inputs(&us).unwrap();
        let mut dx = vec![0.0; nx];
        p.derivatives(&mut dx).unwrap();
        let mut y = vec![0.0; d.outputs.len()];
        p.outputs(&mut y);
        (dx, y)
    };
    let (fp, yp) = eval(1.0);
    let (fm, ym) = eval(-1.0);
    let df = fp.iter().zip(&fm).map(|(a, b)| (a - b) / (2.0 * h)).collect();
    let dy = yp
        .iter()
        .zip(&ym)
        .zip(wrap)
        .map(|((a, b), w)| {
            let diff = a - b;
            // An angle wrapped to (-pi, pi] may jump by 2 pi between the two sides.
            let diff = if *w {
                diff - TAU * ((diff + PI) / TAU).floor()
            } else {
                diff
            };
            diff / (2.0 * h)
        })
        .collect();
    p.set_state(x).unwrap();
    p.set_inputs(u).unwrap();
    (df, dy)
}

/// |exact - fd| small against the entry, its row and the rounding of the difference.
fn close(exact: f64, fd: f64, row_scale: f64, value_scale: f64, h: f64) -> bool {
    let rounding = 1e-14 * value_scale / h;
    (exact - fd).abs() <= 1e-6 * exact.abs() + 1e-6 * row_scale + rounding + 1e-12
}

#[test]
fn dual_number_jacobians_equal_central_differences() {
    for e in CATALOG {
        for mut p in linearisation_points(e) {
            let d = p.description();
            let (x, u) = (p.state().to_vec(), p.inputs().to_vec());
            let lin = p.linearize().unwrap();
            let mut f0 = vec![0.0; x.len()];
            p.derivatives(&mut f0).unwrap();
            let mut y0 = vec![0.0; d.outputs.len()];
            p.outputs(&mut y0);
            // Angles, and outputs that read as angles, may wrap: compare them modulo 2 pi.
            let wrap: Vec<bool> = d.outputs.iter().map(|v| v.unit == "rad").collect();
            let real_inputs: Vec<bool> = d.inputs.iter().map(|v| v.ty == VariableType::Real).collect();
            for k in 0..x.len() + u.len() {
                if k >= x.len() && !real_inputs[k - x.len()] {
                    continue;
                }
                let (value, nominal) = if k < x.len() {
                    (x[k], d.states[k].nominal)
                } else {
                    (u[k - x.len()], d.inputs[k - x.len()].nominal)
                };
                let h = 1e-6 * value.abs().max(nominal);
                let (df, dy) = central_difference(p.as_mut(), &x, &u, k, h, &wrap);
                for i in 0..x.len() {
                    let exact = if k < x.len() {
                        lin.a[(i, k)]
                    } else {
                        lin.b[(i, k - x.len())]
                    };
                    let row = lin.a.row(i).amax().max(lin.b.row(i).amax());
                    assert!(
                        close(exact, df[i], row, f0[i].abs() + 1.0, h),
                        "{} at t = {}: d(d{}/dt)/d{} is {exact:e} by dual numbers, {:e} by central differences",
                        d.name,
                        p.time(),
                        d.states[i].name,
                        if k < x.len() {
                            d.states[k].name
                        } else {
                            d.inputs[k - x.len()].name
                        },
                        df[i]
                    );
                }
                for i in 0..d.outputs.len() {
                    if d.outputs[i].ty != VariableType::Real {
                        continue;
                    }
                    let exact = if k < x.len() {
                        lin.c[(i, k)]
                    } else {
                        lin.d[(i, k - x.len())]
                    };
                    let row = lin.c.row(i).amax().max(lin.d.row(i).amax());
                    assert!(
                        close(exact, dy[i], row, y0[i].abs() + 1.0, h),
                        "{} at t = {}: d{}/d{} is {exact:e} by dual numbers, {:e} by central differences",
                        d.name,
                        p.time(),
                        d.outputs[i].name,
                        if k < x.len() {
                            d.states[k].name
                        } else {
                            d.inputs[k - x.len()].name
                        },
                        dy[i]
                    );
                }
            }
        }
    }
}

#[test]
fn a_directional_derivative_is_the_jacobian_times_the_seed() {
    for e in CATALOG {
        for mut p in linearisation_points(e) {
            let d = p.description();
            let lin = p.linearize().unwrap();
            let sx: Vec<f64> = (0..d.states.len()).map(|i| (i as f64 * 0.7).sin()).collect();
            let su: Vec<f64> = (0..d.inputs.len()).map(|i| (i as f64 * 1.3).cos()).collect();
            let (mut ddx, mut dy) = (vec![0.0; d.states.len()], vec![0.0; d.outputs.len()]);
            p.directional_derivative(&sx, &su, &mut ddx, &mut dy).unwrap();
            let sxv = nalgebra::DVector::from_vec(sx);
            let suv = nalgebra::DVector::from_vec(su);
            let expect_dx = &lin.a * &sxv + &lin.b * &suv;
            let expect_dy = &lin.c * &sxv + &lin.d * &suv;
            for (got, want) in ddx.iter().zip(expect_dx.iter()).chain(dy.iter().zip(expect_dy.iter())) {
                assert!(
                    (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                    "{}: {got} vs {want}",
                    d.name
                );
            }
        }
    }
}

#[test]
fn a_snapshot_continues_bit_for_bit_in_a_new_plant() {
    for e in CATALOG {
        let mut a = plant(e);
        let d = a.description();
        let h = d.default_experiment.step_size;
        for k in 0..37 {
            a.set_inputs(&nudged_inputs(d, k)).unwrap();
            a.step(h).unwrap();
            all_outputs(a.as_mut());
        }
        let snap = a.snapshot();
        let mut b = plant(e);
        b.restore(&snap).unwrap();
        for k in 37..137 {
            for p in [&mut a, &mut b] {
                p.set_inputs(&nudged_inputs(d, k)).unwrap();
                p.step(h).unwrap();
            }
            assert_eq!(
                bits(&all_outputs(a.as_mut())),
                bits(&all_outputs(b.as_mut())),
                "{} after step {k}",
                d.name
            );
        }
        // A snapshot of another model is refused and changes nothing.
        for other in CATALOG.iter().filter(|o| o.description.name != d.name) {
            let mut c = plant(other);
            let before = c.snapshot();
            assert!(c.restore(&snap).is_err());
            assert_eq!(c.snapshot(), before);
        }
    }
}

/// Advances `p` to `t_end` in slices of `budget` internal steps; checks that the plant
/// shows the point it started from while paused; returns the number of slices.
fn advance_in_slices(p: &mut dyn Plant, t_end: f64, budget: u64) -> usize {
    let (time, state) = (p.time(), bits(p.state()));
    for slice in 1.. {
        match p.advance_within(t_end, budget).unwrap() {
            Advance::Reached => return slice,
            Advance::Paused { internal_steps, .. } => {
                assert_eq!(
                    (p.time(), bits(p.state())),
                    (time, state.clone()),
                    "a paused plant moved"
                );
                assert!(
                    internal_steps >= budget * slice as u64,
                    "a slice took fewer steps than its budget"
                );
            }
        }
    }
    unreachable!()
}

#[test]
fn an_advance_in_slices_ends_bit_for_bit_where_one_advance_ends() {
    for e in CATALOG {
        for budget in [1, 2, 3, 17] {
            let mut whole = plant(e);
            let mut sliced = plant(e);
            let d = whole.description();
            let h = d.default_experiment.step_size;
            let mut slices = 0;
            for k in 0..24 {
                let u = nudged_inputs(d, k);
                // Every fourth step is long, so that it takes many slices.
                let t_end = whole.time() + if k % 4 == 3 { 10.0 * h } else { h };
                whole.set_inputs(&u).unwrap();
                whole.advance_to(t_end).unwrap();
                sliced.set_inputs(&u).unwrap();
                slices += advance_in_slices(sliced.as_mut(), t_end, budget);
                assert_eq!(
                    bits(&all_outputs(sliced.as_mut())),
                    bits(&all_outputs(whole.as_mut())),
                    "{} with a budget of {budget}, step {k}",
                    d.name
                );
                let (a, b) = (whole.stats(), sliced.stats());
                assert_eq!((a.accepted, a.rejected), (b.accepted, b.rejected), "{}", d.name);
            }
            assert_eq!(sliced.snapshot(), whole.snapshot(), "{}", d.name);
            if !d.states.is_empty() && budget == 1 {
                assert!(slices > 24, "{}: no advance was ever paused", d.name);
            }
        }
    }
}

#[test]
fn a_paused_advance_dropped_leaves_the_plant_as_it_was() {
    for e in CATALOG {
        let mut p = plant(e);
        let mut never_paused = plant(e);
        let d = p.description();
        if d.states.is_empty() {
            continue;
        }
        let h = d.default_experiment.step_size;
        for q in [&mut p, &mut never_paused] {
            q.step(h).unwrap();
            all_outputs(q.as_mut());
        }
        let before = p.snapshot();
        let t_end = p.time() + 10.0 * h;
        assert!(matches!(p.advance_within(t_end, 1).unwrap(), Advance::Paused { .. }));
        assert_eq!(p.snapshot(), before, "{}: a paused plant's snapshot moved", d.name);
        // Dropped by hand, and by an input that changes: each as if never begun.
        p.cancel_advance();
        assert_eq!(p.snapshot(), before, "{}", d.name);
        assert!(matches!(p.advance_within(t_end, 1).unwrap(), Advance::Paused { .. }));
        let u = nudged_inputs(d, 5);
        p.set_inputs(&u).unwrap();
        never_paused.set_inputs(&u).unwrap();
        for q in [&mut p, &mut never_paused] {
            q.advance_to(t_end).unwrap();
        }
        assert_eq!(
            bits(&all_outputs(p.as_mut())),
            bits(&all_outputs(never_paused.as_mut())),
            "{}",
            d.name
        );
        // A slice allocates nothing.
        let t_end = p.time() + 10.0 * h;
        let allocations = allocations_during(
            || {
                while let Advance::Paused { .. } = p.advance_within(t_end, 3).unwrap() {}
            },
        );
        assert_eq!(allocations, 0, "{}: an advance in slices allocated", d.name);
    }
}

#[test]
fn an_advance_in_slices_fails_where_one_advance_fails_and_changes_nothing() {
    for e in CATALOG {
        let mut p = plant(e);
        let d = p.description();
        if d.states.is_empty() {
            continue;
        }
        // More fixed steps than one advance may take.
        p.set_method(Method::Rk4 { max_step: 1e-9 }).unwrap();
        let before = p.snapshot();
        let whole = p.advance_to(p.time() + 10.0).unwrap_err();
        let sliced = p.advance_within(p.time() + 10.0, 5).unwrap_err();
        assert_eq!(whole, sliced, "{}", d.name);
        assert_eq!(p.snapshot(), before, "{}", d.name);
        // A step backwards, refused alike.
        assert_eq!(
            p.advance_to(p.time() - 1.0).unwrap_err(),
            p.advance_within(p.time() - 1.0, 5).unwrap_err()
        );
    }
}

#[test]
fn runs_are_deterministic() {
    for e in CATALOG {
        let run = || {
            let mut p = plant(e);
            let h = p.description().default_experiment.step_size;
            let mut out = Vec::new();
            for k in 0..100 {
                p.set_inputs(&nudged_inputs(p.description(), k)).unwrap();
                p.step(h).unwrap();
                out.extend(bits(&all_outputs(p.as_mut())));
            }
            out
        };
        assert_eq!(run(), run(), "{}", e.description.name);
    }
}

#[test]
fn refused_values_leave_the_plant_unchanged() {
    for e in CATALOG {
        let mut p = plant(e);
        let d = p.description();
        p.step(d.default_experiment.step_size).unwrap();
        let before = p.snapshot();
        let refused = |p: &mut Box<dyn Linearize>, what: &str, r: Result<(), PlantError>| {
            let err = r.err().unwrap_or_else(|| panic!("{}: {what} was accepted", d.name));
            let sentence = err.to_string();
            assert!(
                !sentence.is_empty() && sentence.len() < 200,
                "{}: {what}: {sentence}",
                d.name
            );
            assert_eq!(p.snapshot(), before, "{}: {what} changed the plant", d.name);
        };
        for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let r = p.step(h);
            refused(&mut p, "a step that is not forward", r);
        }
        if !d.inputs.is_empty() {
            let mut u = p.inputs().to_vec();
            u[0] = f64::NAN;
            let r = p.set_inputs(&u);
            refused(&mut p, "a NaN input", r);
        }
        let r = p.set_inputs(&vec![0.0; d.inputs.len() + 1]);
        refused(&mut p, "too many inputs", r);
        let r = p.set_state(&vec![f64::INFINITY; d.states.len()]);
        refused(&mut p, "an infinite state", r);
        for (i, v) in d.parameters.iter().enumerate() {
            let bad = match v.ty {
                VariableType::Real if v.max.is_finite() => v.max + 1.0 + v.max.abs(),
                VariableType::Real if v.min.is_finite() => v.min - 1.0 - v.min.abs(),
                VariableType::Real => f64::NAN,
                VariableType::Integer => v.start + 0.5,
                VariableType::Boolean => 2.0,
            };
            let r = p.set_parameter(i, bad);
            refused(&mut p, &format!("{} = {bad}", v.name), r);
        }
        let r = p.set_by_name("no_such_variable", 1.0);
        refused(&mut p, "an unknown name", r);
        if let Some(y) = d.outputs.first() {
            let r = p.set_by_name(y.name, 1.0);
            refused(&mut p, "setting an output", r);
        }
    }
}

#[test]
fn every_builtin_scenario_loads_and_starts() {
    for (name, _) in attitude::scenario::BUILTIN {
        let mut s = attitude::scenario::Scenario::load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!s.title.is_empty(), "{name} has no title");
        assert!(!s.plot.is_empty(), "{name} draws nothing");
        let stop = s.stop_time.min(10.0 * s.output_interval);
        s.set_stop_time(stop).unwrap();
        let t = attitude::scenario::run(&s).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            t.rows.iter().flatten().all(|v| v.is_finite()),
            "{name}: non-finite values"
        );
    }
    // Every model is used by at least one scenario.
    for e in CATALOG {
        let used = attitude::scenario::BUILTIN
            .iter()
            .any(|(n, _)| attitude::scenario::Scenario::load(n).unwrap().model.description.name == e.description.name);
        assert!(used, "{} has no built-in scenario", e.description.name);
    }
}
