//! summary.json: pass rates with their 95 % Clopper-Pearson intervals (per
//! requirement and overall), metric percentiles, the worst runs, and each metric's
//! factors ranked by the size of their rank correlation with it.
//!
//! Numbers that are not finite (a settling time of a run that never settled, a
//! percentile over no value) are written as null, which JSON has for them.

use serde::Serialize;

use crate::record::RunRecord;
use crate::spec::Campaign;
use crate::stats::{clopper_pearson, percentile, spearman};

/// The percentiles the summary gives of each metric.
pub const PERCENTILES: [(&str, f64); 5] = [("p1", 0.01), ("p5", 0.05), ("p50", 0.5), ("p95", 0.95), ("p99", 0.99)];

/// A pass rate over the runs that finished.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PassRate {
    /// What passed: a requirement's name, or "overall".
    pub name: String,
    /// Runs that passed.
    pub passed: u64,
    /// Runs that finished.
    pub runs: u64,
    /// passed / runs.
    pub rate: f64,
    /// The 95 % Clopper-Pearson interval of the rate.
    pub interval_95: [f64; 2],
}

impl PassRate {
    fn new(name: &str, passed: u64, runs: u64) -> PassRate {
        let (rate, interval_95) = if runs == 0 {
            (f64::NAN, [0.0, 1.0])
        } else {
            (passed as f64 / runs as f64, clopper_pearson(passed, runs, 0.05))
        };
        PassRate {
            name: name.to_string(),
            passed,
            runs,
            rate,
            interval_95,
        }
    }
}

/// One metric over the runs that integrated.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct MetricSummary {
    /// The metric.
    pub name: String,
    /// Its variable.
    pub variable: String,
    /// Its kind.
    pub kind: String,
    /// How many runs give it a value (not NaN).
    pub runs: u64,
    /// Its p1, p5, p50, p95 and p99 over them.
    pub percentiles: serde_json::Map<String, serde_json::Value>,
    /// Its factors, the most influential first: (column, Spearman's rho).
    pub influence: Vec<(String, f64)>,
}

/// One of the worst runs.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct WorstRun {
    /// The run.
    pub run: u64,
    /// Why it fails (or the empty string when every run passed).
    pub reason: String,
    /// How far it is outside its worst requirement, relative to the bound (infinite
    /// for a run that failed to integrate, written null).
    pub excess: f64,
}

/// summary.json.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    /// The campaign's name.
    pub name: String,
    /// The seed.
    pub seed: u64,
    /// Runs of the campaign.
    pub runs: u64,
    /// Runs finished (all of them unless it was stopped).
    pub runs_done: u64,
    /// Whether every run finished.
    pub complete: bool,
    /// Runs that failed to start or integrate.
    pub failed_to_run: u64,
    /// All requirements met, and the run integrated.
    pub overall: PassRate,
    /// Per requirement.
    pub requirements: Vec<PassRate>,
    /// Per metric.
    pub metrics: Vec<MetricSummary>,
    /// The worst runs, worst first.
    pub worst_runs: Vec<WorstRun>,
}

/// Why run `r` fails: its failure sentence, or the requirements it misses; empty
/// when it passes.
pub fn reason(c: &Campaign, r: &RunRecord) -> String {
    if let Some(f) = &r.failure {
        return f.clone();
    }
    c.requirements
        .iter()
        .filter(|q| !q.met_by(r.metrics[q.metric]))
        .map(|q| q.failure(&c.metrics[q.metric].name, r.metrics[q.metric]))
        .collect::<Vec<_>>()
        .join("; ")
}

/// Whether run `r` passes: it integrated and meets every requirement.
pub fn passes(c: &Campaign, r: &RunRecord) -> bool {
    r.failure.is_none() && c.requirements.iter().all(|q| q.met_by(r.metrics[q.metric]))
}

/// How far run `r` misses its worst requirement (infinite when it failed to run).
fn excess(c: &Campaign, r: &RunRecord) -> f64 {
    if r.failure.is_some() {
        return f64::INFINITY;
    }
    c.requirements
        .iter()
        .map(|q| q.excess(r.metrics[q.metric]))
        .fold(0.0, f64::max)
}

fn metric_summary(c: &Campaign, records: &[RunRecord], m: usize) -> MetricSummary {
    let metric = &c.metrics[m];
    let mut values: Vec<f64> = records.iter().map(|r| r.metrics[m]).filter(|v| !v.is_nan()).collect();
    values.sort_by(f64::total_cmp);
    let percentiles = PERCENTILES
        .iter()
        .map(|(name, p)| (name.to_string(), serde_json::json!(percentile(&values, *p))))
        .collect();
    let ys: Vec<f64> = records.iter().map(|r| r.metrics[m]).collect();
    let mut influence: Vec<(String, f64)> = c
        .plan
        .columns
        .iter()
        .enumerate()
        .filter(|(i, _)| c.plan.factors[*i])
        .map(|(i, name)| {
            let xs: Vec<f64> = records.iter().map(|r| r.values[i]).collect();
            (name.clone(), spearman(&xs, &ys))
        })
        .collect();
    // Largest |rho| first; NaN (a constant factor) last; ties by name.
    influence.sort_by(|a, b| {
        let key = |r: f64| if r.is_nan() { -1.0 } else { r.abs() };
        key(b.1).total_cmp(&key(a.1)).then_with(|| a.0.cmp(&b.0))
    });
    MetricSummary {
        name: metric.name.clone(),
        variable: metric.variable.clone(),
        kind: metric.kind.word().to_string(),
        runs: values.len() as u64,
        percentiles,
        influence,
    }
}

/// The summary of `records` (sorted by run, one per run) of campaign `c`.
pub fn summarize(c: &Campaign, records: &[RunRecord]) -> Summary {
    let n = records.len() as u64;
    let requirements = c
        .requirements
        .iter()
        .map(|q| {
            let passed = records
                .iter()
                .filter(|r| r.failure.is_none() && q.met_by(r.metrics[q.metric]))
                .count();
            PassRate::new(&q.name, passed as u64, n)
        })
        .collect();
    let passed = records.iter().filter(|r| passes(c, r)).count() as u64;
    let mut ranked: Vec<(f64, &RunRecord)> = records.iter().map(|r| (excess(c, r), r)).collect();
    ranked.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.run.cmp(&b.1.run)));
    let worst_runs = ranked
        .iter()
        .take(c.output.worst)
        .map(|(e, r)| WorstRun {
            run: r.run,
            reason: reason(c, r),
            excess: *e,
        })
        .collect();
    Summary {
        name: c.name.clone(),
        seed: c.seed,
        runs: c.runs,
        runs_done: n,
        complete: n == c.runs,
        failed_to_run: records.iter().filter(|r| r.failure.is_some()).count() as u64,
        overall: PassRate::new("overall", passed, n),
        requirements,
        metrics: (0..c.metrics.len()).map(|m| metric_summary(c, records, m)).collect(),
        worst_runs,
    }
}

impl Summary {
    /// The summary as it is printed after a campaign: a few lines of text.
    pub fn text(&self) -> String {
        let rate = |p: &PassRate| {
            format!(
                "{:<24} {:>8} / {:<8} {:>7.3} %  [{:.3}, {:.3}] %",
                p.name,
                p.passed,
                p.runs,
                100.0 * p.rate,
                100.0 * p.interval_95[0],
                100.0 * p.interval_95[1]
            )
        };
        let mut out = format!(
            "{}: {} of {} runs{}, {} failed to run\n",
            self.name,
            self.runs_done,
            self.runs,
            if self.complete { "" } else { " (stopped)" },
            self.failed_to_run
        );
        out += "pass rate (95 % Clopper-Pearson interval):\n";
        for p in self.requirements.iter().chain([&self.overall]) {
            out += &format!("  {}\n", rate(p));
        }
        out += "metrics (p1 p5 p50 p95 p99; most influential factor):\n";
        for m in &self.metrics {
            let p: Vec<String> = m
                .percentiles
                .values()
                .map(|v| {
                    v.as_f64()
                        .map_or("-".into(), |x| format!("{}", attitude::format::Short(x)))
                })
                .collect();
            let top = m
                .influence
                .first()
                .filter(|(_, r)| !r.is_nan())
                .map_or(String::new(), |(name, r)| format!("; {name} (rho {r:+.2})"));
            out += &format!("  {:<24} {}{top}\n", m.name, p.join(" "));
        }
        if let Some(w) = self.worst_runs.first().filter(|w| !w.reason.is_empty()) {
            out += &format!("worst run: {} ({})\n", w.run, w.reason);
        }
        out
    }
}
