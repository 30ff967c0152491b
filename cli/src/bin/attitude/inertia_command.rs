//! `attitude inertia`: principal moments and C_p of a tensor given on the command line.

use attitude::format::{Fixed, Short};
use attitude::inertia::{parallel_axes, principal_axes, tensor};

use nalgebra::Vector3;

#[derive(clap::Args)]
pub struct InertiaArgs {
    /// The tensor entries J_xx J_yy J_zz J_xy J_xz J_yz [kg m^2], as written in the
    /// matrix of eq. 13.16 (default: Example 13.1).
    #[arg(num_args = 6, value_names = ["J_XX", "J_YY", "J_ZZ", "J_XY", "J_XZ", "J_YZ"], allow_negative_numbers = true)]
    entries: Vec<f64>,
    /// Mass [kg] for moving the tensor with the parallel-axes theorem (with --offset).
    #[arg(long, requires = "offset", allow_negative_numbers = true)]
    mass: Option<f64>,
    /// Displacement DX,DY,DZ [m] of the new reference point from the centre of mass.
    #[arg(long, requires = "mass", value_delimiter = ',', allow_negative_numbers = true)]
    offset: Vec<f64>,
}

pub fn run(args: InertiaArgs) -> Result<(), String> {
    let e = if args.entries.is_empty() {
        vec![100.0, 250.0, 300.0, 10.0, 35.0, 50.0]
    } else {
        args.entries
    };
    let mut j = tensor(e[0], e[1], e[2], e[3], e[4], e[5]);
    if let Some(mass) = args.mass {
        if args.offset.len() != 3 {
            return Err(format!(
                "--offset takes three components DX,DY,DZ but got {}",
                args.offset.len()
            ));
        }
        let d = Vector3::new(args.offset[0], args.offset[1], args.offset[2]);
        j = parallel_axes(&j, mass, &d);
        attitude::inertia::check_tensor(&j).map_err(|e| e.to_string())?;
        println!(
            "J about the displaced point (parallel axes, m = {} kg, d = ({}, {}, {}) m):",
            Short(mass),
            Short(d.x),
            Short(d.y),
            Short(d.z)
        );
        print_matrix(&j);
    }
    attitude::inertia::check_tensor(&j).map_err(|e| e.to_string())?;
    let p = principal_axes(&j);
    println!(
        "principal moments (kg m^2): {} {} {}",
        Fixed(p.moments[0], 4),
        Fixed(p.moments[1], 4),
        Fixed(p.moments[2], 4)
    );
    println!("C_p (columns are the principal axes in body components; J_p = C_p^T J C_p):");
    print_matrix(&p.c_p);
    if attitude::inertia::violates_triangle_inequality(&p.moments) {
        println!(
            "note: {} + {} < {}: no real mass distribution has these moments (J1 + J2 >= J3); the equations run all the same",
            Fixed(p.moments[0], 4),
            Fixed(p.moments[1], 4),
            Fixed(p.moments[2], 4)
        );
    }
    Ok(())
}

fn print_matrix(m: &nalgebra::Matrix3<f64>) {
    for r in 0..3 {
        println!(
            "  {:>12} {:>12} {:>12}",
            Fixed(m[(r, 0)], 4),
            Fixed(m[(r, 1)], 4),
            Fixed(m[(r, 2)], 4)
        );
    }
}
