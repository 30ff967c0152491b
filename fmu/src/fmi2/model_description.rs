//! modelDescription.xml of FMI 2.0, generated from the model's description, offering
//! Model Exchange and Co-Simulation from one set of variables.
//!
//! Variables come in value-reference order ([`crate::variables`]), so the XML index
//! (1-based) of value reference `vr` is `vr + 1`. Parameters are `fixed` with
//! `initial="exact"`; inputs are continuous with a start; states are outputs with
//! `initial="exact"`, so importers set initial conditions by the state's own name;
//! calculated outputs have no start; `der(x)` are calculated locals with
//! `derivative` naming their state. `<InitialUnknowns>` lists exactly what FMPy
//! derives: the calculated outputs and the derivatives. Every unknown declares its
//! `dependencies` ([`crate::dependencies`]): in `<Outputs>` and `<Derivatives>` the
//! inputs and states it reads (a state output reads none), in `<InitialUnknowns>`
//! the parameters too, as FMI 2.0.5 section 2.2.8 defines the knowns of each list
//! (the time is not declared, so the standard takes it as read).

use attitude::ModelDescription;
use attitude::model::VariableType;

use super::common::layout;
use crate::guid::guid;
use crate::variables::{Layout, Slot};
use crate::xml::{
    before_variables, causality, dependency_attributes, description, escape, generation_tool, number, range_attributes,
    start_value, unit_attribute,
};

/// The type element: `<Real unit start nominal derivative min max/>`, `<Integer start
/// min max/>` or `<Boolean start/>` (calculated outputs have no start).
fn type_element(l: &Layout, slot: Slot) -> String {
    let ty = l.ty(slot);
    let start = match l.variable(slot) {
        Some(v) if !matches!(slot, Slot::Output(_)) => format!(r#" start="{}""#, start_value(ty, v.start)),
        _ => String::new(),
    };
    match ty {
        VariableType::Real => {
            let nominal = match l.variable(slot) {
                Some(v) if v.nominal != 1.0 => format!(r#" nominal="{}""#, number(v.nominal)),
                _ => String::new(),
            };
            let derivative = match slot {
                Slot::Derivative(i) => format!(r#" derivative="{}""#, l.vr(Slot::State(i)) + 1),
                _ => String::new(),
            };
            format!(
                "<Real{}{start}{nominal}{derivative}{}/>",
                unit_attribute(l, slot),
                range_attributes(l, slot)
            )
        }
        VariableType::Integer => format!("<Integer{start}{}/>", range_attributes(l, slot)),
        VariableType::Boolean => format!("<Boolean{start}/>"),
    }
}

/// The knowns of `<Outputs>` and `<Derivatives>`: inputs and continuous states.
fn known_while_running(s: Slot) -> bool {
    matches!(s, Slot::Input(_) | Slot::State(_))
}

/// The knowns of `<InitialUnknowns>`: inputs and the variables with `initial="exact"`
/// (parameters and states).
fn known_initially(s: Slot) -> bool {
    matches!(s, Slot::Parameter(_) | Slot::Input(_) | Slot::State(_))
}

/// One `<ModelStructure>` list: an `<Unknown>` per slot `listed` keeps, in
/// value-reference order, each with its dependencies on the knowns `knowns` keeps.
fn unknowns(l: &Layout, tag: &str, listed: fn(Slot) -> bool, knowns: fn(Slot) -> bool) -> String {
    let mut x = String::new();
    for (vr, slot) in l.all().filter(|(_, s)| listed(*s)) {
        x += &format!(
            "      <Unknown index=\"{}\"{}/>\n",
            vr + 1,
            dependency_attributes(l, slot, knowns, 1)
        );
    }
    if x.is_empty() {
        return x;
    }
    format!("    <{tag}>\n{x}    </{tag}>\n")
}

/// The modelDescription.xml of one model.
pub fn model_description_xml(d: &'static ModelDescription) -> String {
    let l = layout(d);
    let name = escape(d.name);
    let capabilities = r#"canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true""#;
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x += &format!(
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{name}\" guid=\"{}\" description=\"{}\" generationTool=\"{}\" variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">\n",
        guid(d),
        escape(d.description),
        escape(&generation_tool()),
    );
    x += &format!("  <ModelExchange modelIdentifier=\"{name}\" {capabilities}/>\n");
    x += &format!(
        "  <CoSimulation modelIdentifier=\"{name}\" canHandleVariableCommunicationStepSize=\"true\" {capabilities}/>\n"
    );
    x += &before_variables(&l);
    for (vr, slot) in l.all() {
        x += &format!("    <!-- Index {} -->\n", vr + 1);
        x += &format!(
            "    <ScalarVariable name=\"{}\" valueReference=\"{vr}\" description=\"{}\" {}>\n",
            escape(&l.name(slot)),
            escape(&description(&l, slot)),
            causality(&l, slot)
        );
        x += &format!("      {}\n    </ScalarVariable>\n", type_element(&l, slot));
    }
    x += "  </ModelVariables>\n  <ModelStructure>\n";
    let outputs = |s| matches!(s, Slot::State(_) | Slot::Output(_));
    x += &unknowns(&l, "Outputs", outputs, known_while_running);
    x += &unknowns(
        &l,
        "Derivatives",
        |s| matches!(s, Slot::Derivative(_)),
        known_while_running,
    );
    let initial = |s| matches!(s, Slot::Output(_) | Slot::Derivative(_));
    x += &unknowns(&l, "InitialUnknowns", initial, known_initially);
    x += "  </ModelStructure>\n</fmiModelDescription>\n";
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use attitude::units::DIMENSIONLESS;

    fn parse_each(f: impl Fn(&Layout, &roxmltree::Document)) {
        for entry in crate::catalog::entries() {
            let xml = model_description_xml(entry.description);
            let doc = roxmltree::Document::parse(&xml)
                .unwrap_or_else(|e| panic!("{} XML is not well formed: {e}", entry.description.name));
            f(&layout(entry.description), &doc);
        }
    }

    fn elements<'a>(doc: &'a roxmltree::Document, tag: &str) -> Vec<roxmltree::Node<'a, 'a>> {
        doc.descendants().filter(|n| n.has_tag_name(tag)).collect()
    }

    #[test]
    fn root_attributes_and_both_interfaces() {
        parse_each(|l, doc| {
            let d = l.description;
            let root = doc.root_element();
            assert_eq!(root.attribute("fmiVersion"), Some("2.0"));
            assert_eq!(root.attribute("modelName"), Some(d.name));
            assert_eq!(root.attribute("guid"), Some(guid(d).as_str()));
            for tag in ["ModelExchange", "CoSimulation"] {
                let el = elements(doc, tag);
                assert_eq!(el.len(), 1, "{tag}");
                assert_eq!(el[0].attribute("modelIdentifier"), Some(d.name));
                for flag in [
                    "canNotUseMemoryManagementFunctions",
                    "canGetAndSetFMUstate",
                    "canSerializeFMUstate",
                    "providesDirectionalDerivative",
                ] {
                    assert_eq!(el[0].attribute(flag), Some("true"), "{tag} {flag}");
                }
            }
            let de = &elements(doc, "DefaultExperiment")[0];
            assert_eq!(
                de.attribute("stepSize").unwrap().parse::<f64>().unwrap(),
                d.default_experiment.step_size
            );
        });
    }

    #[test]
    fn variables_follow_the_layout_and_round_trip_starts() {
        parse_each(|l, doc| {
            let vars = elements(doc, "ScalarVariable");
            assert_eq!(vars.len(), l.count());
            for (node, (vr, slot)) in vars.iter().zip(l.all()) {
                assert_eq!(node.attribute("valueReference").unwrap().parse::<u32>().unwrap(), vr);
                assert_eq!(node.attribute("name"), Some(l.name(slot).as_str()));
                let real = node
                    .children()
                    .find(|n| n.has_tag_name(l.ty(slot).name()))
                    .expect("a type element");
                let start = real.attribute("start").map(|s| match s {
                    "true" => 1.0,
                    "false" => 0.0,
                    s => s.parse::<f64>().unwrap(),
                });
                match (slot, l.variable(slot)) {
                    (Slot::Output(_) | Slot::Derivative(_), _) => assert_eq!(start, None),
                    (_, Some(v)) => assert_eq!(start.map(f64::to_bits), Some(v.start.to_bits()), "{}", v.name),
                    _ => unreachable!(),
                }
                if let Slot::Derivative(i) = slot {
                    assert_eq!(
                        real.attribute("derivative").unwrap().parse::<u32>().unwrap(),
                        l.vr(Slot::State(i)) + 1
                    );
                }
            }
        });
    }

    #[test]
    fn every_unit_used_is_defined() {
        parse_each(|l, doc| {
            let defined: Vec<&str> = elements(doc, "Unit")
                .iter()
                .map(|u| u.attribute("name").unwrap())
                .collect();
            for real in elements(doc, "Real") {
                if let Some(u) = real.attribute("unit") {
                    assert!(defined.contains(&u), "{} uses undefined unit {u}", l.description.name);
                }
            }
            assert!(!defined.contains(&DIMENSIONLESS));
        });
    }

    #[test]
    fn model_structure_lists_outputs_derivatives_and_fmpys_initial_unknowns() {
        parse_each(|l, doc| {
            let d = l.description;
            let listed = |tag: &str| -> Vec<u32> {
                elements(doc, tag).first().map_or(vec![], |n| {
                    n.children()
                        .filter(|c| c.has_tag_name("Unknown"))
                        .map(|c| c.attribute("index").unwrap().parse().unwrap())
                        .collect()
                })
            };
            assert_eq!(listed("Outputs").len(), d.states.len() + d.outputs.len());
            assert_eq!(
                listed("Derivatives"),
                (0..d.states.len())
                    .map(|i| l.vr(Slot::Derivative(i)) + 1)
                    .collect::<Vec<_>>()
            );
            let mut expected: Vec<u32> = (0..d.outputs.len()).map(|i| l.vr(Slot::Output(i)) + 1).collect();
            expected.extend(listed("Derivatives"));
            assert_eq!(listed("InitialUnknowns"), expected);
        });
    }

    /// Each `<Unknown>`'s dependencies as (index, dependencies, kinds) of a list.
    fn declared<'a>(doc: &'a roxmltree::Document, tag: &str) -> Vec<(u32, Vec<u32>, Vec<&'a str>)> {
        let split = |a: Option<&'a str>| a.expect("declared").split_whitespace();
        elements(doc, tag).first().map_or(vec![], |n| {
            n.children()
                .filter(|c| c.has_tag_name("Unknown"))
                .map(|c| {
                    let index = c.attribute("index").unwrap().parse().unwrap();
                    let deps = split(c.attribute("dependencies")).map(|i| i.parse().unwrap()).collect();
                    (index, deps, split(c.attribute("dependenciesKind")).collect())
                })
                .collect()
        })
    }

    #[test]
    fn every_unknown_declares_what_it_reads_among_the_knowns_of_its_list() {
        parse_each(|l, doc| {
            let deps = crate::dependencies::of_model(l.description);
            let indices = |slot: Slot, keep: fn(Slot) -> bool| -> Vec<u32> {
                deps.of(slot)
                    .iter()
                    .filter(|s| keep(**s))
                    .map(|s| l.vr(*s) + 1)
                    .collect()
            };
            for (tag, knowns) in [
                ("Outputs", known_while_running as fn(Slot) -> bool),
                ("Derivatives", known_while_running),
                ("InitialUnknowns", known_initially),
            ] {
                for (index, listed, kinds) in declared(doc, tag) {
                    let slot = l.slot(index - 1).unwrap();
                    assert_eq!(
                        listed,
                        indices(slot, knowns),
                        "{} {tag} {}",
                        l.description.name,
                        l.name(slot)
                    );
                    assert!(kinds.len() == listed.len() && kinds.iter().all(|k| *k == "dependent"));
                    if let Slot::State(_) = slot {
                        assert!(listed.is_empty(), "a state output depends on nothing");
                    }
                }
            }
        });
    }
}
