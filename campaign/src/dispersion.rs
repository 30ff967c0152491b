//! Dispersions: what each run draws, and the values it sets on the plant or the
//! controller.
//!
//! Three kinds: a variable by name (deviated from its nominal), the attitude (the
//! nominal quaternion turned about a random axis by a dispersed angle) and the
//! inertia tensor (principal moments dispersed, drawn again until they make a
//! physical body, and the principal axes turned by a small random rotation). Each
//! dispersion draws from its own stream of the run ([`crate::random`]), named after
//! what it disperses.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

use attitude::format::Short;
use attitude::inertia::{principal_axes, tensor, violates_triangle_inequality};
use attitude::kinematics::quaternion_multiply;
use attitude::model::{VariableGroup, VariableType};
use attitude::scenario::Scenario;

use crate::controller::ControllerSpec;
use crate::distribution::{Deviation, Distribution};
use crate::random::{Stream, stream_id};
use crate::spec::{DispersionFile, DistributionFile, SpecError};

/// A body whose moments are drawn again this many times without becoming physical
/// is refused: the distribution is too wide for its nominal.
const MAX_BODY_DRAWS: usize = 1000;

/// Which side of the loop a value is set on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// The plant.
    Plant,
    /// The controller (`controller.NAME` in the file).
    Controller,
}

/// A value set on the plant or the controller for one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// Where it is set.
    pub target: Target,
    /// The variable's name there.
    pub name: String,
    /// The value.
    pub value: f64,
}

/// One dispersion, checked.
#[derive(Debug, Clone, PartialEq)]
pub enum Dispersion {
    /// A variable by name, deviated from its nominal value.
    Variable {
        /// Where it is set.
        target: Target,
        /// The variable's name there.
        name: String,
        /// Its nominal value.
        nominal: f64,
        /// How it deviates.
        deviation: Deviation,
    },
    /// The attitude quaternion q1..q4, turned about a random axis by a dispersed angle.
    Attitude {
        /// The nominal quaternion.
        nominal: [f64; 4],
        /// The angle of the turn \[rad\].
        angle: Distribution,
    },
    /// The inertia tensor `<prefix>_xx` .. `<prefix>_yz`, as principal moments and
    /// a small rotation of the principal axes.
    Inertia {
        /// The parameters' prefix ("J").
        prefix: String,
        /// Nominal principal moments, ascending [kg m^2].
        moments: [f64; 3],
        /// Nominal principal axes (columns, in body components).
        axes: Matrix3<f64>,
        /// How each principal moment deviates.
        deviation: Deviation,
        /// The angle of the principal axes' turn \[rad\].
        turn: Distribution,
    },
}

/// The six entries of an inertia tensor, in the order the models declare them.
const TENSOR_ENTRIES: [&str; 6] = ["xx", "yy", "zz", "xy", "xz", "yz"];

/// The quaternion states, vector part first.
const QUATERNION: [&str; 4] = ["q1", "q2", "q3", "q4"];

/// A distribution written as a table, checked; `relative` only where `allow_relative`.
fn distribution_of(what: &str, file: &DistributionFile, allow_relative: bool) -> Result<Deviation, SpecError> {
    if file.relative.is_some() && !allow_relative {
        return Err(SpecError::Invalid(format!("{what} takes no relative")));
    }
    Ok(Deviation {
        distribution: Distribution::from_fields(what, &file.distribution, file.mean, file.sigma, file.low, file.high)?,
        relative: file.relative.unwrap_or(false),
    })
}

/// Refuses the fields a kind of dispersion does not take.
fn refuse_fields(what: &str, fields: &[(&str, bool)]) -> Result<(), SpecError> {
    match fields.iter().find(|(_, given)| *given) {
        Some((name, _)) => Err(SpecError::Invalid(format!("{what} takes no {name}"))),
        None => Ok(()),
    }
}

impl Dispersion {
    /// Every `[[dispersion]]`, checked against the scenario and the controller; no
    /// variable dispersed twice.
    pub(crate) fn from_files(
        files: &[DispersionFile],
        scenario: &Scenario,
        controller: Option<&ControllerSpec>,
    ) -> Result<Vec<Dispersion>, SpecError> {
        let dispersions = files
            .iter()
            .map(|f| Dispersion::from_file(f, scenario, controller))
            .collect::<Result<Vec<_>, _>>()?;
        let mut seen: Vec<(Target, String)> = Vec::new();
        for d in &dispersions {
            for (target, name) in d.assigned_names() {
                if seen.contains(&(target, name.clone())) {
                    return Err(SpecError::Invalid(format!("{name} is dispersed twice")));
                }
                seen.push((target, name));
            }
        }
        Ok(dispersions)
    }

    fn from_file(
        f: &DispersionFile,
        scenario: &Scenario,
        controller: Option<&ControllerSpec>,
    ) -> Result<Dispersion, SpecError> {
        match f.kind.as_deref().unwrap_or("variable") {
            "variable" => Dispersion::variable(f, scenario, controller),
            "attitude" => Dispersion::attitude(f, scenario),
            "inertia" => Dispersion::inertia(f, scenario),
            other => Err(SpecError::Invalid(format!(
                "unknown kind of dispersion {other}; use variable, attitude or inertia"
            ))),
        }
    }

    fn variable(
        f: &DispersionFile,
        scenario: &Scenario,
        controller: Option<&ControllerSpec>,
    ) -> Result<Dispersion, SpecError> {
        let name = f
            .variable
            .as_deref()
            .ok_or_else(|| SpecError::Invalid("a dispersion of kind variable needs variable".into()))?;
        let what = format!("dispersion {name}");
        refuse_fields(
            &what,
            &[
                ("angle", f.angle.is_some()),
                ("moments", f.moments.is_some()),
                ("axes", f.axes.is_some()),
                ("prefix", f.prefix.is_some()),
            ],
        )?;
        let distribution = f
            .distribution
            .as_deref()
            .ok_or_else(|| SpecError::Invalid(format!("{what} needs distribution")))?;
        let deviation = Deviation {
            distribution: Distribution::from_fields(&what, distribution, f.mean, f.sigma, f.low, f.high)?,
            relative: f.relative.unwrap_or(false),
        };
        let (target, name, nominal) = match name.strip_prefix("controller.") {
            Some(name) => {
                let c = controller.ok_or_else(|| {
                    SpecError::Invalid(format!("{what}: the campaign has no controller to disperse {name} of"))
                })?;
                if c.command().is_some() {
                    return Err(SpecError::Invalid(format!(
                        "{what}: a controller process's parameters cannot be read back from another process, so they cannot be dispersed; pass a fixed value in its command"
                    )));
                }
                let nominal = c.nominal_parameter(name).ok_or_else(|| {
                    SpecError::Invalid(format!(
                        "{what}: the controller {} has no parameter named {name}",
                        c.name()
                    ))
                })?;
                (Target::Controller, name, nominal)
            }
            None => (Target::Plant, name, plant_nominal(&what, scenario, name)?),
        };
        Ok(Dispersion::Variable {
            target,
            name: name.to_string(),
            nominal,
            deviation,
        })
    }

    fn attitude(f: &DispersionFile, scenario: &Scenario) -> Result<Dispersion, SpecError> {
        let what = "the attitude dispersion";
        refuse_fields(
            what,
            &[
                ("variable", f.variable.is_some()),
                ("distribution", f.distribution.is_some()),
                ("moments", f.moments.is_some()),
                ("axes", f.axes.is_some()),
                ("prefix", f.prefix.is_some()),
            ],
        )?;
        let angle = f
            .angle
            .as_ref()
            .ok_or_else(|| SpecError::Invalid(format!("{what} needs angle")))?;
        let angle = distribution_of(&format!("{what}'s angle"), angle, false)?.distribution;
        let d = scenario.model.description;
        let state = scenario.initial_state();
        let mut nominal = [0.0; 4];
        for (q, name) in nominal.iter_mut().zip(QUATERNION) {
            match d.find(name) {
                Some((VariableGroup::State, i)) => *q = state[i],
                _ => {
                    return Err(SpecError::Invalid(format!(
                        "{what}: {} has no attitude quaternion (q1..q4)",
                        d.name
                    )));
                }
            }
        }
        Ok(Dispersion::Attitude { nominal, angle })
    }

    fn inertia(f: &DispersionFile, scenario: &Scenario) -> Result<Dispersion, SpecError> {
        let what = "the inertia dispersion";
        refuse_fields(
            what,
            &[
                ("variable", f.variable.is_some()),
                ("distribution", f.distribution.is_some()),
                ("angle", f.angle.is_some()),
            ],
        )?;
        let prefix = f.prefix.clone().unwrap_or_else(|| "J".into());
        let d = scenario.model.description;
        let mut j = [0.0; 6];
        for (v, entry) in j.iter_mut().zip(TENSOR_ENTRIES) {
            let name = format!("{prefix}_{entry}");
            match d.find(&name) {
                Some((VariableGroup::Parameter, i)) => *v = scenario.parameters[i],
                _ => {
                    return Err(SpecError::Invalid(format!(
                        "{what}: {} has no parameter {name} (an inertia tensor {prefix}_xx .. {prefix}_yz)",
                        d.name
                    )));
                }
            }
        }
        let moments_file = f
            .moments
            .as_ref()
            .ok_or_else(|| SpecError::Invalid(format!("{what} needs moments")))?;
        let deviation = distribution_of(&format!("{what}'s moments"), moments_file, true)?;
        let turn = match &f.axes {
            Some(axes) => distribution_of(&format!("{what}'s axes"), axes, false)?.distribution,
            None => Distribution::Uniform { low: 0.0, high: 0.0 },
        };
        let principal = principal_axes(&tensor(j[0], j[1], j[2], j[3], j[4], j[5]));
        let m = principal.moments;
        if !(m[0] > 0.0) || violates_triangle_inequality(&m) {
            return Err(SpecError::Invalid(format!(
                "{what}: the nominal tensor's principal moments {}, {}, {} kg m^2 are no physical body's \
                 (each positive, none above the sum of the others)",
                Short(m[0]),
                Short(m[1]),
                Short(m[2])
            )));
        }
        Ok(Dispersion::Inertia {
            prefix,
            moments: [m[0], m[1], m[2]],
            axes: principal.c_p,
            deviation,
            turn,
        })
    }

    /// The stream this dispersion draws from.
    fn stream_name(&self) -> String {
        match self {
            Dispersion::Variable {
                target: Target::Plant,
                name,
                ..
            } => name.clone(),
            Dispersion::Variable { name, .. } => format!("controller.{name}"),
            Dispersion::Attitude { .. } => "attitude".into(),
            Dispersion::Inertia { prefix, .. } => format!("inertia {prefix}"),
        }
    }

    /// The variables this dispersion sets, with where.
    pub fn assigned_names(&self) -> Vec<(Target, String)> {
        match self {
            Dispersion::Variable { target, name, .. } => vec![(*target, name.clone())],
            Dispersion::Attitude { .. } => QUATERNION.iter().map(|q| (Target::Plant, q.to_string())).collect(),
            Dispersion::Inertia { prefix, .. } => TENSOR_ENTRIES
                .iter()
                .map(|e| (Target::Plant, format!("{prefix}_{e}")))
                .collect(),
        }
    }

    /// The names of what is drawn beside the values set (the turn's angle and axis,
    /// the principal moments), as columns of runs.parquet.
    pub fn drawn_names(&self) -> Vec<String> {
        match self {
            Dispersion::Variable { .. } => Vec::new(),
            Dispersion::Attitude { .. } => ["angle", "axis_x", "axis_y", "axis_z"]
                .iter()
                .map(|s| format!("attitude_{s}"))
                .collect(),
            Dispersion::Inertia { prefix, .. } => ["moment_1", "moment_2", "moment_3", "axes_angle"]
                .iter()
                .map(|s| format!("inertia_{prefix}_{s}"))
                .collect(),
        }
    }

    /// Which of [`Dispersion::drawn_names`] then [`Dispersion::assigned_names`] are
    /// the factors a metric is ranked against: what was drawn, not what follows from
    /// it (a quaternion's components, a tensor's entries).
    pub fn factors(&self) -> Vec<bool> {
        match self {
            Dispersion::Variable { .. } => vec![true],
            Dispersion::Attitude { .. } => [true, false, false, false].into_iter().chain([false; 4]).collect(),
            Dispersion::Inertia { .. } => [true; 4].into_iter().chain([false; 6]).collect(),
        }
    }

    /// Run `run`'s draw of a campaign seeded `seed`: what was drawn (as
    /// [`Dispersion::drawn_names`]) and the values to set (as
    /// [`Dispersion::assigned_names`]). A body that stays unphysical over
    /// `MAX_BODY_DRAWS` (1000) draws is refused with a sentence.
    pub fn draw(&self, seed: u64, run: u64) -> Result<(Vec<f64>, Vec<Assignment>), String> {
        let mut stream = Stream::new(seed, run, stream_id(&self.stream_name()));
        let plant = |name: String, value: f64| Assignment {
            target: Target::Plant,
            name,
            value,
        };
        match self {
            Dispersion::Variable {
                target,
                name,
                nominal,
                deviation,
            } => Ok((
                Vec::new(),
                vec![Assignment {
                    target: *target,
                    name: name.clone(),
                    value: deviation.sample(*nominal, &mut stream),
                }],
            )),
            Dispersion::Attitude { nominal, angle } => {
                let axis = stream.direction();
                let angle = angle.sample(&mut stream);
                let (s, c) = (libm::sin(angle / 2.0), libm::cos(angle / 2.0));
                let turn = [axis[0] * s, axis[1] * s, axis[2] * s, c];
                let q = quaternion_multiply(nominal, &turn);
                let names = QUATERNION.iter().map(|n| n.to_string());
                Ok((
                    vec![angle, axis[0], axis[1], axis[2]],
                    names.zip(q).map(|(n, v)| plant(n, v)).collect(),
                ))
            }
            Dispersion::Inertia {
                prefix,
                moments,
                axes,
                deviation,
                turn,
            } => {
                let m = physical_moments(moments, deviation, &mut stream).ok_or_else(|| {
                    format!(
                        "the inertia dispersion drew no physical body in {MAX_BODY_DRAWS} tries; its moments' \
                         distribution is too wide"
                    )
                })?;
                let axis = stream.direction();
                let angle = turn.sample(&mut stream);
                let rotation = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::from(axis)), angle);
                let c = axes * rotation.matrix();
                let j = c * Matrix3::from_diagonal(&Vector3::from(m)) * c.transpose();
                // Symmetric by construction up to rounding; each off-diagonal entry
                // is taken once, from the upper triangle.
                let entries = [j[(0, 0)], j[(1, 1)], j[(2, 2)], j[(0, 1)], j[(0, 2)], j[(1, 2)]];
                let names = TENSOR_ENTRIES.iter().map(|e| format!("{prefix}_{e}"));
                Ok((
                    vec![m[0], m[1], m[2], angle],
                    names.zip(entries).map(|(n, v)| plant(n, v)).collect(),
                ))
            }
        }
    }
}

/// Principal moments deviated from `nominal`, drawn again until they are a physical
/// body's (each positive, none above the sum of the others); None after
/// [`MAX_BODY_DRAWS`] tries.
fn physical_moments(nominal: &[f64; 3], deviation: &Deviation, stream: &mut Stream) -> Option<[f64; 3]> {
    (0..MAX_BODY_DRAWS).find_map(|_| {
        let m = nominal.map(|m| deviation.sample(m, stream));
        let largest = m[0].max(m[1]).max(m[2]);
        let physical = m.iter().all(|&v| v > 0.0) && largest <= m.iter().sum::<f64>() - largest;
        physical.then_some(m)
    })
}

/// The nominal value of plant variable `name`: a parameter, a state at t = 0 or an
/// input at t = 0; Real only.
fn plant_nominal(what: &str, scenario: &Scenario, name: &str) -> Result<f64, SpecError> {
    let d = scenario.model.description;
    let (group, i) = d
        .find(name)
        .ok_or_else(|| SpecError::Invalid(format!("{what}: {} has no variable named {name}", d.name)))?;
    let variable = &d.group(group)[i];
    if variable.ty != VariableType::Real {
        return Err(SpecError::Invalid(format!(
            "{what}: {name} is {} and only Real variables are dispersed",
            variable.ty.name()
        )));
    }
    match group {
        VariableGroup::Parameter => Ok(scenario.parameters[i]),
        VariableGroup::State => Ok(scenario.initial_state()[i]),
        VariableGroup::Input => Ok(scenario
            .held_inputs
            .iter()
            .rev()
            .find(|(k, _)| *k == i)
            .map(|(_, v)| *v)
            .or_else(|| {
                scenario
                    .schedule
                    .iter()
                    .rev()
                    .find(|c| c.index == i && c.time <= 0.0)
                    .map(|c| c.value)
            })
            .unwrap_or(variable.start)),
        VariableGroup::Output => Err(SpecError::Invalid(format!(
            "{what}: {name} is an output of {}, which a run cannot set",
            d.name
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use attitude::inertia::check_tensor;

    fn scenario() -> Scenario {
        Scenario::load("ex13_2").unwrap()
    }

    fn file(kind: &str) -> DispersionFile {
        DispersionFile {
            kind: Some(kind.into()),
            variable: None,
            distribution: None,
            mean: None,
            sigma: None,
            low: None,
            high: None,
            relative: None,
            angle: None,
            moments: None,
            axes: None,
            prefix: None,
        }
    }

    fn table(distribution: &str, sigma: f64, relative: Option<bool>) -> DistributionFile {
        DistributionFile {
            distribution: distribution.into(),
            mean: None,
            sigma: Some(sigma),
            low: None,
            high: None,
            relative,
        }
    }

    #[test]
    fn every_inertia_sample_is_a_physical_body_near_the_nominal() {
        let mut f = file("inertia");
        // Wide enough that some draws break the triangle inequality and are drawn again.
        f.moments = Some(table("normal", 0.25, Some(true)));
        f.axes = Some(table("normal", 0.05, None));
        let d = Dispersion::from_file(&f, &scenario(), None).unwrap();
        for run in 0..2000 {
            let (drawn, set) = d.draw(11, run).unwrap();
            let j: Vec<f64> = set.iter().map(|a| a.value).collect();
            let t = tensor(j[0], j[1], j[2], j[3], j[4], j[5]);
            check_tensor(&t).unwrap();
            let m = principal_axes(&t).moments;
            assert!(!violates_triangle_inequality(&m), "run {run}: {m}");
            let mut drawn_m = [drawn[0], drawn[1], drawn[2]];
            drawn_m.sort_by(f64::total_cmp);
            for k in 0..3 {
                assert!((m[k] - drawn_m[k]).abs() < 1e-9 * m[2], "run {run}: {m} vs {drawn_m:?}");
            }
        }
    }

    #[test]
    fn the_attitude_turns_by_the_drawn_angle() {
        let mut f = file("attitude");
        f.angle = Some(DistributionFile {
            distribution: "uniform".into(),
            mean: None,
            sigma: None,
            low: Some(0.1),
            high: Some(0.3),
            relative: None,
        });
        let s = scenario();
        let d = Dispersion::from_file(&f, &s, None).unwrap();
        let Dispersion::Attitude { nominal, .. } = d.clone() else {
            unreachable!()
        };
        for run in 0..200 {
            let (drawn, set) = d.draw(5, run).unwrap();
            let q: Vec<f64> = set.iter().map(|a| a.value).collect();
            let norm: f64 = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() < 1e-14);
            // The angle between nominal and dispersed attitude: 2 acos |<q_nom, q>|.
            let dot: f64 = nominal.iter().zip(&q).map(|(a, b)| a * b).sum();
            let between = 2.0 * dot.abs().min(1.0).acos();
            assert!((between - drawn[0]).abs() < 1e-7, "{between} vs {}", drawn[0]);
            assert!((0.1..=0.3).contains(&drawn[0]));
        }
    }

    #[test]
    fn what_a_dispersion_cannot_reach_is_refused_when_read() {
        let s = scenario();
        let refuse = |f: DispersionFile| Dispersion::from_file(&f, &s, None).unwrap_err().to_string();
        let mut f = file("variable");
        f.variable = Some("T_rot".into());
        f.distribution = Some("normal".into());
        f.sigma = Some(1.0);
        assert_eq!(
            refuse(f.clone()),
            "dispersion T_rot: T_rot is an output of RigidSpacecraft, which a run cannot set"
        );
        f.variable = Some("no_such".into());
        assert!(refuse(f.clone()).contains("has no variable named no_such"));
        f.variable = Some("controller.omega_n".into());
        assert!(refuse(f).contains("has no controller"));
        let mut f = file("inertia");
        f.prefix = Some("K".into());
        f.moments = Some(table("normal", 0.1, Some(true)));
        assert!(refuse(f).contains("has no parameter K_xx"));
    }
}
