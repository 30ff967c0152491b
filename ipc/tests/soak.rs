//! The soak, short: 16 plants stepped at 1 kHz by 4 controller processes for 30 s
//! (`attitude-soak --duration 600` is the 10-minute version, a benchmark). Every
//! scheduled step is done and equals the in-process step bit for bit, and memory
//! stays flat. Lateness is reported, not asserted (speed is for benchmarks).

use std::process::Command;

const SOAK: &str = env!("CARGO_BIN_EXE_attitude-soak");

/// Runs the soak with `args`; its closing line, after it exited 0.
fn soak(args: &[&str]) -> String {
    let out = Command::new(SOAK).args(args).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    let line = stdout.lines().last().unwrap().to_string();
    println!("{line}");
    line
}

#[test]
fn sixteen_plants_at_one_kilohertz_by_four_controllers_for_thirty_seconds() {
    let line = soak(&["--duration", "30", "--wait", "blocking", "--server-wait", "blocking"]);
    let number_after = |key: &str| -> i64 {
        let rest = line.split(key).nth(1).unwrap_or_else(|| panic!("no {key:?} in {line}"));
        rest.trim_start()
            .split(|c: char| !c.is_ascii_digit() && c != '-')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let steps = number_after("s: ");
    assert_eq!(steps, 16 * 1000 * 30, "{line}");
    assert!(line.contains(&format!("{steps} steps of {steps} scheduled")), "{line}");
    assert!(line.contains(" 0 steps differing from in process"), "{line}");
    let early = number_after("server RSS ");
    let late = number_after("kB -> ");
    assert!(
        late - early < 1024,
        "the server grew from {early} kB to {late} kB: {line}"
    );
    assert!(number_after("largest controller RSS growth ") < 1024, "{line}");
}

#[test]
fn the_floor_counts_every_tick_of_processes_that_only_sleep() {
    let line = soak(&["--floor", "--duration", "1", "--controllers", "3"]);
    assert!(
        line.starts_with("soak floor: 3 processes sleeping to 1000 Hz ticks for 1 s, nothing else: "),
        "{line}"
    );
    assert!(line.contains(" missed ticks of 3000, worst lateness "), "{line}");
}
