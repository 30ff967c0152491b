//! Metrics of a run (a variable's final value, extremes, settling time, integrals
//! over a window) and requirements on them.

use attitude::format::Short;
use attitude::scenario::Scenario;

use crate::controller::ControllerSpec;
use crate::signal::Signal;
use crate::spec::{MetricFile, RequirementFile, SpecError};

/// What a metric computes from its variable's samples within its window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MetricKind {
    /// The value at the last sample.
    Final,
    /// The smallest value.
    Min,
    /// The largest value.
    Max,
    /// The largest absolute value.
    MaxAbs,
    /// The first sample time after which |x| stays below the bound to the window's
    /// end \[s\]; infinite when the last sample is not below it.
    SettlingTime {
        /// The bound on |x|, > 0.
        bound: f64,
    },
    /// The integral of x dt (trapezoidal over the samples).
    Integral,
    /// The integral of |x| dt.
    IntegralAbs,
    /// The integral of x^2 dt.
    IntegralSquare,
}

impl MetricKind {
    fn from_file(m: &MetricFile) -> Result<MetricKind, SpecError> {
        let kind = match m.kind.as_str() {
            "final" => MetricKind::Final,
            "min" => MetricKind::Min,
            "max" => MetricKind::Max,
            "max_abs" => MetricKind::MaxAbs,
            "settling_time" => {
                let bound = m.bound.ok_or_else(|| {
                    SpecError::Invalid(format!(
                        "metric {}: settling_time needs a bound on |{}|",
                        m.name, m.variable
                    ))
                })?;
                if !(bound.is_finite() && bound > 0.0) {
                    return Err(SpecError::Invalid(format!(
                        "metric {}: the bound must be positive and finite but is {}",
                        m.name,
                        Short(bound)
                    )));
                }
                return Ok(MetricKind::SettlingTime { bound });
            }
            "integral" => MetricKind::Integral,
            "integral_abs" => MetricKind::IntegralAbs,
            "integral_square" => MetricKind::IntegralSquare,
            other => {
                return Err(SpecError::Invalid(format!(
                    "metric {}: unknown kind {other}; use final, min, max, max_abs, settling_time, integral, \
                     integral_abs or integral_square",
                    m.name
                )));
            }
        };
        if m.bound.is_some() {
            return Err(SpecError::Invalid(format!(
                "metric {}: only settling_time takes a bound",
                m.name
            )));
        }
        Ok(kind)
    }

    /// The file's word for it.
    pub fn word(&self) -> &'static str {
        match self {
            MetricKind::Final => "final",
            MetricKind::Min => "min",
            MetricKind::Max => "max",
            MetricKind::MaxAbs => "max_abs",
            MetricKind::SettlingTime { .. } => "settling_time",
            MetricKind::Integral => "integral",
            MetricKind::IntegralAbs => "integral_abs",
            MetricKind::IntegralSquare => "integral_square",
        }
    }
}

/// A metric, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    /// Its name (a column of runs.parquet).
    pub name: String,
    /// The variable's name.
    pub variable: String,
    /// Where its samples come from.
    pub signal: Signal,
    /// What it computes.
    pub kind: MetricKind,
    /// The part of the run it looks at, [start, end] \[s\].
    pub window: [f64; 2],
}

/// A name that is a column name in every tool: letters, digits and `_`, not first a digit.
pub(crate) fn check_identifier(what: &str, name: &str) -> Result<(), SpecError> {
    let ok = !name.is_empty()
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !name.starts_with(|c: char| c.is_ascii_digit());
    if ok {
        Ok(())
    } else {
        Err(SpecError::Invalid(format!(
            "{what} \"{name}\" must be letters, digits and _, not starting with a digit"
        )))
    }
}

impl Metric {
    pub(crate) fn from_file(
        m: &MetricFile,
        scenario: &Scenario,
        controller: Option<&ControllerSpec>,
    ) -> Result<Metric, SpecError> {
        check_identifier("a metric's name", &m.name)?;
        let what = format!("metric {}", m.name);
        let signal = Signal::resolve(&what, &m.variable, scenario, controller)?;
        let window = m.window.unwrap_or([0.0, scenario.stop_time]);
        if !(window[0].is_finite() && window[1].is_finite() && 0.0 <= window[0] && window[0] <= window[1]) {
            return Err(SpecError::Invalid(format!(
                "{what}: the window [{}, {}] s is not an interval of times >= 0",
                Short(window[0]),
                Short(window[1])
            )));
        }
        Ok(Metric {
            name: m.name.clone(),
            variable: m.variable.clone(),
            signal,
            kind: MetricKind::from_file(m)?,
            window,
        })
    }
}

/// A requirement: a metric within bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Requirement {
    /// Its name (the metric's unless given).
    pub name: String,
    /// The metric's index.
    pub metric: usize,
    /// The smallest value allowed.
    pub min: Option<f64>,
    /// The largest value allowed.
    pub max: Option<f64>,
}

impl Requirement {
    pub(crate) fn from_files(files: &[RequirementFile], metrics: &[Metric]) -> Result<Vec<Requirement>, SpecError> {
        let mut out: Vec<Requirement> = Vec::new();
        for r in files {
            let metric = metrics.iter().position(|m| m.name == r.metric).ok_or_else(|| {
                SpecError::Invalid(format!(
                    "a requirement names the metric {}, which is not defined",
                    r.metric
                ))
            })?;
            let name = r.name.clone().unwrap_or_else(|| r.metric.clone());
            check_identifier("a requirement's name", &name)?;
            if out.iter().any(|o| o.name == name) {
                return Err(SpecError::Invalid(format!(
                    "two requirements are called {name}; name them"
                )));
            }
            if r.min.is_none() && r.max.is_none() {
                return Err(SpecError::Invalid(format!("requirement {name} needs min or max")));
            }
            if r.min.into_iter().chain(r.max).any(f64::is_nan) {
                return Err(SpecError::Invalid(format!(
                    "requirement {name} has a bound that is NaN"
                )));
            }
            out.push(Requirement {
                name,
                metric,
                min: r.min,
                max: r.max,
            });
        }
        Ok(out)
    }

    /// Whether `value` meets it (NaN never does).
    pub fn met_by(&self, value: f64) -> bool {
        !value.is_nan() && self.min.is_none_or(|m| value >= m) && self.max.is_none_or(|m| value <= m)
    }

    /// How far `value` is outside the bounds, relative to the bound's size (0 when it
    /// meets them, infinite for NaN): what orders the worst runs.
    pub fn excess(&self, value: f64) -> f64 {
        if value.is_nan() {
            return f64::INFINITY;
        }
        let over = |bound: f64, by: f64| by / bound.abs().max(f64::MIN_POSITIVE);
        let above = self
            .max
            .map_or(0.0, |m| if value > m { over(m, value - m) } else { 0.0 });
        let below = self
            .min
            .map_or(0.0, |m| if value < m { over(m, m - value) } else { 0.0 });
        above.max(below)
    }

    /// "settling = 35.2 > 30": why `value` fails it.
    pub fn failure(&self, metric: &str, value: f64) -> String {
        match (self.min, self.max) {
            (_, Some(max)) if !(value <= max) => format!("{metric} = {} > {}", Short(value), Short(max)),
            (Some(min), _) => format!("{metric} = {} < {}", Short(value), Short(min)),
            _ => format!("{metric} = {}", Short(value)),
        }
    }
}

/// A metric computed over the samples of one run, one sample at a time.
#[derive(Debug, Clone, Copy)]
pub struct Accumulator {
    kind: MetricKind,
    window: [f64; 2],
    value: f64,
    /// The last sample in the window, (t, x).
    last: Option<(f64, f64)>,
    /// The first time of the current stretch below the bound (settling time).
    settled_since: Option<f64>,
}

impl Accumulator {
    /// A metric before its first sample.
    pub fn new(metric: &Metric) -> Accumulator {
        let value = match metric.kind {
            MetricKind::Min => f64::INFINITY,
            MetricKind::Max => f64::NEG_INFINITY,
            MetricKind::MaxAbs | MetricKind::Integral | MetricKind::IntegralAbs | MetricKind::IntegralSquare => 0.0,
            MetricKind::Final | MetricKind::SettlingTime { .. } => f64::NAN,
        };
        Accumulator {
            kind: metric.kind,
            window: metric.window,
            value,
            last: None,
            settled_since: None,
        }
    }

    /// Takes the sample x at time t \[s\] (samples come in time order).
    #[inline]
    pub fn observe(&mut self, t: f64, x: f64) {
        if t < self.window[0] || t > self.window[1] {
            return;
        }
        let integrand = |x: f64| match self.kind {
            MetricKind::IntegralAbs => x.abs(),
            MetricKind::IntegralSquare => x * x,
            _ => x,
        };
        match self.kind {
            MetricKind::Final => self.value = x,
            MetricKind::Min => self.value = self.value.min(x),
            MetricKind::Max => self.value = self.value.max(x),
            MetricKind::MaxAbs => self.value = self.value.max(x.abs()),
            MetricKind::SettlingTime { bound } => {
                if x.abs() < bound {
                    self.settled_since.get_or_insert(t);
                } else {
                    self.settled_since = None;
                }
            }
            MetricKind::Integral | MetricKind::IntegralAbs | MetricKind::IntegralSquare => {
                if let Some((t0, x0)) = self.last {
                    self.value += 0.5 * (integrand(x0) + integrand(x)) * (t - t0);
                }
            }
        }
        // A NaN sample makes every metric NaN: min and max would skip it.
        if x.is_nan() {
            self.value = f64::NAN;
        }
        self.last = Some((t, x));
    }

    /// The metric's value (NaN when the window held no sample).
    pub fn value(&self) -> f64 {
        match self.kind {
            _ if self.last.is_none() => f64::NAN,
            MetricKind::SettlingTime { .. } if self.value.is_nan() && self.last.is_some_and(|(_, x)| x.is_nan()) => {
                f64::NAN
            }
            MetricKind::SettlingTime { .. } => self.settled_since.unwrap_or(f64::INFINITY),
            _ => self.value,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metric(kind: MetricKind, window: [f64; 2]) -> Metric {
        Metric {
            name: "m".into(),
            variable: "x".into(),
            signal: Signal::Input(0),
            kind,
            window,
        }
    }

    fn over(kind: MetricKind, window: [f64; 2], samples: &[(f64, f64)]) -> f64 {
        let mut a = Accumulator::new(&metric(kind, window));
        for &(t, x) in samples {
            a.observe(t, x);
        }
        a.value()
    }

    #[test]
    fn each_kind_computes_what_it_says() {
        // x = t on [0, 4] in steps of 1, then -5 at t = 5.
        let s: Vec<(f64, f64)> = vec![(0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (3.0, 3.0), (4.0, 4.0), (5.0, -5.0)];
        let all = [0.0, 5.0];
        assert_eq!(over(MetricKind::Final, all, &s), -5.0);
        assert_eq!(over(MetricKind::Min, all, &s), -5.0);
        assert_eq!(over(MetricKind::Max, all, &s), 4.0);
        assert_eq!(over(MetricKind::MaxAbs, all, &s), 5.0);
        assert_eq!(over(MetricKind::Max, [1.0, 3.0], &s), 3.0);
        // Trapezoids: 0.5+1.5+2.5+3.5 + (4 - 5)/2 = 7.5.
        assert_eq!(over(MetricKind::Integral, all, &s), 7.5);
        assert_eq!(over(MetricKind::IntegralAbs, all, &s), 8.0 + 4.5);
        assert_eq!(over(MetricKind::Integral, [0.0, 2.0], &s), 2.0);
        assert!((over(MetricKind::IntegralSquare, [0.0, 1.0], &s) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn the_settling_time_starts_the_last_stretch_below_the_bound() {
        let decaying: Vec<(f64, f64)> = (0..=10).map(|k| (k as f64, (-(k as f64)).exp())).collect();
        let bound = MetricKind::SettlingTime { bound: 0.01 };
        // e^-5 = 0.0067 < 0.01 < e^-4 = 0.018.
        assert_eq!(over(bound, [0.0, 10.0], &decaying), 5.0);
        let mut bounced = decaying.clone();
        bounced[7].1 = 0.5;
        assert_eq!(over(bound, [0.0, 10.0], &bounced), 8.0);
        let growing: Vec<(f64, f64)> = (0..=10).map(|k| (k as f64, k as f64)).collect();
        assert_eq!(over(bound, [0.0, 10.0], &growing), f64::INFINITY);
        assert!(over(bound, [20.0, 30.0], &growing).is_nan(), "no sample in the window");
    }

    #[test]
    fn requirements_bound_and_rank_their_metric() {
        let r = Requirement {
            name: "settling".into(),
            metric: 0,
            min: None,
            max: Some(30.0),
        };
        assert!(r.met_by(30.0) && !r.met_by(30.5) && !r.met_by(f64::NAN) && !r.met_by(f64::INFINITY));
        assert_eq!(r.excess(45.0), 0.5);
        assert_eq!(r.excess(3.0), 0.0);
        assert_eq!(r.failure("settling", 45.0), "settling = 45 > 30");
    }
}
