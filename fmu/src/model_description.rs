//! modelDescription.xml (FMI 2.0, co-simulation) generated from a [`ModelDescription`].
//!
//! Variables come in value-reference order ([`crate::variables`]: parameters,
//! inputs, states, calculated outputs), each with its FMI type (Real, Integer or
//! Boolean): states are outputs with `initial="exact"` so importers set initial
//! conditions by the state's own name; calculated outputs have no start; inputs have
//! a start, continuous when Real and discrete otherwise; parameters are `fixed` with
//! `initial="exact"`. `<InitialUnknowns>` lists exactly
//! what FMPy derives: the outputs with `initial="calculated"` (the states, being
//! exact, are known at initialization and are not listed).

use std::fmt::Write as _;

use attitude::model::VariableType;
use attitude::units::{DIMENSIONLESS, base_unit};
use attitude::{ModelDescription, Variable};

use crate::guid::guid;
use crate::log::CATEGORIES;
use crate::variables::{self, Slot};

/// Escapes text for an XML attribute value.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' => out.push_str("&#9;"),
            c => out.push(c),
        }
    }
    out
}

/// A number that reads back to the same `f64` (shortest round-trip form).
pub fn number(x: f64) -> String {
    assert!(x.is_finite(), "a model description holds the non-finite number {x}");
    format!("{x:?}")
}

/// The units used by a model, in order of first use, without the dimensionless one.
pub fn units_used(d: &ModelDescription) -> Vec<&'static str> {
    let mut units: Vec<&'static str> = Vec::new();
    for (_, _, v) in variables::all(d) {
        if v.unit != DIMENSIONLESS && !units.contains(&v.unit) {
            units.push(v.unit);
        }
    }
    units
}

/// `causality`, `variability` and `initial` of a variable; only a Real may be
/// continuous, so Integer and Boolean inputs and outputs are discrete.
fn attributes(slot: Slot, v: &Variable) -> String {
    let variability = if v.ty == VariableType::Real { "continuous" } else { "discrete" };
    match slot {
        Slot::State(_) => format!(r#"causality="output" variability="{variability}" initial="exact""#),
        Slot::Output(_) => format!(r#"causality="output" variability="{variability}" initial="calculated""#),
        Slot::Input(_) => format!(r#"causality="input" variability="{variability}""#),
        Slot::Parameter(_) => r#"causality="parameter" variability="fixed" initial="exact""#.to_string(),
    }
}

/// The type element (`<Real .../>`, `<Integer .../>`, `<Boolean .../>`) of a variable.
pub fn type_element(slot: Slot, v: &Variable) -> String {
    let start = match (slot, v.ty) {
        (Slot::Output(_), _) => String::new(),
        (_, VariableType::Boolean) => format!(r#" start="{}""#, v.start != 0.0),
        (_, VariableType::Integer) => format!(r#" start="{}""#, v.start as i64),
        (_, VariableType::Real) => format!(r#" start="{}""#, number(v.start)),
    };
    let range = |as_text: fn(f64) -> String| {
        let mut r = String::new();
        if v.min.is_finite() {
            r.push_str(&format!(r#" min="{}""#, as_text(v.min)));
        }
        if v.max.is_finite() {
            r.push_str(&format!(r#" max="{}""#, as_text(v.max)));
        }
        r
    };
    match v.ty {
        VariableType::Real => {
            let unit = if v.unit == DIMENSIONLESS { String::new() } else { format!(r#" unit="{}""#, escape(v.unit)) };
            let nominal = if v.nominal != 1.0 { format!(r#" nominal="{}""#, number(v.nominal)) } else { String::new() };
            format!("<Real{unit}{start}{nominal}{}/>", range(number))
        }
        VariableType::Integer => format!("<Integer{start}{}/>", range(|x| format!("{}", x as i64))),
        VariableType::Boolean => format!("<Boolean{start}/>"),
    }
}

/// The modelDescription.xml of one model.
pub fn model_description_xml(d: &ModelDescription) -> String {
    let mut x = String::new();
    let name = escape(d.name);
    let e = &d.default_experiment;
    // `write!` into a String cannot fail.
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{name}" guid="{}" description="{}" generationTool="{} {}" variableNamingConvention="flat">"#,
        guid(d),
        escape(d.description),
        env!("CARGO_PKG_NAME"),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{name}" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#
    );
    let units = units_used(d);
    if !units.is_empty() {
        let _ = writeln!(x, "  <UnitDefinitions>");
        for u in units {
            match base_unit(u) {
                Some(b) => {
                    let _ = writeln!(x, r#"    <Unit name="{}"><BaseUnit{}/></Unit>"#, escape(u), b.xml_attributes());
                }
                // Still defined (validators require it), only without exponents.
                None => {
                    let _ = writeln!(x, r#"    <Unit name="{}"/>"#, escape(u));
                }
            }
        }
        let _ = writeln!(x, "  </UnitDefinitions>");
    }
    let _ = writeln!(x, "  <LogCategories>");
    for (category, description) in CATEGORIES {
        let _ = writeln!(x, r#"    <Category name="{}" description="{}"/>"#, category.to_string_lossy(), escape(description));
    }
    let _ = writeln!(x, "  </LogCategories>");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="{}" stopTime="{}" tolerance="{}" stepSize="{}"/>"#,
        number(e.start_time),
        number(e.stop_time),
        number(e.tolerance),
        number(e.step_size)
    );
    let _ = writeln!(x, "  <ModelVariables>");
    for (vr, slot, v) in variables::all(d) {
        let _ = writeln!(x, "    <!-- Index {} -->", vr + 1);
        let _ = writeln!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{vr}" description="{}" {}>"#,
            escape(v.name),
            escape(v.description),
            attributes(slot, v)
        );
        let _ = writeln!(x, "      {}", type_element(slot, v));
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    // XML indices are 1-based value references; states and calculated outputs are
    // the outputs, and the calculated ones are also the initial unknowns.
    let index_of = |slot: Slot| variables::value_reference(d, slot) + 1;
    let states = (0..d.states.len()).map(|i| index_of(Slot::State(i)));
    let calculated: Vec<u32> = (0..d.outputs.len()).map(|i| index_of(Slot::Output(i))).collect();
    let outputs: Vec<u32> = states.chain(calculated.iter().copied()).collect();
    if !outputs.is_empty() {
        let _ = writeln!(x, "    <Outputs>");
        for index in &outputs {
            let _ = writeln!(x, r#"      <Unknown index="{index}"/>"#);
        }
        let _ = writeln!(x, "    </Outputs>");
    }
    if !calculated.is_empty() {
        let _ = writeln!(x, "    <InitialUnknowns>");
        for index in &calculated {
            let _ = writeln!(x, r#"      <Unknown index="{index}"/>"#);
        }
        let _ = writeln!(x, "    </InitialUnknowns>");
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_each(f: impl Fn(&ModelDescription, &roxmltree::Document)) {
        for entry in attitude::models::CATALOG {
            let xml = model_description_xml(entry.description);
            let doc = roxmltree::Document::parse(&xml).unwrap_or_else(|e| panic!("{} XML is not well formed: {e}", entry.description.name));
            f(entry.description, &doc);
        }
    }

    fn elements<'a>(doc: &'a roxmltree::Document, tag: &str) -> Vec<roxmltree::Node<'a, 'a>> {
        doc.descendants().filter(|n| n.has_tag_name(tag)).collect()
    }

    #[test]
    fn root_attributes_and_capabilities() {
        parse_each(|d, doc| {
            let root = doc.root_element();
            assert_eq!(root.tag_name().name(), "fmiModelDescription");
            assert_eq!(root.attribute("fmiVersion"), Some("2.0"));
            assert_eq!(root.attribute("modelName"), Some(d.name));
            assert_eq!(root.attribute("guid"), Some(guid(d).as_str()));
            assert_eq!(root.attribute("variableNamingConvention"), Some("flat"));
            assert_eq!(root.attribute("description"), Some(d.description));
            let cs = elements(doc, "CoSimulation");
            assert_eq!(cs.len(), 1);
            assert_eq!(cs[0].attribute("modelIdentifier"), Some(d.name));
            for flag in ["canHandleVariableCommunicationStepSize", "canNotUseMemoryManagementFunctions", "canGetAndSetFMUstate", "canSerializeFMUstate"] {
                assert_eq!(cs[0].attribute(flag), Some("true"), "{flag}");
            }
            assert_eq!(cs[0].attribute("providesDirectionalDerivative"), Some("false"));
            let de = &elements(doc, "DefaultExperiment")[0];
            let e = d.default_experiment;
            assert_eq!(de.attribute("tolerance").unwrap().parse::<f64>().unwrap(), e.tolerance);
            assert_eq!(de.attribute("stepSize").unwrap().parse::<f64>().unwrap(), e.step_size);
            assert_eq!(de.attribute("stopTime").unwrap().parse::<f64>().unwrap(), e.stop_time);
        });
    }

    #[test]
    fn variables_follow_the_value_reference_layout_and_round_trip_starts() {
        parse_each(|d, doc| {
            let vars = elements(doc, "ScalarVariable");
            assert_eq!(vars.len(), variables::count(d));
            for (i, (node, (vr, slot, v))) in vars.iter().zip(variables::all(d)).enumerate() {
                assert_eq!(node.attribute("valueReference").unwrap().parse::<u32>().unwrap(), vr);
                assert_eq!(vr as usize, i);
                assert_eq!(node.attribute("name"), Some(v.name));
                assert_eq!(node.attribute("description"), Some(v.description));
                let element = node.children().find(|n| n.has_tag_name(v.ty.name())).expect("type element");
                let start = element.attribute("start").map(|s| match s {
                    "true" => 1.0,
                    "false" => 0.0,
                    s => s.parse::<f64>().unwrap(),
                });
                match slot {
                    Slot::Output(_) => {
                        assert_eq!(start, None);
                        assert_eq!(node.attribute("initial"), Some("calculated"));
                    }
                    _ => assert_eq!(start.map(f64::to_bits), Some(v.start.to_bits()), "{}", v.name),
                }
                let causality = node.attribute("causality").unwrap();
                let expected = match slot {
                    Slot::State(_) | Slot::Output(_) => "output",
                    Slot::Input(_) => "input",
                    Slot::Parameter(_) => "parameter",
                };
                assert_eq!(causality, expected);
                if let Slot::Parameter(_) = slot {
                    assert_eq!(node.attribute("variability"), Some("fixed"));
                }
                if let Slot::Input(_) = slot {
                    assert_eq!(node.attribute("initial"), None);
                }
            }
        });
    }

    #[test]
    fn every_unit_used_is_defined_and_dimensionless_has_none() {
        parse_each(|d, doc| {
            let defined: Vec<&str> = elements(doc, "Unit").iter().map(|u| u.attribute("name").unwrap()).collect();
            for real in elements(doc, "Real") {
                if let Some(u) = real.attribute("unit") {
                    assert!(defined.contains(&u), "{} uses undefined unit {u}", d.name);
                }
            }
            assert!(!defined.contains(&DIMENSIONLESS));
            for unit in elements(doc, "Unit") {
                assert_eq!(unit.children().filter(|n| n.has_tag_name("BaseUnit")).count(), 1, "{:?}", unit.attribute("name"));
            }
        });
    }

    #[test]
    fn model_structure_has_one_unknown_per_output_and_fmpys_initial_unknowns() {
        parse_each(|d, doc| {
            let vars = elements(doc, "ScalarVariable");
            let index_of = |n: &roxmltree::Node| n.attribute("index").unwrap().parse::<usize>().unwrap();
            let outputs = elements(doc, "Outputs");
            let listed: Vec<usize> = outputs[0].children().filter(|n| n.has_tag_name("Unknown")).map(|n| index_of(&n)).collect();
            let expected: Vec<usize> =
                vars.iter().enumerate().filter(|(_, v)| v.attribute("causality") == Some("output")).map(|(i, _)| i + 1).collect();
            assert_eq!(listed, expected);
            // FMPy: outputs with initial approx or calculated (no calculated parameters here).
            let initial = elements(doc, "InitialUnknowns");
            let listed: Vec<usize> = initial[0].children().filter(|n| n.has_tag_name("Unknown")).map(|n| index_of(&n)).collect();
            let expected: Vec<usize> = vars
                .iter()
                .enumerate()
                .filter(|(_, v)| v.attribute("causality") == Some("output") && matches!(v.attribute("initial"), Some("calculated" | "approx")))
                .map(|(i, _)| i + 1)
                .collect();
            assert_eq!(listed, expected);
            assert_eq!(listed.len(), d.outputs.len());
        });
    }

    #[test]
    fn text_is_escaped_and_numbers_round_trip() {
        assert_eq!(escape(r#"a<b & "c" 'd'>"#), "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;");
        for x in [0.1, 1e-10, std::f64::consts::FRAC_1_SQRT_2, -2.5e300, 4000.0, 0.0] {
            assert_eq!(number(x).parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
    }
}
