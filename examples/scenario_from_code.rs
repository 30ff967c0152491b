//! Builds a scenario in code, with no TOML file, and runs it: `RigidSpacecraft` with
//! principal moments 400, 750 and 850 kg m^2, at rest, given 85 N m about body z for
//! exactly one second (an input breakpoint, which the integrator stops on) and none
//! after. Prints omega_z every half second: it rises by M t / J_zz = 0.1 rad/s and
//! then holds.
//!
//! Run: `cargo run --release --example scenario_from_code`

use attitude::scenario::{Scenario, ScenarioError, run};

fn main() -> Result<(), ScenarioError> {
    // The model at its defaults over its default experiment, then what this run changes.
    let mut scenario = Scenario::new("RigidSpacecraft")?;
    let settings = [
        ("J_xx", 400.0),
        ("J_yy", 750.0),
        ("J_zz", 850.0),
        ("J_xy", 0.0),
        ("J_xz", 0.0),
        ("J_yz", 0.0),
        ("omega_x", 0.0),
        ("omega_y", 0.0),
        ("omega_z", 0.0),
    ];
    for (name, value) in settings {
        scenario.set(name, value)?;
    }
    scenario.set_stop_time(3.0)?;
    scenario.set_output_interval(0.5)?;
    scenario.schedule_input(0.0, "M_z", 85.0)?;
    scenario.schedule_input(1.0, "M_z", 0.0)?;
    let trajectory = run(&scenario)?;
    let omega_z = trajectory.column_index("omega_z").expect("a column omega_z");
    println!("{:>5} {:>14}", "t s", "omega_z rad/s");
    for row in &trajectory.rows {
        println!("{:>5.2} {:>14.12}", row[0], row[omega_z]);
    }
    Ok(())
}
