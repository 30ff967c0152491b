//! What a campaign keeps of a run: its metrics and its envelope samples, gathered
//! one communication point at a time, and the record they make.

use std::sync::atomic::AtomicBool;

use crate::metric::Accumulator;
use crate::record::RunRecord;
use crate::run::{Observer, RunError, execute};
use crate::spec::Campaign;

/// The communication points the envelopes are sampled at: `points` spread evenly
/// over the run's steps (fewer when the run has fewer).
pub fn envelope_steps(c: &Campaign) -> Vec<u64> {
    let n = c.steps();
    let points = (c.output.envelope_points as u64).min(n + 1);
    let mut steps: Vec<u64> = (0..points)
        .map(|j| ((j as f64) * (n as f64) / ((points - 1) as f64)).round() as u64)
        .collect();
    steps.dedup();
    steps
}

/// Gathers a run's metrics and (for the first runs) its envelope samples.
struct Gather<'a> {
    campaign: &'a Campaign,
    accumulators: Vec<Accumulator>,
    envelope_steps: &'a [u64],
    /// Point by point, each point the envelope variables in order.
    envelope: Vec<f64>,
    next: usize,
}

impl Observer for Gather<'_> {
    #[inline]
    fn observe(&mut self, k: u64, time: f64, measured: &[f64], inputs: &[f64]) {
        for (a, m) in self.accumulators.iter_mut().zip(&self.campaign.metrics) {
            a.observe(time, m.signal.value(measured, inputs));
        }
        if self.envelope_steps.get(self.next) == Some(&k) {
            let signals = &self.campaign.plan.envelopes;
            self.envelope.extend(signals.iter().map(|s| s.value(measured, inputs)));
            self.next += 1;
        }
    }
}

/// Runs run `k` of `c` and makes its record; `envelope_steps` from
/// [`envelope_steps`]. A run that fails records NaN metrics and its sentence.
pub fn run_record(c: &Campaign, k: u64, envelope_steps: &[u64], stop: &AtomicBool) -> Result<RunRecord, RunError> {
    let keep_envelope = k < c.output.envelope_runs && !c.plan.envelopes.is_empty();
    let mut gather = Gather {
        campaign: c,
        accumulators: c.metrics.iter().map(Accumulator::new).collect(),
        envelope_steps: if keep_envelope { envelope_steps } else { &[] },
        envelope: Vec::new(),
        next: 0,
    };
    let outcome = execute(c, k, &mut gather, stop)?;
    let metrics = match outcome.failure {
        Some(_) => vec![f64::NAN; c.metrics.len()],
        None => gather.accumulators.iter().map(Accumulator::value).collect(),
    };
    let mut envelope = gather.envelope;
    if keep_envelope {
        // A run that failed part way keeps its samples so far; the rest are NaN.
        envelope.resize(envelope_steps.len() * c.plan.envelopes.len(), f64::NAN);
    }
    Ok(RunRecord {
        run: k,
        values: outcome.values,
        metrics,
        failure: outcome.failure,
        envelope,
    })
}
