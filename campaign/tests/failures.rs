//! A run that fails to integrate is recorded with its sentence and counted as
//! failed, and the campaign goes on; runs.parquet holds every run as a row.

mod common;

use std::collections::BTreeMap;

use attitude_campaign::journal::read_journal;
use common::{out_dir, run};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;

/// Ex. 13.2 with fixed-step RK4 (10 ms), so that a diverging run fails within a few
/// steps rather than after the adaptive integrator's million.
fn rk4_scenario() -> String {
    attitude::scenario::builtin("ex13_2").unwrap().replace(
        "output_interval = 0.01",
        "output_interval = 0.01\nintegrator = { method = \"rk4\", max_step = 0.01 }",
    )
}

/// The PD law's natural frequency dispersed up to 400 rad/s: above about 100 rad/s
/// the loop, sampled and held every 10 ms, is unstable and the run diverges until
/// the integration fails part way; below it the body comes to rest.
const OVERFLOWING: &str = r#"
name = "overflowing"
scenario = "ex13_2_rk4.toml"
runs = 40
seed = 3
stop_time = 2.0
step = 0.01

[controller]
catalog = "AttitudePdController"

[[dispersion]]
variable = "controller.omega_n"
distribution = "uniform"
low = 1.0
high = 400.0

[[metric]]
name = "energy"
variable = "T_rot"
kind = "final"

[[requirement]]
metric = "energy"
max = 1e300
"#;

#[test]
fn runs_that_fail_to_integrate_are_recorded_and_the_campaign_goes_on() {
    let dir = out_dir("failures");
    std::fs::write(dir.join("ex13_2_rk4.toml"), rk4_scenario()).unwrap();
    let c = attitude_campaign::Campaign::from_toml(OVERFLOWING, &dir).unwrap();
    let report = run(&c, &dir, 2);
    let records = read_journal(&dir).unwrap();
    assert_eq!(records.len(), 40);
    let failed: Vec<_> = records.iter().filter(|r| r.failure.is_some()).collect();
    assert!(!failed.is_empty() && failed.len() < 40, "{} failed", failed.len());
    assert_eq!(report.summary.failed_to_run, failed.len() as u64);
    assert_eq!(report.summary.overall.passed + failed.len() as u64, 40);
    for r in &failed {
        let why = r.failure.as_deref().unwrap();
        let t: f64 = why
            .strip_prefix("at t = ")
            .and_then(|w| w.split(' ').next())
            .unwrap()
            .parse()
            .unwrap();
        assert!(t > 0.0 && t < 2.0, "{why}");
        assert!(why.contains("is not finite at t = "), "{why}");
        assert!(r.metrics[0].is_nan());
    }
    // runs.parquet: one row per run, in order, with its reason.
    let reader = SerializedFileReader::new(std::fs::File::open(dir.join("runs.parquet")).unwrap()).unwrap();
    assert_eq!(reader.metadata().file_metadata().num_rows(), 40);
    let rows: Vec<BTreeMap<String, Field>> = reader
        .get_row_iter(None)
        .unwrap()
        .map(|row| {
            row.unwrap()
                .get_column_iter()
                .map(|(n, f)| (n.clone(), f.clone()))
                .collect()
        })
        .collect();
    for (k, (row, record)) in rows.iter().zip(&records_by_run(records)).enumerate() {
        assert_eq!(row["run"], Field::Long(k as i64));
        assert_eq!(row["failed"], Field::Bool(record.failure.is_some()));
        assert_eq!(row["pass"], Field::Bool(record.failure.is_none()));
        assert_eq!(row["meets_energy"], Field::Bool(record.failure.is_none()));
        assert_eq!(row["reason"], Field::Str(record.failure.clone().unwrap_or_default()));
        assert_eq!(row["controller_omega_n"], Field::Double(record.values[0]));
    }
}

fn records_by_run(mut records: Vec<attitude_campaign::record::RunRecord>) -> Vec<attitude_campaign::record::RunRecord> {
    records.sort_by_key(|r| r.run);
    records
}
