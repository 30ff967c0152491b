//! Linearises a model at an equilibrium and prints its linear modes: the ISS of
//! Example 13.6 (`GravityGradientSpacecraft` at its defaults) with its body axes on
//! the orbit frame, turning with it at the orbit rate n. The exact Jacobian (dual
//! numbers, no finite differences) gives the two roll-yaw modes and the pitch
//! libration, printed beside the chapter's closed form of the pitch libration,
//! n sqrt(3 (J_xx - J_zz) / J_yy) (eq. 13.97).
//!
//! Run: `cargo run --release --example linearise_modes`

use attitude::analysis::gravity_gradient::pitch_libration_frequency;
use attitude::analysis::modes::analyse;
use attitude::format::Short;
use attitude::models::create_plant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut plant = create_plant("GravityGradientSpacecraft").expect("GravityGradientSpacecraft is in the catalog")?;
    // The defaults start Ex. 13.6 with a yaw-rate disturbance; the equilibrium has none.
    plant.set_by_name("omega_z", 0.0)?;
    let analysis = analyse(plant.as_mut(), None)?;
    println!("linearised in {}:", analysis.states.join(", "));
    println!(
        "{:<18} {:>14} {:>8} {:>14}",
        "mode", "omega_n rad/s", "zeta", "period s"
    );
    let cell = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| Short(v).to_string());
    for m in &analysis.modes {
        println!(
            "{:<18} {:>14} {:>8} {:>14}",
            m.name.unwrap_or("-"),
            Short(m.omega_n).to_string(),
            cell(m.zeta),
            cell(m.period)
        );
    }
    let d = plant.description();
    let parameter = |name: &str| d.find(name).map(|(_, i)| plant.parameters()[i]).expect("a parameter");
    let closed_form =
        pitch_libration_frequency(parameter("n"), parameter("J_xx"), parameter("J_yy"), parameter("J_zz"))
            .expect("the ISS's pitch libration is stable");
    println!("pitch libration by eq. 13.97: {} rad/s", Short(closed_form));
    Ok(())
}
