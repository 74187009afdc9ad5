//! The `gym_mountain_car` profile through the command line: a model of Gymnasium's
//! MountainCar-v0 records its plant, runs and evaluates without the profile, and its controller
//! reaches Gymnasium's "solved" threshold (a mean return of at least −110 over 100 starts).

use crate::support::friq_text;

fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("friq-gym-cli-")
        .tempdir()
        .unwrap()
}

/// The value after `key` (`return: mean -102.02 …` → `-102.02` for `return: mean`).
fn after<'a>(text: &'a str, key: &str) -> &'a str {
    let at = text
        .find(key)
        .unwrap_or_else(|| panic!("no `{key}` in {text}"))
        + key.len();
    text[at..].split_whitespace().next().unwrap()
}

#[test]
fn a_gym_mountain_car_model_records_its_plant_and_solves_the_task() {
    let dir = scratch();
    let model = dir.path().join("gym.friq");
    let model = model.to_str().unwrap();
    let (ok, out, err) = friq_text(&[
        "train",
        "--quiet",
        "--profile",
        "gym_mountain_car",
        "--model-out",
        model,
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("summary: episodes=3000"), "{out}");
    let (ok, out, err) = friq_text(&["inspect", model]);
    assert!(ok, "{err}");
    assert!(
        out.contains(
            "plant: gym_mountain_car, quantizer grid, start [-0.5, 0.0], at most 200 steps"
        ),
        "{out}"
    );
    let (ok, out, err) = friq_text(&["run", model]);
    assert!(ok, "{err}");
    assert!(out.contains("outcome: goal"), "{out}");
    // Every step's reward is −1: the return is minus the steps.
    let steps: f64 = after(&out, "steps:").parse().unwrap();
    let total: f64 = after(&out, "total_reward:").parse().unwrap();
    assert_eq!(total, -steps);
    // friq's draws of Gymnasium's starts, and Gymnasium's own of seeds 0..99.
    for set in ["gym:100", "gym-seeds:100"] {
        let (ok, out, err) = friq_text(&["eval", model, "--starts", set]);
        assert!(ok, "{err}");
        assert!(
            out.contains("success rate: 1.0000 (100/100)"),
            "{set}: {out}"
        );
        let mean: f64 = after(&out, "return: mean").parse().unwrap();
        assert!(mean >= -110.0, "{set}: {out}");
    }
}

#[test]
fn an_external_plant_is_trained_by_a_program_not_by_friq_train() {
    let dir = scratch();
    let profile = dir.path().join("external.toml");
    let text =
        std::fs::read_to_string(crate::support::fixture("profiles/gym_mountain_car.toml")).unwrap();
    let table = text.find("[gym_mountain_car]").unwrap();
    let text = text[..table].replace(
        "environment = \"gym_mountain_car\"",
        "environment = \"external\"",
    );
    std::fs::write(&profile, text).unwrap();
    let (ok, _, err) = friq_text(&["train", "--config", profile.to_str().unwrap()]);
    assert!(!ok);
    assert!(err.contains("`environment`: `external`"), "{err}");
    assert!(err.contains("train_plant"), "{err}");
}
