//! Replay of an episode's recorded transitions, last to first, after the episode: the plants are
//! deterministic, so a transition stays true, and a backward sweep carries the goal's reward
//! along the whole path at once instead of one step further per episode.

use crate::error::Result;
use crate::five::WeightCache;
use crate::learner::{Experience, Known};
use crate::run::{Agent, Observer, StepRecord};
use crate::scalar::Scalar;

/// One recorded learning step: `(s, a)`, the reward, `(s', a')`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition<S, const D: usize> {
    /// `(s, a)`.
    pub prev: [S; D],
    /// The reward.
    pub reward: S,
    /// `(s', a')`.
    pub next: [S; D],
}

impl<S: Scalar, const D: usize> Default for Transition<S, D> {
    fn default() -> Self {
        Self {
            prev: [S::ZERO; D],
            reward: S::ZERO,
            next: [S::ZERO; D],
        }
    }
}

/// An [`Observer`] that records every step into a buffer (the first `buffer.len()` steps of an
/// episode) and passes it on to `inner`.
pub struct Recorder<'a, 'o, S, O, const D: usize> {
    inner: &'o mut O,
    buffer: &'a mut [Transition<S, D>],
    len: usize,
}

impl<'a, 'o, S, O, const D: usize> Recorder<'a, 'o, S, O, D> {
    /// An empty recording into `buffer`, forwarding to `inner`.
    pub fn new(inner: &'o mut O, buffer: &'a mut [Transition<S, D>]) -> Self {
        Self {
            inner,
            buffer,
            len: 0,
        }
    }

    /// Steps recorded.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Nothing recorded yet.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl<S: Scalar, O: Observer<S, D>, const D: usize> Observer<S, D> for Recorder<'_, '_, S, O, D> {
    fn step(&mut self, record: &StepRecord<'_, S, D>) {
        if let Some(slot) = self.buffer.get_mut(self.len) {
            *slot = Transition {
                prev: *record.prev,
                reward: S::from_f64(record.reward),
                next: *record.next,
            };
            self.len += 1;
        }
        self.inner.step(record);
    }

    fn weighted(&mut self, rule: usize) {
        self.inner.weighted(rule);
    }
}

/// Learns from `transitions` again, `sweeps` times, each from the last transition to the first.
///
/// # Errors
/// As [`crate::learner::Learner::update`].
pub fn replay_backward<S, C, const D: usize, const N: usize, const P: usize>(
    agent: &mut Agent<S, D, N, P, C>,
    transitions: &[Transition<S, D>],
    sweeps: u32,
) -> Result<()>
where
    S: Scalar,
    C: WeightCache<S>,
{
    for _ in 0..sweeps {
        for t in transitions.iter().rev() {
            agent.learner.update(
                &agent.space,
                &mut agent.rules,
                Experience {
                    prev: &t.prev,
                    reward: t.reward,
                    next: &t.next,
                },
                Known::default(),
            )?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learner::{Update, UpdateKind};

    #[derive(Default)]
    struct Count(usize);

    impl Observer<f64, 3> for Count {
        fn step(&mut self, _: &StepRecord<'_, f64, 3>) {
            self.0 += 1;
        }
    }

    #[test]
    fn a_recorder_keeps_the_first_steps_it_has_room_for_and_passes_every_step_on() {
        let update = Update {
            q_now: 0.0,
            q_next: 0.0,
            delta_q: 0.0,
            large: None,
            kind: UpdateKind::Exact(0),
        };
        let mut inner = Count::default();
        let mut buffer = [Transition::<f64, 3>::default(); 2];
        let mut recorder = Recorder::new(&mut inner, &mut buffer);
        for step in 1..=3u32 {
            let x = f64::from(step);
            recorder.step(&StepRecord {
                episode: 1,
                step,
                prev: &[x, 0.0, -1.0],
                next: &[x + 1.0, 0.0, 1.0],
                reward: -x,
                rules_before: 8,
                update: &update,
                q: &[],
            });
        }
        assert_eq!(recorder.len(), 2);
        assert_eq!(inner.0, 3);
        assert_eq!(buffer[1].prev, [2.0, 0.0, -1.0]);
        assert_eq!(buffer[1].reward, -2.0);
        assert_eq!(buffer[1].next, [3.0, 0.0, 1.0]);
    }
}
