//! The cart-pole and acrobot profiles: every built-in profile loads, and bad environment or
//! quantizer settings are errors naming the file, the line and the key.

#![allow(clippy::approx_constant)] // the C source's truncated π/4 and π/2 literals, on purpose

use friq_host::config::{EnvironmentKind, Profile, QuantizerKind, BUILTIN_PROFILES};
use friq_host::error::HostError;

fn text(name: &str) -> &'static str {
    BUILTIN_PROFILES.iter().find(|(n, _)| *n == name).unwrap().1
}

/// Parses `text` and returns the error as (line, message).
fn error(text: &str) -> (usize, String) {
    match Profile::parse(text, "test.toml") {
        Err(HostError::Config {
            file,
            line,
            message,
            ..
        }) => {
            assert_eq!(file, "test.toml");
            (line, message)
        }
        other => panic!("expected a config error, got {other:?}"),
    }
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.starts_with(needle)).unwrap() + 1
}

#[test]
fn builtin_benchmark_profiles_load() {
    let cp = Profile::builtin("cartpole").unwrap();
    assert_eq!(cp.environment, EnvironmentKind::CartPole);
    assert_eq!(cp.quantizer, QuantizerKind::CartPole);
    assert_eq!(cp.antecedents(), 5);
    assert_eq!(cp.actions().len(), 21);
    assert_eq!(cp.grid(0), [-1.0, 1.0]);
    assert_eq!(cp.grid(1), [-1.0, 0.0, 1.0]);
    assert_eq!(cp.state[2].steepness, 21.48591731740587);
    let ab = Profile::builtin("acrobot").unwrap();
    assert_eq!(ab.environment, EnvironmentKind::Acrobot);
    assert_eq!(ab.quantizer, QuantizerKind::Grid);
    assert_eq!(ab.actions(), [-1.0, 0.0, 1.0]);
    let e = 0.785398163397448;
    let g = ab.grid(2);
    assert_eq!(g, [-e, 0.0, e]);
    assert!(g[1].is_sign_positive(), "the middle value is −e + e = +0");
    for (name, _) in BUILTIN_PROFILES {
        let p = Profile::builtin(name).unwrap();
        // Every grid point and action has a term for humanized output.
        for (k, s) in p.state.iter().enumerate() {
            assert_eq!(
                s.terms.len(),
                p.grid(k).len(),
                "{name}: terms of {}",
                s.name
            );
        }
        assert_eq!(
            p.action.terms.len(),
            p.actions().len(),
            "{name}: action terms"
        );
    }
}

#[test]
fn a_plant_needs_its_own_table_and_only_it() {
    let cp = text("cartpole");
    let without = cp.replace("[cartpole]\n", "[unused_marker]\n");
    let without = without[..without.find("[unused_marker]").unwrap()].to_string()
        + &cp[cp.find("\n[cartpole_quantizer]\n").unwrap()..];
    let (_, m) = error(&without);
    assert!(m.contains("`cartpole` needs a [cartpole] table"), "{m}");

    let ab = text("acrobot");
    let extra = format!(
        "{ab}\n[cartpole]\n{}",
        &cp[cp.find("\n[cartpole]\n").unwrap() + 12..cp.find("\n[cartpole_quantizer]\n").unwrap()]
    );
    let (line, m) = error(&extra);
    assert!(
        m.contains("[cartpole] is given but `environment = \"acrobot\"`"),
        "{m}"
    );
    assert_eq!(line, line_of(&extra, "[cartpole]"));

    let three = ab.replacen(
        "[[state]]\nname = \"theta2_dot\"",
        "[[unused]]\nname = \"theta2_dot\"",
        1,
    );
    let three = three[..three.find("[[unused]]").unwrap()].to_string()
        + &three[three.find("[action]").unwrap()..];
    let three = three.replace("start = [0.0, 0.0, 0.0, 0.0]", "start = [0.0, 0.0, 0.0]");
    let (_, m) = error(&three);
    assert!(
        m.contains("acrobot has exactly 4 state dimensions, the profile gives 3"),
        "{m}"
    );
}

#[test]
fn bad_plant_constants_name_their_key() {
    let cp = text("cartpole").replace("tau = 0.02", "tau = -0.02");
    let (line, m) = error(&cp);
    assert!(m.contains("`cartpole.tau`"), "{m}");
    assert_eq!(line, line_of(&cp, "tau ="));
    let ab = text("acrobot").replace("substeps = 4", "substeps = 0");
    let (line, m) = error(&ab);
    assert!(m.contains("`acrobot.substeps`"), "{m}");
    assert_eq!(line, line_of(&ab, "substeps ="));
    let ab = text("acrobot").replace("dt = 0.05", "dt = 0.05\nwobble = 1.0");
    let (_, m) = error(&ab);
    assert!(m.contains("wobble"), "unknown keys are errors: {m}");
}

#[test]
fn the_quantizer_and_its_table_go_together() {
    let cp = text("cartpole");
    let no_table = cp[..cp.find("\n[cartpole_quantizer]\n").unwrap()].to_string();
    let (_, m) = error(&no_table);
    assert!(
        m.contains("`cartpole` needs a [cartpole_quantizer] table"),
        "{m}"
    );
    let grid = cp.replace("quantizer = \"cartpole\"", "quantizer = \"grid\"");
    let (_, m) = error(&grid);
    assert!(
        m.contains("[cartpole_quantizer] is given but `quantizer = \"grid\"`"),
        "{m}"
    );
    let bad = cp.replace("angle_step = 0.05235987755982988", "angle_step = 0.0");
    let (line, m) = error(&bad);
    assert!(m.contains("`cartpole_quantizer.angle_step`"), "{m}");
    assert_eq!(line, line_of(&bad, "angle_step ="));
    let unknown = cp.replace("quantizer = \"cartpole\"", "quantizer = \"octave\"");
    let (line, _) = error(&unknown);
    assert_eq!(line, line_of(&unknown, "quantizer ="));
}
