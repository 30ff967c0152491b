//! The classic Monte Carlo bug is a dispersion that never reaches the model: each
//! run reads back from the plant and the controller what they run with, records it,
//! and stops the campaign where it is not what was drawn.

mod common;

use std::sync::atomic::AtomicBool;

use attitude::inertia::{principal_axes, tensor};
use attitude_campaign::engine::{CampaignError, run_local};
use attitude_campaign::journal::read_journal;
use attitude_campaign::run::RunError;
use common::{CLOSED_LOOP, campaign, out_dir, run};

#[test]
fn an_input_the_controller_overwrites_is_caught_before_any_run_is_recorded() {
    // M_x is the plant input the PD law drives: a dispersion of it would be
    // silently replaced at the first communication point.
    let text = CLOSED_LOOP.replace(
        "[[metric]]\nname = \"settling\"",
        "[[dispersion]]\nvariable = \"M_x\"\ndistribution = \"normal\"\nsigma = 10.0\n\n[[metric]]\nname = \"settling\"",
    );
    let c = campaign(&text);
    let dir = out_dir("overwritten");
    let err = run_local(&c, &dir, 2, false, &AtomicBool::new(false), &mut |_| {}).unwrap_err();
    let CampaignError::Run(RunError::NotReached {
        name,
        side,
        drawn,
        runs_with,
        ..
    }) = &err
    else {
        panic!("{err}");
    };
    assert_eq!((name.as_str(), *side), ("M_x", "plant"));
    assert_ne!(drawn.to_bits(), runs_with.to_bits());
    assert!(
        err.to_string()
            .starts_with("the dispersion of M_x did not reach the plant: run "),
        "{err}"
    );
    assert!(
        read_journal(&dir).unwrap().is_empty(),
        "no run of a wrong campaign is kept"
    );
}

#[test]
fn the_values_recorded_are_what_plant_and_controller_ran_with() {
    let c = campaign(CLOSED_LOOP);
    let dir = out_dir("read_back");
    run(&c, &dir, 2);
    let column = |name: &str| c.plan.columns.iter().position(|n| n == name).unwrap();
    for r in read_journal(&dir).unwrap() {
        assert!(r.failure.is_none(), "{:?}", r.failure);
        // Independently: the tensor recorded has the principal moments drawn.
        let j: Vec<f64> = ["J_xx", "J_yy", "J_zz", "J_xy", "J_xz", "J_yz"]
            .iter()
            .map(|n| r.values[column(n)])
            .collect();
        let mut moments = principal_axes(&tensor(j[0], j[1], j[2], j[3], j[4], j[5])).moments;
        let mut drawn: Vec<f64> = (1..=3)
            .map(|k| r.values[column(&format!("inertia_J_moment_{k}"))])
            .collect();
        drawn.sort_by(f64::total_cmp);
        moments.as_mut_slice().sort_by(f64::total_cmp);
        for k in 0..3 {
            assert!(
                (moments[k] - drawn[k]).abs() < 1e-9 * drawn[2],
                "run {}: {moments} {drawn:?}",
                r.run
            );
        }
        // The controller's damping ratio, dispersed about the law's 0.9.
        let zeta = r.values[column("controller_zeta")];
        assert!(zeta != 0.9 && (zeta - 0.9).abs() < 0.3, "run {}: zeta {zeta}", r.run);
        // omega_z relative to its nominal 0.5, truncated to [-10 %, +20 %].
        let omega_z = r.values[column("omega_z")];
        assert!((0.45..=0.6).contains(&omega_z), "run {}: omega_z {omega_z}", r.run);
    }
}

#[test]
fn what_no_model_has_is_refused_when_the_campaign_is_read() {
    let refused = |from: &str, to: &str| {
        let text = CLOSED_LOOP.replacen(from, to, 1);
        attitude_campaign::Campaign::from_toml(&text, std::path::Path::new("."))
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        refused("variable = \"omega_x\"", "variable = \"omega_w\""),
        "dispersion omega_w: RigidSpacecraft has no variable named omega_w"
    );
    assert_eq!(
        refused("controller.zeta", "controller.q1"),
        "dispersion controller.q1: the controller AttitudePdController has no parameter named q1"
    );
    assert_eq!(
        refused("variable = \"omega_x\"", "variable = \"H_norm\""),
        "dispersion H_norm: H_norm is an output of RigidSpacecraft, which a run cannot set"
    );
    assert_eq!(
        refused("variable = \"omega_x\"", "variable = \"q1\""),
        "q1 is dispersed twice"
    );
    assert!(refused("step = 0.01", "step = 0.03").contains("not a whole number of steps of 0.03 s"));
    assert!(refused("seed = 7", "seed = 7\nsead = 8").contains("unknown field `sead`"));
    assert!(
        refused("metric = \"settling\"", "metric = \"setling\"").contains("the metric setling, which is not defined")
    );
    assert!(refused("bound = 0.05", "").contains("settling_time needs a bound"));
    assert!(refused("catalog = \"AttitudePdController\"", "catalog = \"Pd\"").contains("is not in the catalog"));
}
