//! Requests in slices, deadlines and idempotent steps, transport-free, for every
//! catalog model with states.

use super::*;
use crate::payload::encode_name;
use attitude::models::CATALOG;

const ALICE: u128 = 7;
const BOB: u128 = 9;
/// A clock for the table, far from 0 so that deadlines can lie before it.
const NOW: u64 = 1_000_000_000_000;

/// Slices of one internal step: every step of more than one becomes a job.
fn one_step_slices() -> Limits {
    Limits {
        slice_steps: 1,
        ..Limits::default()
    }
}

/// A plant of `model` at a tight tolerance, so that a step takes many internal steps.
fn create(table: &mut PlantTable, owner: u128, model: &str) -> Box<ControlResponse> {
    let mut r = ControlRequest::new(ControlKind::Create);
    r.model = encode_name(model).unwrap();
    r.rtol = 1e-13;
    let mut resp = Box::new(ControlResponse::answering(&r));
    assert!(matches!(
        table.begin_control(owner, &r, &mut resp, NOW),
        Progress::Answered
    ));
    assert_eq!(resp.status, Status::Ok as u32, "{}", resp.message());
    resp
}

fn step_request(handle: u64, t_start_s: f64, h_s: f64, deadline_ns: u64) -> StepRequest {
    let mut r = StepRequest::new(StepKind::Step);
    r.handle = handle;
    r.t_start_s = t_start_s;
    r.h_s = h_s;
    r.deadline_ns = deadline_ns;
    r
}

/// Works a step to its end at `now`, counting the slices.
fn work(table: &mut PlantTable, owner: u128, r: &StepRequest, now: u64) -> (StepResponse, usize) {
    let mut resp = StepResponse::answering(r);
    let mut slices = 1;
    if let Progress::Working(mut job) = table.begin_step(owner, r, &mut resp, now) {
        while !table.resume_step(&mut job, &mut resp, now) {
            slices += 1;
        }
    }
    (resp, slices)
}

fn models_with_states() -> impl Iterator<Item = &'static attitude::models::CatalogEntry> {
    CATALOG.iter().filter(|e| !e.description.states.is_empty())
}

/// A long step of the model: ten of its communication steps, within the server's limit.
fn long_step(e: &attitude::models::CatalogEntry) -> f64 {
    (10.0 * e.description.default_experiment.step_size).min(Limits::default().max_step_s)
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn a_long_step_in_slices_ends_as_one_step_and_others_are_answered_in_between() {
    for e in models_with_states() {
        let name = e.description.name;
        let h = long_step(e);
        let mut sliced = PlantTable::new(one_step_slices());
        let mut whole = PlantTable::new(Limits::default());
        let heavy = create(&mut sliced, ALICE, name).handle;
        let light = create(&mut sliced, BOB, name).handle;
        let reference = create(&mut whole, ALICE, name).handle;
        let budget = sliced.limits().max_request_steps;
        let r = step_request(heavy, 0.0, h, 0);
        let mut resp = StepResponse::answering(&r);
        let Progress::Working(mut job) = sliced.begin_step(ALICE, &r, &mut resp, NOW) else {
            panic!("{name}: a step of {h} s took one internal step");
        };
        assert_eq!(u64::from(resp.work_budget_steps), budget, "{name}");
        let mut light_time = 0.0;
        let mut slices = 1;
        loop {
            // Another client's step between every two slices, answered at once.
            let (answer, _) = work(&mut sliced, BOB, &step_request(light, light_time, 1e-3, 0), NOW);
            assert_eq!(answer.status, Status::Ok as u32, "{name}: {}", answer.message());
            light_time = answer.t_s;
            // The heavy plant shows where it started until its step ends.
            let (peek, _) = work(
                &mut sliced,
                ALICE,
                &StepRequest {
                    kind: StepKind::GetOutputs as u32,
                    ..r
                },
                NOW,
            );
            assert_eq!(peek.status, Status::PlantBusy as u32, "{name}: {}", peek.message());
            slices += 1;
            if sliced.resume_step(&mut job, &mut resp, NOW) {
                break;
            }
        }
        assert!(slices > 2, "{name}");
        let (unsliced, _) = work(&mut whole, ALICE, &step_request(reference, 0.0, h, 0), NOW);
        assert_eq!(resp.status, Status::Ok as u32, "{name}: {}", resp.message());
        assert_eq!(bits(resp.outputs()), bits(unsliced.outputs()), "{name}");
        assert_eq!(
            (resp.t_s, resp.work_steps),
            (unsliced.t_s, unsliced.work_steps),
            "{name}"
        );
        assert!(resp.work_steps as usize >= slices - 1, "{name}");
    }
}

#[test]
fn a_step_from_a_time_the_plant_has_left_is_refused_with_where_it_is() {
    for e in models_with_states() {
        let name = e.description.name;
        let h = e.description.default_experiment.step_size;
        let mut table = PlantTable::new(Limits::default());
        let plant = create(&mut table, ALICE, name).handle;
        let (first, _) = work(&mut table, ALICE, &step_request(plant, 0.0, h, 0), NOW);
        assert_eq!(first.status, Status::Ok as u32, "{name}: {}", first.message());
        // The same request again (its reply was lost): refused, the plant where it is.
        let (again, _) = work(&mut table, ALICE, &step_request(plant, 0.0, h, 0), NOW);
        assert_eq!(again.status, Status::WrongStartTime as u32, "{name}");
        assert_eq!(
            (again.t_s, bits(again.outputs())),
            (first.t_s, bits(first.outputs())),
            "{name}"
        );
        let m = again.message();
        assert!(
            m.contains("starts from t = 0 s") && m.contains(&format!("at t = {} s", first.t_s)),
            "{m}"
        );
        // From there it steps on.
        let (next, _) = work(&mut table, ALICE, &step_request(plant, first.t_s, h, 0), NOW);
        assert_eq!(next.status, Status::Ok as u32, "{name}: {}", next.message());
    }
}

#[test]
fn a_request_past_its_deadline_is_dropped_and_changes_nothing() {
    for e in models_with_states() {
        let name = e.description.name;
        let h = long_step(e);
        let mut table = PlantTable::new(one_step_slices());
        let plant = create(&mut table, ALICE, name).handle;
        // Taken up after its deadline.
        let (late, slices) = work(&mut table, ALICE, &step_request(plant, 0.0, h, NOW - 1), NOW);
        assert_eq!((late.status, slices), (Status::Expired as u32, 1), "{name}");
        assert!(late.message().contains("dropped"), "{}", late.message());
        // Its deadline passes while it is worked on: undone, inputs as before.
        let n = e.description.inputs.len();
        let mut r = step_request(plant, 0.0, h, NOW + 10);
        r.n_inputs = n as u32;
        r.inputs[..n].fill(1e-3);
        let mut resp = StepResponse::answering(&r);
        let Progress::Working(mut job) = table.begin_step(ALICE, &r, &mut resp, NOW) else {
            panic!("{name}: one slice");
        };
        assert!(table.resume_step(&mut job, &mut resp, NOW + 11));
        assert_eq!(resp.status, Status::Expired as u32, "{name}");
        let entry = &table.plants[&plant];
        assert_eq!(entry.plant.time(), 0.0, "{name}: the plant moved");
        assert_eq!(entry.plant.inputs(), (e.create)().unwrap().inputs(), "{name}");
        assert!(entry.mark.is_none(), "{name}");
    }
}

#[test]
fn a_plant_in_the_works_is_busy_until_its_job_ends_or_expires() {
    for e in models_with_states() {
        let name = e.description.name;
        let h = long_step(e);
        let mut table = PlantTable::new(one_step_slices());
        let plant = create(&mut table, ALICE, name).handle;
        let r = step_request(plant, 0.0, h, NOW + 100);
        let mut resp = StepResponse::answering(&r);
        let Progress::Working(mut job) = table.begin_step(ALICE, &r, &mut resp, NOW) else {
            panic!("{name}: one slice");
        };
        let (busy, _) = work(&mut table, ALICE, &step_request(plant, 0.0, h, 0), NOW + 1);
        assert_eq!(busy.status, Status::PlantBusy as u32, "{name}");
        // Once the job's deadline has passed a new request takes the plant over.
        let (taken, _) = work(&mut table, ALICE, &step_request(plant, 0.0, h, 0), NOW + 101);
        assert_eq!(taken.status, Status::Ok as u32, "{name}: {}", taken.message());
        assert!(table.resume_step(&mut job, &mut resp, NOW + 101));
        assert_eq!(resp.status, Status::Expired as u32, "{name}");
        assert!(table.plants[&plant].mark.is_none());
        // An abandoned job leaves its plant as before it (a plant at rest may take the
        // next step in one internal step: nothing to abandon then).
        let r = step_request(plant, taken.t_s, h, 0);
        let mut resp = StepResponse::answering(&r);
        if let Progress::Working(job) = table.begin_step(ALICE, &r, &mut resp, NOW) {
            table.abandon(&job);
            assert_eq!(table.plants[&plant].plant.time(), taken.t_s, "{name}");
            assert!(table.plants[&plant].mark.is_none());
        }
    }
}

#[test]
fn a_step_beyond_the_work_budget_is_undone_with_the_budget_in_the_reply() {
    for e in models_with_states() {
        let name = e.description.name;
        let limits = Limits {
            max_request_steps: 3,
            slice_steps: 2,
            ..Limits::default()
        };
        let mut table = PlantTable::new(limits);
        let created = create(&mut table, ALICE, name);
        assert_eq!(
            created.work_budget_steps, 3,
            "{name}: the create reply states the budget"
        );
        let h = 1000.0 * e.description.default_experiment.step_size;
        let (r, _) = work(
            &mut table,
            ALICE,
            &step_request(created.handle, 0.0, h.min(10.0), 0),
            NOW,
        );
        assert_eq!(r.status, Status::TooMuchWork as u32, "{name}: {}", r.message());
        assert!(r.message().contains("budget of 3 per request"), "{}", r.message());
        assert_eq!((r.work_steps, r.work_budget_steps), (3, 3), "{name}");
        assert_eq!(table.plants[&created.handle].plant.time(), 0.0, "{name}");
    }
}

#[test]
fn a_batch_in_slices_ends_as_the_batch_in_one_go() {
    let e = models_with_states().next().unwrap();
    let name = e.description.name;
    let h = long_step(e);
    let mut results = Vec::new();
    for limits in [one_step_slices(), Limits::default()] {
        let mut table = PlantTable::new(limits);
        let mut batch = ControlRequest::new(ControlKind::BatchStep);
        batch.n_handles = 3;
        for k in 0..3 {
            batch.handles[k] = create(&mut table, ALICE, name).handle;
        }
        batch.h_s = h;
        let mut resp = Box::new(ControlResponse::answering(&batch));
        let mut slices = 1;
        if let Progress::Working(mut job) = table.begin_control(ALICE, &batch, &mut resp, NOW) {
            while !table.resume_control(&mut job, &batch, &mut resp, NOW) {
                slices += 1;
            }
        }
        assert_eq!(resp.status, Status::Ok as u32, "{}", resp.message());
        results.push((bits(resp.values()), resp.times_s[..3].to_vec(), resp.work_steps, slices));
    }
    let (sliced, whole) = (&results[0], &results[1]);
    assert_eq!((&sliced.0, &sliced.1, sliced.2), (&whole.0, &whole.1, whole.2));
    assert!(sliced.3 > 3 && whole.3 == 1, "{} and {} slices", sliced.3, whole.3);
}
