//! modelDescription.xml of FMI 3.0, generated from the model's description, offering
//! Model Exchange and Co-Simulation from one set of typed variables.
//!
//! The variables and their value references are those of FMI 2.0 ([`crate::variables`]),
//! declared as `<Float64>`, plus the one independent variable `time`. The model
//! structure lists every output, every state derivative and the initial unknowns
//! (calculated outputs and derivatives), by value reference, each with the
//! `dependencies` it reads ([`crate::dependencies`]) among the knowns FMI 3.0.2
//! section 2.4.8 names for every list: inputs, states, parameters and `time` (a
//! state output reads none).

use attitude::ModelDescription;
use attitude::model::VariableType;

use super::common::layout;
use super::shell::fmi3_type;
use crate::guid::guid;
use crate::variables::{Layout, Slot};
use crate::xml::{
    before_variables, causality, dependency_attributes, description, escape, generation_tool, number, range_attributes,
    start_value, unit_attribute,
};

/// The knowns of every `<ModelStructure>` list of FMI 3.0: inputs, states,
/// parameters and the independent variable.
pub fn is_known(s: Slot) -> bool {
    matches!(s, Slot::Parameter(_) | Slot::Input(_) | Slot::State(_) | Slot::Time)
}

fn variable(l: &Layout, vr: u32, slot: Slot) -> String {
    let ty = l.ty(slot);
    let mut extra = String::new();
    if let Some(v) = l.variable(slot) {
        if !matches!(slot, Slot::Output(_)) {
            extra += &format!(r#" start="{}""#, start_value(ty, v.start));
        }
        if ty == VariableType::Real && v.nominal != 1.0 {
            extra += &format!(r#" nominal="{}""#, number(v.nominal));
        }
    }
    if let Slot::Derivative(i) = slot {
        extra += &format!(r#" derivative="{}""#, l.vr(Slot::State(i)));
    }
    let (unit, range) = match ty {
        VariableType::Real => (unit_attribute(l, slot), range_attributes(l, slot)),
        VariableType::Integer => (String::new(), range_attributes(l, slot)),
        VariableType::Boolean => (String::new(), String::new()),
    };
    format!(
        "    <{tag} name=\"{}\" valueReference=\"{vr}\" description=\"{}\" {}{unit}{range}{extra}/>\n",
        escape(&l.name(slot)),
        escape(&description(l, slot)),
        causality(l, slot),
        tag = fmi3_type(ty),
    )
}

/// The modelDescription.xml of one model.
pub fn model_description_xml(d: &'static ModelDescription) -> String {
    let l = layout(d);
    let name = escape(d.name);
    let capabilities = r#"canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true""#;
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x += &format!(
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{name}\" instantiationToken=\"{}\" description=\"{}\" generationTool=\"{}\" variableNamingConvention=\"flat\">\n",
        guid(d),
        escape(d.description),
        escape(&generation_tool()),
    );
    x += &format!(
        "  <ModelExchange modelIdentifier=\"{name}\" needsCompletedIntegratorStep=\"true\" {capabilities}/>\n"
    );
    x += &format!(
        "  <CoSimulation modelIdentifier=\"{name}\" canHandleVariableCommunicationStepSize=\"true\" hasEventMode=\"false\" {capabilities}/>\n"
    );
    x += &before_variables(&l);
    for (vr, slot) in l.all() {
        x += &variable(&l, vr, slot);
    }
    x += "  </ModelVariables>\n  <ModelStructure>\n";
    for (tag, pred) in [
        (
            "Output",
            (|s| matches!(s, Slot::State(_) | Slot::Output(_))) as fn(Slot) -> bool,
        ),
        ("ContinuousStateDerivative", |s| matches!(s, Slot::Derivative(_))),
        ("InitialUnknown", |s| matches!(s, Slot::Output(_) | Slot::Derivative(_))),
    ] {
        for (vr, slot) in l.all().filter(|(_, s)| pred(*s)) {
            let dependencies = dependency_attributes(&l, slot, is_known, 0);
            x += &format!("    <{tag} valueReference=\"{vr}\"{dependencies}/>\n");
        }
    }
    x += "  </ModelStructure>\n</fmiModelDescription>\n";
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typed_variables_one_independent_and_unique_value_references() {
        for entry in crate::catalog::entries() {
            let d = entry.description;
            let xml = model_description_xml(d);
            let doc = roxmltree::Document::parse(&xml).unwrap();
            let root = doc.root_element();
            assert_eq!(root.attribute("fmiVersion"), Some("3.0"));
            assert_eq!(root.attribute("instantiationToken"), Some(guid(d).as_str()));
            let vars: Vec<_> = doc
                .descendants()
                .filter(|n| {
                    n.attribute("valueReference").is_some()
                        && n.parent().is_some_and(|p| p.has_tag_name("ModelVariables"))
                })
                .collect();
            let l = layout(d);
            assert_eq!(vars.len(), l.count());
            assert_eq!(
                vars.iter()
                    .filter(|v| v.attribute("causality") == Some("independent"))
                    .count(),
                1
            );
            let mut vrs: Vec<u32> = vars
                .iter()
                .map(|v| v.attribute("valueReference").unwrap().parse().unwrap())
                .collect();
            vrs.dedup();
            assert_eq!(vrs.len(), vars.len());
            let derivatives = doc
                .descendants()
                .filter(|n| n.has_tag_name("ContinuousStateDerivative"))
                .count();
            assert_eq!(derivatives, d.states.len());
            for tag in ["ModelExchange", "CoSimulation"] {
                assert!(doc.descendants().any(|n| n.has_tag_name(tag)), "{tag}");
            }
        }
    }

    #[test]
    fn every_unknown_declares_what_it_reads() {
        for entry in crate::catalog::entries() {
            let d = entry.description;
            let (l, deps) = (layout(d), crate::dependencies::of_model(d));
            let xml = model_description_xml(d);
            let doc = roxmltree::Document::parse(&xml).unwrap();
            let structure = doc.descendants().find(|n| n.has_tag_name("ModelStructure")).unwrap();
            let mut listed = 0;
            for n in structure.children().filter(|n| n.is_element()) {
                let vr: u32 = n.attribute("valueReference").unwrap().parse().unwrap();
                let slot = l.slot(vr).unwrap();
                let expected: Vec<String> = deps
                    .of(slot)
                    .iter()
                    .filter(|s| is_known(**s))
                    .map(|s| l.vr(*s).to_string())
                    .collect();
                let found: Vec<&str> = n.attribute("dependencies").unwrap().split_whitespace().collect();
                assert_eq!(found, expected, "{} {}", d.name, l.name(slot));
                let kinds = n.attribute("dependenciesKind").unwrap().split_whitespace();
                assert!(kinds.clone().count() == found.len() && kinds.clone().all(|k| k == "dependent"));
                listed += 1;
            }
            assert_eq!(listed, d.states.len() + 2 * d.outputs.len() + 2 * d.states.len());
        }
    }
}
