//! The two kinds of request, step and control, answered the same way whatever
//! carried them (the request-response services or the Zenoh ingress): the reply starts
//! as `answering(request)`, the plant table's handler fills it in (at once, or in
//! slices: [`crate::plants::Job`]), and a panic of the server's own becomes an Internal
//! reply, so that one bad request cannot take every controller's plant down.

use std::fmt::Debug;
use std::panic::{AssertUnwindSafe, catch_unwind};

use iceoryx2::prelude::ZeroCopySend;

use crate::payload::{ControlRequest, ControlResponse, Status, StepRequest, StepResponse};
use crate::plants::{Job, PlantTable, Progress, Reply};

/// What the server needs to know of one kind of request.
pub(crate) trait Exchange {
    /// The request as the request-response service carries it.
    type Request: Debug + Copy + ZeroCopySend;
    /// Its reply.
    type Response: Debug + Copy + Reply + ZeroCopySend;

    /// A reply to `request` that says nothing yet but how many requests the server
    /// had served before it.
    fn answering(request: &Self::Request, served: u64) -> Self::Response;
    /// Takes the request up at `now_ns`: answered, or a job for later slices.
    fn begin(
        table: &mut PlantTable,
        owner: u128,
        request: &Self::Request,
        response: &mut Self::Response,
        now_ns: u64,
    ) -> Progress;
    /// One more slice of `job`; whether the response is complete.
    fn resume(
        table: &mut PlantTable,
        job: &mut Job,
        request: &Self::Request,
        response: &mut Self::Response,
        now_ns: u64,
    ) -> bool;
}

/// Step requests.
pub(crate) struct Steps;

/// Control requests (create, describe, set, save, restore, batches, ...).
pub(crate) struct Controls;

/// The phrase of a reply whose handler panicked.
pub(crate) const INTERNAL_FAILURE: &str = "the server failed internally while answering this request";

/// Takes `request` up as [`Exchange::begin`] does; a panic leaves an Internal reply
/// (and every plant the unfinished job marked as before it) instead.
pub(crate) fn begin_guarded<E: Exchange>(
    table: &mut PlantTable,
    owner: u128,
    request: &E::Request,
    response: &mut E::Response,
    now_ns: u64,
) -> Progress {
    let id = table.next_job_id();
    match catch_unwind(AssertUnwindSafe(|| E::begin(table, owner, request, response, now_ns))) {
        Ok(progress) => progress,
        Err(_) => {
            table.release_job(id);
            *response = E::answering(request, 0);
            response.refuse(Status::Internal, format_args!("{INTERNAL_FAILURE}"));
            Progress::Answered
        }
    }
}

/// One more slice of `job` as [`Exchange::resume`]; a panic as in [`begin_guarded`].
pub(crate) fn resume_guarded<E: Exchange>(
    table: &mut PlantTable,
    job: &mut Job,
    request: &E::Request,
    response: &mut E::Response,
    now_ns: u64,
) -> bool {
    match catch_unwind(AssertUnwindSafe(|| E::resume(table, job, request, response, now_ns))) {
        Ok(done) => done,
        Err(_) => {
            table.release_job(job.id());
            *response = E::answering(request, 0);
            response.refuse(Status::Internal, format_args!("{INTERNAL_FAILURE}"));
            true
        }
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
    fn begin(
        table: &mut PlantTable,
        owner: u128,
        request: &StepRequest,
        response: &mut StepResponse,
        now_ns: u64,
    ) -> Progress {
        table.begin_step(owner, request, response, now_ns)
    }
    fn resume(
        table: &mut PlantTable,
        job: &mut Job,
        _request: &StepRequest,
        response: &mut StepResponse,
        now_ns: u64,
    ) -> bool {
        table.resume_step(job, response, now_ns)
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
    fn begin(
        table: &mut PlantTable,
        owner: u128,
        request: &ControlRequest,
        response: &mut ControlResponse,
        now_ns: u64,
    ) -> Progress {
        table.begin_control(owner, request, response, now_ns)
    }
    fn resume(
        table: &mut PlantTable,
        job: &mut Job,
        request: &ControlRequest,
        response: &mut ControlResponse,
        now_ns: u64,
    ) -> bool {
        table.resume_control(job, request, response, now_ns)
    }
}
