//! Create: a plant of a catalog model, with values by name, an optional full initial
//! state and tolerance, checked in full before it joins the table.

use attitude::integrator::Method;
use attitude::model::VariableGroup;
use attitude::models::{self, CatalogEntry};
use attitude::simulator::{Plant, PlantError};

use super::{Entry, Explain, PlantTable, Refused, fits_the_wire, reject, status_of, write_layout};
use attitude::format::Short;

use crate::message::{Count, Quoted};
use crate::payload::{ControlRequest, ControlResponse, MAX_OVERRIDES, NAME_LEN, PROTOCOL_VERSION, Status, decode_name};

/// The counts and the tolerance of a create request, checked against the model.
struct CreateArgs {
    n_overrides: usize,
    /// 0, or the number of states of a full initial state.
    n_state: usize,
    /// `None` keeps the model's tolerance.
    rtol: Option<f64>,
}

impl PlantTable {
    /// Answers a Create request.
    pub(super) fn create(
        &mut self,
        owner: u128,
        request: &ControlRequest,
        response: &mut ControlResponse,
    ) -> Result<(), Refused> {
        self.check_room(owner, response)?;
        let entry = catalog_entry(&request.model, response)?;
        let d = entry.description;
        if let Err(why) = fits_the_wire(d) {
            return reject!(
                response,
                Status::ModelTooLarge,
                "the model {} is too large for protocol version {PROTOCOL_VERSION}: {why}",
                d.name
            );
        }
        let args = self.create_args(entry, request, response)?;
        let mut plant = build(entry, request, &args, response)?;
        let handle = self.new_handle();
        write_layout(plant.as_mut(), response);
        response.handle = handle;
        let created = plant.snapshot();
        let number = self.next_number;
        self.next_number += 1;
        self.plants.insert(
            handle,
            Entry {
                owner,
                number,
                plant,
                created,
                mark: None,
            },
        );
        Ok(())
    }

    /// Refuses a plant beyond the server's or `owner`'s share.
    fn check_room(&self, owner: u128, response: &mut ControlResponse) -> Result<(), Refused> {
        if self.plants.len() >= self.limits.max_plants {
            return reject!(
                response,
                Status::TooManyPlants,
                "the server already holds its maximum of {}; destroy one first",
                Count(self.limits.max_plants, "plant")
            );
        }
        if self.count_of(owner) >= self.limits.max_plants_per_client {
            return reject!(
                response,
                Status::TooManyPlants,
                "this client already holds its share of {}; destroy one first",
                Count(self.limits.max_plants_per_client, "plant")
            );
        }
        Ok(())
    }

    /// Checks the request's counts and tolerance against the model and the limits.
    fn create_args(
        &self,
        entry: CatalogEntry,
        request: &ControlRequest,
        response: &mut ControlResponse,
    ) -> Result<CreateArgs, Refused> {
        let d = entry.description;
        let n_overrides = request.n_overrides as usize;
        if n_overrides > MAX_OVERRIDES {
            return reject!(
                response,
                Status::InvalidArgument,
                "the request claims {n_overrides} named values but carries at most {MAX_OVERRIDES}"
            );
        }
        let n_state = request.n_values as usize;
        if n_state != 0 && n_state != d.states.len() {
            return reject!(
                response,
                Status::InvalidArgument,
                "a full initial state of {} has {} but the request carries {n_state}",
                d.name,
                Count(d.states.len(), "value")
            );
        }
        let rtol = request.rtol;
        if rtol != 0.0 && !(rtol.is_finite() && rtol > 0.0) {
            return reject!(
                response,
                Status::InvalidArgument,
                "the tolerance must be 0 (the model's default) or a positive finite number but is {}",
                Short(rtol)
            );
        }
        if rtol != 0.0 && rtol < self.limits.min_rtol {
            return reject!(
                response,
                Status::TooMuchWork,
                "the tolerance {} is tighter than this server's limit of {}",
                Short(rtol),
                Short(self.limits.min_rtol)
            );
        }
        Ok(CreateArgs {
            n_overrides,
            n_state,
            rtol: (rtol != 0.0).then_some(rtol),
        })
    }
}

/// The catalog entry of the model a request names.
pub(super) fn catalog_entry(model: &[u8; NAME_LEN], response: &mut ControlResponse) -> Result<CatalogEntry, Refused> {
    let name = match decode_name(model) {
        Ok(n) => n,
        Err(e) => return reject!(response, Status::InvalidArgument, "the model name {e}"),
    };
    match models::find(name) {
        Some(entry) => Ok(entry),
        None => reject!(
            response,
            Status::UnknownModel,
            "there is no model named {} in the catalog",
            Quoted(name)
        ),
    }
}

/// A plant of `entry` as the request says, checked whole (a bad initial condition
/// fails here, not at the first step). On a refusal it is dropped: nothing to undo.
fn build(
    entry: CatalogEntry,
    request: &ControlRequest,
    args: &CreateArgs,
    response: &mut ControlResponse,
) -> Result<Box<dyn Plant>, Refused> {
    let mut plant = match (entry.create)() {
        Ok(p) => p,
        Err(e) => {
            return reject!(
                response,
                status_of(&e),
                "the model {} cannot be created at its defaults: {}",
                entry.description.name,
                Explain(&e)
            );
        }
    };
    for o in &request.overrides[..args.n_overrides] {
        let var = match decode_name(&o.name) {
            Ok(v) => v,
            Err(e) => return reject!(response, Status::InvalidArgument, "a variable name {e}"),
        };
        if let Err(e) = plant.set_by_name(var, o.value) {
            return reject!(
                response,
                status_of(&e),
                "the value for {} was refused: {}",
                Quoted(var),
                Explain(&e)
            );
        }
    }
    if args.n_state != 0
        && let Err(e) = plant.set_state(&request.values[..args.n_state])
    {
        return reject!(
            response,
            status_of(&e),
            "the initial state was refused: {}",
            Explain(&e)
        );
    }
    if let Some(rtol) = args.rtol
        && let Err(e) = plant.set_method(Method::Dopri5 { rtol })
    {
        return reject!(response, status_of(&e), "the tolerance was refused: {}", Explain(&e));
    }
    if let Err(e) = plant.apply_parameters() {
        return reject!(response, status_of(&e), "the parameters were refused: {}", Explain(&e));
    }
    // States set one by one (a quaternion) are checked once all are set, and the run
    // starts from them as the CLI's, the FMU's and Python's do (a non-unit attitude
    // quaternion normalised).
    if let Err(e) = plant.start_from_state() {
        if !at_a_point(&e) {
            return reject!(
                response,
                status_of(&e),
                "the initial state was refused: {}",
                Explain(&e)
            );
        }
        return match parameters_alone_refused(entry, request, args) {
            Some(at_defaults) => reject!(
                response,
                Status::InvalidParameters,
                "the parameters were refused: at the model's default state {}",
                Explain(&at_defaults)
            ),
            None => reject!(
                response,
                Status::InvalidState,
                "the initial state was refused: {}",
                Explain(&e)
            ),
        };
    }
    Ok(plant)
}

/// Whether a refusal of `check_state` is about the point (a derivative or an output
/// that is not finite there, or a model that panics there) rather than the state's
/// own check: then either the parameters or the state may be to blame.
fn at_a_point(e: &PlantError) -> bool {
    matches!(e, PlantError::Integration(_) | PlantError::ModelPanicked { .. })
}

/// Why the request's parameters alone, at the model's default state and inputs, make
/// a point that cannot be stepped from, if they do: then they are to blame
/// ([`Status::InvalidParameters`]), else the initial state ([`Status::InvalidState`]).
fn parameters_alone_refused(entry: CatalogEntry, request: &ControlRequest, args: &CreateArgs) -> Option<PlantError> {
    let mut plant = match (entry.create)() {
        Ok(p) => p,
        Err(e) => return Some(e),
    };
    let d = entry.description;
    for o in &request.overrides[..args.n_overrides] {
        if let Ok(name) = decode_name(&o.name)
            && let Some((VariableGroup::Parameter, _)) = d.find(name)
            && let Err(e) = plant.set_by_name(name, o.value)
        {
            return Some(e);
        }
    }
    plant.apply_parameters().and_then(|()| plant.check_state()).err()
}
