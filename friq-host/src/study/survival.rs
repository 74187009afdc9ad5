//! Episodes to an event (first success, convergence) with right-censoring: a run that never had
//! the event within `run.max_episodes` is censored at its last episode, not dropped. The
//! Kaplan–Meier estimate uses every run; its median has a percentile bootstrap interval
//! ([`super::stats`]) over the runs, censored ones included.

use super::stats::{percentile_interval, sample, Sample};

/// One run: the episode of the event, or the last episode seen without it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Observation {
    /// 1-based episode of the event, or of the last episode run when censored.
    pub time: u32,
    /// `true` for a censored run (no event within the cap). `false` sorts first, so that at
    /// the same time events come before censorings: see [`sorted`].
    pub censored: bool,
}

/// `obs` sorted by time, events before censorings at the same time (a run censored at episode
/// t was still at risk at t, as usual for Kaplan–Meier).
pub fn sorted(obs: &[Observation]) -> Vec<Observation> {
    let mut v = obs.to_vec();
    v.sort();
    v
}

/// A Kaplan–Meier survival curve: per event time, the fraction of runs still without the event
/// just after it.
#[derive(Clone, Debug, PartialEq)]
pub struct KaplanMeier {
    /// (event time, survival just after it), in increasing time.
    pub steps: Vec<(u32, f64)>,
}

/// Two survival values closer than this are equal (products of fractions are not exact).
const TOLERANCE: f64 = 1e-9;

impl KaplanMeier {
    /// The curve of `obs`.
    pub fn new(obs: &[Observation]) -> Self {
        let s = sorted(obs);
        Self::weighted(&s, &vec![1; s.len()])
    }

    /// The curve of `sorted` (as [`sorted`] returns) with run `i` counted `counts[i]` times (a
    /// bootstrap resample; `counts` has one entry per run).
    pub fn weighted(sorted: &[Observation], counts: &[u32]) -> Self {
        let mut at_risk: u64 = counts.iter().map(|&c| u64::from(c)).sum();
        let mut survival = 1.0;
        let mut steps = Vec::new();
        let mut i = 0;
        while i < sorted.len() {
            let t = sorted[i].time;
            let (mut events, mut left) = (0u64, 0u64);
            while i < sorted.len() && sorted[i].time == t {
                left += u64::from(counts[i]);
                if !sorted[i].censored {
                    events += u64::from(counts[i]);
                }
                i += 1;
            }
            if events > 0 {
                survival *= 1.0 - events as f64 / at_risk as f64;
                steps.push((t, survival));
            }
            at_risk -= left;
        }
        Self { steps }
    }

    /// The episode by which a fraction `p` of the runs had the event: the first event time where
    /// survival falls to 1 − p or below; where it equals 1 − p, the midpoint to the next event
    /// time (so that without censoring the median is the sample median). `None` if survival
    /// stays above 1 − p (more than 1 − p of the runs censored first).
    pub fn quantile(&self, p: f64) -> Option<f64> {
        let target = 1.0 - p;
        let j = self
            .steps
            .iter()
            .position(|&(_, s)| s <= target + TOLERANCE)?;
        let (t, s) = self.steps[j];
        match self.steps.get(j + 1) {
            Some(&(next, _)) if (s - target).abs() <= TOLERANCE => {
                Some((f64::from(t) + f64::from(next)) / 2.0)
            }
            _ => Some(f64::from(t)),
        }
    }
}

/// A configuration's episodes to an event, censoring included.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeToEvent {
    /// Runs.
    pub n: usize,
    /// Runs censored (no event within the episode cap).
    pub censored: usize,
    /// The latest episode observed (a median not reached lies beyond it).
    pub last: u32,
    /// Kaplan–Meier median (`None`: not reached, more than half the runs censored first).
    pub median: Option<f64>,
    /// Percentile bootstrap interval of the Kaplan–Meier median over the runs (`f64::INFINITY`
    /// where the resamples' median is not reached; `None` for fewer than 2 runs).
    pub interval: Option<(f64, f64)>,
    /// The runs that had the event alone: count, mean (with its interval), plain median. Biased
    /// low when runs are censored; given for comparison with the paper's means.
    pub uncensored: Option<Sample>,
}

/// The [`TimeToEvent`] of `obs` (`None` if empty).
pub fn time_to_event(obs: &[Observation]) -> Option<TimeToEvent> {
    let last = obs.iter().map(|o| o.time).max()?;
    let s = sorted(obs);
    let median = KaplanMeier::new(&s).quantile(0.5);
    let interval = percentile_interval(s.len(), |counts| {
        KaplanMeier::weighted(&s, counts)
            .quantile(0.5)
            .unwrap_or(f64::INFINITY)
    });
    let events: Vec<f64> = s
        .iter()
        .filter(|o| !o.censored)
        .map(|o| f64::from(o.time))
        .collect();
    Some(TimeToEvent {
        n: s.len(),
        censored: s.len() - events.len(),
        last,
        median,
        interval,
        uncensored: sample(&events),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(v: &[(u32, bool)]) -> Vec<Observation> {
        v.iter()
            .map(|&(time, censored)| Observation { time, censored })
            .collect()
    }

    /// 3, 5, 5, 5+, 8, 10+, 12, 12, 15+ (+: censored). By hand: at 3, 9 at risk, 1 event:
    /// S = 8/9; at 5, 8 at risk (5+ still is), 2 events: S = 8/9·6/8 = 2/3; at 8, 5 at risk:
    /// S = 2/3·4/5 = 8/15; at 12, 3 at risk (10+ left), 2 events: S = 8/15·1/3 = 8/45.
    /// Median: 12, the first time S ≤ 1/2; the plain median of the events alone is 6.5.
    #[test]
    fn kaplan_meier_with_ties_and_censoring() {
        let o = obs(&[
            (12, false),
            (5, true),
            (3, false),
            (15, true),
            (5, false),
            (8, false),
            (10, true),
            (5, false),
            (12, false),
        ]);
        let km = KaplanMeier::new(&o);
        let want = [(3, 8. / 9.), (5, 2. / 3.), (8, 8. / 15.), (12, 8. / 45.)];
        assert_eq!(km.steps.len(), want.len());
        for (&(t, s), &(wt, ws)) in km.steps.iter().zip(&want) {
            assert_eq!(t, wt);
            assert!((s - ws).abs() < 1e-12, "S({t}) = {s}, want {ws}");
        }
        assert_eq!(km.quantile(0.5), Some(12.0));
        assert_eq!(km.quantile(0.25), Some(5.0));
        assert_eq!(km.quantile(0.9), None);
        let t = time_to_event(&o).unwrap();
        assert_eq!((t.n, t.censored, t.last, t.median), (9, 3, 15, Some(12.0)));
        let u = t.uncensored.unwrap();
        assert_eq!((u.n, u.median), (6, 6.5));
    }

    #[test]
    fn without_censoring_the_median_is_the_sample_median() {
        let o = obs(&[(4, false), (1, false), (3, false), (2, false)]);
        assert_eq!(KaplanMeier::new(&o).quantile(0.5), Some(2.5));
        let o = obs(&[(4, false), (1, false), (3, false)]);
        assert_eq!(KaplanMeier::new(&o).quantile(0.5), Some(3.0));
    }

    #[test]
    fn a_median_hidden_by_censoring_is_not_reached() {
        // Two of three runs censored at the cap: S stays at 2/3.
        let o = obs(&[(7, false), (999, true), (999, true)]);
        let t = time_to_event(&o).unwrap();
        assert_eq!((t.median, t.censored, t.last), (None, 2, 999));
        let (lo, hi) = t.interval.unwrap();
        // Resamples drawing the event run twice or more have median 7, the others none.
        assert!(lo == 7.0 && hi == f64::INFINITY, "[{lo}, {hi}]");
    }

    #[test]
    fn the_interval_of_the_median_is_deterministic_and_inside_the_support() {
        let o = obs(&[
            (62, false),
            (41, false),
            (35, false),
            (35, false),
            (999, true),
            (55, false),
            (51, false),
            (68, false),
            (24, false),
            (107, false),
        ]);
        let t = time_to_event(&o).unwrap();
        let (lo, hi) = t.interval.unwrap();
        assert!(24.0 <= lo && lo <= t.median.unwrap() && t.median.unwrap() <= hi);
        assert!(hi <= 999.0 || hi == f64::INFINITY);
        let mut r = o.clone();
        r.reverse();
        assert_eq!(t, time_to_event(&r).unwrap());
        assert!(time_to_event(&[]).is_none());
    }
}
