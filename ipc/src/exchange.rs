//! The two kinds of request, step and control, answered the same way whatever
//! carried them (the request-response services or the Zenoh ingress): the reply starts as `answering(request)`, the plant table's handler
//! fills it in, and a panic of the server's own becomes an Internal reply, so that
//! one bad request cannot take every controller's plant down.

use std::fmt::Debug;
use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::payload::{ControlRequest, ControlResponse, Status, StepRequest, StepResponse};
use crate::plants::{PlantTable, Reply};

/// What the server needs to know of one kind of request.
pub(crate) trait Exchange {
    /// The request as the request-response service carries it.
    type Request: Debug + Copy;
    /// Its reply.
    type Response: Debug + Copy + Reply;

    /// A reply to `request` that says nothing yet but how many requests the server
    /// had served before it.
    fn answering(request: &Self::Request, served: u64) -> Self::Response;
    /// The plant table's handler for this kind.
    fn handle(table: &mut PlantTable, owner: u128, request: &Self::Request, response: &mut Self::Response);
}

/// Step requests.
pub(crate) struct Steps;

/// Control requests (create, describe, set, save, restore, batches, ...).
pub(crate) struct Controls;

/// The phrase of a reply whose handler panicked.
pub(crate) const INTERNAL_FAILURE: &str = "the server failed internally while answering this request";

/// Runs the handler of `E` on `request`; a panic leaves an Internal reply instead.
pub(crate) fn handle_guarded<E: Exchange>(
    table: &mut PlantTable,
    owner: u128,
    request: &E::Request,
    response: &mut E::Response,
) {
    // Plants catch model panics themselves; this catches the server's own bugs.
    if catch_unwind(AssertUnwindSafe(|| E::handle(table, owner, request, response))).is_err() {
        *response = E::answering(request, 0);
        response.refuse(Status::Internal, format_args!("{INTERNAL_FAILURE}"));
    }
}

impl Exchange for Steps {
    type Request = StepRequest;
    type Response = StepResponse;

    fn answering(request: &StepRequest, served: u64) -> StepResponse {
        StepResponse {
            served,
            ..StepResponse::answering(request)
        }
    }
    fn handle(table: &mut PlantTable, owner: u128, request: &StepRequest, response: &mut StepResponse) {
        table.handle_step(owner, request, response);
    }
}

impl Exchange for Controls {
    type Request = ControlRequest;
    type Response = ControlResponse;

    fn answering(request: &ControlRequest, served: u64) -> ControlResponse {
        ControlResponse {
            served,
            ..ControlResponse::answering(request)
        }
    }
    fn handle(table: &mut PlantTable, owner: u128, request: &ControlRequest, response: &mut ControlResponse) {
        table.handle_control(owner, request, response);
    }
}
