//! DualSpinSpacecraft: a platform and an axisymmetric rotor spinning about the
//! body z axis, with bearing friction, a bearing motor and two isotropic viscous
//! (Kane) nutation dampers, one carried by the platform and one by the rotor
//! (section 13.7.2, eq. 13.73-13.86).
//!
//! Each damper is a sphere turning in a viscous fluid inside its host; the fluid's
//! torque on the sphere is -c times its rate relative to the host (for the rotor's
//! damper, relative to the rotor's own angular velocity omega + Omega_r k). The
//! equations are each body's angular momentum balance; see `dual_spin_spacecraft.md`.

use nalgebra::Vector3;

use crate::kinematics::{check_quaternion, dcm_from_quaternion, normalize_quaternion, quaternion_derivative};
use crate::model::{DefaultExperiment, ModeShape, Model, ParameterError, StateError, Variable};
use crate::models::shared::{check_positive, norm};
use crate::scalar::{Scalar, atan2, c};

/// The dual-spin spacecraft: a platform and a rotor about body z, with bearing
/// friction, a bearing motor and a nutation damper on each.
#[derive(Debug, Clone, Copy, Default)]
pub struct DualSpinSpacecraft;

/// One Kane damper: its sphere's inertia and the fluid's viscosity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KaneDamper {
    /// Moment of inertia of the sphere about any axis through its centre [kg m^2].
    pub inertia: f64,
    /// Viscous torque per rate relative to the host [N m s/rad].
    pub viscosity: f64,
}

/// The parameters checked and arranged for the equations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DualSpinSpacecraftData {
    /// Moments of inertia of platform and rotor together about body x, y, z [kg m^2].
    pub j: [f64; 3],
    /// Platform axial moment of inertia (J_p of eq. 13.73) [kg m^2].
    pub j_p: f64,
    /// Rotor axial moment of inertia (J_r of eq. 13.73), 0 for no rotor [kg m^2].
    pub j_r: f64,
    /// Bearing friction [N m s/rad].
    pub c_b: f64,
    /// The platform's damper, if its inertia is not zero.
    pub platform_damper: Option<KaneDamper>,
    /// The rotor's damper, if its inertia is not zero.
    pub rotor_damper: Option<KaneDamper>,
}

crate::declare_model! {
    model: DualSpinSpacecraft,
    name: "DualSpinSpacecraft",
    description: "Dual-spin spacecraft: a platform and an axisymmetric rotor spinning about body z, with bearing \
                  friction, a bearing motor and an isotropic viscous (Kane) nutation damper on each body \
                  (13.73-13.86). Defaults: a prolate craft with a prolate rotor and a despun, damped platform.",
    documentation: include_str!("dual_spin_spacecraft.md"),
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 300.0, step_size: 0.1, tolerance: 1e-12 },
    parameters {
        J_xx: f64 = Variable::real("kg.m2", 1000.0, "Moment of inertia of platform and rotor together about body x (the chapter's J_xy)").with_range(0.0, f64::INFINITY),
        J_yy: f64 = Variable::real("kg.m2", 1000.0, "Moment of inertia of platform and rotor together about body y (the chapter's J_xy)").with_range(0.0, f64::INFINITY),
        Jp_zz: f64 = Variable::real("kg.m2", 200.0, "Platform moment of inertia about the spin axis z (the chapter's J_p)").with_range(0.0, f64::INFINITY),
        Jr_zz: f64 = Variable::real("kg.m2", 400.0, "Rotor moment of inertia about the spin axis z (the chapter's J_r); 0 for no rotor").with_range(0.0, f64::INFINITY),
        c_b: f64 = Variable::real("N.m.s/rad", 0.0, "Viscous friction of the rotor bearing").with_range(0.0, f64::INFINITY),
        Jd_p: f64 = Variable::real("kg.m2", 10.0, "Moment of inertia of the platform damper's sphere; 0 for no damper").with_range(0.0, f64::INFINITY),
        cd_p: f64 = Variable::real("N.m.s/rad", 20.0, "Viscosity of the platform damper: torque per rate of its sphere relative to the platform").with_range(0.0, f64::INFINITY),
        Jd_r: f64 = Variable::real("kg.m2", 0.0, "Moment of inertia of the rotor damper's sphere; 0 for no damper").with_range(0.0, f64::INFINITY),
        cd_r: f64 = Variable::real("N.m.s/rad", 0.0, "Viscosity of the rotor damper: torque per rate of its sphere relative to the rotor").with_range(0.0, f64::INFINITY),
    }
    inputs {
        M_motor = Variable::real("N.m", 0.0, "Bearing motor torque on the rotor about body z (its reaction acts on the platform)"),
    }
    states {
        omega_x = Variable::real("rad/s", 0.05, "Platform angular velocity relative to the reference frame, body x component"),
        omega_y = Variable::real("rad/s", 0.0, "Platform angular velocity relative to the reference frame, body y component"),
        omega_z = Variable::real("rad/s", 0.0, "Platform angular velocity relative to the reference frame, body z component (the chapter's omega_p)"),
        Omega_r = Variable::real("rad/s", 5.0, "Rotor spin rate about body z relative to the platform (the chapter's omega_r)"),
        q1 = Variable::real("1", 0.0, "Platform attitude quaternion, vector part 1 (reference to body)"),
        q2 = Variable::real("1", 0.0, "Platform attitude quaternion, vector part 2 (reference to body)"),
        q3 = Variable::real("1", 0.0, "Platform attitude quaternion, vector part 3 (reference to body)"),
        q4 = Variable::real("1", 1.0, "Platform attitude quaternion, scalar part (reference to body)"),
        omega_dp_x = Variable::real("rad/s", 0.0, "Platform damper sphere's angular velocity relative to the platform, body x component"),
        omega_dp_y = Variable::real("rad/s", 0.0, "Platform damper sphere's angular velocity relative to the platform, body y component"),
        omega_dp_z = Variable::real("rad/s", 0.0, "Platform damper sphere's angular velocity relative to the platform, body z component"),
        omega_dr_x = Variable::real("rad/s", 0.0, "Rotor damper sphere's angular velocity relative to the rotor, body x component"),
        omega_dr_y = Variable::real("rad/s", 0.0, "Rotor damper sphere's angular velocity relative to the rotor, body y component"),
        omega_dr_z = Variable::real("rad/s", 0.0, "Rotor damper sphere's angular velocity relative to the rotor, body z component"),
    }
    outputs {
        nutation_angle = Variable::real("rad", 0.0, "Angle between the spin axis (body z) and the total angular momentum, in [0, pi]"),
        T_rot = Variable::real("J", 0.0, "Rotational kinetic energy of platform, rotor and dampers"),
        H_x = Variable::real("N.m.s", 0.0, "Total angular momentum of platform, rotor and dampers, body x component"),
        H_y = Variable::real("N.m.s", 0.0, "Total angular momentum, body y component"),
        H_z = Variable::real("N.m.s", 0.0, "Total angular momentum, body z component"),
        H_norm = Variable::real("N.m.s", 0.0, "Magnitude of the total angular momentum (constant)"),
        H_ref_x = Variable::real("N.m.s", 0.0, "Total angular momentum in reference-frame components, X (constant)"),
        H_ref_y = Variable::real("N.m.s", 0.0, "Total angular momentum in reference-frame components, Y (constant)"),
        H_ref_z = Variable::real("N.m.s", 0.0, "Total angular momentum in reference-frame components, Z (constant)"),
        omega_rotor_z = Variable::real("rad/s", 0.0, "Rotor spin rate about body z relative to the reference frame, omega_z + Omega_r"),
        P_damper_p = Variable::real("W", 0.0, "Power the platform damper dissipates, cd_p |omega_dp|^2"),
        P_damper_r = Variable::real("W", 0.0, "Power the rotor damper dissipates, cd_r |omega_dr|^2"),
        P_bearing = Variable::real("W", 0.0, "Power the bearing friction dissipates, c_b Omega_r^2"),
    }
    view {
        reference_frame: "inertial frame",
        reference_z: Up,
        attitude: Quaternion(q1, q2, q3, q4),
        vectors {
            omega: Body(omega_x, omega_y, omega_z),
            H: Reference(H_ref_x, H_ref_y, H_ref_z),
        }
    }
}

impl Model for DualSpinSpacecraft {
    type Data = DualSpinSpacecraftData;

    fn data(&self, p: &Parameters) -> Result<DualSpinSpacecraftData, ParameterError> {
        for (name, v) in [("J_xx", p.J_xx), ("J_yy", p.J_yy), ("Jp_zz", p.Jp_zz)] {
            check_positive(name, v)?;
        }
        if p.Jr_zz == 0.0 && p.Jd_r > 0.0 {
            return Err(ParameterError::Inconsistent(
                "a rotor damper (Jd_r > 0) needs a rotor (Jr_zz > 0)".to_string(),
            ));
        }
        let damper = |inertia: f64, viscosity: f64| (inertia > 0.0).then_some(KaneDamper { inertia, viscosity });
        Ok(DualSpinSpacecraftData {
            j: [p.J_xx, p.J_yy, p.Jp_zz + p.Jr_zz],
            j_p: p.Jp_zz,
            j_r: p.Jr_zz,
            c_b: p.c_b,
            platform_damper: damper(p.Jd_p, p.cd_p),
            rotor_damper: damper(p.Jd_r, p.cd_r),
        })
    }

    #[inline(always)]
    fn derivatives<S: Scalar>(&self, d: &DualSpinSpacecraftData, _t: S, x: &[S], u: &[S], dx: &mut [S]) {
        let (x, u, dx) = (&x[..state::COUNT], &u[..input::COUNT], &mut dx[..state::COUNT]);
        let w = body_rate(x);
        let spin = x[state::Omega_r];
        let (s_p, s_r) = (platform_damper_rate(x), rotor_damper_rate(x));
        // The fluid torques on the hosts (the reactions of those on the spheres).
        let tau_p = d
            .platform_damper
            .map_or(Vector3::zeros(), |k| s_p * c::<S>(k.viscosity));
        let tau_r = d.rotor_damper.map_or(Vector3::zeros(), |k| s_r * c::<S>(k.viscosity));
        // Platform and rotor together, dampers' spheres apart:
        // J dw/dt + J_r dOmega_r/dt k = -w x (J w + J_r Omega_r k) + tau_p + tau_r ...
        let h = rigid_momentum(d, &w, spin);
        let total = -w.cross(&h) + tau_p + tau_r;
        // ... and the rotor about its axis: J_r (dw_z/dt + dOmega_r/dt) = M - c_b Omega_r + tau_r.z.
        let axial = u[input::M_motor] - spin * c::<S>(d.c_b) + tau_r.z;
        let (dw_z, d_spin) = if d.j_r > 0.0 {
            let dw_z = (total.z - axial) / c::<S>(d.j_p);
            (dw_z, axial / c::<S>(d.j_r) - dw_z)
        } else {
            (total.z / c::<S>(d.j_p), S::zero())
        };
        let dw = Vector3::new(total.x / c::<S>(d.j[0]), total.y / c::<S>(d.j[1]), dw_z);
        // Each sphere: J_d (d omega_d/dt + w x omega_d) = -c (omega_d - omega_host), with
        // omega_d = omega_host + its relative rate.
        let ds_p = d
            .platform_damper
            .map_or(Vector3::zeros(), |k| -tau_p / c::<S>(k.inertia) - w.cross(&s_p) - dw);
        let k_axis = Vector3::new(S::zero(), S::zero(), S::one());
        let ds_r = d.rotor_damper.map_or(Vector3::zeros(), |k| {
            -tau_r / c::<S>(k.inertia) - w.cross(&(k_axis * spin + s_r)) - dw - k_axis * d_spin
        });
        let dq = quaternion_derivative(&quaternion(x), &w);
        dx[state::omega_x] = dw.x;
        dx[state::omega_y] = dw.y;
        dx[state::omega_z] = dw.z;
        dx[state::Omega_r] = d_spin;
        dx[state::q1..=state::q4].copy_from_slice(&dq);
        dx[state::omega_dp_x..=state::omega_dp_z].copy_from_slice(ds_p.as_slice());
        dx[state::omega_dr_x..=state::omega_dr_z].copy_from_slice(ds_r.as_slice());
    }

    fn outputs<S: Scalar>(&self, d: &DualSpinSpacecraftData, _t: S, x: &[S], _u: &[S], y: &mut [S]) {
        let w = body_rate(x);
        let spin = x[state::Omega_r];
        let (s_p, s_r) = (platform_damper_rate(x), rotor_damper_rate(x));
        let k_axis = Vector3::new(S::zero(), S::zero(), S::one());
        let half = c::<S>(0.5);
        let h_rigid = rigid_momentum(d, &w, spin);
        // T of platform and rotor: w.Jw/2 + J_r w_z Omega_r + J_r Omega_r^2/2 = (w.h + J_r Omega_r (w_z + Omega_r))/2.
        let mut t_rot = (w.dot(&h_rigid) + spin * c::<S>(d.j_r) * (w.z + spin)) * half;
        let mut h = h_rigid;
        let mut p_damper = [S::zero(), S::zero()];
        for (k, (damper, absolute, relative)) in [
            (d.platform_damper, w + s_p, s_p),
            (d.rotor_damper, w + k_axis * spin + s_r, s_r),
        ]
        .into_iter()
        .enumerate()
        {
            if let Some(damper) = damper {
                h += absolute * c::<S>(damper.inertia);
                t_rot += absolute.dot(&absolute) * c::<S>(damper.inertia) * half;
                p_damper[k] = relative.dot(&relative) * c::<S>(damper.viscosity);
            }
        }
        let h_ref = dcm_from_quaternion(&quaternion(x)).transpose() * h;
        y[output::nutation_angle] = atan2(norm(&Vector3::new(h.x, h.y, S::zero())), h.z);
        y[output::T_rot] = t_rot;
        y[output::H_x..=output::H_z].copy_from_slice(h.as_slice());
        y[output::H_norm] = h.norm();
        y[output::H_ref_x..=output::H_ref_z].copy_from_slice(h_ref.as_slice());
        y[output::omega_rotor_z] = w.z + spin;
        y[output::P_damper_p] = p_damper[0];
        y[output::P_damper_r] = p_damper[1];
        y[output::P_bearing] = if d.j_r > 0.0 {
            spin * spin * c::<S>(d.c_b)
        } else {
            S::zero()
        };
    }

    fn project(&self, x: &mut [f64]) -> bool {
        normalize_quaternion(&mut x[state::q1..=state::q4])
    }

    fn check_state(&self, x: &[f64]) -> Result<(), StateError> {
        check_quaternion(&x[state::q1..=state::q4])
    }

    /// About a steady spin: the oscillation of the lateral rates is the nutation, and a
    /// mode carried mostly by a sphere's relative rate is that damper's own decay.
    fn mode_name(&self, _data: &DualSpinSpacecraftData, mode: &ModeShape) -> Option<&'static str> {
        let p = mode.participation;
        let largest = |from: usize| p[from].max(p[from + 1]).max(p[from + 2]);
        let (body, platform_damper, rotor_damper) = (
            p[state::omega_x].max(p[state::omega_y]),
            largest(state::omega_dp_x),
            largest(state::omega_dr_x),
        );
        let significant = mode.re.hypot(mode.im) > 1e-9;
        if !significant {
            None
        } else if mode.im > 0.0 && body >= platform_damper.max(rotor_damper) {
            Some("nutation")
        } else if platform_damper > body.max(rotor_damper) {
            Some("platform damper")
        } else if rotor_damper > body.max(platform_damper) {
            Some("rotor damper")
        } else {
            None
        }
    }
}

/// Angular momentum of platform and rotor (dampers' spheres apart), body axes:
/// J w + J_r Omega_r k [N m s].
fn rigid_momentum<S: Scalar>(d: &DualSpinSpacecraftData, w: &Vector3<S>, spin: S) -> Vector3<S> {
    Vector3::new(
        w.x * c::<S>(d.j[0]),
        w.y * c::<S>(d.j[1]),
        w.z * c::<S>(d.j[2]) + spin * c::<S>(d.j_r),
    )
}

/// The platform rate relative to the reference frame, body axes [rad/s].
fn body_rate<S: Scalar>(x: &[S]) -> Vector3<S> {
    Vector3::new(x[state::omega_x], x[state::omega_y], x[state::omega_z])
}

/// The platform damper sphere's rate relative to the platform, body axes [rad/s].
fn platform_damper_rate<S: Scalar>(x: &[S]) -> Vector3<S> {
    Vector3::new(x[state::omega_dp_x], x[state::omega_dp_y], x[state::omega_dp_z])
}

/// The rotor damper sphere's rate relative to the rotor, body axes [rad/s].
fn rotor_damper_rate<S: Scalar>(x: &[S]) -> Vector3<S> {
    Vector3::new(x[state::omega_dr_x], x[state::omega_dr_y], x[state::omega_dr_z])
}

/// The platform attitude quaternion [q1, q2, q3, q4] (reference to body).
fn quaternion<S: Scalar>(x: &[S]) -> [S; 4] {
    [x[state::q1], x[state::q2], x[state::q3], x[state::q4]]
}
