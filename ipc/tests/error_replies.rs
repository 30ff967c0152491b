//! Malformed and hostile requests, for every catalog model: each gets an error reply
//! with a status and one sentence naming the problem, the plant stays exactly as it
//! was (it keeps stepping like an in-process twin that never saw the bad request),
//! and the server stays up. Several clients with several plants each, interleaved,
//! each get exactly the in-process result.

mod common;

use attitude::models::CATALOG;
use attitude_ipc::payload::{
    ControlKind, ControlRequest, MAX_BULK_VALUES, MAX_OVERRIDES, NamedValue, PROTOCOL_VERSION, Status, StepKind,
    StepRequest, encode_name,
};
use attitude_ipc::{PlantClient, PlantHandle, PlantSpec, Rejection, RequestError};
use common::{ProcessGuard, assert_bits_equal, reference_plant, unique_service};

/// Checks a refusal has the status and a message that is one capitalised sentence.
fn check(r: Rejection, status: Status, what: &str) {
    assert_eq!(r.status(), Some(status), "{what}: {r}");
    let m = r.message();
    assert!(
        m.len() > 10 && m.ends_with('.') && !m.ends_with(".."),
        "{what}: message {m:?} is not a sentence"
    );
    assert!(
        m.chars().next().unwrap().is_uppercase(),
        "{what}: message {m:?} does not start a sentence"
    );
    assert!(!m.contains(". "), "{what}: message {m:?} is more than one sentence");
}

fn refused<T: std::fmt::Debug>(r: Result<T, RequestError>) -> Rejection {
    match r {
        Err(RequestError::Rejected(rej)) => rej,
        other => panic!("expected a refusal, got {other:?}"),
    }
}

fn raw_create(model: &[u8]) -> ControlRequest {
    let mut r = ControlRequest::new(ControlKind::Create);
    r.model[..model.len()].copy_from_slice(model);
    r
}

#[test]
fn hostile_requests_get_error_replies_and_leave_plant_and_server_alive() {
    let service = unique_service("errors");
    let _server = ProcessGuard::server(&service);
    let mut client = PlantClient::connect(&service).expect("connects");
    let mut other = PlantClient::connect(&service).expect("connects");

    check(
        refused(client.create_plant(&PlantSpec::model("NoSuchModel"))),
        Status::UnknownModel,
        "unknown model",
    );
    let r = client.raw_control(&raw_create(b"\xffRigid")).unwrap();
    check(
        Rejection::new(r.status, &r.message),
        Status::InvalidArgument,
        "model name not UTF-8",
    );
    for entry in CATALOG {
        let d = entry.description;
        let n_in = d.inputs.len();
        check(
            refused(client.create_plant(&PlantSpec::model(d.name).with("no_such_variable", 1.0))),
            Status::UnknownVariable,
            "unknown variable",
        );
        if let Some(out) = d.outputs.first() {
            check(
                refused(client.create_plant(&PlantSpec::model(d.name).with(out.name, 1.0))),
                Status::UnknownVariable,
                "output set",
            );
        }
        let p = d.parameters[0].name;
        check(
            refused(client.create_plant(&PlantSpec::model(d.name).with(p, f64::NAN))),
            Status::InvalidArgument,
            "NaN value",
        );
        let short = vec![0.0; d.states.len() - 1];
        check(
            refused(client.create_plant(&PlantSpec {
                initial_state: Some(&short),
                ..PlantSpec::model(d.name)
            })),
            Status::InvalidArgument,
            "short initial state",
        );
        for rtol in [-1.0, f64::INFINITY] {
            check(
                refused(client.create_plant(&PlantSpec {
                    rtol: Some(rtol),
                    ..PlantSpec::model(d.name)
                })),
                Status::InvalidArgument,
                "bad tolerance",
            );
        }
        check(
            refused(client.create_plant(&PlantSpec {
                rtol: Some(1e-300),
                ..PlantSpec::model(d.name)
            })),
            Status::TooMuchWork,
            "absurd tolerance",
        );
        let mut bad_name = raw_create(d.name.as_bytes());
        bad_name.overrides[0] = NamedValue {
            name: encode_name(p).unwrap(),
            value: 1.0,
        };
        bad_name.overrides[0].name[p.len()] = 0xc3;
        bad_name.n_overrides = 1;
        let r = client.raw_control(&bad_name).unwrap();
        check(
            Rejection::new(r.status, &r.message),
            Status::InvalidArgument,
            "variable name not UTF-8",
        );
        let mut past = raw_create(d.name.as_bytes());
        past.n_overrides = MAX_OVERRIDES as u32 + 1;
        let r = client.raw_control(&past).unwrap();
        check(
            Rejection::new(r.status, &r.message),
            Status::InvalidArgument,
            "override count past the array",
        );
        past.n_overrides = 0;
        past.n_values = MAX_BULK_VALUES as u32 * 2;
        let r = client.raw_control(&past).unwrap();
        check(
            Rejection::new(r.status, &r.message),
            Status::InvalidArgument,
            "value count past the array",
        );

        // A good plant, and its in-process twin that never sees a bad request.
        let mut plant = client
            .create_plant(&PlantSpec::model(d.name))
            .expect("a good create works");
        let (mut twin, y0) = reference_plant(d.name, &[]);
        assert_bits_equal("initial outputs", plant.outputs(), &y0);
        let mut y = y0.clone();
        let good = |k: usize| (0..n_in).map(|i| 0.01 * ((k + i) as f64).sin()).collect::<Vec<f64>>();
        let with = |i: usize, v: f64| (0..n_in).map(|j| if j == i { v } else { 0.0 }).collect::<Vec<f64>>();
        for k in 0..3 {
            if n_in > 0 {
                check(
                    refused(client.step(&mut plant, &with(n_in - 1, f64::NAN), 0.01)),
                    Status::InvalidArgument,
                    "NaN input",
                );
                check(
                    refused(client.step(&mut plant, &with(0, f64::NEG_INFINITY), 0.01)),
                    Status::InvalidArgument,
                    "inf input",
                );
            }
            for h in [0.0, -0.01, f64::NAN, f64::INFINITY] {
                check(
                    refused(client.step(&mut plant, &good(k), h)),
                    Status::InvalidArgument,
                    "bad h",
                );
            }
            check(
                refused(client.step(&mut plant, &good(k), 1e9)),
                Status::TooMuchWork,
                "absurd h",
            );
            check(
                refused(client.step(&mut plant, &vec![0.0; n_in + 1], 0.01)),
                Status::InvalidArgument,
                "one input too many",
            );
            // A foreign client cannot step, save, reset or destroy it, nor tell it exists.
            let mut stolen = plant.clone();
            check(
                refused(other.step(&mut stolen, &good(k), 0.01)),
                Status::UnknownPlant,
                "foreign step",
            );
            check(refused(other.save(&stolen)), Status::UnknownPlant, "foreign save");
            check(refused(other.reset(&mut stolen)), Status::UnknownPlant, "foreign reset");
            check(refused(other.destroy(stolen)), Status::UnknownPlant, "foreign destroy");
            // A good step after all that equals the twin's.
            let u = good(k);
            let got = client.step(&mut plant, &u, 0.01).expect("a good step works").to_vec();
            twin.set_inputs(&u).unwrap();
            twin.step(0.01).unwrap();
            twin.all_outputs(&mut y);
            assert_bits_equal(&format!("{} step {k}", d.name), &got, &y);
        }
        // Requests a well-behaved client would not send.
        let mut raw = StepRequest::new(StepKind::Step);
        raw.handle = 987_654;
        raw.h_s = 0.01;
        let r = client.raw_step(&raw).unwrap();
        check(
            Rejection::new(r.status, &r.message),
            Status::UnknownPlant,
            "unknown handle",
        );
        raw.handle = plant.handle();
        raw.version = PROTOCOL_VERSION + 1;
        let r = client.raw_step(&raw).unwrap();
        check(
            Rejection::new(r.status, &r.message),
            Status::WrongVersion,
            "wrong version",
        );
        raw.version = PROTOCOL_VERSION;
        raw.kind = 77;
        let r = client.raw_step(&raw).unwrap();
        check(
            Rejection::new(r.status, &r.message),
            Status::UnknownKind,
            "unknown kind",
        );
        raw.kind = StepKind::Step as u32;
        raw.n_inputs = 1000;
        let r = client.raw_step(&raw).unwrap();
        check(
            Rejection::new(r.status, &r.message),
            Status::InvalidArgument,
            "input count past the array",
        );
        let mut bad_snapshot = client.save(&plant).unwrap();
        bad_snapshot.words[7] = f64::from_bits(bad_snapshot.words[7].to_bits() ^ 0x10);
        check(
            refused(client.restore(&mut plant, &bad_snapshot)),
            Status::InvalidSnapshot,
            "damaged snapshot",
        );

        let got = client.step(&mut plant, &good(9), 0.01).expect("still works").to_vec();
        twin.set_inputs(&good(9)).unwrap();
        twin.step(0.01).unwrap();
        twin.all_outputs(&mut y);
        assert_bits_equal("after raw requests", &got, &y);
        let stale = plant.clone();
        client.destroy(plant).unwrap();
        check(refused(client.destroy(stale)), Status::UnknownPlant, "destroyed plant");
    }
}

#[test]
fn several_clients_with_several_plants_interleaved_match_in_process() {
    let service = unique_service("multi");
    let _server = ProcessGuard::server(&service);
    const CLIENTS: usize = 3;
    const STEPS: usize = 100;
    let workers: Vec<_> = (0..CLIENTS)
        .map(|c| {
            let service = service.clone();
            std::thread::spawn(move || {
                let mut client = PlantClient::connect(&service).expect("connects");
                // Every catalog model, with a parameter nudged per client.
                let specs: Vec<(&str, Vec<(&str, f64)>)> = CATALOG
                    .iter()
                    .map(|e| {
                        // A Real parameter nudged by 1 % per client, where the nudge stays
                        // admissible (Integer and Boolean ones keep their values).
                        let nudged = e.description.parameters.iter().find_map(|p| {
                            let v = p.start * (1.0 + 0.01 * c as f64);
                            (p.ty == attitude::model::VariableType::Real && p.start != 0.0 && p.check_value(v).is_ok())
                                .then_some((p.name, v))
                        });
                        (e.description.name, nudged.into_iter().collect())
                    })
                    .collect();
                let mut remote: Vec<PlantHandle> = specs
                    .iter()
                    .map(|(m, o)| {
                        client
                            .create_plant(&PlantSpec {
                                model: m,
                                overrides: o.clone(),
                                ..PlantSpec::default()
                            })
                            .expect("creates")
                    })
                    .collect();
                let mut local: Vec<_> = specs.iter().map(|(m, o)| reference_plant(m, o)).collect();
                for k in 0..STEPS {
                    for (p, plant) in remote.iter_mut().enumerate() {
                        let n_in = plant.layout().n_inputs();
                        let u: Vec<f64> = (0..n_in).map(|i| 0.01 * ((k + i + c) as f64 * 0.1).sin()).collect();
                        let h = if k % 3 == 0 { 0.02 } else { 0.01 };
                        let got = client.step(plant, &u, h).expect("steps").to_vec();
                        let (twin, y) = &mut local[p];
                        twin.set_inputs(&u).unwrap();
                        twin.step(h).unwrap();
                        twin.all_outputs(y);
                        assert_bits_equal(&format!("client {c} plant {p} step {k}"), &got, y);
                    }
                }
                let handles: Vec<u64> = remote.iter().map(PlantHandle::handle).collect();
                for plant in remote {
                    client.destroy(plant).expect("destroys");
                }
                handles
            })
        })
        .collect();
    let mut handles: Vec<u64> = workers
        .into_iter()
        .flat_map(|w| w.join().expect("a client thread passed"))
        .collect();
    let n = handles.len();
    handles.sort_unstable();
    handles.dedup();
    assert_eq!(handles.len(), n, "handles are unique across clients");
}
