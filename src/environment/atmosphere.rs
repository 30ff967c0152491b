//! U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562) from the geometric altitude, with a
//! stated continuation above 86 km.
//!
//! Up to 86 km the standard is a hydrostatic, ideal-gas atmosphere whose molecular-scale
//! temperature T_M is linear in the *geopotential* altitude H within seven layers
//! (Table 4 of the standard); H follows from the geometric altitude Z by
//! H = r0 Z / (r0 + Z) (eq. 18, r0 = 6 356 766 m). Pressure follows from
//! dP/dH = -g0 M0 P / (R* T_M) in each layer (eqs. 33a, 33b), density from
//! rho = P M0 / (R* T_M) (eq. 42) and the speed of sound from a = sqrt(gamma R* T_M / M0)
//! (eq. 50). The kinetic temperature is T = T_M M / M0 (eq. 22), with M / M0 = 1 below
//! 80 km and the ratios of Table 8 from 80 to 86 km (interpolated here by a C1 cubic).
//!
//! **Above 86 km** (the top of the standard's lower atmosphere, H = 84 852 m) this module
//! continues with one isothermal layer at T_M = 186.946 K and the molar mass of 86 km,
//! so the kinetic temperature stays 186.8673 K (as in the standard's own 86-91 km layer)
//! and the pressure falls exponentially in H with the scale height R* T_M / (g0 M0) =
//! 5.47 km. Pressure, density and the speed of sound are continuous at 86 km, positive
//! and infinitely smooth above it. The continuation is within 0.2 % of the standard's
//! pressure at 90 km and about 3 % below it at 100 km, and falls further below the real
//! thermosphere higher up, where the atmosphere no longer matters to the chapter's
//! vehicles. Below sea level the first layer continues (the standard starts at -5 km).

use crate::scalar::{Scalar, c};

/// Standard acceleration of gravity g0 [m/s^2], which defines the geopotential metre.
pub const STANDARD_GRAVITY: f64 = 9.80665;
/// Universal gas constant R* of the standard [J/(kmol K)] (8.31432e3, not CODATA's value).
pub const GAS_CONSTANT: f64 = 8314.32;
/// Sea-level mean molar mass of air M0 [kg/kmol].
pub const SEA_LEVEL_MOLAR_MASS: f64 = 28.9644;
/// Effective Earth radius r0 for converting geometric to geopotential altitude \[m\].
pub const GEOPOTENTIAL_EARTH_RADIUS: f64 = 6_356_766.0;
/// Ratio of specific heats of air gamma.
pub const HEAT_CAPACITY_RATIO: f64 = 1.4;
/// Specific gas constant of sea-level air R* / M0 [J/(kg K)].
pub const AIR_GAS_CONSTANT: f64 = GAS_CONSTANT / SEA_LEVEL_MOLAR_MASS;

/// One layer: linear molecular-scale temperature in geopotential altitude.
struct Layer {
    /// Base geopotential altitude H_b [m'].
    base: f64,
    /// Lapse rate dT_M/dH [K/m'].
    lapse: f64,
    /// Molecular-scale temperature at the base T_M,b [K].
    temperature: f64,
    /// Pressure at the base P_b [Pa].
    pressure: f64,
}

/// The seven layers of Table 4 and the isothermal continuation above 86 km. The base
/// pressures are the layer formulas carried to double precision from 101 325 Pa, so the
/// pressure is continuous to rounding; they round to Table 4's printed values
/// (22 632.06, 5 474.889, 868.0187, 110.9063, 66.938 87, 3.956 420, 0.373 383 6 Pa).
const LAYERS: [Layer; 8] = [
    Layer {
        base: 0.0,
        lapse: -6.5e-3,
        temperature: 288.15,
        pressure: 101_325.0,
    },
    Layer {
        base: 11_000.0,
        lapse: 0.0,
        temperature: 216.65,
        pressure: 22_632.063_973_462_91,
    },
    Layer {
        base: 20_000.0,
        lapse: 1.0e-3,
        temperature: 216.65,
        pressure: 5_474.888_669_677_774,
    },
    Layer {
        base: 32_000.0,
        lapse: 2.8e-3,
        temperature: 228.65,
        pressure: 868.018_684_755_227_8,
    },
    Layer {
        base: 47_000.0,
        lapse: 0.0,
        temperature: 270.65,
        pressure: 110.906_305_554_965_9,
    },
    Layer {
        base: 51_000.0,
        lapse: -2.8e-3,
        temperature: 270.65,
        pressure: 66.938_873_118_687_27,
    },
    Layer {
        base: 71_000.0,
        lapse: -2.0e-3,
        temperature: 214.65,
        pressure: 3.956_420_428_040_725,
    },
    Layer {
        base: 84_852.0,
        lapse: 0.0,
        temperature: 186.946,
        pressure: 0.373_383_589_976_215_3,
    },
];

/// Table 8 of the standard: M / M0 at Z = 80.0, 80.5, ..., 86.0 km.
const MOLAR_MASS_RATIO: [f64; 13] = [
    1.0, 0.999996, 0.999989, 0.999971, 0.999941, 0.999909, 0.999870, 0.999829, 0.999786, 0.999741, 0.999694, 0.999641,
    0.999579,
];
/// Geometric altitude of the first entry of [`MOLAR_MASS_RATIO`] [m].
const MOLAR_MASS_TABLE_START: f64 = 80_000.0;
/// Spacing of [`MOLAR_MASS_RATIO`] [m].
const MOLAR_MASS_TABLE_STEP: f64 = 500.0;

/// The state of the standard atmosphere at one altitude (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtmosphereState<S> {
    /// Kinetic temperature T \[K\] (the standard's tabulated temperature).
    pub temperature: S,
    /// Pressure \[Pa\].
    pub pressure: S,
    /// Density [kg/m^3].
    pub density: S,
    /// Speed of sound [m/s].
    pub speed_of_sound: S,
}

impl<S: Scalar> AtmosphereState<S> {
    /// Mach number of a vehicle flying at `airspeed` [m/s] relative to the air.
    pub fn mach_number(&self, airspeed: S) -> S {
        airspeed / self.speed_of_sound
    }

    /// Dynamic pressure rho v^2 / 2 \[Pa\] at `airspeed` [m/s].
    pub fn dynamic_pressure(&self, airspeed: S) -> S {
        self.density * airspeed * airspeed * c::<S>(0.5)
    }
}

/// Geopotential altitude H = r0 Z / (r0 + Z) [m'] of the geometric altitude Z \[m\]
/// (eq. 18 of the standard).
pub fn geopotential_altitude<S: Scalar>(altitude: S) -> S {
    let r0 = c::<S>(GEOPOTENTIAL_EARTH_RADIUS);
    r0 * altitude / (r0 + altitude)
}

/// The standard atmosphere at geometric altitude `altitude` \[m\] above mean sea level.
pub fn standard_atmosphere<S: Scalar>(altitude: S) -> AtmosphereState<S> {
    let h = geopotential_altitude(altitude);
    let layer = LAYERS.iter().rev().find(|l| h >= c::<S>(l.base)).unwrap_or(&LAYERS[0]);
    let dh = h - c::<S>(layer.base);
    let base_temperature = c::<S>(layer.temperature);
    let base_pressure = c::<S>(layer.pressure);
    let molecular_temperature = base_temperature + dh * c::<S>(layer.lapse);
    // g0 / (R T) over the layer: the isothermal and the power-law forms of eq. 33.
    let pressure = if layer.lapse == 0.0 {
        base_pressure * (-dh * c::<S>(STANDARD_GRAVITY / (AIR_GAS_CONSTANT * layer.temperature))).exp()
    } else {
        let exponent = c::<S>(STANDARD_GRAVITY / (AIR_GAS_CONSTANT * layer.lapse));
        base_pressure * (base_temperature / molecular_temperature).powf(exponent)
    };
    AtmosphereState {
        temperature: molecular_temperature * molar_mass_ratio(altitude),
        pressure,
        density: pressure / (molecular_temperature * c::<S>(AIR_GAS_CONSTANT)),
        speed_of_sound: (molecular_temperature * c::<S>(HEAT_CAPACITY_RATIO * AIR_GAS_CONSTANT)).sqrt(),
    }
}

/// Mach number of `airspeed` [m/s] at geometric altitude `altitude` \[m\].
pub fn mach_number<S: Scalar>(airspeed: S, altitude: S) -> S {
    standard_atmosphere(altitude).mach_number(airspeed)
}

/// M / M0 at geometric altitude `altitude` [m]: 1 below 80 km, Table 8 from 80 to 86 km
/// by a cubic Hermite interpolant (slopes by central differences, zero at 80 km where the
/// ratio leaves its constant value, one-sided at 86 km), and its 86 km value above.
fn molar_mass_ratio<S: Scalar>(altitude: S) -> S {
    let table = &MOLAR_MASS_RATIO;
    let last = table.len() - 1;
    let u = (altitude - c::<S>(MOLAR_MASS_TABLE_START)) / c::<S>(MOLAR_MASS_TABLE_STEP);
    if u <= S::zero() {
        return S::one();
    }
    if u >= c::<S>(last as f64) {
        return c::<S>(table[last]);
    }
    let i = (1..last).take_while(|&k| u >= c::<S>(k as f64)).count();
    let slope = |k: usize| match k {
        0 => 0.0,
        k if k == last => table[last] - table[last - 1],
        k => (table[k + 1] - table[k - 1]) / 2.0,
    };
    let s = u - c::<S>(i as f64);
    let (s2, s3) = (s * s, s * s * s);
    let two = c::<S>(2.0);
    let three = c::<S>(3.0);
    let h00 = two * s3 - three * s2 + S::one();
    let h10 = s3 - two * s2 + s;
    let h01 = three * s2 - two * s3;
    let h11 = s3 - s2;
    h00 * c::<S>(table[i]) + h10 * c::<S>(slope(i)) + h01 * c::<S>(table[i + 1]) + h11 * c::<S>(slope(i + 1))
}
