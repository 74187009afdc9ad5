//! Instruction budgets of whole training runs, counted by valgrind's cachegrind.
//!
//! Speed itself is measured by benchmarks (`friq bench`, `cargo bench`), never by a timed test.
//! An instruction count is not a time: for one binary it is the same on every run and every
//! machine load, so it can guard in CI against gross regressions that no functional test sees,
//! such as a helper that returns a capacity-sized vector by value and so copies it every step.
//!
//! Each budget is about 20 % above what was measured when it was set, on the binary the test
//! command builds (profile `ci`, see Cargo.toml; Rust 1.95, glibc 2.36), so that toolchain drift
//! does not trip it but a regression of that kind does. A run under budget by far more than that
//! is worth a new, tighter budget. The counts cover the whole process, start-up and profile
//! parsing included.

use std::process::Command;

/// Instructions of `friq train --profile NAME --quiet`, as cachegrind counts them.
fn instructions(profile: &str) -> u64 {
    let out = Command::new("valgrind")
        .args([
            "--tool=cachegrind",
            "--cache-sim=no",
            "--cachegrind-out-file=/dev/null",
            env!("CARGO_BIN_EXE_friq"),
            "train",
            "--profile",
            profile,
            "--quiet",
        ])
        .output()
        .expect("valgrind is needed for the instruction budgets (ci/setup.sh installs it)");
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "valgrind on `{profile}` failed:\n{log}"
    );
    // The summary line reads `==PID== I   refs:      18,955,917`.
    let line = log
        .lines()
        .find(|l| l.contains("I   refs:") || l.contains("I refs:"))
        .unwrap_or_else(|| panic!("no `I refs` line in cachegrind's output:\n{log}"));
    let digits: String = line
        .rsplit(':')
        .next()
        .unwrap_or("")
        .chars()
        .filter(char::is_ascii_digit)
        .collect();
    digits
        .parse()
        .unwrap_or_else(|e| panic!("cannot read the count of `{line}`: {e}"))
}

fn check(profile: &str, measured_millions: f64, budget_millions: f64) {
    let n = instructions(profile);
    let millions = n as f64 / 1e6;
    eprintln!("{profile}: {millions:.2} M instructions (budget {budget_millions} M, measured {measured_millions} M when set)");
    assert!(
        millions <= budget_millions,
        "`friq train --profile {profile} --quiet` executed {millions:.2} M instructions, over its \
         budget of {budget_millions} M ({measured_millions} M when the budget was set)"
    );
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "budgets are for optimised builds: run ci/test.sh"
)]
fn mountain_car_reference_run() {
    check("reference", 16.18, 19.5);
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "budgets are for optimised builds: run ci/test.sh"
)]
fn acrobot_run() {
    check("acrobot", 74.09, 89.0);
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "budgets are for optimised builds: run ci/test.sh"
)]
fn cart_pole_run() {
    check("cartpole", 499.25, 591.0);
}
