//! What travels over Zenoh, shared by the server's ingress and the client transport:
//! the key expressions of a service, the opening handshake, the byte form of the
//! four protocol messages and the refusals the ingress answers with.
//!
//! Keys of service `S` (an iceoryx2 service name such as `attitude/plant` is also a
//! Zenoh key expression):
//!
//! | key | query payload | reply payload |
//! |---|---|---|
//! | `S/open` | [`OpenRequest`] | [`OpenReply`] |
//! | `S/step` | session token (16 B) + [`StepRequest`] | [`StepResponse`] |
//! | `S/control` | session token (16 B) + [`ControlRequest`] | [`ControlResponse`] |
//!
//! and the liveliness token `S/clients/<id>` (the client's public id, 16 hex digits)
//! that a client holds while it is connected. The messages are the local services'
//! `#[repr(C)]` structs byte for byte, in this host's byte order (little-endian on
//! every platform the server is built for). A refusal of the ingress itself is a
//! Zenoh error reply: one [`RemoteRefusal`] code byte, then a sentence in UTF-8.

use core::mem::size_of;

use crate::client_error::RemoteRefusal;
use crate::payload::{ControlRequest, ControlResponse, PROTOCOL_VERSION, StepRequest, StepResponse};

/// The first four bytes of both handshake messages.
pub(crate) const MAGIC: [u8; 4] = *b"ATTZ";

/// Bytes of a session token.
pub(crate) const TOKEN_LEN: usize = 16;

/// The key expressions of `service`.
#[derive(Debug, Clone)]
pub(crate) struct Keys {
    /// The handshake.
    pub(crate) open: String,
    /// Step requests.
    pub(crate) step: String,
    /// Control requests.
    pub(crate) control: String,
    /// Every client's liveliness token.
    pub(crate) clients: String,
}

impl Keys {
    /// The keys of `service`.
    pub(crate) fn of(service: &str) -> Self {
        Keys {
            open: format!("{service}/open"),
            step: format!("{service}/step"),
            control: format!("{service}/control"),
            clients: format!("{service}/clients/*"),
        }
    }

    /// The liveliness key of the client with public id `id`.
    pub(crate) fn client(service: &str, id: u64) -> String {
        format!("{service}/clients/{id:016x}")
    }

    /// The public id in a liveliness key of this service, if it is one.
    pub(crate) fn client_id(key: &str) -> Option<u64> {
        let (_, id) = key.rsplit_once('/')?;
        (id.len() == 16).then(|| u64::from_str_radix(id, 16).ok())?
    }
}

/// A plant-protocol message as bytes: the four `#[repr(C)]` structs of
/// [`crate::payload`].
///
/// # Safety
/// Implemented only for structs without padding whose fields are integers, floats
/// and arrays of them (payload.rs pins their layouts with static assertions, and the
/// test below checks every field), so every byte is initialised and every byte
/// pattern is a valid value.
pub(crate) unsafe trait Message: Copy + Sized {
    /// The struct's bytes.
    fn as_bytes(&self) -> &[u8] {
        // SAFETY: see the trait: no padding, so all size_of::<Self>() bytes are initialised.
        unsafe { core::slice::from_raw_parts((self as *const Self).cast::<u8>(), size_of::<Self>()) }
    }

    /// Overwrites `self` with `bytes`; refuses (and leaves `self` as it was) when
    /// their length is not the struct's.
    fn copy_from(&mut self, bytes: &[u8]) -> Result<(), WrongSize> {
        if bytes.len() != size_of::<Self>() {
            return Err(WrongSize {
                got: bytes.len(),
                want: size_of::<Self>(),
            });
        }
        // SAFETY: see the trait: any byte pattern is a valid value, and the length matches.
        unsafe { core::ptr::copy_nonoverlapping(bytes.as_ptr(), (self as *mut Self).cast::<u8>(), bytes.len()) };
        Ok(())
    }
}

// SAFETY: plain integer, float and array fields without padding (see the test).
unsafe impl Message for StepRequest {}
// SAFETY: as above.
unsafe impl Message for StepResponse {}
// SAFETY: as above.
unsafe impl Message for ControlRequest {}
// SAFETY: as above.
unsafe impl Message for ControlResponse {}

/// A message of the wrong length.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct WrongSize {
    /// Its length \[bytes\].
    pub(crate) got: usize,
    /// The struct's \[bytes\].
    pub(crate) want: usize,
}

/// The client's first query, on `S/open`: who it is and what it speaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct OpenRequest {
    /// The client's [`PROTOCOL_VERSION`].
    pub(crate) protocol: u32,
    /// The sizes of its four messages (step request, step response, control request,
    /// control response), so that a client built from another layout is refused at
    /// the handshake rather than by its first request.
    pub(crate) sizes: [u32; 4],
}

/// Bytes of an [`OpenRequest`].
pub(crate) const OPEN_REQUEST_LEN: usize = 4 + 4 + 16;
/// Bytes of an [`OpenReply`].
pub(crate) const OPEN_REPLY_LEN: usize = 4 + 4 + TOKEN_LEN + 8;

/// The four message sizes of this build.
pub(crate) const SIZES: [u32; 4] = [
    size_of::<StepRequest>() as u32,
    size_of::<StepResponse>() as u32,
    size_of::<ControlRequest>() as u32,
    size_of::<ControlResponse>() as u32,
];

impl OpenRequest {
    /// This build's request.
    pub(crate) fn ours() -> Self {
        OpenRequest {
            protocol: PROTOCOL_VERSION,
            sizes: SIZES,
        }
    }

    /// Little-endian bytes after [`MAGIC`].
    pub(crate) fn encode(&self) -> Vec<u8> {
        let mut bytes = Vec::with_capacity(OPEN_REQUEST_LEN);
        bytes.extend_from_slice(&MAGIC);
        bytes.extend_from_slice(&self.protocol.to_le_bytes());
        for size in self.sizes {
            bytes.extend_from_slice(&size.to_le_bytes());
        }
        bytes
    }

    /// The request in `bytes`, if they are one.
    pub(crate) fn decode(bytes: &[u8]) -> Option<Self> {
        if bytes.len() != OPEN_REQUEST_LEN || bytes[..4] != MAGIC {
            return None;
        }
        let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"));
        Some(OpenRequest {
            protocol: word(4),
            sizes: [word(8), word(12), word(16), word(20)],
        })
    }
}

/// The server's answer to [`OpenRequest`]: the session's secret token, which every
/// request carries, and the client's public id, which names its liveliness token.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct OpenReply {
    /// The server's [`PROTOCOL_VERSION`].
    pub(crate) protocol: u32,
    /// The session token (a capability: whoever holds it acts as this client).
    pub(crate) token: [u8; TOKEN_LEN],
    /// The client's public id.
    pub(crate) id: u64,
}

impl OpenReply {
    /// Little-endian bytes after [`MAGIC`].
    pub(crate) fn encode(&self) -> Vec<u8> {
        let mut bytes = Vec::with_capacity(OPEN_REPLY_LEN);
        bytes.extend_from_slice(&MAGIC);
        bytes.extend_from_slice(&self.protocol.to_le_bytes());
        bytes.extend_from_slice(&self.token);
        bytes.extend_from_slice(&self.id.to_le_bytes());
        bytes
    }

    /// The reply in `bytes`, if they are one.
    pub(crate) fn decode(bytes: &[u8]) -> Option<Self> {
        if bytes.len() != OPEN_REPLY_LEN || bytes[..4] != MAGIC {
            return None;
        }
        Some(OpenReply {
            protocol: u32::from_le_bytes(bytes[4..8].try_into().expect("4 bytes")),
            token: bytes[8..8 + TOKEN_LEN].try_into().expect("16 bytes"),
            id: u64::from_le_bytes(bytes[8 + TOKEN_LEN..].try_into().expect("8 bytes")),
        })
    }
}

/// The error reply of a refusal: its code, then its sentence.
pub(crate) fn encode_refusal(refusal: RemoteRefusal, sentence: &str) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(1 + sentence.len());
    bytes.push(refusal.code());
    bytes.extend_from_slice(sentence.as_bytes());
    bytes
}

/// The refusal in an error reply (an unknown code is [`RemoteRefusal::Other`]).
pub(crate) fn decode_refusal(bytes: &[u8]) -> (RemoteRefusal, &str) {
    match bytes.split_first() {
        Some((code, sentence)) => (
            RemoteRefusal::from_code(*code),
            core::str::from_utf8(sentence).unwrap_or(""),
        ),
        None => (RemoteRefusal::Other(0), ""),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::payload::{WIRE_STRUCTS, WireStruct};

    /// Every field is a number or an array of numbers or of the plain structs, and
    /// the fields fill the struct without a gap: what [`Message`]'s safety needs.
    fn assert_plain(wire: &WireStruct) {
        let plain = |ty: &str| {
            let element = ty.trim_start_matches('[').split(';').next().unwrap_or("").trim();
            ["u8", "u32", "u64", "f64", "Wake", "NamedValue"].contains(&element)
        };
        let mut at = 0;
        for field in wire.fields {
            assert!(
                plain(field.rust_type),
                "{}.{} is {}",
                wire.name,
                field.name,
                field.rust_type
            );
            assert_eq!(field.offset, at, "{}.{} leaves a gap before it", wire.name, field.name);
            at += field.size;
        }
        assert_eq!(at, wire.size, "{} has padding at its end", wire.name);
    }

    #[test]
    fn the_messages_are_plain_bytes() {
        for wire in &WIRE_STRUCTS {
            assert_plain(wire);
        }
    }

    #[test]
    fn a_message_round_trips_and_a_wrong_length_is_refused() {
        let mut request = StepRequest::new(crate::payload::StepKind::Step);
        request.seq = 7;
        request.h_s = 0.25;
        request.inputs[3] = -1.5;
        let mut copy = StepRequest::new(crate::payload::StepKind::GetOutputs);
        copy.copy_from(request.as_bytes()).unwrap();
        assert_eq!(copy.as_bytes(), request.as_bytes());
        let before = copy.as_bytes().to_vec();
        let err = copy.copy_from(&request.as_bytes()[1..]).unwrap_err();
        let want = std::mem::size_of::<StepRequest>();
        assert_eq!(err, WrongSize { got: want - 1, want });
        assert_eq!(copy.as_bytes(), &before[..], "unchanged");
    }

    #[test]
    fn handshakes_round_trip_and_foreign_bytes_are_none() {
        let open = OpenRequest::ours();
        assert_eq!(OpenRequest::decode(&open.encode()), Some(open));
        let reply = OpenReply {
            protocol: 9,
            token: [5; TOKEN_LEN],
            id: 0x0123_4567_89ab_cdef,
        };
        assert_eq!(OpenReply::decode(&reply.encode()), Some(reply));
        assert_eq!(OpenRequest::decode(b"ATTZ"), None);
        let mut foreign = open.encode();
        foreign[0] = b'X';
        assert_eq!(OpenRequest::decode(&foreign), None);
    }

    #[test]
    fn liveliness_keys_name_the_public_id() {
        let key = Keys::client("attitude/plant", 0xab);
        assert_eq!(key, "attitude/plant/clients/00000000000000ab");
        assert_eq!(Keys::client_id(&key), Some(0xab));
        assert_eq!(Keys::client_id("attitude/plant/clients/xyz"), None);
    }

    #[test]
    fn refusals_round_trip() {
        let bytes = encode_refusal(RemoteRefusal::UnknownSession, "no such session");
        assert_eq!(
            decode_refusal(&bytes),
            (RemoteRefusal::UnknownSession, "no such session")
        );
        assert_eq!(decode_refusal(&[]).0, RemoteRefusal::Other(0));
    }
}
