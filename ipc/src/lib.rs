//! attitude-ipc: the attitude plants as an iceoryx2 service.
//!
//! A plant server ([`server`], bin `attitude-plant-server`) holds any number of plants
//! of any catalog model and steps them in lockstep for any number of controllers; the
//! wire format is in [`payload`], its meaning in [`plants`]. Clients: [`client`] in
//! Rust (one [`Client`] over any [`Transport`]; [`PlantClient`] over this host's
//! services), the C ABI in [`ffi`] (header `include/attitude_plant.h`, its wire part
//! generated from [`payload`]; C++ wrapper `include/attitude_plant.hpp`), and in
//! Python the `attitude` package's `PlantClient` over [`PlantClient`]. Telemetry
//! ([`telemetry`]) follows every step. With the cargo feature `zenoh` the server also
//! serves clients on other hosts over Zenoh, with user/password authentication and
//! TLS, and `zenoh::ZenohClient` is the same client over that transport. Nothing here
//! names a model except the example controllers, which close their loops with the
//! catalog's controllers ([`controller`]).
//!
//! iceoryx2 is pinned to 0.10, and every user has a private session ([`session`]):
//! its own root directory and a prefix with its uid, a random token and the iceoryx2
//! version (processes of different iceoryx2 versions must never share one).

#![warn(missing_docs)]

pub mod client;
pub mod client_error;
pub mod clock;
pub mod controller;
pub(crate) mod exchange;
pub mod ffi;
pub(crate) mod key_hash;
pub mod message;
pub mod payload;
pub mod plants;
pub mod record;
pub mod server;
pub mod service;
pub mod session;
pub mod snapshot;
pub mod telemetry;
#[cfg(feature = "zenoh")]
pub mod zenoh;

pub use client::{
    Client, ClientOptions, LocalTransport, PlantClient, PlantHandle, PlantLayout, PlantSpec, Snapshot, Transport,
    VariableInfo,
};
pub use client_error::{ConnectError, Rejection, RemoteRefusal, RequestError, TransportError};
pub use server::{ServeError, ServerOptions, ZenohServerOptions, serve};
pub use service::{DEFAULT_SERVICE, WaitMode};
