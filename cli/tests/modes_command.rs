//! `attitude modes` as a user runs it: the table, the JSON and the figure of a steady
//! spin's modes, and its refusals.

mod support;

use support::attitude;

#[test]
fn the_command_prints_a_table_json_and_a_figure() {
    let rates = "omega_x,omega_y,omega_z";
    let (ok, out, err) = attitude(&["modes", "ex13_3", "--states", rates]);
    assert!(ok, "{err}");
    assert!(out.contains("0.6666666667") && out.contains("9.424777961"), "{out}");
    let (ok, out, err) = attitude(&["modes", "ex13_3", "--states", rates, "--json", "--set", "J_zz=2000"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let eigenvalues = v["eigenvalues"].as_array().unwrap();
    assert_eq!(eigenvalues.len(), 3);
    // J_zz = 2000 about a transverse 1500: λ = ±i n (J3 − JT)/JT = ±i/3.
    let modes = v["modes"].as_array().unwrap();
    let nutation = modes.iter().find(|m| m["period"].is_number()).unwrap();
    assert!(
        (nutation["omega_n"].as_f64().unwrap() - 1.0 / 3.0).abs() < 1e-12,
        "{out}"
    );
    for key in ["name", "omega_n", "zeta", "period", "time_constant", "settling_time"] {
        assert!(nutation.get(key).is_some(), "{key} missing: {out}");
    }
    let png = std::env::temp_dir().join(format!("attitude-modes-{}.png", std::process::id()));
    let (ok, _, err) = attitude(&["modes", "ex13_3", "--states", rates, "--plot", png.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let _ = std::fs::remove_file(&png);
    let (ok, _, err) = attitude(&["modes", "ex13_2"]);
    assert!(!ok && err.contains("not an equilibrium"), "{err}");
    let (ok, _, err) = attitude(&["modes", "ex13_3", "--states", "omega_q"]);
    assert!(!ok && err.contains("no state named omega_q"), "{err}");
}
