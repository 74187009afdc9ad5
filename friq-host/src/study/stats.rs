//! Statistics of a sample of positive counts (episodes, rules): quantiles, and the percentile
//! bootstrap that gives every interval of `summary.md`.
//!
//! Why a percentile bootstrap and not Student's t: the counts are skewed (a few runs take ten
//! times the median), so the mean ± t·s/√n of 10 runs reached below zero episodes. A percentile
//! interval is made of values of the statistic on resamples of the data, so it lies inside the
//! data's range (never below the smallest count, hence never below 1 episode) and follows the
//! skew. It is also what works for the Kaplan–Meier median of [`super::survival`], which has no
//! simple variance. Its known weakness: with very few runs it is too narrow; below 2 runs none
//! is given.
//!
//! Determinism: the resamples come from [`BOOTSTRAP_SEED`] alone and are drawn as indices into
//! the *sorted* sample, so an interval is a function of the multiset of values: the same for
//! any `--jobs`, any order of the runs, and from `runs.csv` alone.

use rand_core::{RngCore, SeedableRng};

/// Resamples of every bootstrap interval (enough that the 2.5 % and 97.5 % points move by well
/// under one episode between seeds for the study's samples).
pub const RESAMPLES: usize = 2000;

/// Seed of every bootstrap interval (fixed: an interval depends on the data only).
pub const BOOTSTRAP_SEED: u64 = 0x0F51_0035;

/// Coverage of the intervals.
pub const LEVEL: f64 = 0.95;

/// Linear-interpolation quantile of sorted values (NaN if empty). Infinite values (a statistic
/// that was not reached) sort last and are returned as such.
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        1 => sorted[0],
        n => {
            let h = p * (n - 1) as f64;
            let lo = h.floor() as usize;
            let hi = (lo + 1).min(n - 1);
            let (a, b) = (sorted[lo], sorted[hi]);
            // `a == b` also covers two infinities, whose difference is NaN.
            if a == b {
                a
            } else {
                a + (h - lo as f64) * (b - a)
            }
        }
    }
}

/// The [`LEVEL`] percentile bootstrap interval of a statistic of `n` values: `stat` gets, per
/// resample, how many times each of the `n` values (in sorted order) was drawn, and returns the
/// statistic (`f64::INFINITY` for one that is not reached). `None` for fewer than 2 values.
pub fn percentile_interval(n: usize, mut stat: impl FnMut(&[u32]) -> f64) -> Option<(f64, f64)> {
    if n < 2 {
        return None;
    }
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(BOOTSTRAP_SEED);
    let mut counts = vec![0u32; n];
    let mut values = Vec::with_capacity(RESAMPLES);
    for _ in 0..RESAMPLES {
        counts.fill(0);
        for _ in 0..n {
            // Multiply-shift: an index in 0..n from 64 random bits, the same on every target.
            let i = ((u128::from(rng.next_u64()) * n as u128) >> 64) as usize;
            counts[i] += 1;
        }
        values.push(stat(&counts));
    }
    values.sort_by(f64::total_cmp);
    let tail = (1.0 - LEVEL) / 2.0;
    Some((quantile(&values, tail), quantile(&values, 1.0 - tail)))
}

/// Mean, median and bootstrap interval of the mean of a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Sample size.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// [`LEVEL`] percentile bootstrap interval of the mean (`None` for n < 2).
    pub interval: Option<(f64, f64)>,
}

/// The [`Sample`] of `values` (`None` if empty).
pub fn sample(values: &[f64]) -> Option<Sample> {
    if values.is_empty() {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let interval = percentile_interval(n, |counts| {
        let sum: f64 = sorted
            .iter()
            .zip(counts)
            .map(|(v, &c)| v * f64::from(c))
            .sum();
        sum / n as f64
    });
    Some(Sample {
        n,
        mean: sorted.iter().sum::<f64>() / n as f64,
        median: quantile(&sorted, 0.5),
        interval,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Episodes to convergence of the empty case, profile `paper`, 10 runs, seed 1 (the
    /// study's `runs.csv`): the sample whose Student-t interval of the mean was [−33.6, 275.8].
    const EMPTY_SEED_1: [f64; 10] = [62., 41., 35., 35., 733., 55., 51., 68., 24., 107.];

    #[test]
    fn the_empty_case_that_went_negative_stays_in_the_support() {
        let s = sample(&EMPTY_SEED_1).unwrap();
        assert_eq!((s.n, s.mean, s.median), (10, 121.1, 53.0));
        // The old interval: mean ± t(9)·s/√n.
        let var = EMPTY_SEED_1
            .iter()
            .map(|v| (v - s.mean).powi(2))
            .sum::<f64>()
            / 9.0;
        let old_low = s.mean - 2.262 * (var / 10.0).sqrt();
        assert!((old_low - -33.6).abs() < 0.05, "{old_low}");
        let (lo, hi) = s.interval.unwrap();
        assert!(lo >= 24.0 && hi <= 733.0, "[{lo}, {hi}]");
        assert!(lo < s.mean && s.mean < hi, "[{lo}, {hi}]");
    }

    #[test]
    fn intervals_are_deterministic_and_ignore_the_order_of_the_runs() {
        let mut reversed = EMPTY_SEED_1;
        reversed.reverse();
        let a = sample(&EMPTY_SEED_1).unwrap();
        assert_eq!(a, sample(&EMPTY_SEED_1).unwrap());
        assert_eq!(a, sample(&reversed).unwrap());
    }

    #[test]
    fn intervals_lie_within_the_range_of_the_data() {
        // A skewed sample of small counts: the t interval of its mean would reach below 1.
        let v = [1., 1., 1., 2., 1., 1., 40.];
        let (lo, hi) = sample(&v).unwrap().interval.unwrap();
        assert!((1.0..=40.0).contains(&lo) && (1.0..=40.0).contains(&hi) && lo <= hi);
        let constant = sample(&[7., 7., 7.]).unwrap();
        assert_eq!(constant.interval, Some((7.0, 7.0)));
        assert_eq!(sample(&[5.]).unwrap().interval, None);
        assert!(sample(&[]).is_none());
    }

    #[test]
    fn quantiles_interpolate_and_keep_infinities() {
        assert_eq!(quantile(&[1., 2., 3., 4.], 0.5), 2.5);
        assert_eq!(quantile(&[1., 2., 3., 4.], 0.25), 1.75);
        assert_eq!(quantile(&[1., f64::INFINITY], 0.5), f64::INFINITY);
        assert_eq!(
            quantile(&[1., f64::INFINITY, f64::INFINITY], 0.9),
            f64::INFINITY
        );
        assert!(quantile(&[], 0.5).is_nan());
    }
}
