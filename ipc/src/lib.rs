//! attitude-ipc: the attitude plants as an iceoryx2 service.
//!
//! A plant server ([`server`], bin `attitude-plant-server`) holds any number of plants
//! of any catalog model and steps them in lockstep for any number of controllers
//! over one request-response service; [`client`] is the Rust client and
//! `attitude-pd-controller` an example controller. The wire format is in [`payload`],
//! its meaning in [`plants`]. Nothing here names a model except the example controller.
//!
//! iceoryx2 is pinned to 0.10 and uses its own file prefix ([`service::IOX2_PREFIX`]):
//! processes of different iceoryx2 versions must never share one.

pub mod client;
pub mod client_error;
pub mod controller;
pub mod payload;
pub mod plants;
pub mod record;
pub mod server;
pub mod service;

pub use client::{ClientOptions, PlantClient, PlantHandle, PlantSpec};
pub use client_error::{ConnectError, CreateError, DescribeError, DestroyError, Rejection, StepError, TransportError};
pub use server::{ServerOptions, serve};
pub use service::DEFAULT_SERVICE;
