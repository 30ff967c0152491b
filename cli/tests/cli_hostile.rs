//! A hostile user of the `attitude` command line: arguments and scenario files of
//! every wrong kind. Every failure is one line `attitude: <sentence>` on standard
//! error with a nonzero status, within seconds: never a panic, a multi-line usage
//! dump, a hang or a run that tries to allocate billions of rows.

mod support;

use std::io::Read;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use support::sentence::assert_sentence;

/// Far more than any of these takes; a run past it has hung.
const DEADLINE: Duration = Duration::from_secs(60);

/// Runs `attitude args`, killing it at the deadline: (success, stdout, stderr).
fn attitude(args: &[&str]) -> (bool, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_attitude"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("attitude runs");
    let (mut stdout, mut stderr) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
    let out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stdout.read_to_string(&mut s);
        s
    });
    let err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > DEADLINE {
            let _ = child.kill();
            let _ = child.wait();
            panic!("attitude {args:?} did not finish in {DEADLINE:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    (status.success(), out.join().unwrap(), err.join().unwrap())
}

/// Asserts that `attitude args` fails with one line `attitude: <sentence>` and returns it.
fn refused(args: &[&str]) -> String {
    let (ok, _, err) = attitude(args);
    let context = format!("attitude {}", args.join(" "));
    assert!(!ok, "{context} succeeded: {err}");
    let line = err.strip_suffix('\n').unwrap_or(&err);
    assert!(line.starts_with("attitude: "), "{context}: {err:?}");
    assert!(
        !line.contains("panicked") && !line.contains("RUST_BACKTRACE"),
        "{context}: {err}"
    );
    assert_sentence(&context, line);
    line.to_string()
}

/// A scenario file: a valid RigidSpacecraft header followed by `extra`.
fn scenario(tag: &str, extra: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("attitude-cli-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{tag}.toml"));
    let text =
        format!("name = \"{tag}\"\nmodel = \"RigidSpacecraft\"\nstop_time = 1.0\noutput_interval = 0.1\n{extra}\n");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn usage_errors_are_one_line_pointing_at_the_right_help() {
    assert!(refused(&["bogus"]).ends_with("see attitude --help"));
    assert!(refused(&["run"]).contains("<SCENARIO>"));
    assert!(refused(&["run", "ex13_2", "--stop-time", "abc"]).ends_with("see attitude run --help"));
    assert!(refused(&["inertia", "1", "2"]).ends_with("see attitude inertia --help"));
    assert!(
        refused(&["maneuver", "rest-to-rest", "--torque", "1", "--time", "1"])
            .ends_with("see attitude maneuver rest-to-rest --help")
    );
    // A negative number is a value the command judges, not an unknown option.
    assert!(refused(&["run", "ex13_2", "--stop-time", "-1"]).contains("stop time must be a positive"));
    assert!(refused(&["maneuver", "spin-axis", "--j-xx", "-5"]).contains("J_xx must be a positive"));
}

#[test]
fn runs_that_would_write_too_many_rows_are_refused_before_they_start() {
    for args in [
        ["--output-interval", "1e-300"],
        ["--stop-time", "1e300"],
        ["--output-interval", "1e-9"],
    ] {
        let line = refused(&["run", "ex13_2", args[0], args[1], "--csv", "-"]);
        assert!(line.contains("rows"), "{line}");
    }
}

#[test]
fn hostile_settings_are_refused_in_one_sentence() {
    for set in [
        "J_xx=NaN",
        "J_xx=inf",
        "J_xx=1e999",
        "foo=1",
        "T_rot=1",
        "J_xx=-1",
        "q1=0",
    ] {
        let args = ["run", "ex13_2", "--set", set, "--set", "q4=0", "--stop-time", "1"];
        refused(if set == "q1=0" { &args } else { &args[..4] });
    }
    refused(&["run", "ex13_2", "--tolerance", "1e-300", "--stop-time", "1"]);
    refused(&["run", "ex13_2", "--tolerance", "1e300", "--stop-time", "1"]);
    refused(&["run", "ex13_2", "--set", "J_xx=1e300", "--stop-time", "1"]);
    refused(&["run", "ex13_2", "--set", "omega_x=1e300", "--stop-time", "1"]);
    let line = refused(&["run", "ex13_2x"]);
    assert!(
        line.ends_with("no built-in scenario of that name (the nearest built-in ones: ex13_2)"),
        "{line}"
    );
    for set in ["=1", " =1"] {
        let line = refused(&["run", "ex13_2", "--set", set]);
        assert!(line.contains("the name is empty"), "{line}");
    }
}

#[test]
fn a_figure_path_that_cannot_be_written_is_refused_before_the_run() {
    let dir = std::env::temp_dir();
    let cases = [
        ("/nonexistent-dir/x.png".to_string(), "does not exist"),
        (dir.join("x.svg").display().to_string(), "must end in .png"),
        (dir.display().to_string(), "is a directory"),
    ];
    for (path, says) in &cases {
        for command in [&["run", "ex13_2"][..], &["modes", "ex13_3"][..]] {
            let args: Vec<&str> = command.iter().copied().chain(["--plot", path.as_str()]).collect();
            let line = refused(&args);
            assert!(
                line.contains(says) && line.contains("cannot draw into"),
                "{args:?}: {line}"
            );
        }
    }
}

#[test]
fn scenario_files_of_every_wrong_kind_are_refused_in_one_line() {
    let cases: [(&str, &str, &str); 16] = [
        ("duplicate_key", "stop_time = 2.0", "line 5, column 1: duplicate key"),
        ("unknown_field", "colour = \"red\"", "unknown field"),
        ("missing_at", "[[inputs]]\nM_x = 1.0", "missing field `at`"),
        ("euler_short", "[initial]\neuler_313 = [0.0, 1.0]", "three numbers"),
        ("euler_nan", "[initial]\neuler_313 = [nan, 0.0, 0.0]", "not finite"),
        (
            "attitude_twice",
            "[initial]\nq1 = 0.5\neuler_313 = [0.0, 1.0, 0.0]",
            "attitude more than once",
        ),
        (
            "angles_twice",
            "[initial]\neuler_321 = [0.0, 1.0, 0.0]\neuler_313_deg = [0.0, 1.0, 0.0]",
            "attitude more than once",
        ),
        ("input_negative_time", "[[inputs]]\nat = -1.0\nM_x = 1.0", "not a time"),
        ("input_nan", "[[inputs]]\nat = 0.5\nM_x = nan", "not finite"),
        ("plot_unknown", "[[plot]]\nvariables = [\"nope\"]", "not a variable"),
        ("plot_empty", "[[plot]]\nvariables = []", "names no variables"),
        ("plot_parameter", "[[plot]]\nvariables = [\"J_xx\"]", "parameter"),
        (
            "plot_unit",
            "[[plot]]\nvariables = [\"omega_x\"]\nunit = \"furlongs\"",
            "furlongs",
        ),
        (
            "rk4_tolerance",
            "tolerance = 1e-8\nintegrator = { method = \"rk4\" }",
            "rk4",
        ),
        (
            "dopri5_max_step",
            "integrator = { method = \"dopri5\", max_step = 0.1 }",
            "max_step",
        ),
        ("tiny_tolerance", "tolerance = 1e-300", "is below"),
    ];
    for (tag, extra, says) in cases {
        let path = scenario(tag, extra);
        // A writable figure path: an unwritable one is refused before the run, and
        // these are the scenario's own mistakes.
        let figure = std::env::temp_dir().join(format!("attitude-hostile-{tag}.png"));
        let line = refused(&["run", path.to_str().unwrap(), "--plot", figure.to_str().unwrap()]);
        assert!(line.contains(says), "{tag}: {line}");
    }
    let many_panels = "[[plot]]\nvariables = [\"omega_x\"]\n".repeat(17);
    refused(&["run", scenario("many_panels", &many_panels).to_str().unwrap()]);
}

#[test]
fn an_input_edge_a_hair_after_the_start_is_taken() {
    let path = scenario("tiny_edge", "[[inputs]]\nat = 1e-300\nM_x = 1.0");
    let (ok, out, err) = attitude(&["run", path.to_str().unwrap(), "--csv", "-"]);
    assert!(ok, "{err}");
    assert_eq!(out.lines().count(), 12, "{out}");
}

#[test]
fn modes_of_a_linearisation_that_is_not_finite_are_refused_not_hung() {
    // Before, NaN reached the eigenvalue solver (which did not return) or an empty
    // table was printed with success.
    for set in ["Cz_alphadot=1e300", "Cm_q=1e300"] {
        let line = refused(&["modes", "ex13_12", "--set", set]);
        assert!(line.contains("not finite"), "{line}");
    }
    refused(&["modes", "ex13_7a", "--set", "lt=1e-300"]);
}

#[test]
fn closed_forms_and_the_environment_refuse_results_beyond_floating_point() {
    for args in [
        &["maneuver", "rest-to-rest", "--inertia", "1e300", "--torque", "1e-300"][..],
        &["maneuver", "rest-to-rest", "--inertia", "1e-300", "--torque", "1e300"],
        &["maneuver", "rest-to-rest", "--time", "1e-300"],
        &[
            "maneuver",
            "spin-axis",
            "--spin-rate",
            "1e200",
            "--pulse-width",
            "1e-300",
        ],
        &[
            "inertia",
            "1",
            "1",
            "1",
            "0",
            "0",
            "0",
            "--mass",
            "1e300",
            "--offset",
            "1e300,1e300,1e300",
        ],
        &["atmosphere", "0", "--airspeed", "1e300"],
        &["gravity", "1e-300", "0"],
    ] {
        let (ok, out, _) = attitude(args);
        assert!(out.is_empty() || ok, "attitude {args:?} printed before failing: {out}");
        refused(args);
    }
    // What succeeds prints its numbers short, however large: no 300-digit columns.
    let (ok, out, err) = attitude(&["maneuver", "spin-axis", "--spin-rate", "1e-300"]);
    assert!(ok, "{err}");
    let longest = out
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(longest <= 12, "{out}");
}

/// A closed standard output (`attitude fmu | head -1`) was a panic with a backtrace
/// for every command but `run --csv -`; it is one line and a failure status. Help
/// and version, which clap prints before any command runs, were lost with status 0.
#[test]
fn a_closed_standard_output_is_one_line() {
    let out_dir = std::env::temp_dir().join(format!("attitude-closed-stdout-{}", std::process::id()));
    let out = out_dir.to_str().unwrap();
    let commands = [
        &["list"][..],
        &["fmu", "--out", out, "--model", "RigidSpacecraft"],
        &["atmosphere", "1000"],
        &["--help"],
        &["--version"],
        &["run", "--help"],
    ];
    for args in commands {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let result = Command::new(env!("CARGO_BIN_EXE_attitude"))
            .args(args)
            .stdout(writer)
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(!result.status.success(), "{args:?}: {stderr}");
        assert!(
            !stderr.contains("panicked") && stderr.trim().lines().count() == 1,
            "{args:?}: {stderr}"
        );
        assert!(
            stderr.starts_with("attitude: cannot write to standard output"),
            "{args:?}: {stderr}"
        );
    }
    let _ = std::fs::remove_dir_all(&out_dir);
}

/// Only the first step after a set value has its outputs checked, so a run whose
/// output overflows later (|H| = 2e154 at t = 0.2 s, its norm beyond f64, while the
/// state stays finite) wrote `inf` into the CSV with status 0; it is refused.
#[test]
fn a_run_whose_output_overflows_after_the_first_step_is_refused() {
    let extra = "[parameters]\nJ_xx = 1e300\nJ_yy = 1e300\nJ_zz = 1e300\nJ_xy = 0.0\nJ_xz = 0.0\nJ_yz = 0.0\n\
                 [initial]\nomega_x = 0.0\nomega_y = 0.0\nomega_z = 0.0\n[[inputs]]\nat = 0.0\nM_z = 1e155";
    let path = scenario("overflow_later", extra);
    let csv = path.with_extension("csv");
    let line = refused(&["run", path.to_str().unwrap(), "--csv", csv.to_str().unwrap()]);
    assert!(line.contains("H_norm is not finite"), "{line}");
}
