//! The run's plant as its controller process sees it: one plant of the campaign,
//! answering the plant server's requests, stepped on the campaign's grid of
//! communication points, every point handed to the run's observer.
//!
//! A Step request at point k (the plant at t_k = k h) sets the inputs it carries
//! (every plant input, or none to keep the current ones, as the plant server takes
//! them), the observer takes point k (the plant's states and outputs
//! at t_k, as the previous reply carried them, and those inputs), and the plant
//! advances to t_(k+1) = (k + 1) h, multiplied, as the in-process loop does, so a
//! controller that computes the same commands gives the same run bit for bit. The
//! last point (the stop time) is observed after the last step, with the inputs the
//! controller last sent. GetOutputs and SetInputs are answered as the plant server
//! answers them; on the control service only Describe (for [`attitude_ipc::Client::attach`]).
//!
//! The plant has one driver: the first client port whose step request names the
//! plant's handle. Step requests of any other client (another process that learnt
//! the handle, a second client of the controller) are refused and change nothing,
//! so no other process can move a run's plant; a controller that reconnects is
//! refused too, and its run fails when it gives up.
//!
//! What the controller does wrong ends the run with a sentence ([`Lockstep::end`]):
//! a step of another length than the campaign's, a step past the stop time, inputs
//! the plant refuses, a plant that fails to integrate.

use attitude::format::Short;
use attitude::simulator::Plant;
use attitude_ipc::message::write_sentence;
use attitude_ipc::payload::{
    ControlKind, ControlRequest, ControlResponse, PROTOCOL_VERSION, Status, StepKind, StepRequest, StepResponse,
};
use attitude_ipc::plants::{Limits, PlantTable, refuse_other_model};

use super::service::Answer;
use crate::run::{Observer, RunError};
use crate::spec::Campaign;

/// How a run's lockstep ended before the controller exited.
#[derive(Debug, Clone, PartialEq)]
pub enum End {
    /// The run failed with this sentence.
    Failed(String),
    /// The campaign is wrong (a dispersion that did not reach the plant).
    Campaign(RunError),
}

/// The read-back of the first command: the dispersed values as the plant runs with
/// them, or why they are not what was set.
pub type ReadBack<'r> = dyn FnMut(&dyn Plant) -> Result<(), RunError> + 'r;

/// One run's plant, stepped by its controller process.
pub struct Lockstep<'a, 'r> {
    campaign: &'a Campaign,
    plant: Box<dyn Plant>,
    handle: u64,
    observer: &'a mut dyn Observer,
    read_back: &'a mut ReadBack<'r>,
    /// The next communication point.
    k: u64,
    /// The states, then the outputs, at the plant's time (what the last reply carried).
    measured: Vec<f64>,
    /// Answers Describe (it holds no plant).
    catalog: PlantTable,
    /// The client port that drives the plant, once one has.
    driver: Option<u128>,
    /// Why the run ended early, once it has.
    pub end: Option<End>,
}

impl<'a, 'r> Lockstep<'a, 'r> {
    /// The lockstep of `plant` (at t = 0, its values set) as plant `handle`.
    pub fn new(
        campaign: &'a Campaign,
        mut plant: Box<dyn Plant>,
        handle: u64,
        observer: &'a mut dyn Observer,
        read_back: &'a mut ReadBack<'r>,
    ) -> Self {
        let d = plant.description();
        let mut measured = vec![0.0; d.states.len() + d.outputs.len()];
        plant.all_outputs(&mut measured);
        Lockstep {
            campaign,
            plant,
            handle,
            observer,
            read_back,
            k: 0,
            measured,
            catalog: PlantTable::new(Limits::default()),
            driver: None,
            end: None,
        }
    }

    /// Communication points stepped so far.
    pub fn steps_taken(&self) -> u64 {
        self.k
    }

    /// The plant's time \[s\].
    pub fn time(&self) -> f64 {
        self.plant.time()
    }

    /// Whether the controller stepped the plant to the stop time.
    pub fn finished(&self) -> bool {
        self.k == self.campaign.steps()
    }

    /// Ends the run with `why` at the plant's time, and refuses the request in `response`.
    fn fail(&mut self, response: &mut StepResponse, status: Status, why: String) {
        refuse(response, status, &why);
        self.end
            .get_or_insert(End::Failed(format!("at t = {} s: {why}", Short(self.plant.time()))));
    }

    /// A step request, checked: its inputs set, point k observed, the plant advanced.
    fn step(&mut self, request: &StepRequest, response: &mut StepResponse) {
        let c = self.campaign;
        let n = c.steps();
        if !((request.h_s - c.step).abs() <= 1e-9 * c.step) {
            // Every digit: a step a little off must not read as the campaign's.
            let why = format!(
                "the controller stepped by {:?} s, but the campaign's communication step is {:?} s",
                request.h_s, c.step
            );
            return self.fail(response, Status::InvalidArgument, why);
        }
        if self.k >= n {
            let why = format!(
                "the controller stepped past the stop time {} s",
                Short(c.scenario.stop_time)
            );
            return self.fail(response, Status::InvalidArgument, why);
        }
        if let Err(e) = set_carried_inputs(self.plant.as_mut(), request) {
            return self.fail(
                response,
                Status::InvalidArgument,
                format!("the plant refused the controller's inputs: {e}"),
            );
        }
        if self.k == 0
            && let Err(e) = (self.read_back)(self.plant.as_ref())
        {
            refuse(response, Status::InvalidArgument, &e.to_string());
            self.end = Some(End::Campaign(e));
            return;
        }
        let t = self.plant.time();
        self.observer.observe(self.k, t, &self.measured, self.plant.inputs());
        if let Err(e) = self.plant.advance_to(c.time_of(self.k + 1)) {
            return self.fail(response, Status::StepFailed, e.to_string());
        }
        self.k += 1;
        self.plant.all_outputs(&mut self.measured);
        if self.k == n {
            self.observer
                .observe(n, self.plant.time(), &self.measured, self.plant.inputs());
        }
        self.reply(response);
    }

    /// The plant's time and outputs in `response`.
    fn reply(&self, response: &mut StepResponse) {
        response.t_s = self.plant.time();
        response.n_outputs = self.measured.len() as u32;
        response.outputs[..self.measured.len()].copy_from_slice(&self.measured);
        response.work_budget_steps = attitude::integrator::MAX_STEPS_PER_ADVANCE as u32;
    }
}

/// Sets the inputs `request` carries on `plant`: all of them (checked by the plant,
/// which keeps its inputs if it refuses one), or none.
fn set_carried_inputs(plant: &mut dyn Plant, request: &StepRequest) -> Result<(), attitude::PlantError> {
    match request.n_inputs as usize {
        0 => Ok(()),
        n => plant.set_inputs(&request.inputs[..n]),
    }
}

/// Makes `response` a refusal with `status` and the sentence `why`.
fn refuse(response: &mut StepResponse, status: Status, why: &str) {
    response.status = status as u32;
    write_sentence(&mut response.message, format_args!("{why}"));
}

impl Answer for Lockstep<'_, '_> {
    fn step(&mut self, client: u128, request: &StepRequest, response: &mut StepResponse) {
        if self.end.is_some() {
            return refuse(response, Status::Internal, "the campaign ended this run");
        }
        if request.version != PROTOCOL_VERSION {
            return refuse(
                response,
                Status::WrongVersion,
                "the request is of another protocol version",
            );
        }
        if request.handle != self.handle {
            return refuse(
                response,
                Status::UnknownPlant,
                "this campaign run's service has no plant of that handle",
            );
        }
        if *self.driver.get_or_insert(client) != client {
            return refuse(
                response,
                Status::UnknownPlant,
                "this campaign run's plant is driven by another client: the first to step it",
            );
        }
        let n_inputs = self.plant.description().inputs.len();
        let kind = StepKind::from_code(request.kind);
        let carried = request.n_inputs as usize;
        if kind != Some(StepKind::GetOutputs) && carried != 0 && carried != n_inputs {
            let why =
                format!("the plant takes {n_inputs} inputs (or none, to keep them), but the request carries {carried}");
            return refuse(response, Status::InvalidArgument, &why);
        }
        if kind == Some(StepKind::Step) && request.t_start_s.to_bits() != self.plant.time().to_bits() {
            // As the plant server: the step is refused and the reply says where the plant is.
            self.reply(response);
            return refuse(
                response,
                Status::WrongStartTime,
                "the plant is not at the step's start time",
            );
        }
        match kind {
            Some(StepKind::Step) => self.step(request, response),
            Some(StepKind::SetInputs) => match set_carried_inputs(self.plant.as_mut(), request) {
                Ok(()) => {
                    self.plant.all_outputs(&mut self.measured);
                    self.reply(response);
                }
                Err(e) => refuse(response, Status::InvalidArgument, &e.to_string()),
            },
            Some(StepKind::GetOutputs) => self.reply(response),
            None => refuse(
                response,
                Status::UnknownKind,
                "the step service takes Step, SetInputs and GetOutputs",
            ),
        }
    }

    fn control(&mut self, request: &ControlRequest, response: &mut ControlResponse) {
        let (status, why) = match ControlKind::from_code(request.kind) {
            _ if request.version != PROTOCOL_VERSION => (
                Status::WrongVersion,
                "the request is of another protocol version".to_string(),
            ),
            Some(ControlKind::Describe) if request.handle != 0 && request.handle != self.handle => (
                Status::UnknownPlant,
                "this campaign run's service has no plant of that handle".to_string(),
            ),
            // A client attaching by handle learns whether it named the plant's model.
            Some(ControlKind::Describe)
                if request.handle != 0 && refuse_other_model(request, self.plant.description().name, response) =>
            {
                return;
            }
            Some(ControlKind::Describe) if request.handle != 0 => {
                // The model is the plant's: the catalog describes it (it holds no plant).
                let model_only = ControlRequest { handle: 0, ..*request };
                return self.catalog.handle_control(0, &model_only, response);
            }
            Some(ControlKind::Describe) => return self.catalog.handle_control(0, request, response),
            Some(kind) => (
                Status::InvalidArgument,
                format!(
                    "a campaign run's plant service answers Describe only, not {kind:?}: its one plant is the campaign's"
                ),
            ),
            None => (
                Status::UnknownKind,
                format!("there is no control request of kind {}", request.kind),
            ),
        };
        response.status = status as u32;
        write_sentence(&mut response.message, format_args!("{why}"));
    }
}

#[cfg(test)]
mod tests {
    //! The lockstep against the requests of a controller that gets them wrong: each is
    //! refused with its status and a sentence, and leaves the plant where it was; the
    //! mistakes that make the run meaningless end it.

    use std::path::Path;

    use attitude::scenario::initial_plant;
    use attitude_ipc::payload::{MAX_INPUTS, encode_name};

    use super::*;

    /// Ex. 13.2's body, 5 communication points of 0.01 s, open loop.
    const CAMPAIGN: &str = r#"
name = "lockstep"
scenario = "ex13_2"
runs = 1
seed = 1
stop_time = 0.05
step = 0.01
"#;
    const HANDLE: u64 = 0x5eed_0001;

    /// Every point observed: k, the time [s], the inputs.
    #[derive(Default)]
    struct Points(Vec<(u64, f64, Vec<f64>)>);

    impl Observer for Points {
        fn observe(&mut self, k: u64, time: f64, _measured: &[f64], inputs: &[f64]) {
            self.0.push((k, time, inputs.to_vec()));
        }
    }

    fn campaign() -> Campaign {
        Campaign::from_toml(CAMPAIGN, Path::new(".")).expect("the test campaign")
    }

    /// A request of `kind` for `handle` from `t_start_s`, carrying `inputs`.
    fn request(kind: StepKind, t_start_s: f64, h_s: f64, inputs: &[f64]) -> StepRequest {
        let mut r = StepRequest::new(kind);
        r.handle = HANDLE;
        r.t_start_s = t_start_s;
        r.h_s = h_s;
        r.n_inputs = inputs.len() as u32;
        r.inputs[..inputs.len()].copy_from_slice(inputs);
        r
    }

    /// The client port of the test's controller.
    const CONTROLLER: u128 = 7;

    /// Sends `r` to `lockstep` from [`CONTROLLER`]; the reply.
    fn send(lockstep: &mut Lockstep<'_, '_>, r: &StepRequest) -> StepResponse {
        send_from(CONTROLLER, lockstep, r)
    }

    /// Sends `r` to `lockstep` from the client port `client`; the reply.
    fn send_from(client: u128, lockstep: &mut Lockstep<'_, '_>, r: &StepRequest) -> StepResponse {
        let mut response = StepResponse::answering(r);
        Answer::step(lockstep, client, r, &mut response);
        response
    }

    /// Runs `test` on a fresh lockstep of the test campaign's plant, then returns
    /// what was observed.
    fn with_lockstep(test: impl FnOnce(&mut Lockstep<'_, '_>, usize)) -> Points {
        let c = campaign();
        let plant: Box<dyn Plant> = initial_plant(&c.scenario).expect("the scenario's plant");
        let n_inputs = plant.description().inputs.len();
        let mut points = Points::default();
        let mut read_back = |_: &dyn Plant| Ok(());
        let mut lockstep = Lockstep::new(&c, plant, HANDLE, &mut points, &mut read_back);
        test(&mut lockstep, n_inputs);
        drop(lockstep);
        points
    }

    fn status(response: &StepResponse) -> Status {
        Status::from_code(response.status).expect("a known status")
    }

    #[test]
    fn a_controller_that_steps_right_is_observed_at_every_point() {
        let points = with_lockstep(|l, n| {
            let h = 0.01;
            for k in 0..5 {
                let r = send(l, &request(StepKind::Step, l.time(), h, &vec![k as f64; n]));
                assert_eq!(status(&r), Status::Ok, "{}", r.message());
            }
            assert!(l.finished() && l.end.is_none());
            assert_eq!(l.time(), 0.05);
        });
        let ks: Vec<u64> = points.0.iter().map(|p| p.0).collect();
        assert_eq!(ks, [0, 1, 2, 3, 4, 5]);
        assert_eq!(points.0[3].2, vec![3.0; points.0[3].2.len()]);
        // The stop time is observed with the inputs last sent.
        assert_eq!(points.0[5].2, points.0[4].2);
    }

    #[test]
    fn a_step_that_carries_no_inputs_keeps_the_ones_set() {
        let points = with_lockstep(|l, n| {
            let torque: Vec<f64> = (1..=n).map(|i| i as f64).collect();
            assert_eq!(
                status(&send(l, &request(StepKind::SetInputs, 0.0, 0.0, &torque))),
                Status::Ok
            );
            let r = send(l, &request(StepKind::Step, 0.0, 0.01, &[]));
            assert_eq!(status(&r), Status::Ok, "{}", r.message());
        });
        let expected: Vec<f64> = (1..=points.0[0].2.len()).map(|i| i as f64).collect();
        assert_eq!(points.0[0].2, expected);
    }

    /// Asserts that `r` was refused with `expected` and a sentence, the plant unmoved
    /// and the run going on.
    fn assert_refused_unchanged(l: &Lockstep<'_, '_>, r: &StepResponse, expected: Status) {
        assert_eq!(status(r), expected, "{}", r.message());
        assert!(!r.message().is_empty(), "a refusal says why");
        assert_eq!((l.steps_taken(), l.time()), (0, 0.0));
        assert!(l.end.is_none(), "{:?}", l.end);
    }

    #[test]
    fn requests_for_another_plant_version_or_kind_are_refused_and_change_nothing() {
        let points = with_lockstep(|l, n| {
            let good = request(StepKind::Step, 0.0, 0.01, &vec![0.0; n]);
            let mut wrong_version = good;
            wrong_version.version = PROTOCOL_VERSION + 1;
            let reply = send(l, &wrong_version);
            assert_refused_unchanged(l, &reply, Status::WrongVersion);
            let mut other_plant = good;
            other_plant.handle = HANDLE + 2;
            let reply = send(l, &other_plant);
            assert_refused_unchanged(l, &reply, Status::UnknownPlant);
            let mut unknown_kind = good;
            unknown_kind.kind = 99;
            let reply = send(l, &unknown_kind);
            assert_refused_unchanged(l, &reply, Status::UnknownKind);
        });
        assert!(points.0.is_empty());
    }

    #[test]
    fn only_the_first_client_to_name_the_plant_drives_it() {
        let points = with_lockstep(|l, n| {
            // A request for another handle claims nothing.
            let mut probe = request(StepKind::GetOutputs, 0.0, 0.0, &[]);
            probe.handle = HANDLE + 2;
            let reply = send_from(99, l, &probe);
            assert_refused_unchanged(l, &reply, Status::UnknownPlant);
            let first = send(l, &request(StepKind::GetOutputs, 0.0, 0.0, &[]));
            assert_eq!(status(&first), Status::Ok);
            for kind in [StepKind::Step, StepKind::SetInputs, StepKind::GetOutputs] {
                let other = send_from(99, l, &request(kind, 0.0, 0.01, &vec![500.0; n]));
                assert_refused_unchanged(l, &other, Status::UnknownPlant);
                assert!(
                    other.message().contains("driven by another client"),
                    "{}",
                    other.message()
                );
            }
            let r = send(l, &request(StepKind::Step, 0.0, 0.01, &vec![0.0; n]));
            assert_eq!(status(&r), Status::Ok, "{}", r.message());
        });
        assert_eq!(
            points.0[0].2,
            vec![0.0; points.0[0].2.len()],
            "the other client's inputs never reached it"
        );
    }

    #[test]
    fn a_wrong_input_count_is_refused_whatever_the_count_says() {
        with_lockstep(|l, n| {
            for count in [n as u32 - 1, n as u32 + 1, MAX_INPUTS as u32, u32::MAX] {
                let mut r = request(StepKind::Step, 0.0, 0.01, &vec![0.0; n]);
                r.n_inputs = count;
                let reply = send(l, &r);
                assert_refused_unchanged(l, &reply, Status::InvalidArgument);
                r.kind = StepKind::SetInputs as u32;
                let reply = send(l, &r);
                assert_refused_unchanged(l, &reply, Status::InvalidArgument);
            }
        });
    }

    #[test]
    fn a_step_from_another_time_is_refused_with_the_plants_time() {
        with_lockstep(|l, n| {
            for t in [0.01, -0.0, f64::NAN, f64::INFINITY] {
                let r = send(l, &request(StepKind::Step, t, 0.01, &vec![0.0; n]));
                assert_refused_unchanged(l, &r, Status::WrongStartTime);
                assert_eq!(r.t_s, 0.0, "the reply says where the plant is");
            }
        });
    }

    #[test]
    fn inputs_the_plant_refuses_keep_the_plant_as_it_was() {
        with_lockstep(|l, n| {
            let mut torque = vec![0.5; n];
            assert_eq!(
                status(&send(l, &request(StepKind::SetInputs, 0.0, 0.0, &torque))),
                Status::Ok
            );
            torque[n - 1] = f64::NAN;
            let r = send(l, &request(StepKind::SetInputs, 0.0, 0.0, &torque));
            assert_refused_unchanged(l, &r, Status::InvalidArgument);
            assert_eq!(l.plant.inputs(), vec![0.5; n].as_slice());
        });
    }

    /// Sends `r` to a fresh lockstep after `before` good steps; the run's end.
    fn ended_by(before: u64, r: impl Fn(f64, usize) -> StepRequest) -> (String, Status) {
        let mut outcome = None;
        with_lockstep(|l, n| {
            for _ in 0..before {
                send(l, &request(StepKind::Step, l.time(), 0.01, &vec![0.0; n]));
            }
            let reply = send(l, &r(l.time(), n));
            // Whatever comes after the end is refused.
            let after = send(l, &request(StepKind::GetOutputs, l.time(), 0.0, &[]));
            assert_eq!(status(&after), Status::Internal);
            let Some(End::Failed(why)) = l.end.clone() else {
                panic!("the run goes on: {:?}", l.end)
            };
            outcome = Some((why, status(&reply)));
        });
        outcome.unwrap()
    }

    #[test]
    fn a_step_of_another_length_ends_the_run_with_a_sentence() {
        for h in [0.02, 0.0, -0.01, f64::NAN, 0.01 * (1.0 + 1e-9)] {
            let (why, status) = ended_by(2, |t, n| request(StepKind::Step, t, h, &vec![0.0; n]));
            assert_eq!(status, Status::InvalidArgument);
            let said = format!(
                "at t = 0.02 s: the controller stepped by {h:?} s, but the campaign's communication step is 0.01 s"
            );
            assert_eq!(why, said);
        }
    }

    #[test]
    fn a_step_past_the_stop_time_ends_the_run() {
        let (why, _) = ended_by(5, |t, n| request(StepKind::Step, t, 0.01, &vec![0.0; n]));
        assert!(why.contains("stepped past the stop time 0.05 s"), "{why}");
    }

    #[test]
    fn a_step_with_inputs_the_plant_refuses_ends_the_run() {
        let (why, status) = ended_by(1, |t, n| request(StepKind::Step, t, 0.01, &vec![f64::INFINITY; n]));
        assert_eq!(status, Status::InvalidArgument);
        assert!(why.contains("the plant refused the controller's inputs"), "{why}");
    }

    #[test]
    fn a_dispersion_that_did_not_reach_the_plant_stops_the_campaign() {
        let c = campaign();
        let plant: Box<dyn Plant> = initial_plant(&c.scenario).unwrap();
        let n = plant.description().inputs.len();
        let mut points = Points::default();
        let mut read_back = |_: &dyn Plant| Err(RunError::Setup("not reached".into()));
        let mut l = Lockstep::new(&c, plant, HANDLE, &mut points, &mut read_back);
        let r = send(&mut l, &request(StepKind::Step, 0.0, 0.01, &vec![0.0; n]));
        assert_eq!(status(&r), Status::InvalidArgument);
        assert_eq!(l.end, Some(End::Campaign(RunError::Setup("not reached".into()))));
        assert_eq!(l.time(), 0.0);
    }

    #[test]
    fn describe_with_a_handle_refuses_another_plant_or_model() {
        with_lockstep(|l, _| {
            let d = l.plant.description();
            let mut describe = ControlRequest::new(ControlKind::Describe);
            describe.model = encode_name(d.name).expect("a catalog name fits");
            describe.handle = HANDLE;
            let mut ok = ControlResponse::answering(&describe);
            Answer::control(l, &describe, &mut ok);
            assert_eq!(ok.status, Status::Ok as u32, "{}", ok.message());
            let other = if d.name == "DualSpinSpacecraft" {
                "VscmgSpacecraft"
            } else {
                "DualSpinSpacecraft"
            };
            let mut wrong_model = describe;
            wrong_model.model = encode_name(other).unwrap();
            let mut refused = ControlResponse::answering(&wrong_model);
            Answer::control(l, &wrong_model, &mut refused);
            assert_eq!(refused.status, Status::InvalidArgument as u32);
            assert!(
                refused.message().contains(&format!("is a {}, not a", d.name)),
                "{}",
                refused.message()
            );
            let mut wrong_handle = describe;
            wrong_handle.handle = HANDLE + 1;
            let mut unknown = ControlResponse::answering(&wrong_handle);
            Answer::control(l, &wrong_handle, &mut unknown);
            assert_eq!(unknown.status, Status::UnknownPlant as u32, "{}", unknown.message());
        });
    }

    #[test]
    fn the_control_service_answers_describe_only() {
        with_lockstep(|l, _| {
            let d = l.plant.description();
            let mut describe = ControlRequest::new(ControlKind::Describe);
            describe.model = encode_name(d.name).expect("a catalog name fits");
            let mut response = ControlResponse::answering(&describe);
            Answer::control(l, &describe, &mut response);
            assert_eq!(response.status, Status::Ok as u32, "{}", response.message());
            let first = d.parameters.first().or(d.inputs.first()).expect("a variable");
            assert!(
                response.message().starts_with(&format!("{}\t", first.name)),
                "{}",
                response.message()
            );
            let destroy = ControlRequest::new(ControlKind::Destroy);
            let mut refused = ControlResponse::answering(&destroy);
            Answer::control(l, &destroy, &mut refused);
            assert_eq!(refused.status, Status::InvalidArgument as u32);
            assert!(
                refused.message().contains("answers Describe only, not Destroy"),
                "{}",
                refused.message()
            );
            let mut other_version = describe;
            other_version.version = PROTOCOL_VERSION + 1;
            let mut wrong = ControlResponse::answering(&other_version);
            Answer::control(l, &other_version, &mut wrong);
            assert_eq!(wrong.status, Status::WrongVersion as u32);
            let mut unknown = describe;
            unknown.kind = 77;
            let mut none = ControlResponse::answering(&unknown);
            Answer::control(l, &unknown, &mut none);
            assert_eq!(none.status, Status::UnknownKind as u32, "{}", none.message());
            assert_eq!((l.steps_taken(), l.time()), (0, 0.0));
        });
    }
}
