//! The dependencies every model description declares, against the models
//! themselves, for every model and controller in both standards:
//!
//! - the exact Jacobian at fresh random admissible points (other seeds than the
//!   declarations were derived with) has no entry clearly above rounding that the
//!   FMI 2.0 or FMI 3.0 `<ModelStructure>` does not declare;
//! - deriving them again from other seeds finds exactly what is declared, no more
//!   (nothing the declarations lack) and no less (nothing declared that other points
//!   do not show again);
//! - no closed loop a controller is designed for (the SSP packages `attitude fmu
//!   --system` writes) has an algebraic loop through the declared feed-through: a
//!   plant's outputs the controller reads are its states, which depend on nothing.

use std::collections::{BTreeSet, HashMap};

use attitude::Linearize;
use attitude::models::CatalogEntry;
use attitude_fmu::dependencies::{self, JacobianRow, Points};
use attitude_fmu::variables::{Layout, Slot};

/// Seeds other than the declarations'.
const SEEDS: [u64; 3] = [1, 2, 3];
/// A Jacobian term (entry times its known's scale) above this fraction of its row's
/// largest is a dependency beyond doubt; the derivation's own threshold is lower.
const CLEARLY: f64 = 1e-9;

/// What the XML of one standard declares: unknown -> the knowns it reads.
type Declared = HashMap<(String, &'static str), BTreeSet<String>>;

/// The `<ModelStructure>` lists of a model description, by unknown name and list.
fn declared(xml: &str, l: &Layout, standard: u32) -> Declared {
    let doc = roxmltree::Document::parse(xml).unwrap();
    let mut found = Declared::new();
    for n in doc.descendants().filter(|n| n.attribute("dependencies").is_some()) {
        let (reference, list) = if standard == 2 {
            let index: u32 = n.attribute("index").unwrap().parse().unwrap();
            (index - 1, n.parent().unwrap().tag_name().name())
        } else {
            (
                n.attribute("valueReference").unwrap().parse().unwrap(),
                n.tag_name().name(),
            )
        };
        let list: &'static str = match list {
            "Outputs" | "Output" => "outputs",
            "Derivatives" | "ContinuousStateDerivative" => "derivatives",
            _ => "initial",
        };
        let knowns = n.attribute("dependencies").unwrap().split_whitespace().map(|r| {
            let r: u32 = r.parse().unwrap();
            l.name(l.slot(if standard == 2 { r - 1 } else { r }).unwrap())
        });
        let unknown = l.name(l.slot(reference).unwrap());
        found.insert((unknown, list), knowns.collect());
    }
    found
}

/// Both standards' declarations of `e`, with the layouts they use.
fn declarations(e: &CatalogEntry) -> [(u32, Layout, Declared); 2] {
    let d = e.description;
    let (l2, l3) = (
        attitude_fmu::fmi2::common::layout(d),
        attitude_fmu::fmi3::common::layout(d),
    );
    let x2 = attitude_fmu::fmi2::model_description::model_description_xml(d);
    let x3 = attitude_fmu::fmi3::model_description::model_description_xml(d);
    [(2, l2, declared(&x2, &l2, 2)), (3, l3, declared(&x3, &l3, 3))]
}

/// The list an unknown's dependencies on states and inputs appear in, in each standard.
fn running_list(unknown: Slot) -> &'static str {
    match unknown {
        Slot::Derivative(_) => "derivatives",
        _ => "outputs",
    }
}

/// The Jacobian terms clearly above rounding at the plant's point: (unknown, known).
fn clear_entries(plant: &mut dyn Linearize) -> Vec<(Slot, Slot)> {
    let rows = dependencies::jacobian_rows(plant).unwrap_or_default();
    let clear = |row: &JacobianRow| {
        let terms = row
            .terms
            .iter()
            .filter(|(_, t)| t.is_finite() && *t > CLEARLY * row.largest);
        terms.map(|(known, _)| (row.unknown, *known)).collect::<Vec<_>>()
    };
    rows.iter().flat_map(clear).collect()
}

#[test]
fn the_jacobian_at_fresh_points_has_no_entry_the_descriptions_do_not_declare() {
    let mut checked = 0;
    for e in attitude_fmu::catalog::entries() {
        let standards = declarations(e);
        for seed in SEEDS {
            let mut points = Points::new(e, seed);
            while points.advance() {
                for (unknown, known) in clear_entries(points.plant()) {
                    for (standard, l, declared) in &standards {
                        let key = (l.name(unknown), running_list(unknown));
                        let listed = &declared[&key];
                        assert!(
                            listed.contains(&l.name(known)),
                            "{} FMI {standard}: d {} / d {} is not zero at a point of seed {seed} but {:?} does not list {}",
                            e.description.name,
                            key.0,
                            l.name(known),
                            key,
                            l.name(known)
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    println!("{checked} nonzero Jacobian entries checked against the declarations");
}

#[test]
fn other_seeds_derive_exactly_what_is_declared() {
    for e in attitude_fmu::catalog::entries() {
        let d = e.description;
        let l = attitude_fmu::fmi3::common::layout(d);
        let declared = dependencies::of_model(d);
        let derived: Vec<_> = SEEDS.iter().map(|seed| dependencies::derive(e, *seed)).collect();
        let names = |list: &[Slot]| list.iter().map(|s| l.name(*s)).collect::<BTreeSet<_>>();
        let unknowns = (0..d.states.len())
            .map(Slot::Derivative)
            .chain((0..d.outputs.len()).map(Slot::Output));
        for unknown in unknowns {
            let union: BTreeSet<String> = derived.iter().flat_map(|deps| names(deps.of(unknown))).collect();
            assert_eq!(
                names(declared.of(unknown)),
                union,
                "{} {}: declared (left) and derived from seeds {SEEDS:?} (right) differ",
                d.name,
                l.name(unknown)
            );
        }
    }
}

/// The FMI 2.0 feed-through of a model: output name -> the input names it reads.
fn feed_through(e: &CatalogEntry) -> HashMap<String, BTreeSet<String>> {
    let [(_, _, declared), _] = declarations(e);
    let inputs: BTreeSet<String> = e.description.inputs.iter().map(|v| v.name.to_string()).collect();
    declared
        .into_iter()
        .filter(|((_, list), _)| *list == "outputs")
        .map(|((output, _), knowns)| (output, knowns.intersection(&inputs).cloned().collect()))
        .collect()
}

#[test]
fn no_closed_loop_has_an_algebraic_loop_through_the_declared_feed_through() {
    let mut loops = 0;
    for (controller_name, plants) in attitude::controllers::DESIGNED_FOR {
        let controller = attitude::controllers::find(controller_name).unwrap();
        for plant_name in *plants {
            let plant = attitude::models::find(plant_name).unwrap();
            let (p, c) = (feed_through(&plant), feed_through(&controller));
            // Connections by name, as the SSP packages make them: the controller reads
            // plant outputs, the plant reads controller outputs.
            for (signal, plant_inputs) in &p {
                let read = controller.description.inputs.iter().any(|v| v.name == signal);
                if !read {
                    continue;
                }
                assert!(
                    plant_inputs.is_empty(),
                    "{plant_name}'s {signal}, read by {controller_name}, depends on the inputs {plant_inputs:?}"
                );
                // Every cycle passes through the plant from an input to such an output,
                // so none is algebraic; the controller does feed its reading through.
                assert!(
                    c.values().any(|ins| ins.contains(signal)),
                    "{controller_name} reads {signal} but no output of it depends on it"
                );
            }
            loops += 1;
        }
    }
    assert!(loops >= 3, "the catalog closes at least three loops");
    // A controller's torques follow its measurements at once: direct feed-through.
    for e in attitude::controllers::CATALOG {
        for (output, inputs) in feed_through(e) {
            assert!(
                !inputs.is_empty(),
                "{}: {output} depends on no input",
                e.description.name
            );
        }
    }
}
