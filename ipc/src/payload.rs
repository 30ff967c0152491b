//! The wire format of the plant service, protocol version 3.
//!
//! Two request-response services carry it (names in [`crate::service`]):
//!
//! - the **step** service, the hot path, carries [`StepRequest`] and [`StepResponse`]
//!   (set inputs and step, set inputs, get outputs) with messages small enough for a
//!   round trip of a few microseconds;
//! - the **control** service carries [`ControlRequest`] and [`ControlResponse`]:
//!   create (the reply holds the handle and the variable layout by name), destroy,
//!   reset, describe, save and restore a state, and a batch step of several plants.
//!
//! Every message is plain `#[repr(C)]` data with fixed-size arrays only, so C and C++
//! clients declare the same layout (`include/attitude_plant.h`, generated from this
//! file and compared with it field by field; Python's local client goes through the
//! Rust client, and its Zenoh client `attitude.remote` declares the layout once more
//! in `python/attitude/_wire.py`, which its tests compare with the C header).
//! iceoryx2 checks the type name, size and alignment when a service is opened but
//! not the field layout, so the layout is pinned by static assertions and versioned
//! twice: in the type names (`...V3`) and in the `version` field of every message.
//! A client of another version cannot open the services (iceoryx2 refuses the
//! type names), and a request of another `version` is refused with
//! [`Status::WrongVersion`].
//!
//! # Idempotent steps and deadlines (new in version 3)
//!
//! A step names the plant time it starts from ([`StepRequest::t_start_s`], and
//! [`ControlRequest::start_times_s`] for each plant of a batch): a request for a
//! time the plant has left is refused with [`Status::WrongStartTime`] and the reply
//! carries where the plant is, so a client that lost a reply resyncs instead of
//! stepping twice. Every request may carry a deadline (`deadline_ns`, on this
//! host's `CLOCK_MONOTONIC`, 0 for none): one whose deadline has passed when the
//! server takes it up, or before a later slice of its work, is dropped, unanswered
//! but for [`Status::Expired`], and changes nothing. The work a request may cause is
//! a budget of internal integrator steps that every reply states
//! (`work_budget_steps`, beside the `work_steps` the request took).
//!
//! Enumerations travel as `u32` codes, never as Rust enums: a foreign client may send
//! any bit pattern, and an invalid discriminant of a Rust enum would be undefined
//! behaviour. Names travel as NUL-padded UTF-8; a name that is not valid UTF-8 is
//! refused with [`Status::InvalidArgument`] (see [`decode_name`]).
//!
//! Values are in the units of the model description (SI, radians). Variables are
//! counted in one group order everywhere: parameters, inputs, states, outputs. A step
//! returns the *outputs* in the FMI sense: the states, then the calculated outputs.
//!
//! # Limits
//!
//! Sized for the largest catalog model with room to spare (an aircraft model of
//! about 30 parameters, 10 states and 30 outputs; a reaction-wheel spacecraft of
//! about 45 parameters) and checked when a plant is created ([`Status::ModelTooLarge`]):
//!
//! | limit | value | what |
//! |---|---:|---|
//! | [`MAX_INPUTS`] | 32 | inputs of one model |
//! | [`MAX_OUTPUTS`] | 128 | states plus calculated outputs of one model |
//! | [`MAX_VARIABLES`] | 256 | all variables of one model (the layout) |
//! | [`MAX_OVERRIDES`] | 128 | values set by name in one create request |
//! | [`MAX_BATCH`] | 64 | plants in one batch step |
//! | [`MAX_BULK_VALUES`] | 4096 | values in one control message (batch, snapshot) |
//! | [`NAME_LEN`] | 32 | bytes of a name |
//! | [`MESSAGE_LEN`] | 256 | bytes of a message |

use core::fmt;
use core::mem::{align_of, offset_of, size_of};

use iceoryx2::prelude::ZeroCopySend;

/// The protocol version in every message; a server rejects any other.
pub const PROTOCOL_VERSION: u32 = 3;
/// Most inputs of a model.
pub const MAX_INPUTS: usize = 32;
/// Most outputs (states plus calculated outputs) of a model.
pub const MAX_OUTPUTS: usize = 128;
/// Most variables of a model, all four groups together.
pub const MAX_VARIABLES: usize = 256;
/// Most named values one create request carries.
pub const MAX_OVERRIDES: usize = 128;
/// Most plants one batch step carries.
pub const MAX_BATCH: usize = 64;
/// Most values one control message carries.
pub const MAX_BULK_VALUES: usize = 4096;
/// Bytes of a variable or model name, UTF-8, NUL-padded (no terminator when full).
pub const NAME_LEN: usize = 32;
/// Bytes of a message, UTF-8, NUL-padded.
pub const MESSAGE_LEN: usize = 256;
/// [`ControlResponse::types`]: a real number.
pub const VARIABLE_REAL: u8 = 0;
/// [`ControlResponse::types`]: an integer (carried as an integral f64).
pub const VARIABLE_INTEGER: u8 = 1;
/// [`ControlResponse::types`]: a Boolean (carried as 0.0 or 1.0).
pub const VARIABLE_BOOLEAN: u8 = 2;

/// What a [`StepRequest`] asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum StepKind {
    /// Hold `inputs[..n_inputs]` over `h_s` seconds and advance; reply with the outputs.
    Step = 1,
    /// Set `inputs[..n_inputs]` without stepping; reply with the outputs.
    SetInputs = 2,
    /// Reply with the outputs at the current time; change nothing.
    GetOutputs = 3,
}

/// What a [`ControlRequest`] asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ControlKind {
    /// Create a plant of `model` with `overrides[..n_overrides]` (parameters, initial
    /// states and inputs by name, applied in order), an optional full initial state
    /// in `values[..n_values]` and an optional tolerance `rtol`. The reply carries the
    /// `handle`, the counts, every variable's name in `names`, its type in `types`
    /// and its value in `values` (parameters, inputs, states, outputs).
    Create = 1,
    /// Destroy plant `handle`.
    Destroy = 2,
    /// Put plant `handle` back to the state it was created in; reply as Create.
    Reset = 3,
    /// Describe variable `index` of `model` (counted over the four groups in order):
    /// `names[0]` is its name, `types[0]` its type, `values[..3]` its start value,
    /// minimum and maximum (+-infinity when unbounded), `message` holds
    /// `name<TAB>unit<TAB>group<TAB>type<TAB>description` and `truncated` says if
    /// that was cut. With `handle` other than 0, refused unless that plant is the
    /// requester's and of `model` (a client attaching by handle checks the model).
    Describe = 4,
    /// Save everything that determines plant `handle`'s future into `values`
    /// (an opaque snapshot of `n_values` words, see [`crate::snapshot`]).
    Save = 5,
    /// Restore plant `handle` from a snapshot in `values[..n_values]` saved from a plant
    /// of the same model; reply with the outputs.
    Restore = 6,
    /// Step the plants `handles[..n_handles]` by `h_s`, each with its inputs taken in
    /// turn from `values`; reply with every plant's outputs in turn in `values`, one
    /// status per plant in `statuses` and the time of each in `times_s`.
    BatchStep = 7,
}

macro_rules! from_code {
    ($ty:ident { $($variant:ident),+ }) => {
        impl $ty {
            /// Every code, in order.
            pub const ALL: &'static [$ty] = &[$($ty::$variant),+];

            /// Decodes a wire code.
            pub fn from_code(code: u32) -> Option<Self> {
                Self::ALL.iter().copied().find(|k| *k as u32 == code)
            }
        }
    };
}

from_code!(StepKind {
    Step,
    SetInputs,
    GetOutputs
});
from_code!(ControlKind {
    Create,
    Destroy,
    Reset,
    Describe,
    Save,
    Restore,
    BatchStep
});

/// The outcome of a request, as carried in the `status` of a response. Every status
/// other than `Ok` comes with one sentence in `message`, and the plant the request
/// named is exactly as it was before.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Status {
    /// Done.
    Ok = 0,
    /// The request's `version` is not [`PROTOCOL_VERSION`].
    WrongVersion = 1,
    /// The request's `kind` is not one of its service's kinds.
    UnknownKind = 2,
    /// No model of that name is in the catalog.
    UnknownModel = 3,
    /// No plant of this client has that handle (never created, destroyed, or another
    /// client's: the answer is the same, so handles cannot be probed).
    UnknownPlant = 4,
    /// An argument is malformed: a count out of range, a non-finite value, a step
    /// that is not positive, a name that is not UTF-8.
    InvalidArgument = 5,
    /// A named value names no variable of the model, or one that cannot be set.
    UnknownVariable = 6,
    /// The parameters are not admissible (a singular inertia tensor, say).
    InvalidParameters = 7,
    /// The initial state is not admissible (a zero quaternion, say).
    InvalidState = 8,
    /// The integration failed or the model panicked; the step was undone.
    StepFailed = 9,
    /// The server, or this client's share of it, holds as many plants as allowed.
    TooManyPlants = 10,
    /// The model has more variables than one message carries.
    ModelTooLarge = 11,
    /// The server hit a bug while answering (it caught the panic and carries on).
    Internal = 12,
    /// The request asks for more work than the server does in one request (a step
    /// longer than its limit, a tolerance tighter than its limit).
    TooMuchWork = 13,
    /// A snapshot is corrupted, of another model, or of another layout.
    InvalidSnapshot = 14,
    /// A step starts from a time the plant is not at (it has left it: an earlier
    /// request with that start was carried out); the reply says where the plant is.
    WrongStartTime = 15,
    /// The request's deadline passed before the server carried it out; it was dropped.
    Expired = 16,
    /// Another request of this client is still working on the plant.
    PlantBusy = 17,
}

from_code!(Status {
    Ok,
    WrongVersion,
    UnknownKind,
    UnknownModel,
    UnknownPlant,
    InvalidArgument,
    UnknownVariable,
    InvalidParameters,
    InvalidState,
    StepFailed,
    TooManyPlants,
    ModelTooLarge,
    Internal,
    TooMuchWork,
    InvalidSnapshot,
    WrongStartTime,
    Expired,
    PlantBusy
});

/// A field of a wire struct as C and Python must declare it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WireField {
    /// The field's name (the same in C and Python).
    pub name: &'static str,
    /// Its Rust type as written in this file (`u32`, `[f64; MAX_INPUTS]`, `Wake`).
    pub rust_type: &'static str,
    /// Its offset in the struct \[bytes\].
    pub offset: usize,
    /// Its size \[bytes\].
    pub size: usize,
}

/// A wire struct's layout, taken from its declaration here, from which the tests
/// generate the C header's structs and check the Python mirror field by field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WireStruct {
    /// The Rust name.
    pub name: &'static str,
    /// The name iceoryx2 compares when a service is opened (Python's `type_name()`).
    pub type_name: &'static str,
    /// The C name in `include/attitude_plant.h`.
    pub c_name: &'static str,
    /// Size \[bytes\].
    pub size: usize,
    /// Alignment \[bytes\].
    pub align: usize,
    /// Every field in order.
    pub fields: &'static [WireField],
}

/// Declares a wire struct: `#[repr(C)]`, `ZeroCopySend` with its iceoryx2 type name,
/// and its [`WireStruct`] layout as the associated constant `WIRE`.
macro_rules! wire_struct {
    (
        $(#[doc = $doc:expr])*
        #[derive($($derive:ident),*)]
        #[type_name($type_name:literal)]
        pub struct $name:ident as $c_name:literal {
            $( $(#[doc = $fdoc:expr])* pub $field:ident : $ty:ty, )*
        }
    ) => {
        $(#[doc = $doc])*
        #[derive($($derive),*)]
        #[type_name($type_name)]
        #[repr(C)]
        pub struct $name {
            $( $(#[doc = $fdoc])* pub $field: $ty, )*
        }

        impl $name {
            /// This struct's layout, for the C header and the layout tests.
            pub const WIRE: WireStruct = WireStruct {
                name: stringify!($name),
                type_name: $type_name,
                c_name: $c_name,
                size: size_of::<$name>(),
                align: align_of::<$name>(),
                fields: &[$(WireField {
                    name: stringify!($field),
                    rust_type: stringify!($ty),
                    offset: offset_of!($name, $field),
                    size: size_of::<$ty>(),
                }),*],
            };
        }
    };
}

wire_struct! {
    /// Who wants to be woken when a response is sent, carried in every request.
    ///
    /// A client that blocks instead of spinning sets `wake` to 1 and `client_tag` to the
    /// tag of its wake event service ([`crate::service::wake_service_name`]); the server
    /// notifies that service after sending the response.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend)]
    #[type_name("AttitudeWakeV3")]
    pub struct Wake as "attitude_wake" {
        /// 1: notify the client's wake event after answering; 0: the client spins.
        pub wake: u32,
        /// Zero.
        pub reserved: u32,
        /// The client's wake tag (random, nonzero).
        pub client_tag: u64,
    }
}

wire_struct! {
    /// A value for a variable given by name.
    ///
    /// Layout (40 bytes, align 8): `name` [u8; 32] @0 (UTF-8, NUL-padded), `value` f64 @32.
    #[derive(Debug, Clone, Copy, ZeroCopySend)]
    #[type_name("AttitudeNamedValueV3")]
    pub struct NamedValue as "attitude_wire_named_value" {
        /// Variable name, UTF-8, NUL-padded.
        pub name: [u8; NAME_LEN],
        /// Value, in the variable's unit.
        pub value: f64,
    }
}

impl NamedValue {
    /// An empty entry (all zero).
    pub const ZERO: NamedValue = NamedValue {
        name: [0; NAME_LEN],
        value: 0.0,
    };
}

wire_struct! {
    /// A request on the step service.
    ///
    /// Layout (328 bytes, align 8, no padding; offsets in bytes): `version` u32 @0,
    /// `kind` u32 @4, `seq` u64 @8, `handle` u64 @16, `t_start_s` f64 @24, `h_s` f64 @32,
    /// `deadline_ns` u64 @40, `n_inputs` u32 @48, `reserved` u32 @52, `wake` [`Wake`] @56,
    /// `inputs` [f64; 32] @72.
    #[derive(Debug, Clone, Copy, ZeroCopySend)]
    #[type_name("AttitudeStepRequestV3")]
    pub struct StepRequest as "attitude_step_request" {
        /// [`PROTOCOL_VERSION`].
        pub version: u32,
        /// A [`StepKind`] code.
        pub kind: u32,
        /// Chosen by the client, echoed in the response and checked there, so that a
        /// response to any other request is detected rather than used (iceoryx2 #1905).
        pub seq: u64,
        /// The plant's handle, as the create reply gave it.
        pub handle: u64,
        /// The plant time the step starts from \[s\] (Step only): the time of the
        /// plant's last reply. A step from a time the plant is not at is refused with
        /// [`Status::WrongStartTime`], so a step sent twice is carried out once.
        pub t_start_s: f64,
        /// Step length \[s\]: finite, > 0 and at most the server's limit (Step only).
        pub h_s: f64,
        /// When the client stops waiting: `CLOCK_MONOTONIC` of this host \[ns\], 0 for
        /// never. A request the server takes up, or would work on further, after it is
        /// dropped ([`Status::Expired`]) and changes nothing.
        pub deadline_ns: u64,
        /// The number of inputs in `inputs`: the model's, or 0 to keep the current inputs.
        pub n_inputs: u32,
        /// Zero.
        pub reserved: u32,
        /// Whom to wake after answering.
        pub wake: Wake,
        /// Inputs in description order, in their units.
        pub inputs: [f64; MAX_INPUTS],
    }
}

wire_struct! {
    /// A response on the step service.
    ///
    /// Layout (1336 bytes, align 8, no padding): `version` u32 @0, `status` u32 @4,
    /// `seq` u64 @8, `handle` u64 @16, `t_s` f64 @24, `kind` u32 @32, `n_outputs` u32 @36,
    /// `served` u64 @40, `work_steps` u32 @48, `work_budget_steps` u32 @52,
    /// `outputs` [f64; 128] @56, `message` [u8; 256] @1080.
    #[derive(Debug, Clone, Copy, ZeroCopySend)]
    #[type_name("AttitudeStepResponseV3")]
    pub struct StepResponse as "attitude_step_response" {
        /// [`PROTOCOL_VERSION`].
        pub version: u32,
        /// A [`Status`] code.
        pub status: u32,
        /// The `seq` of the request this answers.
        pub seq: u64,
        /// The request's handle.
        pub handle: u64,
        /// Plant time after the request \[s\].
        pub t_s: f64,
        /// The request's `kind`.
        pub kind: u32,
        /// The number of entries used in `outputs`.
        pub n_outputs: u32,
        /// How many requests the server had answered before this one, over both services
        /// (lets a client see how many others were served between two of its requests).
        pub served: u64,
        /// Internal integrator steps (accepted and rejected) this request took.
        pub work_steps: u32,
        /// The most internal integrator steps one request may take on this server: a
        /// step that needs more is refused with [`Status::TooMuchWork`], unstepped.
        pub work_budget_steps: u32,
        /// The states, then the calculated outputs, in their units: also with
        /// [`Status::WrongStartTime`], where the plant is.
        pub outputs: [f64; MAX_OUTPUTS],
        /// One sentence when `status` is not Ok; UTF-8, NUL-padded.
        pub message: [u8; MESSAGE_LEN],
    }
}

wire_struct! {
    /// A request on the control service.
    ///
    /// Layout (39024 bytes, align 8, no padding): `version` u32 @0, `kind` u32 @4,
    /// `seq` u64 @8, `handle` u64 @16, `h_s` f64 @24, `rtol` f64 @32, `deadline_ns` u64 @40,
    /// `wake` [`Wake`] @48, `n_overrides` u32 @64, `n_values` u32 @68, `n_handles` u32 @72,
    /// `index` u32 @76, `model` [u8; 32] @80, `handles` [u64; 64] @112,
    /// `start_times_s` [f64; 64] @624, `overrides` [NamedValue; 128] @1136,
    /// `values` [f64; 4096] @6256.
    #[derive(Debug, Clone, Copy, ZeroCopySend)]
    #[type_name("AttitudeControlRequestV3")]
    pub struct ControlRequest as "attitude_control_request" {
        /// [`PROTOCOL_VERSION`].
        pub version: u32,
        /// A [`ControlKind`] code.
        pub kind: u32,
        /// Chosen by the client, echoed and checked as in [`StepRequest::seq`].
        pub seq: u64,
        /// The plant (Destroy, Reset, Save, Restore; Describe: 0, or a plant to check).
        pub handle: u64,
        /// Step length \[s\] (BatchStep).
        pub h_s: f64,
        /// Relative tolerance of the DP5(4) integrator (Create); 0 keeps the model's.
        pub rtol: f64,
        /// As [`StepRequest::deadline_ns`].
        pub deadline_ns: u64,
        /// Whom to wake after answering.
        pub wake: Wake,
        /// Entries used in `overrides` (Create).
        pub n_overrides: u32,
        /// Entries used in `values`: 0 or the number of states (Create), the snapshot's
        /// length (Restore), the sum of the plants' inputs (BatchStep).
        pub n_values: u32,
        /// Entries used in `handles` (BatchStep).
        pub n_handles: u32,
        /// The variable's index over the four groups (Describe).
        pub index: u32,
        /// The model name (Create, Describe), UTF-8, NUL-padded.
        pub model: [u8; NAME_LEN],
        /// The plants of a batch step, in order.
        pub handles: [u64; MAX_BATCH],
        /// The time each plant of a batch step starts from \[s\], as
        /// [`StepRequest::t_start_s`].
        pub start_times_s: [f64; MAX_BATCH],
        /// Values set by name (Create).
        pub overrides: [NamedValue; MAX_OVERRIDES],
        /// A full initial state (Create), a snapshot (Restore), inputs (BatchStep).
        pub values: [f64; MAX_BULK_VALUES],
    }
}

wire_struct! {
    /// A response on the control service.
    ///
    /// Layout (42320 bytes, align 8, no padding): `version` u32 @0, `status` u32 @4,
    /// `seq` u64 @8, `handle` u64 @16, `t_s` f64 @24, `served` u64 @32, `kind` u32 @40,
    /// `n_values` u32 @44, `n_parameters` u32 @48, `n_inputs` u32 @52, `n_states` u32 @56,
    /// `n_outputs` u32 @60, `n_handles` u32 @64, `truncated` u32 @68, `work_steps` u32 @72,
    /// `work_budget_steps` u32 @76, `statuses` [u32; 64] @80, `times_s` [f64; 64] @336,
    /// `names` [[u8; 32]; 256] @848, `types` [u8; 256] @9040, `values` [f64; 4096] @9296,
    /// `message` [u8; 256] @42064.
    #[derive(Debug, Clone, Copy, ZeroCopySend)]
    #[type_name("AttitudeControlResponseV3")]
    pub struct ControlResponse as "attitude_control_response" {
        /// [`PROTOCOL_VERSION`].
        pub version: u32,
        /// A [`Status`] code.
        pub status: u32,
        /// The `seq` of the request this answers.
        pub seq: u64,
        /// The plant: the new handle after Create.
        pub handle: u64,
        /// Plant time after the request \[s\].
        pub t_s: f64,
        /// As [`StepResponse::served`].
        pub served: u64,
        /// The request's `kind`.
        pub kind: u32,
        /// Entries used in `values`.
        pub n_values: u32,
        /// The model's number of parameters (Create, Reset, Describe).
        pub n_parameters: u32,
        /// The model's number of inputs.
        pub n_inputs: u32,
        /// The model's number of states.
        pub n_states: u32,
        /// The model's number of calculated outputs (states not included).
        pub n_outputs: u32,
        /// Entries used in `statuses` and `times_s` (BatchStep).
        pub n_handles: u32,
        /// 1 if the Describe text in `message` was cut to fit.
        pub truncated: u32,
        /// As [`StepResponse::work_steps`] (a batch: all its plants' together).
        pub work_steps: u32,
        /// As [`StepResponse::work_budget_steps`] (a batch: all its plants' together);
        /// the create reply tells it before the first step.
        pub work_budget_steps: u32,
        /// One [`Status`] per plant of a batch step.
        pub statuses: [u32; MAX_BATCH],
        /// Each batch plant's time after the step \[s\].
        pub times_s: [f64; MAX_BATCH],
        /// Create, Reset: every variable's name in the one group order. Describe: the name.
        pub names: [[u8; NAME_LEN]; MAX_VARIABLES],
        /// Create, Reset: every variable's type in the one group order, as
        /// [`VARIABLE_REAL`], [`VARIABLE_INTEGER`] or [`VARIABLE_BOOLEAN`] (all values
        /// travel as f64: an Integer holds an integral value, a Boolean 0 or 1).
        /// Describe: the type in `types[0]`.
        pub types: [u8; MAX_VARIABLES],
        /// Create, Reset: every variable's value in the one group order. Save: the
        /// snapshot. Restore: the outputs. BatchStep: every plant's outputs in turn.
        pub values: [f64; MAX_BULK_VALUES],
        /// One sentence when `status` is not Ok (for a batch: the first failure).
        pub message: [u8; MESSAGE_LEN],
    }
}

/// Every wire struct of the request-response services, in the order the C header
/// declares them.
pub const WIRE_STRUCTS: [WireStruct; 6] = [
    Wake::WIRE,
    NamedValue::WIRE,
    StepRequest::WIRE,
    StepResponse::WIRE,
    ControlRequest::WIRE,
    ControlResponse::WIRE,
];

/// Every wire constant by its name here (C prefixes `ATTITUDE_`, Python uses it as is).
pub const WIRE_CONSTANTS: [(&str, usize); 12] = [
    ("PROTOCOL_VERSION", PROTOCOL_VERSION as usize),
    ("MAX_INPUTS", MAX_INPUTS),
    ("MAX_OUTPUTS", MAX_OUTPUTS),
    ("MAX_VARIABLES", MAX_VARIABLES),
    ("MAX_OVERRIDES", MAX_OVERRIDES),
    ("MAX_BATCH", MAX_BATCH),
    ("MAX_BULK_VALUES", MAX_BULK_VALUES),
    ("NAME_LEN", NAME_LEN),
    ("MESSAGE_LEN", MESSAGE_LEN),
    ("VARIABLE_REAL", VARIABLE_REAL as usize),
    ("VARIABLE_INTEGER", VARIABLE_INTEGER as usize),
    ("VARIABLE_BOOLEAN", VARIABLE_BOOLEAN as usize),
];

// The layout is part of the protocol, declared again in C and Python (generated and
// compared by the tests from WIRE_STRUCTS): fail the build if it drifts here.
const _: () = assert!(size_of::<Wake>() == 16 && align_of::<Wake>() == 8);
const _: () = assert!(size_of::<NamedValue>() == 40 && align_of::<NamedValue>() == 8);
const _: () = assert!(size_of::<StepRequest>() == 328 && align_of::<StepRequest>() == 8);
const _: () = assert!(offset_of!(StepRequest, wake) == 56 && offset_of!(StepRequest, inputs) == 72);
const _: () = assert!(size_of::<StepResponse>() == 1336 && align_of::<StepResponse>() == 8);
const _: () = assert!(offset_of!(StepResponse, outputs) == 56 && offset_of!(StepResponse, message) == 1080);
const _: () = assert!(size_of::<ControlRequest>() == 39024 && align_of::<ControlRequest>() == 8);
const _: () = assert!(offset_of!(ControlRequest, handles) == 112 && offset_of!(ControlRequest, overrides) == 1136);
const _: () = assert!(offset_of!(ControlRequest, values) == 6256);
const _: () = assert!(size_of::<ControlResponse>() == 42320 && align_of::<ControlResponse>() == 8);
const _: () = assert!(offset_of!(ControlResponse, statuses) == 80 && offset_of!(ControlResponse, times_s) == 336);
const _: () = assert!(offset_of!(ControlResponse, names) == 848 && offset_of!(ControlResponse, types) == 9040);
const _: () = assert!(offset_of!(ControlResponse, values) == 9296 && offset_of!(ControlResponse, message) == 42064);

impl StepRequest {
    /// A request of `kind` with every other field zero.
    pub const fn new(kind: StepKind) -> Self {
        StepRequest {
            version: PROTOCOL_VERSION,
            kind: kind as u32,
            seq: 0,
            handle: 0,
            t_start_s: 0.0,
            h_s: 0.0,
            deadline_ns: 0,
            n_inputs: 0,
            reserved: 0,
            wake: Wake {
                wake: 0,
                reserved: 0,
                client_tag: 0,
            },
            inputs: [0.0; MAX_INPUTS],
        }
    }
}

impl StepResponse {
    /// A successful, empty answer to `request` (version, kind, seq and handle filled in).
    pub const fn answering(request: &StepRequest) -> Self {
        StepResponse {
            version: PROTOCOL_VERSION,
            status: Status::Ok as u32,
            seq: request.seq,
            handle: request.handle,
            t_s: 0.0,
            kind: request.kind,
            n_outputs: 0,
            served: 0,
            work_steps: 0,
            work_budget_steps: 0,
            outputs: [0.0; MAX_OUTPUTS],
            message: [0; MESSAGE_LEN],
        }
    }

    /// The message as text (up to the first NUL; invalid UTF-8 cut).
    pub fn message(&self) -> &str {
        message_str(&self.message)
    }

    /// The used part of `outputs`.
    pub fn outputs(&self) -> &[f64] {
        &self.outputs[..(self.n_outputs as usize).min(MAX_OUTPUTS)]
    }
}

impl ControlRequest {
    /// A request of `kind` with every other field zero.
    pub const fn new(kind: ControlKind) -> Self {
        ControlRequest {
            version: PROTOCOL_VERSION,
            kind: kind as u32,
            seq: 0,
            handle: 0,
            h_s: 0.0,
            rtol: 0.0,
            deadline_ns: 0,
            wake: Wake {
                wake: 0,
                reserved: 0,
                client_tag: 0,
            },
            n_overrides: 0,
            n_values: 0,
            n_handles: 0,
            index: 0,
            model: [0; NAME_LEN],
            handles: [0; MAX_BATCH],
            start_times_s: [0.0; MAX_BATCH],
            overrides: [NamedValue::ZERO; MAX_OVERRIDES],
            values: [0.0; MAX_BULK_VALUES],
        }
    }
}

impl ControlResponse {
    /// A successful, empty answer to `request`.
    pub const fn answering(request: &ControlRequest) -> Self {
        ControlResponse {
            version: PROTOCOL_VERSION,
            status: Status::Ok as u32,
            seq: request.seq,
            handle: request.handle,
            t_s: 0.0,
            served: 0,
            kind: request.kind,
            n_values: 0,
            n_parameters: 0,
            n_inputs: 0,
            n_states: 0,
            n_outputs: 0,
            n_handles: 0,
            truncated: 0,
            work_steps: 0,
            work_budget_steps: 0,
            statuses: [0; MAX_BATCH],
            times_s: [0.0; MAX_BATCH],
            names: [[0; NAME_LEN]; MAX_VARIABLES],
            types: [0; MAX_VARIABLES],
            values: [0.0; MAX_BULK_VALUES],
            message: [0; MESSAGE_LEN],
        }
    }

    /// The message as text.
    pub fn message(&self) -> &str {
        message_str(&self.message)
    }

    /// The used part of `values`.
    pub fn values(&self) -> &[f64] {
        &self.values[..(self.n_values as usize).min(MAX_BULK_VALUES)]
    }

    /// Number of variables the counts add up to.
    pub fn n_variables(&self) -> usize {
        [self.n_parameters, self.n_inputs, self.n_states, self.n_outputs]
            .iter()
            .map(|n| *n as usize)
            .sum()
    }
}

/// Why a name field cannot be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NameError {
    /// The field is all NUL.
    Empty,
    /// The bytes before the first NUL are not UTF-8; the first bad byte is at `at`.
    NotUtf8 {
        /// Offset of the first invalid byte.
        at: usize,
    },
    /// A NUL is followed by something other than NUL padding.
    BadPadding,
}

impl fmt::Display for NameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NameError::Empty => write!(f, "is empty"),
            NameError::NotUtf8 { at } => write!(f, "is not valid UTF-8 (byte {at} is wrong)"),
            NameError::BadPadding => write!(f, "has bytes after its terminating NUL"),
        }
    }
}

/// The text of a NUL-padded UTF-8 name field, strictly: it must be valid UTF-8 up to
/// the first NUL, nonempty, and padded with NULs only.
pub fn decode_name(bytes: &[u8]) -> Result<&str, NameError> {
    let end = bytes.iter().position(|b| *b == 0).unwrap_or(bytes.len());
    if end == 0 {
        return Err(NameError::Empty);
    }
    if bytes[end..].iter().any(|b| *b != 0) {
        return Err(NameError::BadPadding);
    }
    core::str::from_utf8(&bytes[..end]).map_err(|e| NameError::NotUtf8 { at: e.valid_up_to() })
}

/// The text of a NUL-padded message field, for display: up to the first NUL, cut at
/// the last valid character if the bytes are not UTF-8 (a message is never parsed).
pub fn message_str(bytes: &[u8]) -> &str {
    let end = bytes.iter().position(|b| *b == 0).unwrap_or(bytes.len());
    match core::str::from_utf8(&bytes[..end]) {
        Ok(s) => s,
        Err(e) => core::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or(""),
    }
}

/// A name that does not fit a name field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NameTooLong {
    /// Its length in bytes.
    pub len: usize,
}

impl fmt::Display for NameTooLong {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a name of {} bytes does not fit the {NAME_LEN}-byte field", self.len)
    }
}

/// Writes `name` NUL-padded into a name field; fails if it is longer than
/// [`NAME_LEN`] bytes. Any other bad name (empty, unknown) is the server's to reject.
pub fn encode_name(name: &str) -> Result<[u8; NAME_LEN], NameTooLong> {
    let bytes = name.as_bytes();
    if bytes.len() > NAME_LEN {
        return Err(NameTooLong { len: bytes.len() });
    }
    let mut out = [0u8; NAME_LEN];
    out[..bytes.len()].copy_from_slice(bytes);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip() {
        for k in [StepKind::Step, StepKind::SetInputs, StepKind::GetOutputs] {
            assert_eq!(StepKind::from_code(k as u32), Some(k));
        }
        assert_eq!(ControlKind::from_code(7), Some(ControlKind::BatchStep));
        assert_eq!(ControlKind::from_code(0), None);
        assert_eq!(
            Status::from_code(Status::InvalidSnapshot as u32),
            Some(Status::InvalidSnapshot)
        );
        assert_eq!(Status::from_code(99), None);
    }

    #[test]
    fn names_encode_and_decode_strictly() {
        assert_eq!(
            decode_name(&encode_name("RigidSpacecraft").unwrap()),
            Ok("RigidSpacecraft")
        );
        assert!(encode_name(&"x".repeat(33)).is_err());
        assert_eq!(decode_name(&encode_name(&"x".repeat(32)).unwrap()).unwrap().len(), 32);
        let mut bad = encode_name("J_xx").unwrap();
        bad[4] = 0xff;
        assert_eq!(decode_name(&bad), Err(NameError::NotUtf8 { at: 4 }));
        bad = encode_name("J_xx").unwrap();
        bad[10] = b'y';
        assert_eq!(decode_name(&bad), Err(NameError::BadPadding));
        assert_eq!(decode_name(&[0; NAME_LEN]), Err(NameError::Empty));
    }
}
