//! `attitude maneuver`, `attitude atmosphere` and `attitude gravity` as a user runs them:
//! the printed numbers, and JSON that reads back to the library's values.

mod support;

use attitude::analysis::{RestToRest, SpinAxisManeuver};
use attitude::environment::{ZonalGravity, standard_atmosphere};
use serde_json::Value;
use support::attitude;

fn json(args: &[&str]) -> Value {
    let (ok, out, err) = attitude(args);
    assert!(ok, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?} printed no JSON ({e}): {out}"))
}

fn number(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("no number {key} in {v}"))
}

#[test]
fn maneuver_spin_axis_prints_ex13_3_by_default() {
    let (ok, out, err) = attitude(&["maneuver", "spin-axis"]);
    assert!(ok, "{err}");
    for expected in [
        "1.0472 rad",
        "4.7124 s",
        "86602.54 N m",
        "[4.7124, 4.7224] s",
        "120.0000 deg",
    ] {
        assert!(out.contains(expected), "missing {expected} in\n{out}");
    }
    let v = json(&["maneuver", "spin-axis", "--json"]);
    let d = SpinAxisManeuver::design(1500.0, 500.0, 1.0, 120f64.to_radians(), 0.01).unwrap();
    assert_eq!(number(&v, "nutation_angle"), d.nutation_angle);
    assert_eq!(number(&v, "half_spin_time"), d.half_spin_time());
    assert_eq!(number(&v, "pulse_torque"), d.pulse_torque());
    assert_eq!(number(&v, "second_pulse_start"), d.second_pulse_start());
    assert!((number(&v, "nutation_angle") - std::f64::consts::FRAC_PI_3).abs() < 1e-12);
    assert!((number(&v, "synchronous_deflection") - 120f64.to_radians()).abs() < 1e-12);
}

#[test]
fn maneuver_spin_axis_takes_other_bodies_and_refuses_impossible_ones() {
    let v = json(&[
        "maneuver",
        "spin-axis",
        "--j-xx",
        "600",
        "--j-zz",
        "900",
        "--spin-rate",
        "0.5",
        "--deflection-deg",
        "30",
        "--pulse-width",
        "0.02",
        "--json",
    ]);
    let d = SpinAxisManeuver::design(600.0, 900.0, 0.5, 30f64.to_radians(), 0.02).unwrap();
    assert_eq!(number(&v, "nutation_angle"), d.nutation_angle);
    assert_eq!(number(&v, "pulse_torque"), d.pulse_torque());
    assert!(v["synchronous_deflection"].is_null(), "an oblate body has none: {v}");
    let (ok, out, _) = attitude(&["maneuver", "spin-axis", "--j-xx", "600", "--j-zz", "900"]);
    assert!(ok && out.contains("no synchronous deflection"), "{out}");
    let (ok, _, err) = attitude(&["maneuver", "spin-axis", "--j-zz", "1500"]);
    assert!(!ok && err.contains("J_xx = J_zz"), "{err}");
    let (ok, _, err) = attitude(&["maneuver", "spin-axis", "--deflection-deg", "180"]);
    assert!(!ok && err.contains("between 0 and 180 deg"), "{err}");
}

#[test]
fn maneuver_rest_to_rest_by_torque_by_time_and_by_pulses() {
    let (ok, out, err) = attitude(&["maneuver", "rest-to-rest"]);
    assert!(ok, "{err}");
    // 90 deg, J = 850, 1000 N m: tau = sqrt(pi/2 * 0.85) = 1.155499 s.
    assert!(out.contains("1.155499 s") && out.contains("2.310997 s"), "{out}");
    let v = json(&["maneuver", "rest-to-rest", "--json"]);
    let m = RestToRest::bang_bang(850.0, 90f64.to_radians(), 1000.0).unwrap();
    for (key, want) in [
        ("switch_time", m.switch_time),
        ("total_time", m.total_time()),
        ("peak_rate", m.peak_rate()),
        ("torque", 1000.0),
        ("angle", m.angle),
    ] {
        assert_eq!(number(&v, key), want, "{key}");
    }
    let v = json(&[
        "maneuver",
        "rest-to-rest",
        "--inertia",
        "400",
        "--angle-deg",
        "-30",
        "--time",
        "4",
        "--json",
    ]);
    let m = RestToRest::bang_bang_in_time(400.0, -30f64.to_radians(), 4.0).unwrap();
    assert_eq!(number(&v, "torque"), m.torque);
    assert!(m.torque < 0.0 && (number(&v, "total_time") - 4.0).abs() < 1e-12);
    let v = json(&[
        "maneuver",
        "rest-to-rest",
        "--torque",
        "2000",
        "--pulse-width",
        "0.05",
        "--json",
    ]);
    let m = RestToRest::with_pulses(850.0, 90f64.to_radians(), 2000.0, 0.05).unwrap();
    assert_eq!(number(&v, "switch_time"), m.switch_time);
    assert_eq!(number(&v, "pulse_width"), 0.05);
    let (ok, _, err) = attitude(&["maneuver", "rest-to-rest", "--pulse-width", "5"]);
    assert!(!ok && err.contains("at most"), "{err}");
    let (ok, _, err) = attitude(&["maneuver", "rest-to-rest", "--time", "1", "--torque", "5"]);
    assert!(!ok && err.contains("cannot be used with"), "{err}");
}

#[test]
fn atmosphere_prints_the_standard_and_json_reads_back() {
    let (ok, out, err) = attitude(&["atmosphere", "0", "11000", "86000"]);
    assert!(ok, "{err}");
    for expected in [
        "288.150",
        "1.01325e5",
        "216.774",
        "2.27000e4",
        "340.29",
        "274.10",
        "6.95782e-6",
    ] {
        assert!(out.contains(expected), "missing {expected} in\n{out}");
    }
    let v = json(&["atmosphere", "0", "2000", "25000", "-1000", "--json"]);
    let rows = v.as_array().expect("a list");
    assert_eq!(rows.len(), 4);
    for row in rows {
        let z = number(row, "altitude");
        let s = standard_atmosphere(z);
        for (key, want) in [
            ("temperature", s.temperature),
            ("pressure", s.pressure),
            ("density", s.density),
            ("speed_of_sound", s.speed_of_sound),
        ] {
            assert_eq!(number(row, key), want, "{key} at {z} m");
        }
        assert!(row.get("mach").is_none());
    }
    let v = json(&["atmosphere", "11000", "--airspeed", "295.1536953255817", "--json"]);
    assert!((number(&v[0], "mach") - 1.0).abs() < 1e-12, "{v}");
    let (ok, out, _) = attitude(&["atmosphere"]);
    assert!(ok && out.contains("288.150"), "sea level by default: {out}");
    let (ok, _, err) = attitude(&["atmosphere", "-6000"]);
    assert!(!ok && err.contains("-5000"), "{err}");
    let (ok, _, err) = attitude(&["atmosphere", "NaN"]);
    assert!(!ok && err.contains("finite"), "{err}");
}

#[test]
fn gravity_prints_g_c_and_g_delta_and_json_reads_back() {
    let (ok, out, err) = attitude(&["gravity"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("latitude 45 deg") && out.contains("EGM96") && out.contains("9.79028"),
        "{out}"
    );
    let v = json(&["gravity", "6378137", "-30", "--json"]);
    let g = ZonalGravity::EGM96.gravity(6_378_137.0, (-30f64).to_radians());
    assert_eq!(number(&v, "radius"), 6_378_137.0);
    assert_eq!(number(&v, "latitude"), (-30f64).to_radians());
    assert_eq!(number(&v, "g_c"), g.g_c);
    assert_eq!(number(&v, "g_delta"), g.g_delta);
    assert!(g.g_delta > 0.0, "south of the equator the bulge pulls north");
    assert_eq!(number(&v, "earth_rotation_rate"), 7.292115e-5);
    let v = json(&["gravity", "7000000", "10", "--constants", "tewari", "--json"]);
    assert_eq!(
        number(&v, "g_c"),
        ZonalGravity::TEWARI.gravity(7.0e6, 10f64.to_radians()).g_c
    );
    assert_eq!(v["constants"], "Tewari");
    let v = json(&["gravity", "7000000", "10", "--constants", "spherical", "--json"]);
    assert_eq!(number(&v, "g_delta"), 0.0);
    let (ok, _, err) = attitude(&["gravity", "6378137", "95"]);
    assert!(!ok && err.contains("between -90 and 90"), "{err}");
    let (ok, _, err) = attitude(&["gravity", "0", "0"]);
    assert!(!ok && err.contains("positive"), "{err}");
}
