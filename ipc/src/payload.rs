//! The wire format of the plant service, protocol version 1.
//!
//! One request-response service carries every operation: a [`PlantRequest`] says
//! which one in [`PlantRequest::kind`] and the server answers with one
//! [`PlantResponse`]. Both are plain `#[repr(C)]` data with fixed-size arrays only,
//! so C, C++ and Python clients can declare the same layout. iceoryx2 checks the type
//! name, size and alignment when a service is opened but not the field layout, so the
//! layout is written out below, pinned by static assertions, and versioned twice: in
//! the type name (`...V1`) and in the `version` field of every message.
//!
//! Enumerations travel as `u32` codes, never as Rust enums: a foreign client may send
//! any bit pattern, and an invalid discriminant of a Rust enum would be undefined
//! behaviour. [`RequestKind::from_code`] and [`Status::from_code`] decode them.
//!
//! Values are in the units of the model description (SI, radians): inputs in the
//! units of `ModelDescription::inputs`, outputs in those of `states` then `outputs`.

use core::fmt;
use core::mem::{align_of, size_of};

use iceoryx2::prelude::ZeroCopySend;

/// The protocol version in every message; a server rejects any other.
pub const PROTOCOL_VERSION: u32 = 1;
/// Most values one message carries: inputs, an initial state, or all outputs.
pub const MAX_VALUES: usize = 64;
/// Most named overrides one create request carries.
pub const MAX_OVERRIDES: usize = 32;
/// Bytes of a variable or model name, UTF-8, NUL-padded (no terminator when full).
pub const NAME_LEN: usize = 32;
/// Bytes of an error message, UTF-8, NUL-padded.
pub const MESSAGE_LEN: usize = 160;

/// What a request asks for, as carried in [`PlantRequest::kind`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum RequestKind {
    /// Create a plant of `model` with `overrides`, an optional full initial state in
    /// `values[..n_values]` and an optional tolerance `rtol`. The reply carries the
    /// new `plant_id`, the variable counts, the start time and all outputs at it.
    CreatePlant = 1,
    /// Hold `values[..n_values]` as inputs and advance plant `plant_id` by `h_s`. The
    /// reply carries the new time and all outputs (states, then calculated outputs).
    Step = 2,
    /// Destroy plant `plant_id`.
    DestroyPlant = 3,
    /// Describe variable `index` of `model`, counting parameters, inputs, states and
    /// calculated outputs in that order. The reply carries the counts, the start value
    /// in `values[0]` and `"name<TAB>unit<TAB>description"` in `message`.
    Describe = 4,
}

impl RequestKind {
    /// Decodes a wire code.
    pub fn from_code(code: u32) -> Option<Self> {
        match code {
            1 => Some(RequestKind::CreatePlant),
            2 => Some(RequestKind::Step),
            3 => Some(RequestKind::DestroyPlant),
            4 => Some(RequestKind::Describe),
            _ => None,
        }
    }
}

/// The outcome of a request, as carried in [`PlantResponse::status`]. Every status
/// other than `Ok` comes with one sentence in [`PlantResponse::message`], and the
/// plant the request named is exactly as it was before.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Status {
    /// Done.
    Ok = 0,
    /// The request's `version` is not [`PROTOCOL_VERSION`].
    WrongVersion = 1,
    /// The request's `kind` is not a [`RequestKind`].
    UnknownKind = 2,
    /// No model of that name is in the catalog.
    UnknownModel = 3,
    /// No plant has that id (never created, or destroyed).
    UnknownPlant = 4,
    /// An argument is malformed: a count out of range, a non-finite value, a step
    /// that is not positive, a name that is not UTF-8.
    InvalidArgument = 5,
    /// An override names no variable of the model, or one that cannot be set.
    UnknownVariable = 6,
    /// The parameters are not admissible (a singular inertia tensor, say).
    InvalidParameters = 7,
    /// The initial state is not admissible (a zero quaternion, say).
    InvalidState = 8,
    /// The integration failed or the model panicked; the step was undone.
    StepFailed = 9,
    /// The server holds as many plants as it was started to allow.
    TooManyPlants = 10,
    /// The model has more variables than one message can carry.
    ModelTooLarge = 11,
    /// The server hit a bug while answering (it caught the panic and carries on).
    Internal = 12,
}

impl Status {
    /// Decodes a wire code.
    pub fn from_code(code: u32) -> Option<Self> {
        use Status::*;
        [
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
        ]
        .into_iter()
        .find(|s| *s as u32 == code)
    }
}

/// A value for a variable given by name (a parameter, a state or an input).
///
/// Layout (40 bytes, align 8): `name` at 0 (32 B, UTF-8, NUL-padded), `value` at 32.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("AttitudeNamedValueV1")]
#[repr(C)]
pub struct NamedValue {
    /// Variable name, UTF-8, NUL-padded.
    pub name: [u8; NAME_LEN],
    /// Value, in the variable's unit.
    pub value: f64,
}

impl NamedValue {
    /// An empty entry (all zero).
    pub const ZERO: NamedValue = NamedValue { name: [0; NAME_LEN], value: 0.0 };
}

/// A request to the plant server.
///
/// Layout (1880 bytes, align 8, no padding; offsets in bytes):
///
/// | offset | field         | type              | used by                      |
/// |-------:|---------------|-------------------|------------------------------|
/// |      0 | `version`     | u32               | all                          |
/// |      4 | `kind`        | u32               | all ([`RequestKind`])        |
/// |      8 | `seq`         | u64               | all (echoed in the response) |
/// |     16 | `plant_id`    | u64               | Step, DestroyPlant           |
/// |     24 | `h_s`         | f64               | Step                         |
/// |     32 | `rtol`        | f64               | CreatePlant (0 = default)    |
/// |     40 | `n_values`    | u32               | Step, CreatePlant            |
/// |     44 | `n_overrides` | u32               | CreatePlant                  |
/// |     48 | `index`       | u32               | Describe                     |
/// |     52 | `reserved`    | u32               | zero                         |
/// |     56 | `model`       | [u8; 32]          | CreatePlant, Describe        |
/// |     88 | `values`      | [f64; 64]         | Step, CreatePlant            |
/// |    600 | `overrides`   | [NamedValue; 32]  | CreatePlant                  |
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("AttitudePlantRequestV1")]
#[repr(C)]
pub struct PlantRequest {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// A [`RequestKind`] code.
    pub kind: u32,
    /// Chosen by the client, echoed in the response, and checked there: a response to
    /// any other request is detected rather than used (iceoryx2 #1905).
    pub seq: u64,
    /// The plant a Step or DestroyPlant is for.
    pub plant_id: u64,
    /// Step length [s]: finite and > 0.
    pub h_s: f64,
    /// CreatePlant: relative tolerance of the DP5(4) integrator [1]; 0 keeps the
    /// model's default.
    pub rtol: f64,
    /// Step: the number of inputs in `values`, which must equal the model's.
    /// CreatePlant: 0, or the number of states for a full initial state.
    pub n_values: u32,
    /// CreatePlant: the number of entries used in `overrides`.
    pub n_overrides: u32,
    /// Describe: the variable's index over parameters, inputs, states, outputs.
    pub index: u32,
    /// Zero; keeps every byte of the message defined.
    pub reserved: u32,
    /// CreatePlant, Describe: the model name, UTF-8, NUL-padded.
    pub model: [u8; NAME_LEN],
    /// Step: inputs in description order, in their units. CreatePlant: the full
    /// initial state in description order; applied after `overrides`.
    pub values: [f64; MAX_VALUES],
    /// CreatePlant: parameters, initial states and initial inputs set by name,
    /// applied in order before `values`.
    pub overrides: [NamedValue; MAX_OVERRIDES],
}

/// A response from the plant server.
///
/// Layout (728 bytes, align 8, no padding; offsets in bytes):
///
/// | offset | field          | type       | meaning                                 |
/// |-------:|----------------|------------|-----------------------------------------|
/// |      0 | `version`      | u32        | [`PROTOCOL_VERSION`]                    |
/// |      4 | `status`       | u32        | [`Status`] code                         |
/// |      8 | `seq`          | u64        | the request's `seq`                     |
/// |     16 | `plant_id`     | u64        | the plant (new id for CreatePlant)      |
/// |     24 | `t_s`          | f64        | plant time after the request [s]        |
/// |     32 | `kind`         | u32        | the request's `kind`                    |
/// |     36 | `n_values`     | u32        | entries used in `values`                |
/// |     40 | `n_parameters` | u32        | model counts (CreatePlant, Describe)    |
/// |     44 | `n_inputs`     | u32        |                                         |
/// |     48 | `n_states`     | u32        |                                         |
/// |     52 | `n_outputs`    | u32        | calculated outputs (not states)         |
/// |     56 | `values`       | [f64; 64]  | all outputs: states, then calculated    |
/// |    568 | `message`      | [u8; 160]  | one sentence when `status` is not Ok    |
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("AttitudePlantResponseV1")]
#[repr(C)]
pub struct PlantResponse {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// A [`Status`] code.
    pub status: u32,
    /// The `seq` of the request this answers.
    pub seq: u64,
    /// The plant the request was for; the new plant's id after CreatePlant.
    pub plant_id: u64,
    /// Plant time after the request [s].
    pub t_s: f64,
    /// The request's `kind`.
    pub kind: u32,
    /// The number of entries used in `values`.
    pub n_values: u32,
    /// Number of parameters of the model.
    pub n_parameters: u32,
    /// Number of inputs of the model.
    pub n_inputs: u32,
    /// Number of states of the model.
    pub n_states: u32,
    /// Number of calculated outputs of the model (states not included).
    pub n_outputs: u32,
    /// CreatePlant, Step: every output, states first, in their units. Describe: the
    /// variable's start value in `values[0]`.
    pub values: [f64; MAX_VALUES],
    /// UTF-8, NUL-padded: one sentence saying what was wrong (or, for Describe,
    /// `name<TAB>unit<TAB>description`).
    pub message: [u8; MESSAGE_LEN],
}

// The layout tables above are part of the protocol: fail the build if they drift.
const _: () = assert!(size_of::<NamedValue>() == 40 && align_of::<NamedValue>() == 8);
const _: () = assert!(size_of::<PlantRequest>() == 1880 && align_of::<PlantRequest>() == 8);
const _: () = assert!(size_of::<PlantResponse>() == 728 && align_of::<PlantResponse>() == 8);
const _: () = assert!(core::mem::offset_of!(PlantRequest, values) == 88);
const _: () = assert!(core::mem::offset_of!(PlantRequest, overrides) == 600);
const _: () = assert!(core::mem::offset_of!(PlantResponse, values) == 56);
const _: () = assert!(core::mem::offset_of!(PlantResponse, message) == 568);

impl PlantRequest {
    /// A request of `kind` with every other field zero.
    pub const fn new(kind: RequestKind) -> Self {
        PlantRequest {
            version: PROTOCOL_VERSION,
            kind: kind as u32,
            seq: 0,
            plant_id: 0,
            h_s: 0.0,
            rtol: 0.0,
            n_values: 0,
            n_overrides: 0,
            index: 0,
            reserved: 0,
            model: [0; NAME_LEN],
            values: [0.0; MAX_VALUES],
            overrides: [NamedValue::ZERO; MAX_OVERRIDES],
        }
    }
}

impl PlantResponse {
    /// A successful, empty answer to `request` (version, kind and seq filled in).
    pub const fn answering(request: &PlantRequest) -> Self {
        PlantResponse {
            version: PROTOCOL_VERSION,
            status: Status::Ok as u32,
            seq: request.seq,
            plant_id: request.plant_id,
            t_s: 0.0,
            kind: request.kind,
            n_values: 0,
            n_parameters: 0,
            n_inputs: 0,
            n_states: 0,
            n_outputs: 0,
            values: [0.0; MAX_VALUES],
            message: [0; MESSAGE_LEN],
        }
    }

    /// The message as text, up to the first NUL.
    pub fn message(&self) -> &str {
        fixed_str(&self.message)
    }

    /// The used part of `values`.
    pub fn values(&self) -> &[f64] {
        &self.values[..(self.n_values as usize).min(MAX_VALUES)]
    }
}

/// The text of a NUL-padded UTF-8 field, up to the first NUL; invalid UTF-8 is cut
/// at the last valid character.
pub fn fixed_str(bytes: &[u8]) -> &str {
    let end = bytes.iter().position(|b| *b == 0).unwrap_or(bytes.len());
    match core::str::from_utf8(&bytes[..end]) {
        Ok(s) => s,
        Err(e) => core::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or(""),
    }
}

/// Why a name does not fit a fixed name field.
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

/// A `fmt::Write` into a fixed message field that truncates at a character boundary,
/// so the server formats error sentences without allocating.
pub struct MessageWriter<'a> {
    buffer: &'a mut [u8; MESSAGE_LEN],
    len: usize,
}

impl<'a> MessageWriter<'a> {
    /// Clears `buffer` and writes into it from the start.
    pub fn new(buffer: &'a mut [u8; MESSAGE_LEN]) -> Self {
        buffer.fill(0);
        MessageWriter { buffer, len: 0 }
    }
}

impl fmt::Write for MessageWriter<'_> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        for c in s.chars() {
            let mut tmp = [0u8; 4];
            let encoded = c.encode_utf8(&mut tmp).as_bytes();
            if self.len + encoded.len() > MESSAGE_LEN {
                // Truncate silently: a cut sentence is better than a failed reply.
                return Ok(());
            }
            self.buffer[self.len..self.len + encoded.len()].copy_from_slice(encoded);
            self.len += encoded.len();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::fmt::Write;

    #[test]
    fn codes_round_trip() {
        for k in [RequestKind::CreatePlant, RequestKind::Step, RequestKind::DestroyPlant, RequestKind::Describe] {
            assert_eq!(RequestKind::from_code(k as u32), Some(k));
        }
        assert_eq!(RequestKind::from_code(0), None);
        assert_eq!(Status::from_code(Status::ModelTooLarge as u32), Some(Status::ModelTooLarge));
        assert_eq!(Status::from_code(99), None);
    }

    #[test]
    fn message_writer_truncates_on_char_boundary() {
        let mut buf = [0u8; MESSAGE_LEN];
        let mut w = MessageWriter::new(&mut buf);
        for _ in 0..100 {
            write!(w, "é").unwrap();
        }
        let s = fixed_str(&buf);
        assert_eq!(s.chars().count(), MESSAGE_LEN / 2);
    }

    #[test]
    fn names_encode() {
        assert_eq!(fixed_str(&encode_name("RigidSpacecraft").unwrap()), "RigidSpacecraft");
        assert!(encode_name(&"x".repeat(33)).is_err());
        assert_eq!(fixed_str(&encode_name(&"x".repeat(32)).unwrap()).len(), 32);
    }
}
