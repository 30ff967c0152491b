//! `attitude fmu --system DIR`: every closed loop as an SSP 1.0 package.
//!
//! A loop is a plant of the model catalog and a controller of the controller
//! catalog designed for it (`attitude::controllers::designed_for`) whose names match:
//! every controller input is a plant state or output of the same name, and every
//! controller output a plant input of the same name. The
//! package holds `SystemStructure.ssd` (the two components, their connectors and
//! connections, the start values of every parameter and state as inline parameter
//! sets, and the default experiment) and both FMUs (FMI 2.0, which every SSP tool
//! here loads) under `resources/`.

use std::io::Write;
use std::path::{Path, PathBuf};

use attitude::ModelDescription;
use attitude::models::CatalogEntry;

use super::archive::{Library, escape_markup};

/// A plant, a controller and the connections that close the loop between them.
pub struct Loop {
    /// The plant.
    pub plant: &'static ModelDescription,
    /// The controller.
    pub controller: &'static ModelDescription,
    /// (from component, variable, to component, variable), plant to controller first.
    pub connections: Vec<(&'static str, &'static str, &'static str, &'static str)>,
}

impl Loop {
    /// `<Plant>_<Controller>`: the package's name.
    pub fn name(&self) -> String {
        format!("{}_{}", self.plant.name, self.controller.name)
    }
}

/// The loop of `plant` and `controller`, if the controller is designed for the plant
/// and their names close one.
fn close(plant: &'static CatalogEntry, controller: &'static CatalogEntry) -> Option<Loop> {
    let (p, c) = (plant.description, controller.description);
    if !attitude::controllers::designed_for(c.name, p.name) {
        return None;
    }
    let measured = |name: &str| p.states.iter().chain(p.outputs).any(|v| v.name == name);
    let actuated = |name: &str| p.inputs.iter().any(|v| v.name == name);
    let closes = !c.outputs.is_empty()
        && c.inputs.iter().all(|v| measured(v.name))
        && c.outputs.iter().all(|v| actuated(v.name));
    closes.then(|| Loop {
        plant: p,
        controller: c,
        connections: c
            .inputs
            .iter()
            .map(|v| (p.name, v.name, c.name, v.name))
            .chain(c.outputs.iter().map(|v| (c.name, v.name, p.name, v.name)))
            .collect(),
    })
}

/// Every loop the catalogs close.
pub fn loops() -> Vec<Loop> {
    attitude::models::CATALOG
        .iter()
        .flat_map(|p| attitude::controllers::CATALOG.iter().filter_map(move |c| close(p, c)))
        .collect()
}

fn component(d: &ModelDescription, connected: &[(&str, &str)]) -> String {
    let mut x = format!(
        "      <ssd:Component name=\"{0}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{0}.fmu\">\n",
        d.name
    );
    x += "        <ssd:Connectors>\n";
    for (name, kind) in connected {
        x += &format!("          <ssd:Connector name=\"{name}\" kind=\"{kind}\"><ssc:Real/></ssd:Connector>\n");
    }
    x += "        </ssd:Connectors>\n";
    x += "        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            <ssd:ParameterValues>\n";
    x += &format!(
        "              <ssv:ParameterSet version=\"1.0\" name=\"{}\">\n                <ssv:Parameters>\n",
        d.name
    );
    for v in d.parameters.iter().chain(d.states) {
        // Each value in the SSV type of its FMI type (n_wheels is an Integer, a flag
        // a Boolean): an importer checks the two agree.
        let (ty, value) = (v.ty.name(), v.ty.literal(v.start));
        x += &format!(
            "                  <ssv:Parameter name=\"{}\"><ssv:{ty} value=\"{value}\"/></ssv:Parameter>\n",
            v.name
        );
    }
    x += "                </ssv:Parameters>\n              </ssv:ParameterSet>\n";
    x + "            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>\n      </ssd:Component>\n"
}

/// The SystemStructure.ssd of a loop.
pub fn system_structure(l: &Loop) -> String {
    let name = l.name();
    let kind_of = |component: &str, var: &'static str| -> (&'static str, &'static str) {
        let from = l
            .connections
            .iter()
            .any(|(fc, fv, _, _)| *fc == component && *fv == var);
        (var, if from { "output" } else { "input" })
    };
    let connected = |d: &ModelDescription| -> Vec<(&'static str, &'static str)> {
        l.connections
            .iter()
            .flat_map(|(fc, fv, tc, tv)| [(*fc, *fv), (*tc, *tv)])
            .filter(|(c, _)| *c == d.name)
            .map(|(c, v)| kind_of(c, v))
            .collect()
    };
    let stop = l
        .plant
        .default_experiment
        .stop_time
        .max(l.controller.default_experiment.stop_time);
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x += &format!(
        "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" \
         xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"{name}\" generationTool=\"attitude {}\">\n",
        env!("CARGO_PKG_VERSION")
    );
    x += &format!(
        "  <ssd:System name=\"{name}\" description=\"{}\">\n    <ssd:Elements>\n",
        escape_markup(&format!(
            "{} closes the loop on {}: each output drives the input of the same name",
            l.controller.name, l.plant.name
        ))
    );
    x += &component(l.plant, &connected(l.plant));
    x += &component(l.controller, &connected(l.controller));
    x += "    </ssd:Elements>\n    <ssd:Connections>\n";
    for (fc, fv, tc, tv) in &l.connections {
        x += &format!(
            "      <ssd:Connection startElement=\"{fc}\" startConnector=\"{fv}\" endElement=\"{tc}\" endConnector=\"{tv}\"/>\n"
        );
    }
    x += "    </ssd:Connections>\n  </ssd:System>\n";
    x += &format!("  <ssd:DefaultExperiment startTime=\"0.0\" stopTime=\"{stop:?}\"/>\n");
    x + "</ssd:SystemStructureDescription>\n"
}

/// Writes `<dir>/<Plant>_<Controller>.ssp` for every loop; returns their paths.
pub fn write_systems(library: &Library, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let fmus = tempdir(dir)?;
    let mut written = Vec::new();
    for l in loops() {
        let path = dir.join(format!("{}.ssp", l.name()));
        let file = std::fs::File::create(&path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
        let mut zip = zip::ZipWriter::new(file);
        let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        zip.start_file("SystemStructure.ssd", options)
            .map_err(|e| e.to_string())?;
        zip.write_all(system_structure(&l).as_bytes())
            .map_err(|e| e.to_string())?;
        for d in [l.plant, l.controller] {
            let fmu = library.write(&fmus, d.name, 2)?;
            let bytes = std::fs::read(&fmu).map_err(|e| e.to_string())?;
            zip.start_file(format!("resources/{}.fmu", d.name), options)
                .map_err(|e| e.to_string())?;
            zip.write_all(&bytes).map_err(|e| e.to_string())?;
        }
        zip.finish().map_err(|e| e.to_string())?;
        written.push(path);
    }
    std::fs::remove_dir_all(&fmus).map_err(|e| e.to_string())?;
    Ok(written)
}

/// A scratch folder for the FMUs that go into the packages.
fn tempdir(dir: &Path) -> Result<PathBuf, String> {
    let t = dir.join(format!(".fmus-{}", std::process::id()));
    std::fs::create_dir_all(&t).map_err(|e| format!("cannot create {}: {e}", t.display()))?;
    Ok(t)
}
