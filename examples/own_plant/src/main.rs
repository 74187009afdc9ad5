//! FRIQ-learning on a plant of your own: a trolley on a straight track, pushed left, not at all,
//! or right, that must come to rest at the platform at `position = 0.5` (within 0.1, slower than
//! 0.02).
//!
//! 1. implement [`Environment`] for the plant;
//! 2. describe its universes, observation grids and actions in a profile (`trolley.toml`, with
//!    `environment = "external"`);
//! 3. train with [`train_plant`] and export the kept rule base as a `.friq` model;
//! 4. load the model into a [`Controller`] (what a microcontroller runs) and drive the plant.
//!
//! `cargo run --release -p own-plant [MODEL.friq]` does all four; copy this folder to start
//! your own. `friq inspect MODEL.friq` shows the model (its plant is `external`: `friq run` and
//! `friq eval` cannot simulate it, this program does).

use friq_core::env::{Environment, Transition};
use friq_core::model::Controller;
use friq_host::config::Profile;
use friq_host::deploy::{export, ScalarType};
use friq_host::train::{train_plant, TrainOptions};

/// The trolley: position and velocity, the push changes the velocity by `ACCEL` a step.
#[derive(Clone, Debug, Default)]
struct Trolley {
    state: [f64; 2],
}

const ACCEL: f64 = 0.002;
const MAX_SPEED: f64 = 0.1;
const PLATFORM: f64 = 0.5;
/// The ends of the track: leaving it fails the episode.
const TRACK_END: f64 = 0.7;

impl Environment for Trolley {
    fn state_dims(&self) -> usize {
        2
    }

    fn reset(&mut self, start: &[f64]) -> friq_core::Result<()> {
        match *start {
            [x, v] if x.is_finite() && v.is_finite() => {
                self.state = [x, v];
                Ok(())
            }
            _ => Err(friq_core::Error::WrongDimensionCount {
                expected: 2,
                found: start.len().min(255) as u8,
            }),
        }
    }

    fn state(&self) -> &[f64] {
        &self.state
    }

    /// `push` is an action value of the profile: −1, 0 or +1.
    fn step(&mut self, push: f64) -> Transition {
        let [x, v] = self.state;
        let v = (v + ACCEL * push).clamp(-MAX_SPEED, MAX_SPEED);
        let x = x + v;
        self.state = [x, v];
        let parked = (x - PLATFORM).abs() < 0.1 && v.abs() < 0.02;
        let off = x.abs() > TRACK_END;
        Transition {
            // −1 a step: the fewer steps to the platform, the better; leaving the track costs more.
            reward: if off { -100.0 } else { -1.0 },
            done: parked || off,
            success: parked,
        }
    }
}

/// Where the demonstration drives from: the profile's start and one further left.
const STARTS: [[f64; 2]; 2] = [[0.0, 0.0], [-0.5, 0.0]];

/// Trains the trolley's controller and returns the model file (in `f32`, as a device runs it).
fn train() -> Result<Vec<u8>, friq_host::error::HostError> {
    let profile = Profile::parse(include_str!("../trolley.toml"), "trolley.toml")?;
    let mut plant = Trolley::default();
    let outcome = train_plant(&profile, &TrainOptions::default(), &mut plant, &mut |_| {})?;
    println!(
        "trained: {} episodes, {} rules kept",
        outcome.episodes.len(),
        outcome.kept_rules().len()
    );
    export(&profile, outcome.kept_rules(), ScalarType::F32, "trolley")
}

/// Drives the trolley from `start` with the model's greedy decisions: the steps it took to park,
/// or `None` if it did not within `max_steps`.
fn drive(model: &[u8], start: [f64; 2], max_steps: u32) -> Option<u32> {
    // 3 antecedents (2 states + the push), up to 512 rules, up to 16 levels per dimension.
    let mut controller: Box<Controller<f32, 3, 512, 16>> = Box::default();
    controller.load(model).ok()?;
    let mut plant = Trolley::default();
    plant.reset(&start).ok()?;
    for step in 1..=max_steps {
        let decision = controller.decide_f64(plant.state()).ok()?;
        let t = plant.step(f64::from(decision.value));
        if t.done {
            return t.success.then_some(step);
        }
    }
    None
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = train()?;
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "trolley.friq".into());
    std::fs::write(&path, &model)?;
    println!("wrote {path} ({} bytes)", model.len());
    for start in STARTS {
        match drive(&model, start, 200) {
            Some(steps) => println!("from {start:?}: parked in {steps} steps"),
            None => println!("from {start:?}: not parked"),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_exported_controller_parks_the_trolley() {
        let model = train().unwrap();
        for start in STARTS {
            let steps = drive(&model, start, 200);
            assert!(steps.is_some_and(|s| s < 100), "{start:?}: {steps:?}");
        }
    }
}
