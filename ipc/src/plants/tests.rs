//! The protocol's meaning, transport-free, for every catalog model.

use super::*;
use crate::payload::{NAME_LEN, NamedValue, decode_name, encode_name, message_str};
use attitude::integrator::Method;
use attitude::models;
use attitude::models::CATALOG;

const ALICE: u128 = 7;
const MALLORY: u128 = 8;

fn create_request(model: &str, overrides: &[(&str, f64)]) -> ControlRequest {
    let mut r = ControlRequest::new(ControlKind::Create);
    r.model = encode_name(model).unwrap();
    for (i, (n, v)) in overrides.iter().enumerate() {
        r.overrides[i] = NamedValue {
            name: encode_name(n).unwrap(),
            value: *v,
        };
    }
    r.n_overrides = overrides.len() as u32;
    r
}

fn control(table: &mut PlantTable, owner: u128, r: &ControlRequest) -> Box<ControlResponse> {
    let mut resp = Box::new(ControlResponse::answering(r));
    table.handle_control(owner, r, &mut resp);
    resp
}

fn step(table: &mut PlantTable, owner: u128, handle: u64, inputs: &[f64], h: f64) -> StepResponse {
    let mut r = StepRequest::new(StepKind::Step);
    r.handle = handle;
    // From where the plant is, as a client that has its last reply sends it.
    r.t_start_s = table.plants.get(&handle).map_or(0.0, |e| e.plant.time());
    r.h_s = h;
    r.n_inputs = inputs.len() as u32;
    r.inputs[..inputs.len()].copy_from_slice(inputs);
    let mut resp = StepResponse::answering(&r);
    table.handle_step(owner, &r, &mut resp);
    resp
}

fn ok<T>(status: u32, message: &str, value: T) -> T {
    assert_eq!(Status::from_code(status), Some(Status::Ok), "{message}");
    value
}

/// Inputs that change every step, scaled to nothing in particular (generic).
fn inputs_for(d: &ModelDescription, k: usize) -> Vec<f64> {
    (0..d.inputs.len())
        .map(|i| 0.01 * ((k + 3 * i) as f64 * 0.37).sin())
        .collect()
}

fn a_reference(model: &str) -> Box<dyn Plant> {
    let mut p = models::create_plant(model).unwrap().unwrap();
    p.apply_parameters().unwrap();
    let mut y = vec![0.0; p.description().states.len() + p.description().outputs.len()];
    p.all_outputs(&mut y);
    p
}

#[test]
fn every_model_steps_like_in_process_and_its_layout_is_in_the_one_group_order() {
    for entry in CATALOG {
        let d = entry.description;
        let mut table = PlantTable::new(Limits::default());
        let created = control(&mut table, ALICE, &create_request(d.name, &[]));
        ok(created.status, created.message(), ());
        let names: Vec<&str> = created.names[..created.n_variables()]
            .iter()
            .map(|n| decode_name(n).unwrap())
            .collect();
        let want: Vec<&str> = d.variables().map(|p| p.variable.name).collect();
        assert_eq!(names, want, "{}", d.name);
        let types: Vec<u8> = d.variables().map(|p| type_code(p.variable.ty)).collect();
        assert_eq!(&created.types[..types.len()], &types[..], "{}", d.name);
        let mut reference = a_reference(d.name);
        let n_out = d.states.len() + d.outputs.len();
        let mut y = vec![0.0; n_out];
        for k in 0..50 {
            let u = inputs_for(d, k);
            let got = step(&mut table, ALICE, created.handle, &u, 0.01);
            ok(got.status, got.message(), ());
            reference.set_inputs(&u).unwrap();
            reference.step(0.01).unwrap();
            reference.all_outputs(&mut y);
            let same = got.outputs().iter().zip(&y).all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same && got.outputs().len() == n_out, "{} step {k}", d.name);
        }
    }
}

#[test]
fn handles_are_unguessable_and_belong_to_their_owner() {
    let mut table = PlantTable::new(Limits::default());
    let model = CATALOG[0].description.name;
    let a = control(&mut table, ALICE, &create_request(model, &[])).handle;
    let b = control(&mut table, ALICE, &create_request(model, &[])).handle;
    assert!((a ^ b) >> 32 != 0 && a.wrapping_sub(b) > 1000, "{a:#x} {b:#x}");
    let n_in = CATALOG[0].description.inputs.len();
    let foreign = step(&mut table, MALLORY, a, &vec![0.0; n_in], 0.01);
    let unknown = step(&mut table, MALLORY, 12345, &vec![0.0; n_in], 0.01);
    assert_eq!(foreign.status, Status::UnknownPlant as u32);
    // A foreign handle is answered exactly like a missing one, but for the number.
    assert_eq!(
        foreign.message().replace(&format!("{a:#x}"), "H"),
        unknown.message().replace("0x3039", "H")
    );
    let mut destroy = ControlRequest::new(ControlKind::Destroy);
    destroy.handle = a;
    assert_eq!(
        control(&mut table, MALLORY, &destroy).status,
        Status::UnknownPlant as u32
    );
    assert_eq!(table.len(), 2);
    assert_eq!(control(&mut table, ALICE, &destroy).status, Status::Ok as u32);
    assert_eq!(table.release_orphans(|o| o != ALICE), 1);
    assert!(table.is_empty());
}

#[test]
fn quota_step_bound_and_tolerance_bound_are_refused_with_a_sentence() {
    let limits = Limits {
        max_plants: 3,
        max_plants_per_client: 2,
        ..Limits::default()
    };
    let mut table = PlantTable::new(limits);
    let d = CATALOG[0].description;
    let h = control(&mut table, ALICE, &create_request(d.name, &[])).handle;
    control(&mut table, ALICE, &create_request(d.name, &[]));
    let r = control(&mut table, ALICE, &create_request(d.name, &[]));
    assert_eq!(r.status, Status::TooManyPlants as u32);
    assert_eq!(
        r.message(),
        "This client already holds its share of 2 plants; destroy one first."
    );
    control(&mut table, MALLORY, &create_request(d.name, &[]));
    let r = control(&mut table, MALLORY, &create_request(d.name, &[]));
    assert_eq!(
        r.message(),
        "The server already holds its maximum of 3 plants; destroy one first."
    );
    let r = step(&mut table, ALICE, h, &inputs_for(d, 0), 1e5);
    assert_eq!(r.status, Status::TooMuchWork as u32);
    assert!(
        r.message().contains("1e5 s") || r.message().contains("100000 s"),
        "{}",
        r.message()
    );
    assert!(r.message().contains("limit of 10 s"), "{}", r.message());
    let mut tight = create_request(d.name, &[]);
    tight.rtol = 1e-300;
    table.release_orphans(|_| false);
    let r = control(&mut table, ALICE, &tight);
    assert_eq!(r.status, Status::TooMuchWork as u32);
    assert_eq!(
        r.message(),
        "The tolerance 1e-300 is tighter than this server's limit of 1e-14."
    );
}

#[test]
fn a_name_that_is_not_utf8_is_an_invalid_argument() {
    let mut table = PlantTable::new(Limits::default());
    let d = CATALOG[0].description;
    let mut r = create_request(d.name, &[]);
    r.model[d.name.len()] = 0xff;
    assert_eq!(control(&mut table, ALICE, &r).status, Status::InvalidArgument as u32);
    let mut r = create_request(d.name, &[(d.parameters[0].name, d.parameters[0].start)]);
    r.overrides[0].name[d.parameters[0].name.len()] = 0xff;
    let resp = control(&mut table, ALICE, &r);
    assert_eq!(resp.status, Status::InvalidArgument as u32, "{}", resp.message());
    assert!(table.is_empty());
}

#[test]
fn a_snapshot_continues_bit_for_bit_here_and_in_another_plant() {
    for entry in CATALOG {
        let d = entry.description;
        let mut table = PlantTable::new(Limits::default());
        let h = control(&mut table, ALICE, &create_request(d.name, &[])).handle;
        for k in 0..7 {
            step(&mut table, ALICE, h, &inputs_for(d, k), 0.01);
        }
        let mut save = ControlRequest::new(ControlKind::Save);
        save.handle = h;
        let saved = control(&mut table, ALICE, &save);
        ok(saved.status, saved.message(), ());
        let run = |table: &mut PlantTable, handle: u64| -> Vec<Vec<u64>> {
            (7..30)
                .map(|k| {
                    step(table, ALICE, handle, &inputs_for(d, k), 0.013)
                        .outputs()
                        .iter()
                        .map(|v| v.to_bits())
                        .collect()
                })
                .collect()
        };
        let first = run(&mut table, h);
        let mut restore = ControlRequest::new(ControlKind::Restore);
        restore.handle = h;
        restore.n_values = saved.n_values;
        restore.values[..saved.n_values as usize].copy_from_slice(saved.values());
        ok(control(&mut table, ALICE, &restore).status, "restore", ());
        assert_eq!(run(&mut table, h), first, "{}: restored in place", d.name);
        let other = control(&mut table, ALICE, &create_request(d.name, &[])).handle;
        restore.handle = other;
        ok(control(&mut table, ALICE, &restore).status, "restore elsewhere", ());
        assert_eq!(run(&mut table, other), first, "{}: restored into another plant", d.name);
        // A damaged snapshot is refused and changes nothing.
        restore.values[8] += 1.0;
        let before = step(&mut table, ALICE, other, &[], 0.01).outputs().to_vec();
        let r = control(&mut table, ALICE, &restore);
        assert_eq!(r.status, Status::InvalidSnapshot as u32, "{}", r.message());
        let mut get = StepRequest::new(StepKind::GetOutputs);
        get.handle = other;
        let mut now = StepResponse::answering(&get);
        table.handle_step(ALICE, &get, &mut now);
        assert_eq!(now.outputs(), &before[..]);
    }
}

#[test]
fn reset_returns_to_the_created_state() {
    for entry in CATALOG {
        let d = entry.description;
        let mut table = PlantTable::new(Limits::default());
        let p = d.parameters.first().map(|v| (v.name, v.start * 1.1));
        let overrides: Vec<(&str, f64)> = p.into_iter().collect();
        let created = control(&mut table, ALICE, &create_request(d.name, &overrides));
        let first = step(&mut table, ALICE, created.handle, &inputs_for(d, 1), 0.01)
            .outputs()
            .to_vec();
        step(&mut table, ALICE, created.handle, &inputs_for(d, 2), 0.02);
        let mut reset = ControlRequest::new(ControlKind::Reset);
        reset.handle = created.handle;
        let again = control(&mut table, ALICE, &reset);
        assert_eq!(again.values(), created.values(), "{}", d.name);
        assert_eq!(
            step(&mut table, ALICE, created.handle, &inputs_for(d, 1), 0.01).outputs(),
            &first[..]
        );
    }
}

#[test]
fn a_batch_steps_each_plant_as_a_single_step_would() {
    let d = CATALOG[0].description;
    let mut table = PlantTable::new(Limits::default());
    let mut twin_table = PlantTable::new(Limits::default());
    let handles: Vec<u64> = (0..5)
        .map(|_| control(&mut table, ALICE, &create_request(d.name, &[])).handle)
        .collect();
    let twins: Vec<u64> = (0..5)
        .map(|_| control(&mut twin_table, ALICE, &create_request(d.name, &[])).handle)
        .collect();
    let mut batch = ControlRequest::new(ControlKind::BatchStep);
    batch.n_handles = 5;
    batch.handles[..5].copy_from_slice(&handles);
    batch.h_s = 0.02;
    let mut inputs = Vec::new();
    for k in 0..5 {
        inputs.extend(inputs_for(d, k));
    }
    batch.n_values = inputs.len() as u32;
    batch.values[..inputs.len()].copy_from_slice(&inputs);
    let r = control(&mut table, ALICE, &batch);
    ok(r.status, r.message(), ());
    let n_out = d.states.len() + d.outputs.len();
    for k in 0..5 {
        let single = step(&mut twin_table, ALICE, twins[k], &inputs_for(d, k), 0.02);
        assert_eq!(&r.values()[k * n_out..(k + 1) * n_out], single.outputs());
        assert_eq!(r.times_s[k], single.t_s);
    }
    // A foreign or repeated handle refuses the whole batch and changes nothing.
    batch.start_times_s[..5].fill(r.times_s[0]);
    batch.handles[1] = batch.handles[0];
    assert_eq!(
        control(&mut table, ALICE, &batch).status,
        Status::InvalidArgument as u32
    );
    batch.handles[1] = handles[1];
    assert_eq!(control(&mut table, MALLORY, &batch).status, Status::UnknownPlant as u32);
    let again = control(&mut twin_table, ALICE, &{
        let mut b = batch;
        b.handles[..5].copy_from_slice(&twins);
        b
    });
    assert_eq!(control(&mut table, ALICE, &batch).values(), again.values());
}

#[test]
fn describe_counts_over_the_four_groups_and_flags_a_cut_line() {
    for entry in CATALOG {
        let d = entry.description;
        let mut table = PlantTable::new(Limits::default());
        let all: Vec<_> = d
            .parameters
            .iter()
            .chain(d.inputs)
            .chain(d.states)
            .chain(d.outputs)
            .collect();
        for (i, v) in all.iter().enumerate() {
            let mut r = ControlRequest::new(ControlKind::Describe);
            r.model = encode_name(d.name).unwrap();
            r.index = i as u32;
            let resp = control(&mut table, ALICE, &r);
            ok(resp.status, resp.message(), ());
            assert_eq!(decode_name(&resp.names[0]).unwrap(), v.name);
            assert_eq!(resp.values(), &[v.start, v.min, v.max]);
            assert_eq!(resp.types[0], type_code(v.ty));
            let line = format!("{}\t{}", v.name, v.unit);
            assert!(message_str(&resp.message).starts_with(&line));
            let full = line.len() + v.description.len() + 4 + 9 + 7 > crate::payload::MESSAGE_LEN;
            assert!(resp.truncated == 0 || full, "{} flagged as cut", v.name);
        }
        let mut r = ControlRequest::new(ControlKind::Describe);
        r.model = encode_name(d.name).unwrap();
        r.index = all.len() as u32;
        assert_eq!(control(&mut table, ALICE, &r).status, Status::InvalidArgument as u32);
    }
    let _ = NAME_LEN;
}

#[test]
fn bad_steps_leave_the_plant_unchanged() {
    let d = CATALOG[0].description;
    let mut table = PlantTable::new(Limits::default());
    let h = control(&mut table, ALICE, &create_request(d.name, &[])).handle;
    let mut reference = a_reference(d.name);
    let n_in = d.inputs.len();
    let nan: Vec<f64> = (0..n_in).map(|i| if i == 0 { f64::NAN } else { 0.0 }).collect();
    for (inputs, h_s) in [
        (nan.clone(), 0.01),
        (vec![0.0; n_in], 0.0),
        (vec![0.0; n_in], -1.0),
        (vec![0.0; n_in + 1], 0.01),
    ] {
        let r = step(&mut table, ALICE, h, &inputs, h_s);
        assert_ne!(r.status, Status::Ok as u32);
        assert!(
            r.message().ends_with('.') && !r.message().ends_with(".."),
            "{}",
            r.message()
        );
    }
    let u = inputs_for(d, 3);
    let got = step(&mut table, ALICE, h, &u, 0.01);
    reference.set_inputs(&u).unwrap();
    reference.step(0.01).unwrap();
    let mut y = vec![0.0; d.states.len() + d.outputs.len()];
    reference.all_outputs(&mut y);
    assert_eq!(got.outputs(), &y[..]);
}

#[test]
fn a_model_too_large_for_the_wire_is_named_with_the_limit_it_breaks() {
    let base = *CATALOG[0].description;
    let many = |n: usize| -> &'static [attitude::model::Variable] {
        let v = base.outputs.first().copied().unwrap_or(base.states[0]);
        Box::leak(vec![v.named("x"); n].into_boxed_slice())
    };
    assert!(fits_the_wire(&base).is_ok(), "{}", base.name);
    let cases = [
        (
            ModelDescription {
                inputs: many(MAX_INPUTS + 1),
                ..base
            },
            "a step carries at most 32",
        ),
        (
            ModelDescription {
                outputs: many(MAX_OUTPUTS),
                ..base
            },
            "a step reply carries at most 128",
        ),
        (
            ModelDescription {
                parameters: many(MAX_VARIABLES),
                ..base
            },
            "a layout carries at most 256",
        ),
    ];
    for (d, limit) in cases {
        let why = fits_the_wire(&d).unwrap_err();
        assert!(why.contains(limit), "{why}");
    }
}

/// Refused for their cause: a parameter of 1e300 made a point with an infinite output
/// and was answered StepFailed, as was an angular rate of 1e154 whose square
/// overflows; now the parameters, or the state, are named.
#[test]
fn absurd_parameters_and_states_are_refused_for_their_cause_not_as_a_failed_step() {
    let mut table = PlantTable::new(Limits::default());
    let status = |table: &mut PlantTable, model: &str, name: &str, value: f64| {
        let r = control(table, ALICE, &create_request(model, &[(name, value)]));
        (Status::from_code(r.status), r.message().to_string())
    };
    // The cases found, on the model they were found on.
    let (s, m) = status(&mut table, "RigidSpacecraft", "J_xx", 1e300);
    assert_eq!(s, Some(Status::InvalidParameters), "{m}");
    let (s, m) = status(&mut table, "RigidSpacecraft", "omega_x", 1e154);
    assert_eq!(s, Some(Status::InvalidState), "{m}");
    // Every model: a huge parameter is taken or refused as a parameter, a huge state
    // as a state, never as a step that failed.
    for entry in CATALOG {
        let d = entry.description;
        for p in d.parameters.iter().filter(|p| p.ty == VariableType::Real) {
            let (s, m) = status(&mut table, d.name, p.name, 1e300);
            assert!(
                matches!(
                    s,
                    Some(Status::Ok | Status::InvalidParameters | Status::InvalidArgument)
                ),
                "{} {}: {s:?} {m}",
                d.name,
                p.name
            );
        }
        for x in d.states {
            let (s, m) = status(&mut table, d.name, x.name, 1e154);
            assert!(
                matches!(s, Some(Status::Ok | Status::InvalidState | Status::InvalidArgument)),
                "{} {}: {s:?} {m}",
                d.name,
                x.name
            );
        }
        table = PlantTable::new(Limits::default());
    }
}

/// A snapshot with a tolerance of 0 or -1 was answered TooMuchWork; one at t = 1e20
/// was taken, after which every step was refused; a claimed length of 0xffffffff
/// words was reported as the 4096 the message carries.
#[test]
fn snapshots_no_plant_could_have_saved_are_refused_at_restore_for_their_cause() {
    for entry in CATALOG {
        let d = entry.description;
        let mut table = PlantTable::new(Limits::default());
        let handle = control(&mut table, ALICE, &create_request(d.name, &[])).handle;
        let saved = table.plants[&handle].plant.snapshot();
        let restore = |table: &mut PlantTable, s: &PlantSnapshot, claimed: Option<u32>| {
            let mut r = ControlRequest::new(ControlKind::Restore);
            r.handle = handle;
            r.n_values = snapshot::encode(d, s, &mut r.values) as u32;
            if let Some(n) = claimed {
                r.n_values = n;
            }
            let resp = control(table, ALICE, &r);
            (Status::from_code(resp.status), resp.message().to_string())
        };
        for rtol in [0.0, -1.0] {
            let s = PlantSnapshot {
                method: Method::Dopri5 { rtol },
                ..saved.clone()
            };
            let (status, m) = restore(&mut table, &s, None);
            assert_eq!(status, Some(Status::InvalidSnapshot), "{}: {m}", d.name);
        }
        let far = PlantSnapshot {
            time: 1e20,
            ..saved.clone()
        };
        let (status, m) = restore(&mut table, &far, None);
        assert_eq!(status, Some(Status::InvalidSnapshot), "{}: {m}", d.name);
        assert!(m.contains("1e20 s"), "{m}");
        let (status, m) = restore(&mut table, &saved, Some(u32::MAX));
        assert_eq!(status, Some(Status::InvalidArgument), "{}: {m}", d.name);
        assert!(m.contains("4294967295") && m.contains("at most 4096"), "{m}");
        assert_eq!(table.plants[&handle].plant.snapshot(), saved, "{}", d.name);
        assert_eq!(restore(&mut table, &saved, None).0, Some(Status::Ok));
    }
}

/// A model name with a newline and a terminal escape went raw into the sentence.
#[test]
fn text_a_client_sent_is_quoted_and_escaped_in_the_reply() {
    let mut table = PlantTable::new(Limits::default());
    let r = control(&mut table, ALICE, &create_request("Evil\n\u{1b}[31m", &[]));
    assert_eq!(r.status, Status::UnknownModel as u32);
    assert_eq!(
        r.message(),
        "There is no model named \"Evil\\n\\u{1b}[31m\" in the catalog."
    );
    let d = CATALOG[0].description;
    let r = control(&mut table, ALICE, &create_request(d.name, &[("x\r\u{7}", 1.0)]));
    assert_eq!(r.status, Status::UnknownVariable as u32);
    assert!(!r.message().chars().any(char::is_control), "{:?}", r.message());
    assert!(r.message().contains("\"x\\r\\u{7}\""), "{}", r.message());
}
