//! The closed loop: from the model's recorded start, up to its step limit, each observation
//! converted to the controller's scalar type as a sensor would give it, the greedy action's value
//! applied to the plant, the action sequence folded into a checksum as it goes.

use crate::plant::{Ctl, Plant, STATES};
use crate::scalar::S;
use friq_core::env::Environment;
use friq_core::Scalar;

/// FNV-1a over the action sequence, one action at a time (no buffer for the sequence): the
/// host's `friq_host::deploy::action_checksum`.
struct Fnv1a(u32);

impl Fnv1a {
    const NEW: Self = Self(0x811c_9dc5);

    fn push(&mut self, byte: u8) {
        self.0 ^= u32::from(byte);
        self.0 = self.0.wrapping_mul(0x0100_0193);
    }
}

/// What an episode gave.
pub struct Episode {
    /// Decisions taken.
    pub steps: u32,
    /// The plant ended the episode at its goal.
    pub success: bool,
    /// The plant ended the episode (at the goal or failing) before the step limit.
    pub ended: bool,
    /// FNV-1a of the action indices, one byte each.
    pub checksum: u32,
}

impl Episode {
    /// `goal`, `failure` or `timeout`, as the host's `GreedyRun::outcome`.
    pub fn outcome(&self) -> &'static [u8] {
        match (self.success, self.ended) {
            (true, _) => b"goal",
            (false, true) => b"failure",
            (false, false) => b"timeout",
        }
    }
}

/// Runs the plant (already reset to the start) for at most `max_steps` decisions of `c`; with
/// the harness each decision is timed and recorded by `timer`.
pub fn run(
    c: &Ctl,
    plant: &mut Plant,
    max_steps: u32,
    #[cfg(feature = "harness")] timer: &mut crate::harness::Timer,
) -> Episode {
    let mut e = Episode {
        steps: 0,
        success: false,
        ended: false,
        checksum: 0,
    };
    let mut checksum = Fnv1a::NEW;
    while e.steps < max_steps {
        let state = plant.state();
        let mut observation = [S::ZERO; STATES];
        for (o, &x) in observation.iter_mut().zip(state) {
            *o = S::from_f64(x);
        }
        #[cfg(feature = "harness")]
        let d = timer.decide(c, e.steps as usize, &observation, state);
        #[cfg(not(feature = "harness"))]
        let d = crate::decide(c, &observation);
        let Ok(d) = d else {
            crate::fail("a decision failed")
        };
        checksum.push(d.action as u8);
        #[cfg(feature = "harness")]
        timer.record(e.steps as usize, d.action as u8);
        e.steps += 1;
        let t = plant.step(d.value.to_f64());
        if t.done {
            e.success = t.success;
            e.ended = true;
            break;
        }
    }
    e.checksum = checksum.0;
    e
}
