//! What both standards' XML writers share: escaping, numbers that read back to the
//! same bits, the unit definitions of a layout, each variable's causality, and the
//! elements written before the variables.

use crate::variables::{Layout, Slot};
use attitude::units::{BaseUnit, DIMENSIONLESS, base_unit};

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

/// The base-unit exponents of a slot's unit: a derivative's are its state's with one
/// more 1/s, so they are right whatever the state's unit is.
fn slot_base_unit(layout: &Layout, slot: Slot) -> Option<BaseUnit> {
    match slot {
        Slot::Derivative(i) => {
            let unit = layout.description.states[i].unit;
            let base = if unit == DIMENSIONLESS {
                Some(BaseUnit::default())
            } else {
                base_unit(unit)
            };
            base.map(|b| BaseUnit { s: b.s - 1, ..b })
        }
        s => base_unit(&layout.unit(s)),
    }
}

/// The units a layout uses, in order of first use, without the dimensionless one,
/// with their base-unit exponents where known.
pub fn units_used(layout: &Layout) -> Vec<(String, Option<BaseUnit>)> {
    let mut units: Vec<(String, Option<BaseUnit>)> = Vec::new();
    for (_, slot) in layout.all() {
        let u = layout.unit(slot);
        if u != DIMENSIONLESS && !units.iter().any(|(n, _)| *n == u) {
            units.push((u, slot_base_unit(layout, slot)));
        }
    }
    units
}

/// `<UnitDefinitions>` (empty string when nothing has a unit).
pub fn unit_definitions(layout: &Layout) -> String {
    let units = units_used(layout);
    if units.is_empty() {
        return String::new();
    }
    let mut x = String::from("  <UnitDefinitions>\n");
    for (u, base) in units {
        match base {
            Some(b) => {
                x += &format!(
                    "    <Unit name=\"{}\"><BaseUnit{}/></Unit>\n",
                    escape(&u),
                    b.xml_attributes()
                )
            }
            // Still defined (validators require it), only without exponents.
            None => x += &format!("    <Unit name=\"{}\"/>\n", escape(&u)),
        }
    }
    x + "  </UnitDefinitions>\n"
}

/// The `causality`, `variability` and `initial` attributes of a slot's variable, the
/// same in both standards: parameters are fixed with `initial="exact"`; inputs
/// continuous (Real) or discrete, with a start; states outputs with `initial="exact"`,
/// so importers set initial conditions by the state's own name; calculated outputs
/// and `der(x)` calculated; `time` (FMI 3.0 only) the independent variable.
pub fn causality(l: &Layout, slot: Slot) -> &'static str {
    let continuous = l.continuous(slot);
    match slot {
        Slot::Parameter(_) => r#"causality="parameter" variability="fixed" initial="exact""#,
        Slot::Input(_) if continuous => r#"causality="input" variability="continuous""#,
        Slot::Input(_) => r#"causality="input" variability="discrete""#,
        Slot::State(_) => r#"causality="output" variability="continuous" initial="exact""#,
        Slot::Output(_) if continuous => r#"causality="output" variability="continuous" initial="calculated""#,
        Slot::Output(_) => r#"causality="output" variability="discrete" initial="calculated""#,
        Slot::Derivative(_) => r#"causality="local" variability="continuous" initial="calculated""#,
        Slot::Time => r#"causality="independent" variability="continuous""#,
    }
}

/// What both standards write between the interface elements and the variables:
/// `<UnitDefinitions>`, `<LogCategories>`, `<DefaultExperiment>`, and the opening
/// `<ModelVariables>`.
pub fn before_variables(l: &Layout) -> String {
    let e = &l.description.default_experiment;
    let mut x = unit_definitions(l);
    x += &log_categories();
    x += &format!(
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" tolerance=\"{}\" stepSize=\"{}\"/>\n",
        number(e.start_time),
        number(e.stop_time),
        number(e.tolerance),
        number(e.step_size)
    );
    x + "  <ModelVariables>\n"
}

/// `<LogCategories>`.
pub fn log_categories() -> String {
    let mut x = String::from("  <LogCategories>\n");
    for (_, name, description) in crate::log::CATEGORIES {
        x += &format!(
            "    <Category name=\"{}\" description=\"{}\"/>\n",
            name.to_string_lossy(),
            escape(description)
        );
    }
    x + "  </LogCategories>\n"
}

/// The ` min` and ` max` attributes of a slot's variable, where finite.
pub fn range_attributes(layout: &Layout, slot: Slot) -> String {
    let Some(v) = layout.variable(slot) else {
        return String::new();
    };
    let mut x = String::new();
    // An Integer's bounds are written as integers (xs:int), a Real's round-trip.
    if v.min.is_finite() {
        x += &format!(" min=\"{}\"", start_value(v.ty, v.min));
    }
    if v.max.is_finite() {
        x += &format!(" max=\"{}\"", start_value(v.ty, v.max));
    }
    x
}

/// A start value as the XML writes it for the variable's type (`true`/`false`,
/// integers without a fraction).
pub fn start_value(ty: attitude::model::VariableType, start: f64) -> String {
    if ty == attitude::model::VariableType::Real {
        // Refuses a non-finite number, which no model description may hold.
        return number(start);
    }
    ty.literal(start)
}

/// The ` unit="..."` attribute of a slot (none for dimensionless).
pub fn unit_attribute(layout: &Layout, slot: Slot) -> String {
    let u = layout.unit(slot);
    if u == DIMENSIONLESS {
        String::new()
    } else {
        format!(" unit=\"{}\"", escape(&u))
    }
}

/// The description of a slot's variable.
pub fn description(layout: &Layout, slot: Slot) -> String {
    match slot {
        Slot::Derivative(i) => format!("Time derivative of {}", layout.description.states[i].name),
        Slot::Time => "Simulation time".to_string(),
        s => layout
            .variable(s)
            .map(|v| v.description.to_string())
            .unwrap_or_default(),
    }
}

/// The ` dependencies` and ` dependenciesKind` attributes of `unknown` (a state, a
/// calculated output or a derivative) in a `<ModelStructure>` list whose knowns are
/// those `may_name` keeps: the knowns it reads ([`crate::dependencies`]), by value
/// reference plus `index_base` (FMI 2.0 names variables by 1-based index), in
/// increasing order, each `dependent` (no linear structure is claimed: a factor that
/// the points showed constant could still change in a regime they missed). A state
/// reads nothing: `dependencies=""`.
pub fn dependency_attributes(l: &Layout, unknown: Slot, may_name: fn(Slot) -> bool, index_base: u32) -> String {
    let knowns = crate::dependencies::of_model(l.description).of(unknown);
    let refs: Vec<String> = knowns
        .iter()
        .filter(|s| may_name(**s))
        .map(|s| (l.vr(*s) + index_base).to_string())
        .collect();
    let kinds = vec!["dependent"; refs.len()].join(" ");
    format!(r#" dependencies="{}" dependenciesKind="{kinds}""#, refs.join(" "))
}

/// `generationTool`: this crate and its version.
pub fn generation_tool() -> String {
    format!("{} {}", env!("CARGO_PKG_NAME"), env!("CARGO_PKG_VERSION"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_and_numbers_round_trip() {
        assert_eq!(
            escape(r#"a<b & "c" 'd'>"#),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;"
        );
        for x in [0.1, 1e-10, std::f64::consts::FRAC_1_SQRT_2, -2.5e300, 4000.0, 0.0] {
            assert_eq!(number(x).parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
    }

    #[test]
    fn derivative_units_have_one_more_inverse_second() {
        for e in crate::catalog::entries() {
            let l = Layout {
                description: e.description,
                with_time: true,
            };
            for (i, v) in e.description.states.iter().enumerate() {
                let base = slot_base_unit(&l, Slot::Derivative(i));
                let state = if v.unit == DIMENSIONLESS {
                    Some(BaseUnit::default())
                } else {
                    base_unit(v.unit)
                };
                if let (Some(b), Some(s)) = (base, state) {
                    assert_eq!(b.s, s.s - 1, "{}", v.name);
                }
            }
        }
    }
}
