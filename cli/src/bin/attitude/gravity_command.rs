//! `attitude gravity`: the oblate-Earth gravity g_c (down) and g_delta (north) at a
//! radius and geocentric latitude.

use attitude::environment::{EARTH_ROTATION_RATE, ZonalGravity};
use attitude::format::{Fixed, Short};

#[derive(Clone, Copy, clap::ValueEnum)]
enum Constants {
    /// EGM96: mu = 3.986004415e14 m^3/s^2, R = 6378136.3 m, J2, J3, J4 of the Earth.
    Egm96,
    /// The book's gravity.m: mu = 3.986004e14, R = 6378135 m, its J2, J3, J4.
    Tewari,
    /// No zonals: mu / r^2 with the EGM96 mu.
    Spherical,
}

impl Constants {
    fn model(self) -> (&'static str, ZonalGravity) {
        match self {
            Constants::Egm96 => ("EGM96", ZonalGravity::EGM96),
            Constants::Tewari => ("Tewari", ZonalGravity::TEWARI),
            Constants::Spherical => ("spherical", ZonalGravity::SPHERICAL),
        }
    }
}

#[derive(clap::Args)]
pub struct GravityArgs {
    /// Distance from the Earth's centre [m] (default: the EGM96 equatorial radius 6378136.3 m).
    #[arg(value_name = "RADIUS_M", allow_negative_numbers = true)]
    radius: Option<f64>,
    /// Geocentric latitude [deg] (default: 45, Ex. 13.12's delta).
    #[arg(value_name = "LATITUDE_DEG", allow_negative_numbers = true)]
    latitude_deg: Option<f64>,
    /// Gravity constants.
    #[arg(long, value_enum, default_value = "egm96")]
    constants: Constants,
    /// Print JSON (SI units, the latitude in rad).
    #[arg(long)]
    json: bool,
}

/// The result, in SI units.
#[derive(serde::Serialize)]
struct GravityReport {
    constants: &'static str,
    radius: f64,
    latitude: f64,
    g_c: f64,
    g_delta: f64,
    g_magnitude: f64,
    potential: f64,
    earth_rotation_rate: f64,
    mu: f64,
    reference_radius: f64,
    j2: f64,
    j3: f64,
    j4: f64,
}

pub fn run(args: GravityArgs) -> Result<(), String> {
    let (name, model) = args.constants.model();
    let radius = args.radius.unwrap_or(ZonalGravity::EGM96.radius);
    let latitude_deg = args.latitude_deg.unwrap_or(45.0);
    if !(radius.is_finite() && radius > 0.0) {
        return Err(format!(
            "the radius {} m is not a positive finite distance from the Earth's centre",
            Short(radius)
        ));
    }
    if !(latitude_deg.is_finite() && latitude_deg.abs() <= 90.0) {
        return Err(format!(
            "the latitude {} deg is not between -90 and 90 deg",
            Short(latitude_deg)
        ));
    }
    let latitude = latitude_deg.to_radians();
    let g = model.gravity(radius, latitude);
    let report = GravityReport {
        constants: name,
        radius,
        latitude,
        g_c: g.g_c,
        g_delta: g.g_delta,
        g_magnitude: g.magnitude(),
        potential: model.potential(radius, latitude),
        earth_rotation_rate: EARTH_ROTATION_RATE,
        mu: model.mu,
        reference_radius: model.radius,
        j2: model.j2,
        j3: model.j3,
        j4: model.j4,
    };
    if ![report.g_c, report.g_delta, report.g_magnitude, report.potential]
        .iter()
        .all(|v| v.is_finite())
    {
        return Err(format!(
            "gravity at r = {} m is beyond floating point (the zonal series holds outside the Earth)",
            Short(radius)
        ));
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(|e| format!("cannot write JSON: {e}"))?
        );
        return Ok(());
    }
    println!(
        "gravity at r = {} m, geocentric latitude {} deg ({name} zonal field up to J4)",
        Short(radius),
        Short(latitude_deg)
    );
    println!("  g_c (radial, down)        {} m/s^2", Fixed(report.g_c, 9));
    println!("  g_delta (latitudinal, N)  {:.6e} m/s^2", report.g_delta);
    println!("  |g|                       {} m/s^2", Fixed(report.g_magnitude, 9));
    println!("  potential U               {:.9e} m^2/s^2", report.potential);
    println!("  Earth rotation rate Omega {:e} rad/s", report.earth_rotation_rate);
    Ok(())
}
