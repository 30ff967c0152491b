//! `attitude._native`: the Python package's native module, a thin adapter over the
//! model core (`attitude`) and the plant server's Rust client (`attitude-ipc`).
//! The Python package (`python/attitude/`) re-exports it and adds the run result's
//! data frames, the environment's broadcasting and the Gymnasium environments.
//!
//! One file per face: the errors (`errors.rs`), the catalogs (`catalog.rs`), runs of
//! scenarios (`run.rs`), a plant to step (`plant.rs`) and its snapshot
//! (`snapshot.rs`), linearisation and modes (`linear.rs`), batches of runs on every
//! core (`batch.rs`) and their buffers sized by the caller (`buffer.rs`), the
//! environment and closed forms over arrays (`closed_forms.rs`), the plant server's
//! client (`client.rs`) and campaigns, local or chunk by chunk on Dask workers
//! (`campaign.rs`).

use pyo3::prelude::*;

mod batch;
mod buffer;
mod campaign;
mod catalog;
mod client;
mod closed_forms;
mod errors;
mod linear;
mod plant;
mod run;
mod snapshot;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("IntegrationError", py.get_type::<errors::IntegrationError>())?;
    m.add("PlantServerError", py.get_type::<errors::PlantServerError>())?;
    m.add_class::<catalog::Variable>()?;
    m.add_class::<catalog::DefaultExperiment>()?;
    m.add_class::<catalog::ModelInfo>()?;
    m.add_class::<catalog::ScenarioInfo>()?;
    m.add_function(wrap_pyfunction!(catalog::models, m)?)?;
    m.add_function(wrap_pyfunction!(catalog::controllers, m)?)?;
    m.add_function(wrap_pyfunction!(catalog::model, m)?)?;
    m.add_function(wrap_pyfunction!(catalog::scenarios, m)?)?;
    m.add_class::<run::RunData>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_class::<plant::Plant>()?;
    m.add_class::<snapshot::Snapshot>()?;
    m.add_class::<linear::Linearization>()?;
    m.add_class::<linear::Mode>()?;
    m.add_class::<linear::ModalAnalysis>()?;
    m.add_function(wrap_pyfunction!(linear::modes, m)?)?;
    m.add_function(wrap_pyfunction!(batch::simulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(batch::output_times, m)?)?;
    m.add_function(wrap_pyfunction!(closed_forms::atmosphere_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(closed_forms::gravity_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(closed_forms::spin_axis_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(closed_forms::rest_to_rest_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(closed_forms::principal_axes_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::campaign_run_local, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::campaign_run_chunk, m)?)?;
    m.add_class::<campaign::CampaignDriver>()?;
    m.add_function(wrap_pyfunction!(campaign::campaign_records, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::campaign_rerun, m)?)?;
    m.add_class::<client::PlantClient>()?;
    m.add_class::<client::RemotePlant>()?;
    m.add_class::<client::TelemetryFeed>()?;
    m.add_class::<client::TelemetrySample>()?;
    Ok(())
}
