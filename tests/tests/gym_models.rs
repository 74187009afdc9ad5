//! The CartPole-v1 and Acrobot-v1 controllers trained from Python on the real gymnasium
//! (`fixtures/models/gym-*-f32.friq`, written by `friq-py/examples/gymnasium_models.py`; see
//! docs/gymnasium.md) load into a device's controller of the least capacities the model names,
//! and decide there as the host's loader does.

use friq_core::model::Controller;
use friq_host::deploy;
use std::path::PathBuf;

fn bytes(name: &str) -> Vec<u8> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures/models")
        .join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Observations spread over `box_` (per dimension its range), `n` per dimension along a
/// diagonal sweep, with a few outside the box (the quantizer clamps them).
fn observations(box_: &[(f64, f64)], n: usize) -> Vec<Vec<f64>> {
    (0..n * n)
        .map(|i| {
            box_.iter()
                .enumerate()
                .map(|(k, &(lo, hi))| {
                    let t = ((i * (2 * k + 3)) % (n + 2)) as f64 / n as f64 - 0.1;
                    lo + (hi - lo) * t
                })
                .collect()
        })
        .collect()
}

/// Loads `name` into a `Controller<f32, D, N, P>` and compares every decision with the host's.
fn device_decides_as_the_host<const D: usize, const N: usize, const P: usize>(
    name: &str,
    box_: &[(f64, f64)],
) {
    let bytes = bytes(name);
    let host = deploy::load(&bytes, name).unwrap();
    assert_eq!(
        host.controller_alias(),
        format!("type Ctl = friq_core::model::Controller<f32, {D}, {N}, {P}>;"),
        "{name}"
    );
    assert_eq!(host.info.recorded.unwrap().plant.name(), "external");
    let mut device: Box<Controller<f32, D, N, P>> = Box::default();
    device.load(&bytes).unwrap();
    for x in observations(box_, 40) {
        let s: Vec<f32> = x.iter().map(|&v| v as f32).collect();
        assert_eq!(
            device.decide(&s).unwrap().action,
            host.decide_in_scalar(&x).unwrap(),
            "{name} at {x:?}"
        );
    }
}

#[test]
fn the_python_trained_cartpole_v1_controller_loads_on_a_device() {
    let box_ = [(-2.4, 2.4), (-2.0, 2.0), (-0.2095, 0.2095), (-3.0, 3.0)];
    device_decides_as_the_host::<5, 2048, 7>("gym-cartpole-v1-f32.friq", &box_);
}

#[test]
fn the_python_trained_acrobot_v1_controller_loads_on_a_device() {
    let box_ = [
        (-1.0, 1.0),
        (-1.0, 1.0),
        (-1.0, 1.0),
        (-1.0, 1.0),
        (-12.57, 12.57),
        (-28.27, 28.27),
    ];
    device_decides_as_the_host::<7, 2048, 4>("gym-acrobot-v1-f32.friq", &box_);
}
