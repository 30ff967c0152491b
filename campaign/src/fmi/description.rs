//! What an importer reads from an FMU's modelDescription.xml: the standard, the
//! co-simulation model identifier, the GUID or instantiation token, and the scalar
//! variables (name, value reference, causality, type, start).

use super::FmuError;

/// The FMI standard an FMU follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

/// The type of a variable, as the importer sets and gets it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ValueType {
    /// fmi2Real / fmi3Float64.
    Real,
    /// fmi2Integer / fmi3Int32.
    Integer,
    /// fmi2Boolean / fmi3Boolean.
    Boolean,
}

/// One scalar variable of the FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuVariable {
    /// Its name.
    pub name: String,
    /// Its value reference.
    pub value_reference: u32,
    /// `parameter`, `input`, `output`, `local`, `independent`, `calculatedParameter`.
    pub causality: String,
    /// Its type.
    pub ty: ValueType,
    /// Its start value, if it has one.
    pub start: Option<f64>,
    /// Whether it is a continuous state (another variable is its derivative).
    pub state: bool,
}

/// What the importer needs of a modelDescription.xml.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuDescription {
    /// The standard.
    pub version: FmiVersion,
    /// The model's name.
    pub model_name: String,
    /// The co-simulation interface's model identifier: the binary's name.
    pub model_identifier: String,
    /// FMI 2.0's guid or FMI 3.0's instantiationToken.
    pub token: String,
    /// The scalar variables, in file order.
    pub variables: Vec<FmuVariable>,
}

fn attribute<'a>(node: &roxmltree::Node<'a, 'a>, name: &str) -> Result<&'a str, FmuError> {
    node.attribute(name).ok_or_else(|| {
        FmuError::Description(format!(
            "the element {} has no {name} attribute",
            node.tag_name().name()
        ))
    })
}

/// A start value: a number, or true/false for a Boolean.
fn start_value(text: Option<&str>) -> Option<f64> {
    match text? {
        "true" => Some(1.0),
        "false" => Some(0.0),
        t => t.trim().parse().ok(),
    }
}

/// FMI 2.0: `<ScalarVariable name vr causality><Real start derivative/></ScalarVariable>`.
fn fmi2_variables(root: &roxmltree::Node) -> Result<Vec<FmuVariable>, FmuError> {
    let Some(list) = root.children().find(|n| n.has_tag_name("ModelVariables")) else {
        return Ok(Vec::new());
    };
    let scalars: Vec<_> = list.children().filter(|n| n.has_tag_name("ScalarVariable")).collect();
    let mut variables = Vec::with_capacity(scalars.len());
    let mut derivative_of = Vec::new();
    for v in &scalars {
        let typed = v.children().find(|n| n.is_element()).ok_or_else(|| {
            FmuError::Description(format!(
                "the variable {} has no type element",
                v.attribute("name").unwrap_or("?")
            ))
        })?;
        let ty = match typed.tag_name().name() {
            "Real" => ValueType::Real,
            "Integer" | "Enumeration" => ValueType::Integer,
            "Boolean" => ValueType::Boolean,
            _ => continue,
        };
        if let Some(k) = typed.attribute("derivative").and_then(|k| k.parse::<usize>().ok()) {
            derivative_of.push(k);
        }
        variables.push(FmuVariable {
            name: attribute(v, "name")?.to_string(),
            value_reference: parse_vr(attribute(v, "valueReference")?)?,
            causality: v.attribute("causality").unwrap_or("local").to_string(),
            ty,
            start: start_value(typed.attribute("start")),
            state: false,
        });
    }
    // `derivative` is the 1-based index of the state among the ScalarVariables.
    for k in derivative_of {
        if let Some(name) = scalars.get(k.wrapping_sub(1)).and_then(|n| n.attribute("name"))
            && let Some(v) = variables.iter_mut().find(|v| v.name == name)
        {
            v.state = true;
        }
    }
    Ok(variables)
}

/// FMI 3.0: `<Float64 name valueReference causality start derivative/>`.
fn fmi3_variables(root: &roxmltree::Node) -> Result<Vec<FmuVariable>, FmuError> {
    let Some(list) = root.children().find(|n| n.has_tag_name("ModelVariables")) else {
        return Ok(Vec::new());
    };
    let mut variables = Vec::new();
    let mut derivative_of = Vec::new();
    for v in list.children().filter(|n| n.is_element()) {
        let ty = match v.tag_name().name() {
            "Float64" => ValueType::Real,
            "Int32" | "Enumeration" => ValueType::Integer,
            "Boolean" => ValueType::Boolean,
            _ => continue,
        };
        if let Some(vr) = v.attribute("derivative") {
            derivative_of.push(parse_vr(vr)?);
        }
        variables.push(FmuVariable {
            name: attribute(&v, "name")?.to_string(),
            value_reference: parse_vr(attribute(&v, "valueReference")?)?,
            causality: v.attribute("causality").unwrap_or("local").to_string(),
            ty,
            start: start_value(v.attribute("start")),
            state: false,
        });
    }
    for vr in derivative_of {
        if let Some(v) = variables.iter_mut().find(|v| v.value_reference == vr) {
            v.state = true;
        }
    }
    Ok(variables)
}

fn parse_vr(text: &str) -> Result<u32, FmuError> {
    text.trim()
        .parse()
        .map_err(|_| FmuError::Description(format!("the value reference {text:?} is not an unsigned integer")))
}

impl FmuDescription {
    /// Reads a modelDescription.xml.
    pub fn parse(xml: &str) -> Result<FmuDescription, FmuError> {
        let doc = roxmltree::Document::parse(xml).map_err(|e| FmuError::Description(e.to_string()))?;
        let root = doc.root_element();
        if !root.has_tag_name("fmiModelDescription") {
            return Err(FmuError::Description(format!(
                "its root element is {}, not fmiModelDescription",
                root.tag_name().name()
            )));
        }
        let version = match attribute(&root, "fmiVersion")? {
            "2.0" => FmiVersion::Fmi2,
            v if v.starts_with("3.") => FmiVersion::Fmi3,
            v => return Err(FmuError::Unsupported(format!("FMI version {v}; FMI 2.0 and 3.0 are"))),
        };
        let cs = root
            .children()
            .find(|n| n.has_tag_name("CoSimulation"))
            .ok_or_else(|| FmuError::Unsupported("an FMU without Co-Simulation; only co-simulation is".into()))?;
        let token = match version {
            FmiVersion::Fmi2 => attribute(&root, "guid")?,
            FmiVersion::Fmi3 => attribute(&root, "instantiationToken")?,
        };
        let variables = match version {
            FmiVersion::Fmi2 => fmi2_variables(&root)?,
            FmiVersion::Fmi3 => fmi3_variables(&root)?,
        };
        Ok(FmuDescription {
            version,
            model_name: attribute(&root, "modelName")?.to_string(),
            model_identifier: attribute(&cs, "modelIdentifier")?.to_string(),
            token: token.to_string(),
            variables,
        })
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&FmuVariable> {
        self.variables.iter().find(|v| v.name == name)
    }
}
