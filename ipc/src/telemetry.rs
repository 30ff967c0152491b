//! Telemetry: every plant's outputs after every step, published so that a logger,
//! plotter or monitor in another process can follow (`attitude-plant-monitor`).
//!
//! The topic is created with safe overflow: a subscriber that falls behind loses its
//! oldest samples, and the server never waits for it. Plants are named by a public
//! serial number, never by their handle (a handle is the capability to drive a plant).

use iceoryx2::prelude::ZeroCopySend;

use crate::payload::{MAX_OUTPUTS, NAME_LEN, PROTOCOL_VERSION, message_str};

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
    /// Plant time [s].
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
