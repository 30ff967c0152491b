//! `attitude atmosphere`: the U.S. Standard Atmosphere 1976 at given geometric altitudes.

use attitude::environment::standard_atmosphere;
use attitude::format::{Fixed, Short};

#[derive(clap::Args)]
pub struct AtmosphereArgs {
    /// Geometric altitudes above mean sea level [m] (default: sea level).
    #[arg(value_name = "ALTITUDE_M", allow_negative_numbers = true)]
    altitudes: Vec<f64>,
    /// Also give the Mach number and the dynamic pressure at this airspeed [m/s].
    #[arg(long, value_name = "M_PER_S", allow_negative_numbers = true)]
    airspeed: Option<f64>,
    /// Print JSON: a list of objects with altitude, temperature, pressure, density,
    /// speed_of_sound (and mach, dynamic_pressure with --airspeed), SI units.
    #[arg(long)]
    json: bool,
}

/// One altitude's row, in SI units.
#[derive(serde::Serialize)]
struct Row {
    altitude: f64,
    temperature: f64,
    pressure: f64,
    density: f64,
    speed_of_sound: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    mach: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    dynamic_pressure: Option<f64>,
}

/// The standard's lowest altitude [m].
const LOWEST_ALTITUDE: f64 = -5000.0;

pub fn run(args: AtmosphereArgs) -> Result<(), String> {
    let altitudes = if args.altitudes.is_empty() {
        vec![0.0]
    } else {
        args.altitudes
    };
    if let Some(&z) = altitudes.iter().find(|z| !(z.is_finite() && **z >= LOWEST_ALTITUDE)) {
        return Err(format!(
            "the altitude {} m is not a finite number of at least {LOWEST_ALTITUDE} m, where the standard starts",
            Short(z)
        ));
    }
    if let Some(v) = args.airspeed.filter(|v| !v.is_finite()) {
        return Err(format!("the airspeed {} m/s is not finite", Short(v)));
    }
    let rows: Vec<Row> = altitudes
        .iter()
        .map(|&z| {
            let s = standard_atmosphere(z);
            Row {
                altitude: z,
                temperature: s.temperature,
                pressure: s.pressure,
                density: s.density,
                speed_of_sound: s.speed_of_sound,
                mach: args.airspeed.map(|v| s.mach_number(v)),
                dynamic_pressure: args.airspeed.map(|v| s.dynamic_pressure(v)),
            }
        })
        .collect();
    if let Some(r) = rows.iter().find(|r| r.dynamic_pressure.is_some_and(|q| !q.is_finite())) {
        return Err(format!(
            "the dynamic pressure at {} m/s and {} m is beyond floating point",
            Short(args.airspeed.unwrap_or(0.0)),
            Short(r.altitude)
        ));
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&rows).map_err(|e| format!("cannot write JSON: {e}"))?
        );
        return Ok(());
    }
    print!(
        "{:>12} {:>16} {:>14} {:>17} {:>21}",
        "altitude (m)", "temperature (K)", "pressure (Pa)", "density (kg/m^3)", "speed of sound (m/s)"
    );
    if args.airspeed.is_some() {
        print!(" {:>8} {:>22}", "Mach", "dynamic pressure (Pa)");
    }
    println!();
    for r in &rows {
        print!(
            "{:>12} {:>16} {:>14.5e} {:>17.5e} {:>21}",
            Short(r.altitude).to_string(),
            Fixed(r.temperature, 3),
            r.pressure,
            r.density,
            Fixed(r.speed_of_sound, 2)
        );
        if let (Some(mach), Some(q)) = (r.mach, r.dynamic_pressure) {
            print!(" {:>8} {q:>22.5e}", Fixed(mach, 4));
        }
        println!();
    }
    if altitudes.iter().any(|&z| z > 86_000.0) {
        println!("(above 86 km: the isothermal continuation at T_M = 186.946 K, not the standard's upper atmosphere)");
    }
    Ok(())
}
