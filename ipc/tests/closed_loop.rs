//! The plant server and the example PD controller as two processes: the slew
//! converges, the server stops cleanly on SIGTERM, and the recorded remote run equals
//! an in-process run bit for bit.

mod common;

use std::fs::File;
use std::io::BufReader;
use std::process::Command;
use std::time::Duration;

use attitude_ipc::controller::attitude_error_rad;
use attitude_ipc::record::read_record;
use common::{CONTROLLER, ProcessGuard, assert_bits_equal, reference_plant, unique_path, unique_service};

#[test]
fn pd_slew_over_ipc_converges_and_matches_in_process_bit_for_bit() {
    let service = unique_service("loop");
    let record_path = unique_path("loop", "csv");
    let mut server = ProcessGuard::server(&service);
    let out = Command::new(CONTROLLER)
        .args(["--service", &service, "--duration", "20", "--step", "0.01", "--record"])
        .arg(&record_path)
        .output()
        .expect("the controller runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "controller failed: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );

    // The summary line, exactly in the documented form.
    let last = stdout.lines().last().expect("a summary line");
    let rest = last
        .strip_prefix("final attitude error: ")
        .unwrap_or_else(|| panic!("unexpected summary {last:?}"));
    let (error, rest) = rest.split_once(" rad, steps: ").unwrap();
    let (steps, rest) = rest.split_once(", rtt p50: ").unwrap();
    let (p50, p99) = rest.split_once(" us, p99: ").unwrap();
    assert!(p99.ends_with(" us"));
    let final_error: f64 = error.parse().unwrap();
    assert_eq!(steps, "2000");
    let p50: f64 = p50.parse().unwrap();
    let p99: f64 = p99.trim_end_matches(" us").parse().unwrap();
    assert!(p50 > 0.0 && p99 >= p50, "{last}");
    assert!(final_error < 1e-3, "final error {final_error} rad");

    // The server ends on SIGTERM through its signal check, not by being killed.
    let (status, stderr) = server
        .terminate(Duration::from_secs(5))
        .expect("the server stops on SIGTERM");
    assert!(status.success(), "server exit {status:?}: {stderr}");
    assert!(stderr.contains("stopped on a signal"), "{stderr}");

    let record = read_record(BufReader::new(File::open(&record_path).unwrap())).unwrap();
    std::fs::remove_file(&record_path).ok();
    assert_eq!(record.rows.len(), 2000);
    let overrides: Vec<(&str, f64)> = record.overrides.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let (mut plant, _) = reference_plant(&record.model, &overrides);
    let d = plant.description();
    let n_in = d.inputs.len();
    let n_out = d.states.len() + d.outputs.len();
    assert_eq!(record.columns.len(), n_in + n_out);
    let q_col = |name: &str| 1 + n_in + d.states.iter().position(|v| v.name == name).unwrap();
    let q_cols = [q_col("q1"), q_col("q2"), q_col("q3"), q_col("q4")];

    // Convergence: the error shrinks over the run (sampled every 2 s) to below 1e-3 rad.
    let errors: Vec<f64> = record
        .rows
        .iter()
        .step_by(200)
        .chain(record.rows.last())
        .map(|row| attitude_error_rad(&[0.0, 0.0, 0.0, 1.0], &q_cols.map(|c| row[c])))
        .collect();
    assert!(
        errors.windows(2).all(|w| w[1] < w[0]),
        "error not decreasing: {errors:?}"
    );
    assert!((errors.last().unwrap() - final_error).abs() <= 1e-3 * final_error.max(1e-12) + 1e-12);

    // Replay: same overrides, same inputs, same steps, in this process.
    let mut y = vec![0.0; n_out];
    for (k, row) in record.rows.iter().enumerate() {
        plant.set_inputs(&row[1..1 + n_in]).unwrap();
        plant.step(record.step_s).unwrap();
        plant.all_outputs(&mut y);
        assert_eq!(plant.time().to_bits(), row[0].to_bits(), "time of step {k}");
        assert_bits_equal(&format!("step {k}"), &row[1 + n_in..], &y);
    }
}
