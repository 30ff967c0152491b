//! The run's plant as its controller process sees it: one plant of the campaign,
//! answering the plant server's requests, stepped on the campaign's grid of
//! communication points, every point handed to the run's observer.
//!
//! A Step request at point k (the plant at t_k = k h) sets the inputs it carries
//! (every plant input), the observer takes point k (the plant's states and outputs
//! at t_k, as the previous reply carried them, and those inputs), and the plant
//! advances to t_(k+1) = (k + 1) h, multiplied, as the in-process loop does, so a
//! controller that computes the same commands gives the same run bit for bit. The
//! last point (the stop time) is observed after the last step, with the inputs the
//! controller last sent. GetOutputs and SetInputs are answered as the plant server
//! answers them; on the control service only Describe (for [`attitude_ipc::Client::attach`]).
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
use attitude_ipc::plants::{Limits, PlantTable};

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
            let why = format!(
                "the controller stepped by {} s, but the campaign's communication step is {} s",
                Short(request.h_s),
                Short(c.step)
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
        if let Err(e) = self.plant.set_inputs(&request.inputs[..request.n_inputs as usize]) {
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

/// Makes `response` a refusal with `status` and the sentence `why`.
fn refuse(response: &mut StepResponse, status: Status, why: &str) {
    response.status = status as u32;
    write_sentence(&mut response.message, format_args!("{why}"));
}

impl Answer for Lockstep<'_, '_> {
    fn step(&mut self, request: &StepRequest, response: &mut StepResponse) {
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
        let n_inputs = self.plant.description().inputs.len();
        let kind = StepKind::from_code(request.kind);
        if kind != Some(StepKind::GetOutputs) && request.n_inputs as usize != n_inputs {
            let why = format!(
                "the plant takes {n_inputs} inputs, but the request carries {}",
                request.n_inputs
            );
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
            Some(StepKind::SetInputs) => match self.plant.set_inputs(&request.inputs[..n_inputs]) {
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
        if ControlKind::from_code(request.kind) == Some(ControlKind::Describe) {
            self.catalog.handle_control(0, request, response);
            return;
        }
        response.status = Status::InvalidArgument as u32;
        write_sentence(
            &mut response.message,
            format_args!("a campaign run's plant service answers Describe only: its one plant is the campaign's"),
        );
    }
}
