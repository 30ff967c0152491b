//! The Python client (`python/attitude_plant.py`, over PyPI iceoryx2 0.10.0): its
//! ctypes payloads match `payload.rs` offset by offset, a snapshot continues bit for
//! bit, a foreign handle is refused, and the example controller closes its loop and
//! plots it. Python is `$ATTITUDE_PYTHON`, else `target/venv/bin/python` (tests/run.sh
//! installs iceoryx2 and matplotlib there); without one the test fails rather than
//! passing silently.

mod common;

use std::mem::{offset_of, size_of};
use std::path::PathBuf;
use std::process::{Command, Output};

use attitude_ipc::payload::*;
use common::{ProcessGuard, unique_path, unique_service};

fn python() -> PathBuf {
    let workspace = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf();
    let p = std::env::var_os("ATTITUDE_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace.join("target/venv/bin/python"));
    assert!(
        p.exists(),
        "no Python with iceoryx2 at {}; run `bash tests/run.sh`, which installs it",
        p.display()
    );
    p
}

fn run_python(args: &[&str]) -> Output {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("python");
    Command::new(python())
        .args(args)
        .current_dir(&dir)
        .env("PYTHONPATH", &dir)
        .output()
        .expect("Python runs")
}

macro_rules! rust_layout {
    ($($c:literal => $ty:ty { $($field:ident),* }),* $(,)?) => {{
        let mut v: Vec<(String, usize)> = Vec::new();
        $(
            v.push((format!("{}.size", $c), size_of::<$ty>()));
            $( v.push((format!("{}.{}", $c, stringify!($field)), offset_of!($ty, $field))); )*
        )*
        v
    }};
}

#[test]
fn the_ctypes_payloads_match_payload_rs_field_by_field() {
    let out = run_python(&[
        "-c",
        "import attitude_plant as a\nfor k, v in a.layout().items(): print(k, v)",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let py: std::collections::HashMap<&str, usize> = text
        .lines()
        .map(|l| l.split_once(' ').map(|(k, v)| (k, v.parse().unwrap())).unwrap())
        .collect();
    let rust = rust_layout! {
        "Wake" => Wake { wake, reserved, client_tag },
        "NamedValue" => NamedValue { name, value },
        "StepRequest" => StepRequest {
            version, kind, seq, handle, t_start_s, h_s, deadline_ns, n_inputs, reserved, wake, inputs
        },
        "StepResponse" => StepResponse {
            version, status, seq, handle, t_s, kind, n_outputs, served, work_steps, work_budget_steps, outputs, message
        },
        "ControlRequest" => ControlRequest {
            version, kind, seq, handle, h_s, rtol, deadline_ns, wake, n_overrides, n_values, n_handles, index, model,
            handles, start_times_s, overrides, values
        },
        "ControlResponse" => ControlResponse {
            version, status, seq, handle, t_s, served, kind, n_values, n_parameters, n_inputs, n_states, n_outputs,
            n_handles, truncated, work_steps, work_budget_steps, statuses, times_s, names, types, values, message
        },
    };
    for (key, offset) in &rust {
        assert_eq!(py.get(key.as_str()), Some(offset), "{key}");
    }
    assert_eq!(py.len(), rust.len(), "Python declares fields payload.rs does not");
    // And the type names iceoryx2 compares when the service is opened.
    let names = run_python(&[
        "-c",
        "import attitude_plant as a\nprint(' '.join(t.type_name() for t in a.WIRE_TYPES))",
    ]);
    let names = String::from_utf8(names.stdout).unwrap();
    assert_eq!(
        names.trim(),
        "AttitudeWakeV3 AttitudeNamedValueV3 AttitudeStepRequestV3 AttitudeStepResponseV3 AttitudeControlRequestV3 AttitudeControlResponseV3"
    );
}

#[test]
fn python_snapshots_continue_bit_for_bit_and_foreign_handles_are_refused() {
    let service = unique_service("python-api");
    let _server = ProcessGuard::server(&service);
    let script = format!(
        r#"
import attitude_plant as a
c = a.PlantClient.connect("{service}")
other = a.PlantClient.connect("{service}")
for model in [m for m in "{models}".split(",")]:
    p = c.create(model)
    u = [0.01 * (i + 1) for i in range(p.n_inputs)]
    for _ in range(5): p.step(u, 0.01)
    s = p.save()
    first = [p.step(u, 0.013) for _ in range(5)]
    p.restore(s)
    again = [p.step(u, 0.013) for _ in range(5)]
    assert first == again, model
    stolen = a.Plant.__new__(a.Plant)
    stolen.__dict__.update(p.__dict__)
    stolen.client = other
    try:
        stolen.step(u, 0.01)
        raise SystemExit("a foreign client stepped the plant")
    except a.PlantError as e:
        assert e.status == "UnknownPlant" and e.message.endswith("."), (e.status, e.message)
    try:
        p.step(u, float("nan"))
        raise SystemExit("h = NaN was accepted")
    except a.PlantError as e:
        assert e.status == "InvalidArgument", e.status
    p.destroy()
print("ok")
"#,
        models = attitude::models::CATALOG
            .iter()
            .map(|e| e.description.name)
            .collect::<Vec<_>>()
            .join(",")
    );
    let out = run_python(&["-c", &script]);
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_python_example_controller_closes_its_loop_and_plots_it() {
    let service = unique_service("python-loop");
    let _server = ProcessGuard::server(&service);
    let png = unique_path("python-loop", "png");
    let out = run_python(&[
        "example_controller.py",
        "--service",
        &service,
        "--duration",
        "20",
        "--plot",
        png.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    let last = stdout.lines().last().unwrap();
    let error: f64 = last
        .strip_prefix("final attitude error: ")
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(error < 1e-3, "{last}");
    assert!(last.contains("steps: 2000"), "{last}");
    let bytes = std::fs::read(&png).expect("the plot was written");
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 10_000,
        "not a real PNG"
    );
    std::fs::remove_file(&png).ok();
}
