//! The `attitude` command line as a user runs it.

mod support;

use attitude_cli::csv::read_csv;
use support::attitude;

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("attitude-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn list_names_every_builtin_scenario_and_model() {
    let (ok, out, _) = attitude(&["list"]);
    assert!(ok);
    for name in ["ex13_1", "ex13_2", "ex13_4", "RigidSpacecraft"] {
        assert!(out.contains(name), "{out}");
    }
    assert!(!out.contains("invalid"), "{out}");
}

#[test]
fn run_prints_csv_that_reads_back_to_the_library_run() {
    let (ok, out, err) = attitude(&["run", "ex13_2", "--stop-time", "2", "--output-interval", "0.5"]);
    assert!(ok, "{err}");
    assert!(out.starts_with("\"time\",\"M_x\",\"M_y\",\"M_z\",\"omega_x\""), "{out}");
    let (names, rows) = read_csv(&out).unwrap();
    assert_eq!(rows.len(), 5);
    assert_eq!(
        rows.iter().map(|r| r[0]).collect::<Vec<_>>(),
        vec![0.0, 0.5, 1.0, 1.5, 2.0]
    );
    let mut s = attitude::scenario::Scenario::load("ex13_2").unwrap();
    s.set_stop_time(2.0).unwrap();
    s.set_output_interval(0.5).unwrap();
    let tr = attitude::scenario::run(&s).unwrap();
    assert_eq!(names, tr.columns.iter().map(|c| c.name.clone()).collect::<Vec<_>>());
    for (a, b) in rows.iter().zip(&tr.rows) {
        assert!(
            a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()),
            "CSV numbers must read back exactly"
        );
    }
}

#[test]
fn set_overrides_parameters_states_and_inputs() {
    let (ok, out, err) = attitude(&[
        "run",
        "ex13_2",
        "--stop-time",
        "1",
        "--output-interval",
        "1",
        "--set",
        "J_xx=5000",
        "--set",
        "omega_x=0",
        "--set",
        "M_z=100",
        "--csv",
        "-",
    ]);
    assert!(ok, "{err}");
    let (names, rows) = read_csv(&out).unwrap();
    let col = |n: &str| names.iter().position(|c| c == n).unwrap();
    assert_eq!(rows[0][col("omega_x")], 0.0);
    assert_eq!(rows[1][col("M_z")], 100.0);
    // omega_x = 0 and J_xx = 5000: T_rot(0) = (7500 0.04 + 8500 0.25)/2.
    assert_eq!(rows[0][col("T_rot")], 1212.5);
    let (ok, _, err) = attitude(&["run", "ex13_2", "--set", "T_rot=1"]);
    assert!(!ok && err.contains("output"), "{err}");
    let (ok, _, err) = attitude(&["run", "ex13_2", "--set", "J_xx=-1", "--stop-time", "1"]);
    assert!(!ok && err.contains("positive definite"), "{err}");
    let (ok, _, err) = attitude(&["run", "no_such_scenario"]);
    assert!(!ok && err.contains("no_such_scenario"), "{err}");
}

#[test]
fn run_reads_a_user_scenario_file_and_draws_a_png() {
    let dir = temp_dir("file");
    let path = dir.join("spin.toml");
    std::fs::write(
        &path,
        "name = \"spin\"\nmodel = \"RigidSpacecraft\"\nstop_time = 3.0\noutput_interval = 0.1\ntolerance = 1e-9\n\
         [initial]\nomega_x = 0.0\nomega_y = 0.0\nomega_z = 1.0\neuler_321_deg = [0.0, 0.0, 0.0]\n\
         [[inputs]]\nat = 1.0\nM_z = 85.0\n[[inputs]]\nat = 2.0\nM_z = 0.0\n\
         [[plot]]\nvariables = [\"omega_z\"]\nunit = \"deg/s\"\n",
    )
    .unwrap();
    let png = dir.join("spin.png");
    let csv = dir.join("spin.csv");
    let (ok, _, err) = attitude(&[
        "run",
        path.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert!(bytes.len() > 10_000, "a PNG of {} bytes has no content", bytes.len());
    let (names, rows) = read_csv(&std::fs::read_to_string(&csv).unwrap()).unwrap();
    let wz = names.iter().position(|c| c == "omega_z").unwrap();
    // 85 N m for exactly 1 s about z on J_zz = 8500: omega_z rises by 0.01 rad/s.
    assert!(
        (rows.last().unwrap()[wz] - 1.01).abs() < 1e-12,
        "{}",
        rows.last().unwrap()[wz]
    );
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"bad\"\nmodel = \"RigidSpacecraft\"\nstop_time = 1.0\noutput_interval = 0.1\n[[inputs]]\nat = 0.0\nM_q = 1.0\n").unwrap();
    let (ok, _, err) = attitude(&["run", bad.to_str().unwrap()]);
    assert!(!ok && err.contains("M_q"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn inertia_prints_ex13_1_and_applies_parallel_axes() {
    let (ok, out, _) = attitude(&["inertia"]);
    assert!(ok);
    assert!(out.contains("94.0366 219.8462 336.1172"), "{out}");
    assert!(
        out.contains("0.9862") && out.contains("-0.5039") && out.contains("0.8479"),
        "{out}"
    );
    assert!(
        out.contains("no real mass distribution"),
        "Ex. 13.1 breaks J1 + J2 >= J3: {out}"
    );
    let (ok, out, _) = attitude(&[
        "inertia", "2", "2", "2", "0", "0", "0", "--mass", "1", "--offset", "0,0,1",
    ]);
    assert!(ok);
    // A unit mass 1 m along z adds 1 kg m^2 about x and y: moments 2, 3, 3.
    assert!(
        out.contains("principal moments (kg m^2): 2.0000 3.0000 3.0000"),
        "{out}"
    );
    let (ok, _, err) = attitude(&["inertia", "1", "1", "-3", "0", "0", "0"]);
    assert!(!ok && err.contains("positive definite"), "{err}");
}

#[test]
fn fmu_writes_one_archive_per_model_with_its_description_and_binary() {
    let dir = temp_dir("fmu");
    let lib = support::fmu_library();
    let (ok, out, err) = attitude(&["fmu", "--out", dir.to_str().unwrap(), "--lib", lib.to_str().unwrap()]);
    assert!(ok, "{err}");
    for entry in attitude::models::CATALOG {
        let name = entry.description.name;
        let path = dir.join(format!("{name}.fmu"));
        assert!(out.contains(path.to_str().unwrap()), "{out}");
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
        let mut names: Vec<String> = (0..zip.len())
            .map(|i| zip.by_index(i).unwrap().name().unwrap().to_string())
            .collect();
        names.sort();
        assert_eq!(
            names,
            vec![
                format!("binaries/linux64/{name}.so"),
                "documentation/index.html".to_string(),
                "modelDescription.xml".to_string()
            ]
        );
        let mut html = String::new();
        std::io::Read::read_to_string(&mut zip.by_name("documentation/index.html").unwrap(), &mut html).unwrap();
        for v in entry
            .description
            .states
            .iter()
            .chain(entry.description.inputs)
            .chain(entry.description.parameters)
            .chain(entry.description.outputs)
        {
            assert!(
                html.contains(&format!("<code>{}</code>", v.name)),
                "{} missing from the documentation",
                v.name
            );
        }
        let mut xml = String::new();
        std::io::Read::read_to_string(&mut zip.by_name("modelDescription.xml").unwrap(), &mut xml).unwrap();
        assert!(xml.contains(&format!("modelIdentifier=\"{name}\"")), "{xml}");
        for v in entry
            .description
            .states
            .iter()
            .chain(entry.description.inputs)
            .chain(entry.description.parameters)
            .chain(entry.description.outputs)
        {
            assert!(xml.contains(&format!("name=\"{}\"", v.name)), "{} missing", v.name);
        }
        let mut so = Vec::new();
        std::io::Read::read_to_end(
            &mut zip.by_name(&format!("binaries/linux64/{name}.so")).unwrap(),
            &mut so,
        )
        .unwrap();
        assert_eq!(so, std::fs::read(&lib).unwrap(), "the packaged binary is the library");
    }
    let (ok, _, err) = attitude(&["fmu", "--out", dir.to_str().unwrap(), "--lib", "/nonexistent/lib.so"]);
    assert!(!ok && err.contains("cargo build --release --workspace"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_command_line_takes_n_wheels_and_prints_the_saturation_flags() {
    let (ok, out, err) = attitude(&[
        "run",
        "rw_spinup",
        "--set",
        "n_wheels=2",
        "--set",
        "Omega_max_1=400",
        "--output-interval",
        "1",
        "--csv",
        "-",
    ]);
    assert!(ok, "{err}");
    let (names, rows) = read_csv(&out).unwrap();
    let col = |n: &str| names.iter().position(|c| c == n).unwrap();
    // The flags print as 0 and 1; wheel 1 now saturates at 400 rad/s (about 69 s), and
    // the unused wheel 3 neither moves nor reports anything.
    let sat: Vec<f64> = rows.iter().map(|r| r[col("saturated_1")]).collect();
    assert!(sat.iter().all(|v| *v == 0.0 || *v == 1.0) && sat.contains(&1.0));
    let first = rows.iter().find(|r| r[col("saturated_1")] == 1.0).unwrap()[0];
    assert!((first - 70.0).abs() <= 1.0, "saturated from {first} s");
    assert!(
        rows.iter()
            .all(|r| r[col("h_3")] == 0.0 && r[col("saturated_3")] == 0.0 && r[col("Omega_3")] == 0.0)
    );
    let (ok, _, err) = attitude(&["run", "rw_spinup", "--set", "n_wheels=5"]);
    assert!(!ok && err.contains("n_wheels") && err.contains("[1, 4]"), "{err}");
    let (ok, _, err) = attitude(&["run", "rw_spinup", "--set", "n_wheels=1.5"]);
    assert!(!ok && err.contains("integer"), "{err}");
    let (ok, _, err) = attitude(&["run", "rw_spinup", "--set", "a1_y=1"]);
    assert!(!ok && err.contains("wheel 1") && err.contains("unit vector"), "{err}");
}
