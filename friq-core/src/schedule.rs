//! What changes from one training episode to the next, beyond the rule base: the exploration
//! rate of ε-greedy (a decay schedule) and the state an episode starts from (exploring starts).
//! Both draw from the run's seeded generator, so a seed gives the same run everywhere.

use crate::env::MAX_STATE_DIMS;
use crate::error::{Error, Result};
use rand_core::RngCore;

/// ε of episode `e` (1-based): `max(min, start · decay^(e−1))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpsilonSchedule {
    /// ε of the first episode, in [0, 1].
    pub start: f64,
    /// Factor per episode, in (0, 1] (1 keeps ε constant).
    pub decay: f64,
    /// The floor, in [0, 1].
    pub min: f64,
}

impl EpsilonSchedule {
    /// Checks every field's range.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let unit = |v: f64| (0.0..=1.0).contains(&v);
        let bad = |name, value| Err(Error::InvalidParameter { name, value });
        if !unit(self.start) {
            return bad("epsilon", self.start);
        }
        if !(self.decay > 0.0 && self.decay <= 1.0) {
            return bad("epsilon_decay", self.decay);
        }
        if !unit(self.min) {
            return bad("epsilon_min", self.min);
        }
        Ok(())
    }

    /// ε of episode `episode` (1-based; 0 counts as 1).
    ///
    /// ```
    /// use friq_core::schedule::EpsilonSchedule;
    /// let s = EpsilonSchedule { start: 0.5, decay: 0.5, min: 0.1 };
    /// assert_eq!(s.at(1), 0.5);
    /// assert_eq!(s.at(2), 0.25);
    /// assert_eq!(s.at(10), 0.1);
    /// ```
    pub fn at(&self, episode: u32) -> f64 {
        let e = episode.saturating_sub(1).min(i32::MAX as u32) as i32;
        let eps = self.start * libm::pow(self.decay, f64::from(e));
        if eps > self.min {
            eps
        } else {
            self.min
        }
    }
}

/// Where the episodes of a run start: the run's fixed start, or, with probability `share`, a
/// state drawn uniformly from a box (exploring starts).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StartSampler {
    low: [f64; MAX_STATE_DIMS],
    high: [f64; MAX_STATE_DIMS],
    dims: usize,
    share: f64,
}

impl Default for StartSampler {
    fn default() -> Self {
        Self::fixed()
    }
}

impl StartSampler {
    /// Every episode from the run's fixed start (no random number is drawn).
    pub const fn fixed() -> Self {
        Self {
            low: [0.0; MAX_STATE_DIMS],
            high: [0.0; MAX_STATE_DIMS],
            dims: 0,
            share: 0.0,
        }
    }

    /// With probability `share`, a start drawn uniformly from the box `low[k] ≤ x[k] ≤ high[k]`
    /// (a dimension with `low = high` keeps that value); otherwise the fixed start.
    ///
    /// # Errors
    /// [`Error::WrongDimensionCount`] for bounds of different lengths or more than
    /// [`MAX_STATE_DIMS`]; [`Error::InvalidParameter`] for a share outside [0, 1] or a bound that is
    /// not finite or a `low` above its `high`.
    pub fn uniform(low: &[f64], high: &[f64], share: f64) -> Result<Self> {
        if low.len() != high.len() || low.len() > MAX_STATE_DIMS {
            return Err(Error::WrongDimensionCount {
                expected: low.len().min(MAX_STATE_DIMS) as u8,
                found: high.len().min(255) as u8,
            });
        }
        if !(0.0..=1.0).contains(&share) {
            return Err(Error::InvalidParameter {
                name: "start_share",
                value: share,
            });
        }
        let mut s = Self::fixed();
        for (k, (&l, &h)) in low.iter().zip(high).enumerate() {
            if !(l.is_finite() && h.is_finite() && l <= h) {
                return Err(Error::InvalidParameter {
                    name: "start box",
                    value: if l.is_finite() { h } else { l },
                });
            }
            if let (Some(a), Some(b)) = (s.low.get_mut(k), s.high.get_mut(k)) {
                *a = l;
                *b = h;
            }
        }
        s.dims = low.len();
        s.share = share;
        Ok(s)
    }

    /// Whether any episode can start elsewhere than at the fixed start.
    pub fn explores(&self) -> bool {
        self.share > 0.0 && self.dims > 0
    }

    /// The start of the next episode, written to `out` (the fixed start's length): `fixed`, or a
    /// drawn state (see [`StartSampler::uniform`]).
    ///
    /// ```
    /// use friq_core::schedule::StartSampler;
    /// let mut rng = rand_pcg::Pcg64Mcg::new(7);
    /// let s = StartSampler::uniform(&[-0.6, 0.0], &[-0.4, 0.0], 1.0).unwrap();
    /// let mut out = [0.0; 2];
    /// s.next(&[-0.5, 0.0], &mut rng, &mut out);
    /// assert!((-0.6..=-0.4).contains(&out[0]) && out[1] == 0.0);
    /// ```
    pub fn next<R: RngCore>(&self, fixed: &[f64], rng: &mut R, out: &mut [f64]) {
        let drawn = self.explores()
            && fixed.len() == self.dims
            && (self.share >= 1.0 || unit_interval(rng) < self.share);
        for (k, (o, &f)) in out.iter_mut().zip(fixed).enumerate() {
            *o = match (drawn, self.low.get(k), self.high.get(k)) {
                (true, Some(&l), Some(&h)) if h > l => l + unit_interval(rng) * (h - l),
                (true, Some(&l), Some(_)) => l,
                _ => f,
            };
        }
    }
}

/// A uniform draw in [0, 1) with 53 random bits (as the ε-greedy policy draws).
fn unit_interval<R: RngCore>(rng: &mut R) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fixed_sampler_draws_nothing_and_keeps_the_start() {
        let mut rng = rand_pcg::Pcg64Mcg::new(1);
        let mut twin = rng.clone();
        let mut out = [9.0; 2];
        StartSampler::fixed().next(&[-0.5, 0.0], &mut rng, &mut out);
        assert_eq!(out, [-0.5, 0.0]);
        assert_eq!(rng.next_u64(), twin.next_u64());
    }

    #[test]
    fn a_share_mixes_fixed_and_drawn_starts() {
        let s = StartSampler::uniform(&[-1.2, -0.07], &[0.4, 0.07], 0.5).unwrap();
        let mut rng = rand_pcg::Pcg64Mcg::new(3);
        let (mut fixed, mut drawn) = (0, 0);
        for _ in 0..400 {
            let mut out = [0.0; 2];
            s.next(&[-0.5, 0.0], &mut rng, &mut out);
            if out == [-0.5, 0.0] {
                fixed += 1;
            } else {
                assert!((-1.2..=0.4).contains(&out[0]) && (-0.07..=0.07).contains(&out[1]));
                drawn += 1;
            }
        }
        assert!(fixed > 150 && drawn > 150, "{fixed} {drawn}");
    }

    #[test]
    fn bad_bounds_and_schedules_are_refused() {
        assert!(StartSampler::uniform(&[0.0], &[0.0, 1.0], 1.0).is_err());
        assert!(StartSampler::uniform(&[1.0], &[0.0], 1.0).is_err());
        assert!(StartSampler::uniform(&[0.0], &[1.0], 1.5).is_err());
        let s = EpsilonSchedule {
            start: 0.1,
            decay: 0.0,
            min: 0.0,
        };
        assert!(s.validate().is_err());
        assert!(EpsilonSchedule { decay: 0.9, ..s }.validate().is_ok());
    }
}
