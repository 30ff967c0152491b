//! The C ABI: the header's wire structs match `payload.rs` offset by offset (checked
//! with `offsetof` in a C program), the library refuses NULL pointers with a sentence,
//! and the C and C++ examples compile against the header and `libattitude_ipc.so`
//! and close their loops on a running server.

mod common;

use std::mem::{offset_of, size_of};
use std::path::{Path, PathBuf};
use std::process::Command;

use attitude_ipc::ffi::*;
use attitude_ipc::payload::*;
use common::{ProcessGuard, unique_service};

/// target/release, where cargo put `libattitude_ipc.so`.
fn target_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().unwrap().parent().unwrap().to_path_buf()
}

fn ipc_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Compiles `sources` with `compiler` into `name` under target/release/c-tests.
fn compile(compiler: &str, sources: &[&Path], name: &str, extra: &[&str]) -> PathBuf {
    let out_dir = target_dir().join("c-tests");
    std::fs::create_dir_all(&out_dir).unwrap();
    let out = out_dir.join(name);
    let lib_dir = target_dir();
    assert!(
        lib_dir.join("libattitude_ipc.so").exists(),
        "libattitude_ipc.so is not in {}",
        lib_dir.display()
    );
    let status = Command::new(compiler)
        .args(["-O2", "-Wall", "-Wextra", "-Werror"])
        .arg("-I")
        .arg(ipc_dir().join("include"))
        .args(sources)
        .arg("-o")
        .arg(&out)
        .arg(format!("-L{}", lib_dir.display()))
        .arg(format!("-Wl,-rpath,{}", lib_dir.display()))
        .args(extra)
        .status()
        .unwrap_or_else(|e| panic!("{compiler} could not be run: {e}"));
    assert!(status.success(), "{compiler} failed on {sources:?}");
    out
}

/// An error record for the calls to fill.
fn no_error() -> attitude_error {
    attitude_error {
        status: 0,
        message: [0; MESSAGE_LEN],
    }
}

/// The sentence in an error record.
fn message(e: &attitude_error) -> String {
    unsafe { std::ffi::CStr::from_ptr(e.message.as_ptr()) }
        .to_string_lossy()
        .to_string()
}

/// A C client of the server on `service`, with the default options otherwise.
fn c_client(service: &str) -> *mut attitude_client {
    let service_c = std::ffi::CString::new(service).unwrap();
    let mut options = attitude_client_options {
        service: std::ptr::null(),
        iox2_prefix: std::ptr::null(),
        deadline_s: 0.0,
        connect_timeout_s: 0.0,
        wait_mode: 0,
        spin_s: 0.0,
    };
    unsafe { attitude_client_options_default(&mut options) };
    // The library copies the name when it connects.
    options.service = service_c.as_ptr();
    let (mut client, mut err) = (std::ptr::null_mut(), no_error());
    let s = unsafe { attitude_client_connect(&options, &mut client, &mut err) };
    assert_eq!(s, 0, "{}", message(&err));
    client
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
fn the_header_matches_payload_rs_field_by_field() {
    let exe = compile("gcc", &[&ipc_dir().join("tests/c/layout.c")], "layout", &[]);
    let out = Command::new(&exe).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let c: std::collections::HashMap<&str, usize> = text
        .lines()
        .map(|l| l.split_once(' ').map(|(k, v)| (k, v.parse().unwrap())).unwrap())
        .collect();
    let rust = rust_layout! {
        "attitude_wake" => Wake { wake, reserved, client_tag },
        "attitude_wire_named_value" => NamedValue { name, value },
        "attitude_step_request" => StepRequest {
            version, kind, seq, handle, t_start_s, h_s, deadline_ns, n_inputs, reserved, wake, inputs
        },
        "attitude_step_response" => StepResponse {
            version, status, seq, handle, t_s, kind, n_outputs, served, work_steps, work_budget_steps, outputs, message
        },
        "attitude_control_request" => ControlRequest {
            version, kind, seq, handle, h_s, rtol, deadline_ns, wake, n_overrides, n_values, n_handles, index, model,
            handles, start_times_s, overrides, values
        },
        "attitude_control_response" => ControlResponse {
            version, status, seq, handle, t_s, served, kind, n_values, n_parameters, n_inputs, n_states, n_outputs,
            n_handles, truncated, work_steps, work_budget_steps, statuses, times_s, names, types, values, message
        },
    };
    for (key, offset) in &rust {
        assert_eq!(
            c.get(key.as_str()),
            Some(offset),
            "{key}: C says {:?}, payload.rs says {offset}",
            c.get(key.as_str())
        );
    }
    let constants = [
        ("ATTITUDE_PROTOCOL_VERSION", PROTOCOL_VERSION as usize),
        ("ATTITUDE_MAX_INPUTS", MAX_INPUTS),
        ("ATTITUDE_MAX_OUTPUTS", MAX_OUTPUTS),
        ("ATTITUDE_MAX_VARIABLES", MAX_VARIABLES),
        ("ATTITUDE_MAX_OVERRIDES", MAX_OVERRIDES),
        ("ATTITUDE_MAX_BATCH", MAX_BATCH),
        ("ATTITUDE_MAX_BULK_VALUES", MAX_BULK_VALUES),
        ("ATTITUDE_NAME_LEN", NAME_LEN),
        ("ATTITUDE_MESSAGE_LEN", MESSAGE_LEN),
        ("ATTITUDE_VARIABLE_REAL", VARIABLE_REAL as usize),
        ("ATTITUDE_VARIABLE_INTEGER", VARIABLE_INTEGER as usize),
        ("ATTITUDE_VARIABLE_BOOLEAN", VARIABLE_BOOLEAN as usize),
    ];
    for (name, value) in constants {
        assert_eq!(c.get(name), Some(&value), "{name}");
    }
    // Every C line was compared: nothing in the header is left unchecked.
    assert_eq!(c.len(), rust.len() + constants.len());
    // The status codes of the header are payload.rs's.
    let header = std::fs::read_to_string(ipc_dir().join("include/attitude_plant.h")).unwrap();
    for code in 0..=14u32 {
        let status = Status::from_code(code).unwrap();
        let name = format!("{status:?}");
        let snake: String = name
            .chars()
            .enumerate()
            .flat_map(|(i, ch)| {
                let sep = (i > 0 && ch.is_uppercase()).then_some('_');
                sep.into_iter().chain(ch.to_uppercase())
            })
            .collect();
        assert!(
            header.contains(&format!("#define ATTITUDE_STATUS_{snake} {code}\n")),
            "{snake} = {code}"
        );
    }
}

#[test]
fn the_library_refuses_null_pointers_with_a_sentence() {
    let mut err = no_error();
    let s = unsafe { attitude_client_connect(std::ptr::null(), std::ptr::null_mut(), &mut err) };
    assert_eq!((s, err.status), (ATTITUDE_ERROR_ARGUMENT, ATTITUDE_ERROR_ARGUMENT));
    assert!(
        message(&err).ends_with('.') && message(&err).starts_with("The"),
        "{}",
        message(&err)
    );
    let s = unsafe {
        attitude_plant_step(
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            std::ptr::null(),
            0,
            0.01,
            &mut err,
        )
    };
    assert_eq!(s, ATTITUDE_ERROR_ARGUMENT);
    let s = unsafe {
        attitude_plant_step(
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            std::ptr::null(),
            3,
            0.01,
            std::ptr::null_mut(),
        )
    };
    assert_eq!(s, ATTITUDE_ERROR_ARGUMENT);
    assert_eq!(attitude_plant_count(std::ptr::null(), 1), 0);
    assert!(attitude_plant_outputs(std::ptr::null()).is_null());
    assert!(attitude_plant_time(std::ptr::null()).is_nan());
    unsafe { attitude_client_free(std::ptr::null_mut()) };
    unsafe { attitude_plant_free(std::ptr::null_mut()) };
    let name = unsafe { std::ffi::CStr::from_ptr(attitude_status_name(13)) };
    assert_eq!(name.to_str().unwrap(), "TooMuchWork");
}

#[test]
fn the_c_attitude_controller_closes_its_loop() {
    let exe = compile(
        "gcc",
        &[&ipc_dir().join("examples/c/attitude_controller.c")],
        "attitude_controller_rigid",
        &["-lattitude_ipc", "-lm"],
    );
    let service = unique_service("c-loop");
    let _server = ProcessGuard::server(&service);
    for wait in ["busy", "hybrid"] {
        let out = Command::new(&exe)
            .args(["--service", &service, "--duration", "20", "--wait", wait])
            .output()
            .unwrap();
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
    }
}

/// The last line's first number after `prefix`.
fn final_number(stdout: &str, prefix: &str) -> f64 {
    let last = stdout.lines().last().unwrap();
    last.strip_prefix(prefix)
        .unwrap_or_else(|| panic!("{last}"))
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn the_c_controller_closes_a_reaction_wheel_attitude_loop() {
    let exe = compile(
        "gcc",
        &[&ipc_dir().join("examples/c/attitude_controller.c")],
        "attitude_controller_wheels",
        &["-lattitude_ipc", "-lm"],
    );
    let service = unique_service("c-wheels");
    let _server = ProcessGuard::server(&service);
    // Wheel motor torques react on the body with the opposite sign; a 2-degree slew at
    // a bandwidth the wheels' momentum (0.05 kg.m2 x 600 rad/s) can hold.
    let out = Command::new(&exe)
        .args([
            "--service",
            &service,
            "--model",
            "ReactionWheelSpacecraft",
            "--torque",
            "u_1,u_2,u_3",
            "--torque-sign",
            "-1",
        ])
        .args([
            "--angles",
            "1,2,1",
            "--wn",
            "0.05",
            "--zeta",
            "1",
            "--step",
            "0.1",
            "--duration",
            "600",
            "--wait",
            "hybrid",
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    // From 0.035 rad to well under a tenth of it.
    let error = final_number(&stdout, "final attitude error: ");
    assert!(error < 2e-3, "{stdout}");
}

#[test]
fn the_cpp_pitch_damper_damps_the_aircraft_pitch_rate() {
    let exe = compile(
        "g++",
        &[&ipc_dir().join("examples/cpp/pitch_damper.cpp")],
        "pitch_damper_aircraft",
        &["-std=c++17", "-lattitude_ipc"],
    );
    let service = unique_service("cpp-aircraft");
    let _server = ProcessGuard::server(&service);
    // The elevator moves the nose only with an elevator derivative (the chapter's
    // examples give none): Cm_de = -1 /rad. delta_e = +K Q then opposes the rate.
    let run = |gain: &str| {
        let out = Command::new(&exe)
            .args([
                "--service",
                &service,
                "--model",
                "AircraftLongitudinal",
                "--rate",
                "Q",
                "--control",
                "delta_e",
            ])
            .args([
                "--gain",
                gain,
                "--set",
                "Cm_de=-1.0",
                "--initial-rate",
                "0.05",
                "--duration",
                "3",
            ])
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout).to_string();
        assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
        final_number(&stdout, "final pitch rate: ").abs()
    };
    let (free, damped) = (run("0"), run("-1"));
    assert!(damped < 0.5 * free, "damped {damped} rad/s, free {free} rad/s");
}

#[test]
fn the_cpp_pitch_damper_closes_its_loop() {
    let exe = compile(
        "g++",
        &[&ipc_dir().join("examples/cpp/pitch_damper.cpp")],
        "pitch_damper_rigid",
        &["-std=c++17", "-lattitude_ipc"],
    );
    let service = unique_service("cpp-loop");
    let _server = ProcessGuard::server(&service);
    let out = Command::new(&exe)
        .args([
            "--service",
            &service,
            "--duration",
            "5",
            "--set",
            "omega_x=0",
            "--set",
            "omega_z=0",
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    let last = stdout.lines().last().unwrap();
    let rate: f64 = last
        .strip_prefix("final pitch rate: ")
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    // Five time constants (J_yy / K = 1 s) take the rate to e^-5 of its start.
    assert!(rate.abs() < 0.01 * 0.2 && rate.abs() > 1e-4 * 0.2, "{last}");
    // A wrong name is an error in one sentence, not a crash.
    let out = Command::new(&exe)
        .args(["--service", &service, "--control", "no_such_input", "--duration", "0.1"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("no input named no_such_input."),
        "{stderr}"
    );
}

/// The raw calls send a request as it is and copy the whole response out, whatever
/// its status; only a NULL pointer or a transport failure makes them return nonzero.
#[test]
fn the_raw_calls_copy_every_response_out_and_refuse_null_pointers() {
    let service = unique_service("c-raw");
    let _server = ProcessGuard::server(&service);
    let client = c_client(&service);
    let mut err = no_error();

    let mut create = Box::new(ControlRequest::new(ControlKind::Create));
    create.model = encode_name("RigidSpacecraft").unwrap();
    let mut created = Box::new(ControlResponse::answering(&create));
    assert_eq!(
        unsafe { attitude_client_raw_control(client, &*create, &mut *created, &mut err) },
        0
    );
    assert_eq!(created.status, Status::Ok as u32, "{}", created.message());
    assert!(created.handle != 0 && created.n_values as usize == created.n_variables());

    let mut step = StepRequest::new(StepKind::Step);
    step.handle = created.handle;
    step.h_s = 0.01;
    let mut stepped = StepResponse::answering(&step);
    assert_eq!(
        unsafe { attitude_client_raw_step(client, &step, &mut stepped, &mut err) },
        0
    );
    assert_eq!(stepped.status, Status::Ok as u32, "{}", stepped.message());
    assert_eq!((stepped.handle, stepped.t_s), (created.handle, 0.01));
    // A refusal is a response like any other: copied out, with status 0 returned.
    step.version = PROTOCOL_VERSION + 1;
    assert_eq!(
        unsafe { attitude_client_raw_step(client, &step, &mut stepped, &mut err) },
        0
    );
    assert_eq!(stepped.status, Status::WrongVersion as u32);
    assert!(
        stepped
            .message()
            .starts_with(&format!("The request has protocol version {}", PROTOCOL_VERSION + 1)),
        "{}",
        stepped.message()
    );

    let null_step = unsafe { attitude_client_raw_step(client, std::ptr::null(), &mut stepped, &mut err) };
    assert_eq!(
        (null_step, err.status),
        (ATTITUDE_ERROR_ARGUMENT, ATTITUDE_ERROR_ARGUMENT)
    );
    let null_control =
        unsafe { attitude_client_raw_control(client, &*create, std::ptr::null_mut(), std::ptr::null_mut()) };
    assert_eq!(null_control, ATTITUDE_ERROR_ARGUMENT);
    unsafe { attitude_client_free(client) };
}

/// A call on a freed plant or client, and a second free, answered "in use by another
/// thread" (reading freed memory); they are refused with a sentence saying the object
/// was freed, and nothing happens.
#[test]
fn a_freed_object_is_refused_as_freed_and_a_second_free_is_detected() {
    let service = unique_service("c-freed");
    let _server = ProcessGuard::server(&service);
    let client = c_client(&service);
    let mut err = no_error();
    let model = c"RigidSpacecraft";
    let mut plant = std::ptr::null_mut();
    let s = unsafe { attitude_plant_create(client, model.as_ptr(), std::ptr::null(), 0, 0.0, &mut plant, &mut err) };
    assert_eq!(s, 0, "{}", message(&err));
    let u = [0.0; 3];
    assert_eq!(
        unsafe { attitude_plant_step(client, plant, u.as_ptr(), 3, 0.01, &mut err) },
        0
    );

    assert_eq!(unsafe { attitude_plant_free(plant) }, 0);
    let s = unsafe { attitude_plant_step(client, plant, u.as_ptr(), 3, 0.01, &mut err) };
    assert_eq!((s, err.status), (ATTITUDE_ERROR_ARGUMENT, ATTITUDE_ERROR_ARGUMENT));
    assert!(
        message(&err).starts_with("The plant was freed (attitude_plant_free)"),
        "{}",
        message(&err)
    );
    assert!(attitude_plant_time(plant).is_nan());
    assert_eq!(attitude_plant_count(plant, 1), 0);
    assert_eq!(
        unsafe { attitude_plant_free(plant) },
        ATTITUDE_ERROR_ARGUMENT,
        "a double free"
    );

    assert_eq!(unsafe { attitude_client_free(client) }, 0);
    let s = unsafe { attitude_plant_create(client, model.as_ptr(), std::ptr::null(), 0, 0.0, &mut plant, &mut err) };
    assert_eq!(s, ATTITUDE_ERROR_ARGUMENT);
    assert!(plant.is_null());
    assert!(
        message(&err).starts_with("The client was freed (attitude_client_free)"),
        "{}",
        message(&err)
    );
    assert_eq!(
        unsafe { attitude_client_free(client) },
        ATTITUDE_ERROR_ARGUMENT,
        "a double free"
    );
    // A pointer that never was an object, but points to readable memory, is told apart.
    let junk = [0u64; 8];
    let s = unsafe {
        attitude_plant_get_outputs(
            junk.as_ptr() as *mut attitude_client,
            junk.as_ptr() as *mut attitude_plant,
            &mut err,
        )
    };
    assert_eq!(s, ATTITUDE_ERROR_ARGUMENT);
    assert!(message(&err).contains("not a live client"), "{}", message(&err));
}

#[test]
fn a_plant_is_attached_by_its_handle_and_no_plant_is_refused_with_the_servers_status() {
    let service = unique_service("c-attach");
    let _server = ProcessGuard::server(&service);
    let client = c_client(&service);
    let mut err = no_error();
    let model = c"RigidSpacecraft";
    let omega = attitude_named_value {
        name: c"omega_z".as_ptr(),
        value: 0.4,
    };
    let (mut created, mut attached) = (std::ptr::null_mut(), std::ptr::null_mut());
    let s = unsafe { attitude_plant_create(client, model.as_ptr(), &omega, 1, 0.0, &mut created, &mut err) };
    assert_eq!(s, 0, "{}", message(&err));
    let u = [0.5, 0.0, -0.5];
    assert_eq!(
        unsafe { attitude_plant_step(client, created, u.as_ptr(), 3, 0.1, &mut err) },
        0
    );
    let handle = attitude_plant_handle(created);
    assert_ne!(handle, 0);
    assert_eq!(attitude_plant_handle(std::ptr::null()), 0);

    let s = unsafe { attitude_plant_attach(client, handle, model.as_ptr(), &mut attached, &mut err) };
    assert_eq!(s, 0, "{}", message(&err));
    let n_all = attitude_plant_count(created, 4);
    assert_eq!(attitude_plant_count(attached, 5), attitude_plant_count(created, 5));
    let outputs = |p| unsafe { std::slice::from_raw_parts(attitude_plant_outputs(p), n_all) }.to_vec();
    assert_eq!(outputs(attached), outputs(created));
    assert_eq!(
        attitude_plant_time(attached).to_bits(),
        attitude_plant_time(created).to_bits()
    );
    // The attached object steps the same plant: the creator's object is then behind.
    assert_eq!(
        unsafe { attitude_plant_step(client, attached, u.as_ptr(), 3, 0.1, &mut err) },
        0
    );
    let s = unsafe { attitude_plant_step(client, created, u.as_ptr(), 3, 0.1, &mut err) };
    assert_eq!(s, Status::WrongStartTime as i32, "{}", message(&err));
    assert_eq!(outputs(attached), outputs(created), "resynced to where the plant is");

    let mut none = std::ptr::null_mut();
    let s = unsafe { attitude_plant_attach(client, handle ^ 2, model.as_ptr(), &mut none, &mut err) };
    assert_eq!(s, Status::UnknownPlant as i32, "{}", message(&err));
    assert!(none.is_null());
    let s = unsafe { attitude_plant_attach(client, handle, std::ptr::null(), &mut none, &mut err) };
    assert_eq!((s, err.status), (ATTITUDE_ERROR_ARGUMENT, ATTITUDE_ERROR_ARGUMENT));
    assert!(message(&err).contains("model name is NULL"), "{}", message(&err));
    let s = unsafe { attitude_plant_attach(client, handle, c"NoSuchModel".as_ptr(), &mut none, &mut err) };
    assert_eq!(s, Status::UnknownModel as i32, "{}", message(&err));
    unsafe {
        attitude_plant_free(attached);
        attitude_plant_free(created);
        attitude_client_free(client);
    }
}
