//! The plant protocol across hosts, over Zenoh (cargo feature `zenoh`).
//!
//! A server started with `--zenoh-listen ENDPOINT` also runs a Zenoh session that
//! listens there (`ingress.rs`); a [`ZenohClient`] on another host connects to it with a
//! locator and credentials and has every call of a [`crate::PlantClient`], answered by
//! the same plant table and checks. Requests are Zenoh queries and responses their
//! replies, which Zenoh routes back to the querier alone, so no client sees another's
//! responses; the messages are the local services' structs byte for byte
//! (`protocol.rs`).
//!
//! # Who may do what
//!
//! - **Connecting**: the server checks each Zenoh session's user and password against
//!   its credentials file (Zenoh's user/password authentication: a challenge and an
//!   HMAC, so the password itself is never sent). A `tls/` endpoint also encrypts the
//!   link and proves the server's identity with its certificate; over `tcp/` the
//!   traffic, and with it the session tokens below, can be read by anyone on the
//!   network path, so use TLS beyond a trusted network.
//! - **Plants**: the handshake gives each client a random 128-bit session token that
//!   every request must carry; the plants a session creates belong to it alone, so
//!   another client, even one with the same user name, gets `UnknownPlant` for them,
//!   whatever handle it sends.
//! - **Routing**: Zenoh's access control on the server denies every message but the
//!   plant protocol's (queries on the three keys, the client's liveliness token, the
//!   replies to a client's own queries), so no client can declare a queryable that
//!   would receive other clients' queries and tokens, answer in the server's name, or
//!   subscribe to anything (`config.rs`).
//! - **Lifetime**: a session ends when its client's liveliness token goes (it closed
//!   its session, it died, or its link's lease of 10 s ran out), and the server then
//!   destroys its plants, as it does for a local client whose node died.
//!
//! # Fairness
//!
//! The server loop answers remote requests between its sweeps of the local services,
//! at most as many per turn as a sweep takes, and each session may have as many
//! requests in flight as a local client ([`crate::service::limits::ACTIVE_REQUESTS_PER_CLIENT`]);
//! a blocked server is woken for remote work (`waker.rs`).

pub(crate) mod config;
pub(crate) mod ingress;
pub(crate) mod protocol;
pub(crate) mod sessions;
mod transport;
pub(crate) mod waker;

pub use transport::{ZenohClient, ZenohOptions, ZenohTransport};
