//! The flight environment (attitude::environment) against independent references: the
//! U.S. Standard Atmosphere 1976's printed table, hydrostatic and ideal-gas consistency,
//! and a zonal potential differentiated numerically.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use attitude::environment::atmosphere::{GEOPOTENTIAL_EARTH_RADIUS, HEAT_CAPACITY_RATIO, STANDARD_GRAVITY};
use attitude::environment::{
    EARTH_ROTATION_RATE, ZonalGravity, geopotential_altitude, gravity, mach_number, standard_atmosphere,
};
use num_dual::Dual64;

/// Checks `value` against a table entry `printed` as the table prints it ("1.0066e0",
/// "288.150"): equal within half a unit of the entry's last printed digit.
fn assert_printed(what: &str, value: f64, printed: &str) {
    let (mantissa, exponent) = match printed.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().unwrap()),
        None => (printed, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    let half_unit = 0.5 * 10f64.powi(exponent - decimals);
    let table: f64 = printed.parse().unwrap();
    assert!(
        (value - table).abs() <= half_unit * (1.0 + 1e-9),
        "{what}: {value} does not round to the table's {printed}"
    );
}

/// U.S. Standard Atmosphere 1976, NOAA-S/T 76-1562, Table I (geometric altitude, SI):
/// Z [km], H [m'], T [K], P [Pa], rho [kg/m^3], speed of sound [m/s], to the table's
/// printed precision. Each row was also recomputed independently from the standard's
/// layer definitions (Table 4, eq. 18, 33, 42, 50, Table 8) in double precision.
const TABLE_I: [(f64, &str, &str, &str, &str, &str); 10] = [
    (0.0, "0", "288.150", "1.01325e5", "1.2250e0", "340.29"),
    (2.0, "1999", "275.154", "7.9501e4", "1.0066e0", "332.53"),
    (11.0, "10981", "216.774", "2.2700e4", "3.6480e-1", "295.15"),
    (20.0, "19937", "216.650", "5.5293e3", "8.8910e-2", "295.07"),
    (25.0, "24902", "221.552", "2.5492e3", "4.0084e-2", "298.39"),
    (32.0, "31840", "228.490", "8.8906e2", "1.3555e-2", "303.02"),
    (47.0, "46655", "269.684", "1.1585e2", "1.4965e-3", "329.21"),
    (51.0, "50594", "270.650", "7.0458e1", "9.0690e-4", "329.80"),
    (71.0, "70216", "216.846", "4.4796e0", "7.1965e-5", "295.20"),
    (86.0, "84852", "186.867", "3.7338e-1", "6.9578e-6", "274.10"),
];

/// Geometric altitudes [m] of the layer bases of Table 4 (H = 11, 20, 32, 47, 51, 71,
/// 84.852 km').
fn layer_boundaries() -> Vec<f64> {
    let r0 = GEOPOTENTIAL_EARTH_RADIUS;
    [11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0, 84_852.0]
        .iter()
        .map(|h| r0 * h / (r0 - h))
        .collect()
}

#[test]
fn us76_reproduces_table_i() {
    for (z_km, h, t, p, rho, a) in TABLE_I {
        let z = z_km * 1000.0;
        let s = standard_atmosphere(z);
        assert_printed(&format!("H at {z_km} km"), geopotential_altitude(z), h);
        assert_printed(&format!("T at {z_km} km"), s.temperature, t);
        assert_printed(&format!("P at {z_km} km"), s.pressure, p);
        assert_printed(&format!("rho at {z_km} km"), s.density, rho);
        assert_printed(&format!("a at {z_km} km"), s.speed_of_sound, a);
    }
    // The defining sea-level values exactly.
    let s = standard_atmosphere(0.0f64);
    assert_eq!((s.temperature, s.pressure), (288.15, 101_325.0));
}

#[test]
fn us76_is_an_ideal_gas_with_the_molar_mass_of_table_8() {
    // P = rho R* T / M: M = M0 below 80 km, M / M0 = 0.999786 at 84 km and 0.999579 at
    // 86 km (Table 8); a^2 = gamma P / rho everywhere (a uses T_M = T M0 / M).
    let r_air = 8314.32 / 28.9644;
    for (z, ratio) in [
        (0.0f64, 1.0),
        (30_000.0, 1.0),
        (79_000.0, 1.0),
        (80_000.0, 1.0),
        (84_000.0, 0.999786),
        (86_000.0, 0.999579),
        (120_000.0, 0.999579),
    ] {
        let s = standard_atmosphere(z);
        let m_over_m0 = r_air * s.density * s.temperature / s.pressure;
        assert!(
            (m_over_m0 - ratio).abs() < 1e-12,
            "M/M0 at {z} m is {m_over_m0}, Table 8 says {ratio}"
        );
        let a2 = HEAT_CAPACITY_RATIO * s.pressure / s.density;
        assert!(
            (s.speed_of_sound * s.speed_of_sound / a2 - 1.0).abs() < 1e-12,
            "a^2 != gamma P / rho at {z} m"
        );
    }
}

#[test]
fn us76_pressure_obeys_hydrostatics_with_gravity_falling_with_altitude() {
    // dP/dZ = -rho g(Z), g = g0 (r0 / (r0 + Z))^2 (eq. 17): the pressure drop over each
    // slice equals the weight of its air, integrated by Simpson's rule on slices that do
    // not straddle a layer base (where the density has a kink). Up to 120 km.
    let r0 = GEOPOTENTIAL_EARTH_RADIUS;
    let g = |z: f64| STANDARD_GRAVITY * (r0 / (r0 + z)).powi(2);
    let mut edges: Vec<f64> = (0..=240).map(|k| k as f64 * 500.0).chain(layer_boundaries()).collect();
    edges.sort_by(f64::total_cmp);
    let mut worst = 0.0f64;
    for w in edges.windows(2) {
        let (z1, z2) = (w[0], w[1]);
        if z2 - z1 < 1e-6 {
            continue;
        }
        let n = 64;
        let h = (z2 - z1) / n as f64;
        let f = |z: f64| standard_atmosphere(z).density * g(z);
        let simpson: f64 = (0..=n)
            .map(|i| {
                f(z1 + i as f64 * h)
                    * if i == 0 || i == n {
                        1.0
                    } else if i % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    }
            })
            .sum::<f64>()
            * h
            / 3.0;
        let drop = standard_atmosphere(z1).pressure - standard_atmosphere(z2).pressure;
        worst = worst.max((drop / simpson - 1.0).abs());
    }
    assert!(
        worst < 1e-9,
        "pressure drop and weight of the air differ by {worst:e} relative"
    );
}

#[test]
fn us76_is_continuous_at_every_layer_base() {
    for z in layer_boundaries().into_iter().chain([80_000.0, 86_000.0]) {
        let (below, above) = (
            standard_atmosphere(z * (1.0 - 1e-12)),
            standard_atmosphere(z * (1.0 + 1e-12)),
        );
        for (name, b, a) in [
            ("T", below.temperature, above.temperature),
            ("P", below.pressure, above.pressure),
            ("rho", below.density, above.density),
            ("a", below.speed_of_sound, above.speed_of_sound),
        ] {
            assert!(
                (b / a - 1.0).abs() < 1e-10,
                "{name} jumps at {z} m: {b} below, {a} above"
            );
        }
    }
}

#[test]
fn us76_continuation_above_86_km_is_positive_smooth_and_near_the_standard() {
    // Kinetic temperature 186.8673 K as the standard's own 86-91 km layer.
    for z in [86_000.0f64, 88_000.0, 91_000.0, 150_000.0] {
        assert!((standard_atmosphere(z).temperature - 186.8673).abs() < 1e-4);
    }
    // The standard's pressure at 90 km is 1.8359e-1 Pa and at 100 km 3.2011e-2 Pa.
    assert!((standard_atmosphere(90_000.0f64).pressure / 0.18359 - 1.0).abs() < 3e-3);
    assert!((standard_atmosphere(100_000.0f64).pressure / 0.032011 - 1.0).abs() < 4e-2);
    // Positive and falling up to 5000 km.
    let mut previous = standard_atmosphere(86_000.0f64);
    for k in 1..=1000 {
        let s = standard_atmosphere(86_000.0 + 5_000.0 * k as f64);
        assert!(
            s.pressure > 0.0 && s.density > 0.0 && s.pressure < previous.pressure && s.density < previous.density,
            "at step {k}"
        );
        assert!(s.speed_of_sound.is_finite() && s.speed_of_sound > 0.0);
        previous = s;
    }
    // dP/dZ is continuous across 86 km (it is -rho g on both sides).
    let slope = |z: f64| standard_atmosphere(Dual64::new(z, 1.0)).pressure.eps;
    assert!((slope(85_999.0) / slope(86_001.0) - 1.0).abs() < 1e-3);
}

#[test]
fn us76_on_dual_numbers_gives_the_exact_altitude_derivative() {
    for z in [
        500.0, 5_000.0, 15_000.0, 25_000.0, 40_000.0, 49_000.0, 60_000.0, 75_000.0, 81_200.0, 84_900.0, 95_000.0,
    ] {
        let d = standard_atmosphere(Dual64::new(z, 1.0));
        let h = 0.05;
        let (up, down) = (standard_atmosphere(z + h), standard_atmosphere(z - h));
        for (name, exact, fd) in [
            ("T", d.temperature.eps, (up.temperature - down.temperature) / (2.0 * h)),
            ("P", d.pressure.eps, (up.pressure - down.pressure) / (2.0 * h)),
            ("rho", d.density.eps, (up.density - down.density) / (2.0 * h)),
            (
                "a",
                d.speed_of_sound.eps,
                (up.speed_of_sound - down.speed_of_sound) / (2.0 * h),
            ),
        ] {
            let scale = fd.abs().max(1e-9);
            assert!(
                (exact - fd).abs() < 1e-5 * scale,
                "d{name}/dZ at {z} m: dual {exact:e}, finite difference {fd:e}"
            );
        }
        assert!(
            (d.density.re / standard_atmosphere(z).density - 1.0).abs() < 1e-14,
            "the dual's real part is the f64 result"
        );
    }
}

#[test]
fn mach_number_and_dynamic_pressure() {
    assert!((mach_number(340.294_108f64, 0.0) - 1.0).abs() < 1e-8);
    let s = standard_atmosphere(11_000.0f64);
    assert!((s.mach_number(2.0 * s.speed_of_sound) - 2.0).abs() < 1e-15);
    // 0.5 * 1.225 * 100^2 at sea level.
    assert!((standard_atmosphere(0.0f64).dynamic_pressure(100.0) - 6125.0).abs() < 0.01);
}

// ---- Gravity ----

/// The zonal potential written out independently: Legendre polynomials by Bonnet's
/// recursion, U = (mu / r) [1 - sum J_n (R / r)^n P_n(sin delta)].
fn potential(model: &ZonalGravity, r: f64, latitude: f64) -> f64 {
    let x = latitude.sin();
    let (mut p_prev, mut p) = (1.0, x);
    let mut sum = 0.0;
    for n in 1..4 {
        let p_next = ((2 * n + 1) as f64 * x * p - n as f64 * p_prev) / (n + 1) as f64;
        (p_prev, p) = (p, p_next);
        let j = [model.j2, model.j3, model.j4][n - 1];
        sum += j * (model.radius / r).powi(n as i32 + 1) * p;
    }
    model.mu / r * (1.0 - sum)
}

/// (g_c, g_delta) = (-dU/dr, dU/d(delta) / r) by fourth-order central differences.
fn numerical_gravity(model: &ZonalGravity, r: f64, latitude: f64) -> (f64, f64) {
    let d4 = |f: &dyn Fn(f64) -> f64, x: f64, h: f64| {
        (f(x - 2.0 * h) - 8.0 * f(x - h) + 8.0 * f(x + h) - f(x + 2.0 * h)) / (12.0 * h)
    };
    let g_c = -d4(&|rr| potential(model, rr, latitude), r, 200.0);
    let g_delta = d4(&|lat| potential(model, r, lat), latitude, 1e-3) / r;
    (g_c, g_delta)
}

const POINTS: [(f64, f64); 9] = [
    (6_378_137.0, 0.0),
    (6_378_137.0, 30.0),
    (6_371_000.0, 45.0),
    (6_360_000.0, 75.0),
    (6_356_752.3, 89.9),
    (6_370_000.0, -20.0),
    (6_365_000.0, -60.0),
    (6_500_000.0, 10.0),
    (42_164_000.0, 5.0),
];

#[test]
fn gravity_is_the_gradient_of_the_zonal_potential() {
    for model in [ZonalGravity::EGM96, ZonalGravity::TEWARI] {
        for (r, lat_deg) in POINTS {
            let lat = lat_deg.to_radians();
            let g = model.gravity(r, lat);
            let (g_c, g_delta) = numerical_gravity(&model, r, lat);
            assert!(
                (g.g_c - g_c).abs() < 1e-9,
                "g_c at r {r}, lat {lat_deg}: {} vs {g_c}",
                g.g_c
            );
            assert!(
                (g.g_delta - g_delta).abs() < 1e-9,
                "g_delta at r {r}, lat {lat_deg}: {:e} vs {g_delta:e}",
                g.g_delta
            );
            assert!((model.potential(r, lat) / potential(&model, r, lat) - 1.0).abs() < 1e-14);
        }
    }
}

#[test]
fn gravity_limiting_cases() {
    // No zonals: Newton's mu / r^2 and nothing northward.
    for (r, lat_deg) in POINTS {
        let g = ZonalGravity::SPHERICAL.gravity(r, lat_deg.to_radians());
        assert!((g.g_c - 3.986_004_415e14 / (r * r)).abs() < 1e-15 * g.g_c && g.g_delta == 0.0);
    }
    // J2 alone against the Cartesian J2 acceleration (e.g. Vallado, Fundamentals of
    // Astrodynamics, eq. 8-31), resolved on down = -r/|r| and north.
    let j2_only = ZonalGravity {
        j3: 0.0,
        j4: 0.0,
        ..ZonalGravity::EGM96
    };
    for (r, lat_deg) in POINTS {
        let (lat, lon) = (lat_deg.to_radians(), 0.7f64);
        let (x, y, z) = (r * lat.cos() * lon.cos(), r * lat.cos() * lon.sin(), r * lat.sin());
        let k = 1.5 * j2_only.j2 * (j2_only.radius / r).powi(2);
        let s = z * z / (r * r);
        let m = -j2_only.mu / r.powi(3);
        let a = [
            m * x * (1.0 - k * (5.0 * s - 1.0)),
            m * y * (1.0 - k * (5.0 * s - 1.0)),
            m * z * (1.0 - k * (5.0 * s - 3.0)),
        ];
        let down = [-x / r, -y / r, -z / r];
        let north = [-lat.sin() * lon.cos(), -lat.sin() * lon.sin(), lat.cos()];
        let dot = |u: [f64; 3]| a[0] * u[0] + a[1] * u[1] + a[2] * u[2];
        let g = j2_only.gravity(r, lat);
        assert!(
            (g.g_c - dot(down)).abs() < 1e-12 * g.g_c,
            "lat {lat_deg}: {} vs {}",
            g.g_c,
            dot(down)
        );
        assert!(
            (g.g_delta - dot(north)).abs() < 1e-14,
            "lat {lat_deg}: {:e} vs {:e}",
            g.g_delta,
            dot(north)
        );
    }
}

#[test]
fn gravity_matches_the_known_equatorial_and_polar_values() {
    // WGS 84 normal gravity (NIMA TR8350.2): 9.7803253359 m/s^2 on the equator (gravity
    // less the centrifugal Omega^2 a) and 9.8321849378 m/s^2 at the poles, on the
    // ellipsoid a = 6378137 m, b = 6356752.3142 m. The zonal field up to J4 is within
    // 1e-4 m/s^2 (10 mGal) of the ellipsoid's normal field.
    let a = 6_378_137.0;
    let equator = gravity(a, 0.0);
    assert!(
        (equator.g_c - EARTH_ROTATION_RATE.powi(2) * a - 9.780_325_335_9).abs() < 1e-4,
        "{}",
        equator.g_c
    );
    let pole = gravity(6_356_752.314_2, std::f64::consts::FRAC_PI_2);
    assert!((pole.g_c - 9.832_184_937_8).abs() < 1e-4, "{}", pole.g_c);
    assert!(pole.g_delta.abs() < 1e-15);
    // North of the equator the bulge pulls south (J2); on the equator only J3 pulls, and
    // the magnitude sits between the two.
    assert!(gravity(a, 0.6).g_delta < -0.01);
    assert!(equator.g_delta != 0.0 && equator.g_delta.abs() < 1e-4);
    assert!(equator.magnitude() < pole.magnitude());
    assert!(
        (EARTH_ROTATION_RATE * 86_164.090_5 / std::f64::consts::TAU - 1.0).abs() < 1e-6,
        "one sidereal day per turn"
    );
}

#[test]
fn the_book_listing_of_g_delta_differs_from_the_derivative_of_its_potential() {
    // gravity.m of the book, transcribed: its J4 term has (7 x^2 - 1) and its J3 term is
    // divided by x = sin(delta). The derivative of P_4 gives (7 x^2 - 3).
    let m = ZonalGravity::TEWARI;
    let book = |r: f64, lat: f64| {
        let (x, cl) = (lat.sin(), lat.cos());
        let q = m.radius / r;
        -3.0 * m.mu
            * cl
            * x
            * q
            * q
            * (m.j2 + 0.5 * m.j3 * (5.0 * x * x - 1.0) * q / x + 5.0 / 6.0 * m.j4 * (7.0 * x * x - 1.0) * q * q)
            / (r * r)
    };
    let (r, lat) = (6_378_135.0, 40f64.to_radians());
    let (_, reference) = numerical_gravity(&m, r, lat);
    assert!((m.gravity(r, lat).g_delta - reference).abs() < 1e-9);
    // The misprint costs 5 J4 mu / r^2 sin(delta) cos(delta) = 3.9e-6 m/s^2 here.
    let misprint = (book(r, lat) - reference).abs();
    assert!(
        (misprint - 5.0 * m.j4 * m.mu / (r * r) * lat.sin() * lat.cos()).abs() < 1e-9,
        "{misprint:e}"
    );
    assert!(book(r, 0.0).is_nan() && m.gravity(r, 0.0).g_delta.is_finite());
}

#[test]
fn gravity_on_dual_numbers_gives_the_exact_derivatives() {
    for (r, lat_deg) in POINTS {
        let lat = lat_deg.to_radians();
        let by_radius = gravity(Dual64::new(r, 1.0), Dual64::from_re(lat));
        let by_latitude = gravity(Dual64::from_re(r), Dual64::new(lat, 1.0));
        let (hr, hl) = (1.0, 1e-6);
        let fd_r = (gravity(r + hr, lat).g_c - gravity(r - hr, lat).g_c) / (2.0 * hr);
        let fd_l = (gravity(r, lat + hl).g_delta - gravity(r, lat - hl).g_delta) / (2.0 * hl);
        assert!(
            (by_radius.g_c.eps - fd_r).abs() < 1e-6 * fd_r.abs(),
            "dg_c/dr at {r}, {lat_deg}"
        );
        assert!(
            (by_latitude.g_delta.eps - fd_l).abs() < 1e-6 * fd_l.abs().max(1e-6),
            "dg_delta/d(delta) at {r}, {lat_deg}"
        );
        assert_eq!(by_radius.g_c.re, gravity(r, lat).g_c);
    }
}

// ---- No allocation (models call these inside their derivative functions) ----

/// Counts heap allocations made on the counting thread only (tests run in parallel).
struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            COUNT.with(|n| n.set(n.get() + 1));
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> u64 {
    COUNT.with(|n| n.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    COUNT.with(|n| n.get())
}

#[test]
fn atmosphere_and_gravity_allocate_nothing_on_f64_and_on_dual_numbers() {
    let n = allocations_during(|| {
        let mut sum = 0.0;
        for k in 0..2000 {
            let z = -4000.0 + 60.0 * k as f64;
            let s = standard_atmosphere(z);
            let d = standard_atmosphere(Dual64::new(z, 1.0));
            let g = gravity(6.4e6 + z, 0.001 * k as f64);
            let gd = gravity(Dual64::new(6.4e6 + z, 1.0), Dual64::from_re(0.3));
            sum += s.density + d.pressure.eps + g.g_delta + gd.g_c.eps + s.mach_number(250.0);
        }
        std::hint::black_box(sum);
    });
    assert_eq!(n, 0, "{n} allocations");
    // The counter works: a Vec allocates.
    assert_eq!(allocations_during(|| drop(std::hint::black_box(vec![1u8; 10]))), 1);
}
