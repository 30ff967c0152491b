//! Telemetry: every plant's outputs after every step, published so that a logger,
//! plotter or monitor in another process can follow (`attitude-plant-monitor`).
//!
//! The topic is created with safe overflow: a subscriber that falls behind loses its
//! oldest samples, and the server never waits for it. Plants are named by a public
//! serial number, never by their handle (a handle is the capability to drive a plant).
//! [`TelemetryFeed`] subscribes.

use std::time::{Duration, Instant};

use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

use crate::payload::{MAX_OUTPUTS, NAME_LEN, PROTOCOL_VERSION, message_str};
use crate::service::{create_node, limits, resolve_session, telemetry_service_name};

/// One plant's outputs after a step.
///
/// Layout (1096 bytes, align 8): `version` u32 @0, `n_outputs` u32 @4, `plant` u64 @8,
/// `sample` u64 @16, `t_s` f64 @24, `model` [u8; 32] @32, `outputs` [f64; 128] @64,
/// `reserved` u64 @1088.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("AttitudeTelemetryV2")]
#[repr(C)]
pub struct TelemetrySample {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// Entries used in `outputs`.
    pub n_outputs: u32,
    /// The plant's public serial number (1 for the server's first plant, and so on).
    pub plant: u64,
    /// This sample's number over the whole topic, so a subscriber can count gaps.
    pub sample: u64,
    /// Plant time \[s\].
    pub t_s: f64,
    /// The model name, UTF-8, NUL-padded.
    pub model: [u8; NAME_LEN],
    /// The states, then the calculated outputs.
    pub outputs: [f64; MAX_OUTPUTS],
    /// Zero.
    pub reserved: u64,
}

const _: () = assert!(size_of::<TelemetrySample>() == 1096 && core::mem::offset_of!(TelemetrySample, outputs) == 64);

impl TelemetrySample {
    /// A sample of `plant` of `model` at `t_s` with `outputs`.
    pub fn new(plant: u64, sample: u64, model: &str, t_s: f64, outputs: &[f64]) -> Self {
        let mut s = TelemetrySample {
            version: PROTOCOL_VERSION,
            n_outputs: outputs.len().min(MAX_OUTPUTS) as u32,
            plant,
            sample,
            t_s,
            model: crate::payload::encode_name(model).unwrap_or([0; NAME_LEN]),
            outputs: [0.0; MAX_OUTPUTS],
            reserved: 0,
        };
        s.outputs[..s.n_outputs as usize].copy_from_slice(&outputs[..s.n_outputs as usize]);
        s
    }

    /// The model name.
    pub fn model(&self) -> &str {
        message_str(&self.model)
    }

    /// The used part of `outputs`.
    pub fn outputs(&self) -> &[f64] {
        &self.outputs[..(self.n_outputs as usize).min(MAX_OUTPUTS)]
    }
}

/// Why telemetry could not be followed. Each is one sentence (without its period).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TelemetryError {
    /// The user's session cannot be used, or the node not created in it.
    #[error("{0}")]
    Session(String),
    /// The service name is not one iceoryx2 accepts.
    #[error("the service name is not valid")]
    InvalidServiceName,
    /// No server published telemetry on the service within the connect timeout.
    #[error(
        "no telemetry appeared on the service \"{service}\" ({cause}); start attitude-plant-server with the same --service and --iox2-prefix"
    )]
    NoTelemetry {
        /// The service waited on.
        service: String,
        /// iceoryx2's reason.
        cause: String,
    },
    /// The subscriber could not be created (the topic has its most subscribers).
    #[error("the telemetry subscriber could not be created ({cause})")]
    Subscriber {
        /// iceoryx2's reason.
        cause: String,
    },
    /// A sample could not be received.
    #[error("telemetry could not be received ({cause})")]
    Receive {
        /// iceoryx2's reason.
        cause: String,
    },
}

/// A subscription to a plant server's telemetry: every plant's outputs after every
/// step, the oldest lost when the subscriber falls [`limits::TELEMETRY_BUFFER`]
/// samples behind (count the gaps in [`TelemetrySample::sample`]).
pub struct TelemetryFeed {
    // Field order is drop order: the subscriber goes before the node that owns it.
    subscriber: Subscriber<ipc::Service, TelemetrySample, ()>,
    node: Node<ipc::Service>,
}

impl TelemetryFeed {
    /// Subscribes to the telemetry of `service` in the session `iox2_prefix` names
    /// (`None`: the user's own), waiting up to `connect_timeout` for the topic.
    pub fn open(service: &str, iox2_prefix: Option<&str>, connect_timeout: Duration) -> Result<Self, TelemetryError> {
        let session = resolve_session(iox2_prefix).map_err(TelemetryError::Session)?;
        let node = create_node(&session, "attitude-plant-monitor").map_err(TelemetryError::Session)?;
        let name =
            ServiceName::new(&telemetry_service_name(service)).map_err(|_| TelemetryError::InvalidServiceName)?;
        let start = Instant::now();
        let topic = loop {
            match node
                .service_builder(&name)
                .publish_subscribe::<TelemetrySample>()
                .open()
            {
                Ok(topic) => break topic,
                Err(_) if start.elapsed() < connect_timeout => std::thread::sleep(Duration::from_millis(10)),
                Err(e) => {
                    return Err(TelemetryError::NoTelemetry {
                        service: service.to_string(),
                        cause: format!("{e:?}"),
                    });
                }
            }
        };
        let subscriber = topic
            .subscriber_builder()
            .buffer_size(limits::TELEMETRY_BUFFER)
            .create()
            .map_err(|e| TelemetryError::Subscriber {
                cause: format!("{e:?}"),
            })?;
        Ok(TelemetryFeed { subscriber, node })
    }

    /// The oldest sample not yet received, if any (it does not wait).
    pub fn receive(&self) -> Result<Option<TelemetrySample>, TelemetryError> {
        match self.subscriber.receive() {
            Ok(sample) => Ok(sample.map(|s| *s)),
            Err(e) => Err(TelemetryError::Receive {
                cause: format!("{e:?}"),
            }),
        }
    }

    /// Whether the process was asked to stop (SIGINT or SIGTERM).
    pub fn stop_requested(&self) -> bool {
        self.node.wait(Duration::ZERO).is_err()
    }
}
