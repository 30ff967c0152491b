//! Bad requests get an error reply with a status and one sentence, leave the plant
//! unchanged, and never stop the server; several clients with several plants each,
//! interleaved, each get exactly the in-process result.

mod common;

use attitude_ipc::payload::{PROTOCOL_VERSION, PlantRequest, RequestKind, Status};
use attitude_ipc::{CreateError, PlantClient, PlantHandle, PlantSpec, Rejection, StepError};
use common::{ProcessGuard, assert_bits_equal, reference_plant, unique_service};

const MODEL: &str = "RigidSpacecraft";

/// Checks a rejection has the status and a message that is one capitalised sentence.
fn check(rejection: Rejection, status: Status, what: &str) {
    assert_eq!(rejection.status(), Some(status), "{what}: {rejection}");
    let m = rejection.message();
    assert!(m.len() > 10 && m.ends_with('.'), "{what}: message {m:?} is not a sentence");
    assert!(m.chars().next().unwrap().is_uppercase(), "{what}: message {m:?} does not start a sentence");
    assert!(!m.contains(". "), "{what}: message {m:?} is more than one sentence");
}

fn rejected_create(r: Result<PlantHandle, CreateError>) -> Rejection {
    match r {
        Err(CreateError::Rejected(rej)) => rej,
        other => panic!("expected a rejection, got {other:?}"),
    }
}

fn rejected_step(r: Result<&[f64], StepError>) -> Rejection {
    match r {
        Err(StepError::Rejected(rej)) => rej,
        other => panic!("expected a rejection, got {other:?}"),
    }
}

#[test]
fn bad_requests_get_error_replies_and_leave_plant_and_server_alive() {
    let service = unique_service("errors");
    let _server = ProcessGuard::server(&service);
    let mut client = PlantClient::connect(&service).expect("connects");

    // Creation errors: nothing is created, the server carries on.
    check(rejected_create(client.create_plant("NoSuchModel", &[], None)), Status::UnknownModel, "unknown model");
    check(
        rejected_create(client.create_plant(MODEL, &[("J_xx", 0.0), ("J_yy", 0.0), ("J_zz", 0.0)], None)),
        Status::InvalidParameters,
        "singular inertia",
    );
    check(
        rejected_create(client.create_plant(MODEL, &[("J_xx", -4000.0)], None)),
        Status::InvalidParameters,
        "negative moment of inertia",
    );
    check(
        rejected_create(client.create_plant(MODEL, &[("q1", 0.0), ("q2", 0.0), ("q3", 0.0), ("q4", 0.0)], None)),
        Status::InvalidState,
        "zero quaternion",
    );
    check(
        rejected_create(client.create_plant(MODEL, &[("no_such_variable", 1.0)], None)),
        Status::UnknownVariable,
        "unknown variable",
    );
    check(
        rejected_create(client.create_plant(MODEL, &[("T_rot", 1.0)], None)),
        Status::UnknownVariable,
        "output override",
    );
    check(
        rejected_create(client.create_plant(MODEL, &[("omega_x", f64::NAN)], None)),
        Status::InvalidArgument,
        "NaN override",
    );
    check(
        rejected_create(client.create_plant(MODEL, &[], Some(&[0.0; 3]))),
        Status::InvalidArgument,
        "short initial state",
    );
    let spec = PlantSpec { model: MODEL, rtol: Some(-1.0), ..PlantSpec::default() };
    check(rejected_create(client.create_plant_with(&spec)), Status::InvalidArgument, "negative tolerance");

    // A good plant, and its in-process twin that never sees a bad request.
    let overrides = [("omega_x", 0.01), ("J_xy", 10.0)];
    let mut plant = client.create_plant(MODEL, &overrides, None).expect("a good create works");
    let (mut twin, y0) = reference_plant(MODEL, &overrides);
    assert_bits_equal("initial outputs", plant.outputs(), &y0);
    let mut y = y0.clone();
    let good = |k: usize| [0.5 * (k as f64).sin(), -1.0, 0.25 * k as f64];

    for k in 0..6 {
        // Every bad step is refused and changes nothing.
        check(
            rejected_step(client.step(&mut plant, &[f64::NAN, 0.0, 0.0], 0.01)),
            Status::InvalidArgument,
            "NaN input",
        );
        check(
            rejected_step(client.step(&mut plant, &[f64::INFINITY, 0.0, 0.0], 0.01)),
            Status::InvalidArgument,
            "inf input",
        );
        check(rejected_step(client.step(&mut plant, &[0.0, 0.0, 0.0], 0.0)), Status::InvalidArgument, "h = 0");
        check(rejected_step(client.step(&mut plant, &[0.0, 0.0, 0.0], -0.01)), Status::InvalidArgument, "h < 0");
        check(rejected_step(client.step(&mut plant, &[0.0, 0.0, 0.0], f64::NAN)), Status::InvalidArgument, "h NaN");
        check(rejected_step(client.step(&mut plant, &[0.0, 0.0], 0.01)), Status::InvalidArgument, "two inputs");
        check(rejected_step(client.step(&mut plant, &[0.0; 4], 0.01)), Status::InvalidArgument, "four inputs");
        // A good step after all that equals the twin's.
        let u = good(k);
        let got = client.step(&mut plant, &u, 0.01).expect("a good step works").to_vec();
        twin.set_inputs(&u).unwrap();
        twin.step(0.01).unwrap();
        twin.all_outputs(&mut y);
        assert_bits_equal(&format!("step {k}"), &got, &y);
        assert_eq!(plant.time_s(), twin.time());
    }

    // Requests a well-behaved client would not send.
    let mut raw = PlantRequest::new(RequestKind::Step);
    raw.plant_id = 987_654;
    raw.h_s = 0.01;
    raw.n_values = 3;
    let r = client.raw_request(&raw).unwrap();
    check(Rejection::of(&r), Status::UnknownPlant, "unknown plant id");
    raw.plant_id = plant.id();
    raw.version = PROTOCOL_VERSION + 1;
    let r = client.raw_request(&raw).unwrap();
    check(Rejection::of(&r), Status::WrongVersion, "wrong version");
    raw.version = PROTOCOL_VERSION;
    raw.kind = 77;
    check(Rejection::of(&client.raw_request(&raw).unwrap()), Status::UnknownKind, "unknown kind");
    raw.kind = RequestKind::Step as u32;
    raw.n_values = 1000;
    check(Rejection::of(&client.raw_request(&raw).unwrap()), Status::InvalidArgument, "count past the array");
    let mut raw_create = PlantRequest::new(RequestKind::CreatePlant);
    raw_create.model[..MODEL.len()].copy_from_slice(MODEL.as_bytes());
    raw_create.n_overrides = 1000;
    check(
        Rejection::of(&client.raw_request(&raw_create).unwrap()),
        Status::InvalidArgument,
        "override count past the array",
    );

    // Still the same plant, still stepping like its twin.
    let got = client.step(&mut plant, &good(9), 0.01).expect("still works").to_vec();
    twin.set_inputs(&good(9)).unwrap();
    twin.step(0.01).unwrap();
    twin.all_outputs(&mut y);
    assert_bits_equal("after raw requests", &got, &y);

    // Describe, destroy, and a destroyed plant is unknown.
    let described = client.describe(MODEL, 0).unwrap();
    assert!(described.message().starts_with("J_xx\tkg.m2\t"), "{}", described.message());
    assert_eq!((described.n_inputs, described.n_states), (3, 7));
    let id = plant.id();
    let mut stale = plant.clone();
    client.destroy_plant(plant).unwrap();
    let rej = rejected_step(client.step(&mut stale, &[0.0; 3], 0.01));
    check(rej, Status::UnknownPlant, "destroyed plant");
    assert!(rej.message().contains(&id.to_string()));
}

#[test]
fn several_clients_with_several_plants_interleaved_match_in_process() {
    let service = unique_service("multi");
    let _server = ProcessGuard::server(&service);
    const CLIENTS: usize = 3;
    const PLANTS: usize = 2;
    const STEPS: usize = 150;
    let workers: Vec<_> = (0..CLIENTS)
        .map(|c| {
            let service = service.clone();
            std::thread::spawn(move || {
                let mut client = PlantClient::connect(&service).expect("connects");
                let overrides: Vec<Vec<(&str, f64)>> = (0..PLANTS)
                    .map(|p| {
                        vec![
                            ("omega_x", 0.05 * (c + 1) as f64),
                            ("omega_z", -0.1 * (p + 1) as f64),
                            ("J_zz", 8000.0 + 100.0 * p as f64),
                        ]
                    })
                    .collect();
                let mut remote: Vec<PlantHandle> =
                    overrides.iter().map(|o| client.create_plant(MODEL, o, None).expect("creates")).collect();
                let mut local: Vec<_> = overrides.iter().map(|o| reference_plant(MODEL, o)).collect();
                for k in 0..STEPS {
                    for p in 0..PLANTS {
                        let u = [(k as f64 * 0.1 + c as f64).sin() * 10.0, p as f64 - 0.5, (k % 7) as f64];
                        let h = if k % 3 == 0 { 0.02 } else { 0.01 };
                        let got = client.step(&mut remote[p], &u, h).expect("steps").to_vec();
                        let (twin, y) = &mut local[p];
                        twin.set_inputs(&u).unwrap();
                        twin.step(h).unwrap();
                        twin.all_outputs(y);
                        assert_bits_equal(&format!("client {c} plant {p} step {k}"), &got, y);
                    }
                }
                let ids: Vec<u64> = remote.iter().map(PlantHandle::id).collect();
                for plant in remote {
                    client.destroy_plant(plant).expect("destroys");
                }
                ids
            })
        })
        .collect();
    let mut ids: Vec<u64> = workers.into_iter().flat_map(|w| w.join().expect("a client thread passed")).collect();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), CLIENTS * PLANTS, "plant ids are unique across clients");
}
