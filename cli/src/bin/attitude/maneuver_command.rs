//! `attitude maneuver`: design the chapter's impulsive maneuvers in closed form, the
//! spin-axis maneuver of a spinning axisymmetric body (eq. 13.60-13.64) and the
//! single-axis rest-to-rest maneuver (eq. 13.56-13.59).

use attitude::analysis::{RestToRest, SpinAxisManeuver};
use attitude::format::{Fixed, Short};

#[derive(clap::Args)]
pub struct ManeuverArgs {
    #[command(subcommand)]
    kind: ManeuverKind,
}

#[derive(clap::Subcommand)]
enum ManeuverKind {
    /// Two torque pulses about body y, half an inertial spin apart, that deflect the spin
    /// axis of an axisymmetric body (default: Ex. 13.3).
    SpinAxis(SpinAxisArgs),
    /// Two equal and opposite torque pulses that turn a body at rest about one principal
    /// axis and stop it (default: bang-bang, 90 deg with Ex. 13.4's J_zz and 1000 N m).
    RestToRest(RestToRestArgs),
}

#[derive(clap::Args)]
struct SpinAxisArgs {
    /// Transverse moment of inertia J_xx = J_yy [kg m^2].
    #[arg(long, default_value_t = 1500.0, allow_negative_numbers = true)]
    j_xx: f64,
    /// Axial moment of inertia J_zz [kg m^2].
    #[arg(long, default_value_t = 500.0, allow_negative_numbers = true)]
    j_zz: f64,
    /// Spin rate n about +z [rad/s].
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    spin_rate: f64,
    /// Desired angle between the spin axis before and after [deg].
    #[arg(long, default_value_t = 120.0, allow_negative_numbers = true)]
    deflection_deg: f64,
    /// Duration of each torque pulse [s].
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    pulse_width: f64,
    /// Print JSON (SI units, angles in rad).
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct RestToRestArgs {
    /// Moment of inertia about the rotation axis [kg m^2].
    #[arg(long, default_value_t = 850.0, allow_negative_numbers = true)]
    inertia: f64,
    /// Rotation angle [deg], signed.
    #[arg(long, default_value_t = 90.0, allow_negative_numbers = true)]
    angle_deg: f64,
    /// Torque magnitude [N m] (default 1000 unless --time is given).
    #[arg(long, conflicts_with = "time", allow_negative_numbers = true)]
    torque: Option<f64>,
    /// Total maneuver time [s] of a bang-bang maneuver; the torque follows from it.
    #[arg(long, conflicts_with = "pulse_width", allow_negative_numbers = true)]
    time: Option<f64>,
    /// Width of each pulse [s]; without it the pulses are adjacent (bang-bang, time-optimal).
    #[arg(long, allow_negative_numbers = true)]
    pulse_width: Option<f64>,
    /// Print JSON (SI units, angles in rad).
    #[arg(long)]
    json: bool,
}

/// The spin-axis design, in SI units.
#[derive(serde::Serialize)]
struct SpinAxisReport {
    j_xx: f64,
    j_zz: f64,
    spin_rate: f64,
    deflection: f64,
    pulse_width: f64,
    nutation_angle: f64,
    half_spin_time: f64,
    impulse: f64,
    pulse_torque: f64,
    second_pulse_start: f64,
    lateral_rate: f64,
    precession_rate: f64,
    inertial_spin_rate: f64,
    precession_angle: f64,
    synchronous_deflection: Option<f64>,
}

/// The rest-to-rest design, in SI units.
#[derive(serde::Serialize)]
struct RestToRestReport {
    inertia: f64,
    angle: f64,
    torque: f64,
    pulse_width: f64,
    switch_time: f64,
    total_time: f64,
    peak_rate: f64,
    impulse: f64,
}

pub fn run(args: ManeuverArgs) -> Result<(), String> {
    match args.kind {
        ManeuverKind::SpinAxis(a) => spin_axis(a),
        ManeuverKind::RestToRest(a) => rest_to_rest(a),
    }
}

fn print_json<T: serde::Serialize>(value: &T) -> Result<(), String> {
    println!(
        "{}",
        serde_json::to_string_pretty(value).map_err(|e| format!("cannot write JSON: {e}"))?
    );
    Ok(())
}

fn spin_axis(a: SpinAxisArgs) -> Result<(), String> {
    let d = SpinAxisManeuver::design(
        a.j_xx,
        a.j_zz,
        a.spin_rate,
        a.deflection_deg.to_radians(),
        a.pulse_width,
    )?;
    let r = SpinAxisReport {
        j_xx: d.j_transverse,
        j_zz: d.j_axial,
        spin_rate: d.spin_rate,
        deflection: d.deflection,
        pulse_width: d.pulse_width,
        nutation_angle: d.nutation_angle,
        half_spin_time: d.half_spin_time(),
        impulse: d.impulse(),
        pulse_torque: d.pulse_torque(),
        second_pulse_start: d.second_pulse_start(),
        lateral_rate: d.lateral_rate(),
        precession_rate: d.precession_rate(),
        inertial_spin_rate: d.inertial_spin_rate(),
        precession_angle: d.precession_angle(),
        synchronous_deflection: d.synchronous_deflection(),
    };
    if a.json {
        return print_json(&r);
    }
    println!(
        "spin-axis maneuver: J_xx = J_yy = {} kg m^2, J_zz = {} kg m^2, n = {} rad/s, deflection {} deg, pulses of {} s",
        Short(r.j_xx),
        Short(r.j_zz),
        Short(r.spin_rate),
        Short(a.deflection_deg),
        Short(r.pulse_width)
    );
    println!(
        "  half-angle (nutation angle beta)      {} rad ({} deg)",
        Fixed(r.nutation_angle, 4),
        Fixed(r.nutation_angle.to_degrees(), 4)
    );
    println!(
        "  half inertial spin t_1/2 (eq. 13.63)  {} s",
        Fixed(r.half_spin_time, 4)
    );
    println!("  impulse J_zz n tan(beta) (eq. 13.60)  {} N m s", Fixed(r.impulse, 4));
    println!(
        "  pulse torque about body y             {} N m",
        Fixed(r.pulse_torque, 2)
    );
    println!(
        "  pulses on [0, {}] s and [{}, {}] s",
        Short(r.pulse_width),
        Fixed(r.second_pulse_start, 4),
        Fixed(r.second_pulse_start + r.pulse_width, 4)
    );
    println!(
        "  precession {} rad/s, inertial spin {} rad/s, precession angle between pulses {} deg",
        Fixed(r.precession_rate, 4),
        Fixed(r.inertial_spin_rate, 4),
        Fixed(r.precession_angle.to_degrees(), 2)
    );
    match r.synchronous_deflection {
        Some(s) => println!(
            "  largest (synchronous) deflection of eq. 13.64: {} deg",
            Fixed(s.to_degrees(), 4)
        ),
        None => println!("  no synchronous deflection (eq. 13.64 needs J_xx > 2 J_zz)"),
    }
    Ok(())
}

fn rest_to_rest(a: RestToRestArgs) -> Result<(), String> {
    let angle = a.angle_deg.to_radians();
    let m = match (a.time, a.pulse_width) {
        (Some(t), _) => RestToRest::bang_bang_in_time(a.inertia, angle, t)?,
        (None, Some(dt)) => RestToRest::with_pulses(a.inertia, angle, a.torque.unwrap_or(1000.0), dt)?,
        (None, None) => RestToRest::bang_bang(a.inertia, angle, a.torque.unwrap_or(1000.0))?,
    };
    let r = RestToRestReport {
        inertia: m.inertia,
        angle: m.angle,
        torque: m.torque,
        pulse_width: m.pulse_width,
        switch_time: m.switch_time,
        total_time: m.total_time(),
        peak_rate: m.peak_rate(),
        impulse: m.impulse(),
    };
    if a.json {
        return print_json(&r);
    }
    println!(
        "rest-to-rest maneuver about a principal axis: J = {} kg m^2, angle {} deg",
        Short(r.inertia),
        Short(a.angle_deg)
    );
    println!(
        "  torque                     {} N m, then {} N m",
        Fixed(r.torque, 4),
        Fixed(-r.torque, 4)
    );
    println!("  pulse width                {} s", Fixed(r.pulse_width, 6));
    println!(
        "  switching time tau         {} s (start of the braking pulse)",
        Fixed(r.switch_time, 6)
    );
    println!("  total time                 {} s", Fixed(r.total_time, 6));
    println!(
        "  peak rate                  {} rad/s ({} deg/s)",
        Fixed(r.peak_rate, 6),
        Fixed(r.peak_rate.to_degrees(), 4)
    );
    println!("  impulse M dt (eq. 13.59)   {} N m s", Fixed(r.impulse, 4));
    Ok(())
}
