//! The distributions a dispersion draws from, and deviations from a nominal value.

use crate::random::Stream;
use crate::spec::SpecError;
use attitude::format::Short;

/// The fewest of its normal's samples a truncated normal may keep (rejection
/// sampling then takes 20 draws at most on average).
pub const MIN_TRUNCATED_MASS: f64 = 0.05;

/// A truncated normal's draws give up after this many rejections: with
/// [`MIN_TRUNCATED_MASS`] the chance of reaching it is below 1e-200.
const MAX_REJECTIONS: usize = 10_000;

/// A distribution of one real number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// Normal with this mean and standard deviation.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation, > 0.
        sigma: f64,
    },
    /// Uniform over [low, high].
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound, > low.
        high: f64,
    },
    /// Normal with this mean and standard deviation, restricted to [low, high].
    TruncatedNormal {
        /// Mean of the untruncated normal.
        mean: f64,
        /// Standard deviation of the untruncated normal, > 0.
        sigma: f64,
        /// Lower bound.
        low: f64,
        /// Upper bound, > low.
        high: f64,
    },
}

/// Φ(x), the standard normal distribution function.
fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

impl Distribution {
    /// The distribution the fields of a dispersion describe, checked: `what` names
    /// it in sentences ("dispersion omega_x").
    pub fn from_fields(
        what: &str,
        distribution: &str,
        mean: Option<f64>,
        sigma: Option<f64>,
        low: Option<f64>,
        high: Option<f64>,
    ) -> Result<Distribution, SpecError> {
        let finite = |name: &str, v: Option<f64>| match v {
            Some(v) if v.is_finite() => Ok(Some(v)),
            Some(v) => Err(SpecError::Invalid(format!(
                "{what}: {name} = {} is not finite",
                Short(v)
            ))),
            None => Ok(None),
        };
        let (mean, sigma, low, high) = (
            finite("mean", mean)?,
            finite("sigma", sigma)?,
            finite("low", low)?,
            finite("high", high)?,
        );
        let need = |name: &str, v: Option<f64>| {
            v.ok_or_else(|| SpecError::Invalid(format!("{what}: a {distribution} distribution needs {name}")))
        };
        let unused = |name: &str, v: Option<f64>| match v {
            Some(_) => Err(SpecError::Invalid(format!(
                "{what}: a {distribution} distribution takes no {name}"
            ))),
            None => Ok(()),
        };
        let positive_sigma = |sigma: f64| {
            if sigma > 0.0 {
                Ok(sigma)
            } else {
                Err(SpecError::Invalid(format!(
                    "{what}: sigma must be > 0 but is {}",
                    Short(sigma)
                )))
            }
        };
        let ordered = |low: f64, high: f64| {
            if low < high {
                Ok(())
            } else {
                Err(SpecError::Invalid(format!(
                    "{what}: low = {} must be below high = {}",
                    Short(low),
                    Short(high)
                )))
            }
        };
        let d = match distribution {
            "normal" => {
                unused("low", low)?;
                unused("high", high)?;
                Distribution::Normal {
                    mean: mean.unwrap_or(0.0),
                    sigma: positive_sigma(need("sigma", sigma)?)?,
                }
            }
            "uniform" => {
                unused("mean", mean)?;
                unused("sigma", sigma)?;
                let (low, high) = (need("low", low)?, need("high", high)?);
                ordered(low, high)?;
                Distribution::Uniform { low, high }
            }
            "truncated_normal" => {
                let (low, high) = (need("low", low)?, need("high", high)?);
                ordered(low, high)?;
                let d = Distribution::TruncatedNormal {
                    mean: mean.unwrap_or(0.0),
                    sigma: positive_sigma(need("sigma", sigma)?)?,
                    low,
                    high,
                };
                let kept = d.kept_mass();
                if !(kept >= MIN_TRUNCATED_MASS) {
                    return Err(SpecError::Invalid(format!(
                        "{what}: the bounds [{}, {}] keep {} % of the normal, less than the {} % a truncated normal may keep; \
                         widen them or draw from a uniform",
                        Short(low),
                        Short(high),
                        Short(100.0 * kept),
                        Short(100.0 * MIN_TRUNCATED_MASS)
                    )));
                }
                d
            }
            other => {
                return Err(SpecError::Invalid(format!(
                    "{what}: unknown distribution {other}; use normal, uniform or truncated_normal"
                )));
            }
        };
        Ok(d)
    }

    /// The share of its normal a truncated normal keeps (1 for the others).
    fn kept_mass(&self) -> f64 {
        match *self {
            Distribution::TruncatedNormal { mean, sigma, low, high } => {
                normal_cdf((high - mean) / sigma) - normal_cdf((low - mean) / sigma)
            }
            _ => 1.0,
        }
    }

    /// One draw from `stream`.
    pub fn sample(&self, stream: &mut Stream) -> f64 {
        match *self {
            Distribution::Normal { mean, sigma } => mean + sigma * stream.normal(),
            Distribution::Uniform { low, high } => low + (high - low) * stream.uniform(),
            Distribution::TruncatedNormal { mean, sigma, low, high } => {
                for _ in 0..MAX_REJECTIONS {
                    let x = mean + sigma * stream.normal();
                    if (low..=high).contains(&x) {
                        return x;
                    }
                }
                // Unreachable in practice (see MAX_REJECTIONS); the mean clamped keeps
                // the run reproducible rather than failing it.
                mean.clamp(low, high)
            }
        }
    }
}

/// A deviation from a nominal value: absolute (value = nominal + x) or relative to the
/// nominal (value = nominal (1 + x)), with x drawn from a distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deviation {
    /// What x is drawn from.
    pub distribution: Distribution,
    /// Whether x is a fraction of the nominal.
    pub relative: bool,
}

impl Deviation {
    /// The dispersed value for the nominal `nominal`, drawn from `stream`.
    pub fn sample(&self, nominal: f64, stream: &mut Stream) -> f64 {
        let x = self.distribution.sample(stream);
        if self.relative {
            nominal * (1.0 + x)
        } else {
            nominal + x
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn d(kind: &str, mean: Option<f64>, sigma: Option<f64>, low: Option<f64>, high: Option<f64>) -> Distribution {
        Distribution::from_fields("x", kind, mean, sigma, low, high).unwrap()
    }

    #[test]
    fn each_distribution_keeps_its_support_and_moments() {
        let n = 50_000;
        let mut s = Stream::new(3, 9, 1);
        let uniform = d("uniform", None, None, Some(-2.0), Some(5.0));
        let u: Vec<f64> = (0..n).map(|_| uniform.sample(&mut s)).collect();
        assert!(u.iter().all(|x| (-2.0..=5.0).contains(x)));
        assert!((u.iter().sum::<f64>() / n as f64 - 1.5).abs() < 0.05);
        let truncated = d("truncated_normal", Some(0.0), Some(1.0), Some(-0.5), Some(2.0));
        let t: Vec<f64> = (0..n).map(|_| truncated.sample(&mut s)).collect();
        assert!(t.iter().all(|x| (-0.5..=2.0).contains(x)));
        // Mean of N(0,1) on [a, b]: (phi(a) - phi(b)) / (Phi(b) - Phi(a)).
        let phi = |x: f64| (-x * x / 2.0).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let expected = (phi(-0.5) - phi(2.0)) / (normal_cdf(2.0) - normal_cdf(-0.5));
        assert!((t.iter().sum::<f64>() / n as f64 - expected).abs() < 0.02, "{expected}");
        let normal = d("normal", Some(10.0), Some(2.0), None, None);
        let z: Vec<f64> = (0..n).map(|_| normal.sample(&mut s)).collect();
        assert!((z.iter().sum::<f64>() / n as f64 - 10.0).abs() < 0.05);
    }

    #[test]
    fn a_relative_deviation_scales_with_the_nominal() {
        let dev = Deviation {
            distribution: d("uniform", None, None, Some(0.1), Some(0.1 + 1e-12)),
            relative: true,
        };
        let v = dev.sample(200.0, &mut Stream::new(0, 0, 0));
        assert!((v - 220.0).abs() < 1e-6, "{v}");
    }

    #[test]
    fn bad_fields_are_refused_in_one_sentence() {
        let err = |kind, mean, sigma, low, high| {
            Distribution::from_fields("dispersion omega_x", kind, mean, sigma, low, high)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            err("normal", None, None, None, None),
            "dispersion omega_x: a normal distribution needs sigma"
        );
        assert_eq!(
            err("uniform", None, None, Some(1.0), Some(1.0)),
            "dispersion omega_x: low = 1 must be below high = 1"
        );
        assert!(err("truncated_normal", Some(0.0), Some(1.0), Some(5.0), Some(6.0)).contains("keep"));
        assert!(err("lognormal", None, Some(1.0), None, None).contains("unknown distribution lognormal"));
        assert!(err("normal", None, Some(f64::NAN), None, None).contains("not finite"));
        assert!(err("normal", None, Some(-1.0), None, None).contains("sigma must be > 0"));
    }
}
