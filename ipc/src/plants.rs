//! The plant table: every plant a server holds, and the meaning of each request.
//!
//! This is the whole protocol without the transport, so the iceoryx2 server, the
//! Unix-socket benchmark and unit tests all answer requests through
//! [`PlantTable::handle`]. It never names a model: models come from
//! `attitude::models` by the name in the request.
//!
//! Every rejected request gets a [`Status`] and one sentence, and leaves every plant
//! exactly as it was. A step allocates nothing.
//!
//! A plant belongs to the client that created it (an opaque owner key, the iceoryx2
//! client id in the server) and is destroyed with [`PlantTable::release_orphans`]
//! once that client is gone, so crashed controllers do not fill the table.

use std::collections::HashMap;
use std::fmt::Write;

use attitude::integrator::Method;
use attitude::model::ModelDescription;
use attitude::models;
use attitude::simulator::{Plant, PlantError};

use crate::payload::{
    MAX_OVERRIDES, MAX_VALUES, MessageWriter, PROTOCOL_VERSION, PlantRequest, PlantResponse, RequestKind, Status,
    fixed_str,
};

/// Every plant of one server, by id.
pub struct PlantTable {
    plants: HashMap<u64, Owned>,
    next_id: u64,
    max_plants: usize,
}

/// A plant and the key of the client that created it (0: nobody's, never released).
struct Owned {
    owner: u128,
    plant: Box<dyn Plant>,
}

/// Fills `response` with an error status and one sentence.
macro_rules! reject {
    ($response:expr, $status:expr, $($fmt:tt)+) => {{
        let r: &mut PlantResponse = $response;
        r.status = $status as u32;
        r.n_values = 0;
        let _ = write!(MessageWriter::new(&mut r.message), $($fmt)+);
        return;
    }};
}

impl PlantTable {
    /// An empty table that holds at most `max_plants` plants.
    pub fn new(max_plants: usize) -> Self {
        PlantTable { plants: HashMap::with_capacity(max_plants.min(1024)), next_id: 1, max_plants }
    }

    /// The number of plants alive.
    pub fn len(&self) -> usize {
        self.plants.len()
    }

    /// Whether no plant is alive.
    pub fn is_empty(&self) -> bool {
        self.plants.is_empty()
    }

    /// Answers one request on behalf of nobody in particular (plants it creates are
    /// never released as orphans). `response` must come from [`PlantResponse::answering`].
    pub fn handle(&mut self, request: &PlantRequest, response: &mut PlantResponse) {
        self.handle_from(0, request, response)
    }

    /// Destroys every plant whose owner `is_alive` says is gone; returns how many.
    pub fn release_orphans(&mut self, mut is_alive: impl FnMut(u128) -> bool) -> usize {
        let before = self.plants.len();
        self.plants.retain(|_, p| p.owner == 0 || is_alive(p.owner));
        before - self.plants.len()
    }

    /// Answers one request from client `owner` (a nonzero key; 0 for nobody).
    /// `response` must come from [`PlantResponse::answering`].
    pub fn handle_from(&mut self, owner: u128, request: &PlantRequest, response: &mut PlantResponse) {
        if request.version != PROTOCOL_VERSION {
            reject!(
                response,
                Status::WrongVersion,
                "The request has protocol version {} but this server speaks version {PROTOCOL_VERSION}.",
                request.version
            );
        }
        match RequestKind::from_code(request.kind) {
            Some(RequestKind::Step) => self.step(request, response),
            Some(RequestKind::CreatePlant) => self.create(owner, request, response),
            Some(RequestKind::DestroyPlant) => self.destroy(request, response),
            Some(RequestKind::Describe) => describe(request, response),
            None => reject!(
                response,
                Status::UnknownKind,
                "The request kind {} is not one this server knows.",
                request.kind
            ),
        }
    }

    fn step(&mut self, request: &PlantRequest, response: &mut PlantResponse) {
        let id = request.plant_id;
        let Some(Owned { plant, .. }) = self.plants.get_mut(&id) else {
            reject!(
                response,
                Status::UnknownPlant,
                "There is no plant with id {id}; it was never created or was destroyed."
            );
        };
        let d = plant.description();
        let n_inputs = d.inputs.len();
        if request.n_values as usize != n_inputs {
            reject!(
                response,
                Status::InvalidArgument,
                "Plant {id} ({}) takes {n_inputs} inputs but the step request carries {}.",
                d.name,
                request.n_values
            );
        }
        let h = request.h_s;
        if !(h.is_finite() && h > 0.0) {
            reject!(
                response,
                Status::InvalidArgument,
                "The step length must be a positive finite number of seconds but is {h:e}."
            );
        }
        let inputs = &request.values[..n_inputs];
        if let Some(i) = inputs.iter().position(|u| !u.is_finite()) {
            reject!(
                response,
                Status::InvalidArgument,
                "The input {} is {}, which is not finite.",
                d.inputs[i].name,
                inputs[i]
            );
        }
        // A failed step restores the plant's state but not its inputs: put them back.
        let mut previous = [0.0; MAX_VALUES];
        previous[..n_inputs].copy_from_slice(plant.inputs());
        if let Err(e) = plant.set_inputs(inputs) {
            reject!(response, status_of(&e), "Plant {id} refused the inputs: {e}.");
        }
        if let Err(e) = plant.step(h) {
            let _ = plant.set_inputs(&previous[..n_inputs]);
            reject!(response, status_of(&e), "The step of plant {id} from t = {} s was undone: {e}.", plant.time());
        }
        write_outputs(plant.as_mut(), d, response);
    }

    fn create(&mut self, owner: u128, request: &PlantRequest, response: &mut PlantResponse) {
        if self.plants.len() >= self.max_plants {
            reject!(
                response,
                Status::TooManyPlants,
                "The server already holds its maximum of {} plants; destroy one first.",
                self.max_plants
            );
        }
        let name = fixed_str(&request.model);
        let Some(entry) = models::find(name) else {
            reject!(response, Status::UnknownModel, "There is no model named \"{name}\" in the catalog.");
        };
        let d = entry.description;
        if d.states.len() + d.outputs.len() > MAX_VALUES || d.inputs.len() > MAX_VALUES {
            reject!(
                response,
                Status::ModelTooLarge,
                "The model {} has {} outputs and {} inputs but protocol version 1 carries at most {MAX_VALUES}.",
                d.name,
                d.states.len() + d.outputs.len(),
                d.inputs.len()
            );
        }
        let n_overrides = request.n_overrides as usize;
        if n_overrides > MAX_OVERRIDES {
            reject!(
                response,
                Status::InvalidArgument,
                "The request claims {n_overrides} overrides but carries at most {MAX_OVERRIDES}."
            );
        }
        let n_state = request.n_values as usize;
        if n_state != 0 && n_state != d.states.len() {
            reject!(
                response,
                Status::InvalidArgument,
                "A full initial state of {} has {} values but the request carries {n_state}.",
                d.name,
                d.states.len()
            );
        }
        let rtol = request.rtol;
        if rtol != 0.0 && !(rtol.is_finite() && rtol > 0.0) {
            reject!(
                response,
                Status::InvalidArgument,
                "The tolerance must be 0 (the default) or a positive finite number but is {rtol:e}."
            );
        }
        let mut plant = match (entry.create)() {
            Ok(p) => p,
            Err(e) => reject!(response, status_of(&e), "The model {} cannot be created at its defaults: {e}.", d.name),
        };
        // The new plant is dropped on any error below, so nothing needs undoing.
        for o in &request.overrides[..n_overrides] {
            let var = fixed_str(&o.name);
            if let Err(e) = plant.set_by_name(var, o.value) {
                reject!(response, status_of(&e), "The override of {var} was refused: {e}.");
            }
        }
        if n_state != 0
            && let Err(e) = plant.set_state(&request.values[..n_state])
        {
            reject!(response, status_of(&e), "The initial state was refused: {e}.");
        }
        if rtol != 0.0
            && let Err(e) = plant.set_method(Method::Dopri5 { rtol })
        {
            reject!(response, status_of(&e), "The tolerance was refused: {e}.");
        }
        if let Err(e) = plant.apply_parameters() {
            reject!(response, status_of(&e), "The parameters were refused: {e}.");
        }
        // States set one by one (a quaternion) are only checked when stepping; check
        // the whole state now so a bad initial condition fails here, not at step 1.
        if let Err(e) = plant.check_state() {
            reject!(response, status_of(&e), "The initial state was refused: {e}.");
        }
        let id = self.next_id;
        self.next_id += 1;
        response.plant_id = id;
        write_outputs(plant.as_mut(), d, response);
        self.plants.insert(id, Owned { owner, plant });
    }

    fn destroy(&mut self, request: &PlantRequest, response: &mut PlantResponse) {
        let id = request.plant_id;
        if self.plants.remove(&id).is_none() {
            reject!(response, Status::UnknownPlant, "There is no plant with id {id} to destroy.");
        }
    }
}

/// Answers a Describe request from the catalog alone.
fn describe(request: &PlantRequest, response: &mut PlantResponse) {
    let name = fixed_str(&request.model);
    let Some(entry) = models::find(name) else {
        reject!(response, Status::UnknownModel, "There is no model named \"{name}\" in the catalog.");
    };
    let d = entry.description;
    write_counts(d, response);
    let all = d.parameters.iter().chain(d.inputs).chain(d.states).chain(d.outputs);
    let total = d.parameters.len() + d.inputs.len() + d.states.len() + d.outputs.len();
    let Some(v) = all.clone().nth(request.index as usize) else {
        reject!(
            response,
            Status::InvalidArgument,
            "The model {} has {total} variables, so there is no variable {}.",
            d.name,
            request.index
        );
    };
    response.values[0] = v.start;
    response.n_values = 1;
    let _ = write!(MessageWriter::new(&mut response.message), "{}\t{}\t{}", v.name, v.unit, v.description);
}

fn write_counts(d: &ModelDescription, response: &mut PlantResponse) {
    response.n_parameters = d.parameters.len() as u32;
    response.n_inputs = d.inputs.len() as u32;
    response.n_states = d.states.len() as u32;
    response.n_outputs = d.outputs.len() as u32;
}

/// Time, counts and every output (states, then calculated outputs) into `response`.
fn write_outputs(plant: &mut dyn Plant, d: &ModelDescription, response: &mut PlantResponse) {
    let n = d.states.len() + d.outputs.len();
    plant.all_outputs(&mut response.values[..n]);
    response.n_values = n as u32;
    response.t_s = plant.time();
    write_counts(d, response);
}

/// The wire status of a plant's refusal.
fn status_of(e: &PlantError) -> Status {
    match e {
        PlantError::NonFiniteValue { .. }
        | PlantError::InvalidValue { .. }
        | PlantError::WrongLength { .. }
        | PlantError::IndexOutOfRange { .. }
        | PlantError::InvalidMethod(_)
        | PlantError::StepNotForward { .. } => Status::InvalidArgument,
        PlantError::UnknownVariable { .. } | PlantError::NotSettable { .. } => Status::UnknownVariable,
        PlantError::Parameter(_) => Status::InvalidParameters,
        PlantError::InvalidState(_) => Status::InvalidState,
        PlantError::Integration(_) | PlantError::ModelPanicked { .. } => Status::StepFailed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::payload::{NamedValue, encode_name};

    fn create_request(overrides: &[(&str, f64)]) -> PlantRequest {
        let mut r = PlantRequest::new(RequestKind::CreatePlant);
        r.model = encode_name("RigidSpacecraft").unwrap();
        for (i, (n, v)) in overrides.iter().enumerate() {
            r.overrides[i] = NamedValue { name: encode_name(n).unwrap(), value: *v };
        }
        r.n_overrides = overrides.len() as u32;
        r
    }

    fn answer(table: &mut PlantTable, r: &PlantRequest) -> PlantResponse {
        let mut resp = PlantResponse::answering(r);
        table.handle(r, &mut resp);
        resp
    }

    #[test]
    fn create_step_destroy_matches_in_process() {
        let mut table = PlantTable::new(4);
        let created = answer(&mut table, &create_request(&[("omega_x", 0.0), ("J_xx", 5000.0)]));
        assert_eq!(created.status, Status::Ok as u32, "{}", created.message());
        let mut reference = models::create_plant("RigidSpacecraft").unwrap().unwrap();
        reference.set_by_name("omega_x", 0.0).unwrap();
        reference.set_by_name("J_xx", 5000.0).unwrap();
        reference.apply_parameters().unwrap();
        let mut y = vec![0.0; 23];
        reference.all_outputs(&mut y);
        assert_eq!(created.values(), &y[..]);

        let mut step = PlantRequest::new(RequestKind::Step);
        step.plant_id = created.plant_id;
        step.h_s = 0.01;
        step.n_values = 3;
        step.values[..3].copy_from_slice(&[1.0, -2.0, 3.0]);
        let stepped = answer(&mut table, &step);
        assert_eq!(stepped.status, Status::Ok as u32, "{}", stepped.message());
        reference.set_inputs(&[1.0, -2.0, 3.0]).unwrap();
        reference.step(0.01).unwrap();
        reference.all_outputs(&mut y);
        assert_eq!(stepped.values(), &y[..]);
        assert_eq!(stepped.t_s, 0.01);

        let mut destroy = PlantRequest::new(RequestKind::DestroyPlant);
        destroy.plant_id = created.plant_id;
        assert_eq!(answer(&mut table, &destroy).status, Status::Ok as u32);
        assert_eq!(answer(&mut table, &step).status, Status::UnknownPlant as u32);
    }

    #[test]
    fn bad_requests_are_refused_with_a_sentence() {
        let mut table = PlantTable::new(1);
        let mut bad = create_request(&[("J_xx", 0.0), ("J_yy", 0.0)]);
        let r = answer(&mut table, &bad);
        assert_eq!(r.status, Status::InvalidParameters as u32, "{}", r.message());
        bad = create_request(&[("q1", 0.0), ("q2", 0.0), ("q3", 0.0), ("q4", 0.0)]);
        let r = answer(&mut table, &bad);
        assert_eq!(r.status, Status::InvalidState as u32, "{}", r.message());
        bad = create_request(&[("T_rot", 1.0)]);
        assert_eq!(answer(&mut table, &bad).status, Status::UnknownVariable as u32);
        assert!(table.is_empty());
        assert_eq!(answer(&mut table, &create_request(&[])).status, Status::Ok as u32);
        let r = answer(&mut table, &create_request(&[]));
        assert_eq!(r.status, Status::TooManyPlants as u32);
        assert!(r.message().ends_with('.'), "{}", r.message());
    }

    #[test]
    fn orphans_are_released() {
        let mut table = PlantTable::new(4);
        let mut resp = PlantResponse::answering(&create_request(&[]));
        table.handle_from(7, &create_request(&[]), &mut resp);
        table.handle_from(8, &create_request(&[]), &mut resp);
        table.handle(&create_request(&[]), &mut resp);
        assert_eq!(table.len(), 3);
        assert_eq!(table.release_orphans(|owner| owner == 8), 1);
        assert_eq!(table.len(), 2);
    }

    #[test]
    fn describe_names_variables() {
        let mut r = PlantRequest::new(RequestKind::Describe);
        r.model = encode_name("RigidSpacecraft").unwrap();
        r.index = 6;
        let resp = answer(&mut PlantTable::new(1), &r);
        assert_eq!(resp.status, Status::Ok as u32);
        assert!(resp.message().starts_with("M_x\tN.m\t"), "{}", resp.message());
        assert_eq!(resp.n_inputs, 3);
    }
}
