//! k-means over rules for strategies 14–21: Lloyd's iterations from a seeded k-means++ start,
//! empty clusters dropped (as the framework's `'EmptyAction', 'drop'`). A rule's point is its
//! antecedents' VE positions and its q, each coordinate scaled to [0, 1] over the rules (in
//! raw units the q values, hundreds of times wider, would decide the clusters alone).

use super::{Context, Judge};
use crate::train::RuleRow;
use friq_core::rule::Provenance;
use rand_core::{RngCore, SeedableRng};

/// Most Lloyd iterations.
const MOST_ITERATIONS: usize = 100;

/// The points of `rules`: VE positions and q, min-max scaled per coordinate.
pub(crate) fn points(rules: &[RuleRow], judge: &dyn Judge) -> Vec<Vec<f64>> {
    let mut points: Vec<Vec<f64>> = rules
        .iter()
        .map(|r| {
            let mut p = judge.ve(r);
            p.push(r.q);
            p
        })
        .collect();
    let dims = points.first().map_or(0, Vec::len);
    for k in 0..dims {
        // A don't care (NaN) has no position: it sits at the middle of the normalised range.
        let column = points
            .iter()
            .filter_map(|p| p.get(k).copied())
            .filter(|x| !x.is_nan());
        let (lo, hi) = column.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
        let width = hi - lo;
        for p in &mut points {
            if let Some(x) = p.get_mut(k) {
                *x = if x.is_nan() {
                    0.5
                } else if width > 0.0 {
                    (*x - lo) / width
                } else {
                    0.0
                };
            }
        }
    }
    points
}

fn squared(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The index of the nearest centre (first of equals).
fn nearest(p: &[f64], centres: &[Vec<f64>]) -> usize {
    let mut best = (0, f64::INFINITY);
    for (c, centre) in centres.iter().enumerate() {
        let d = squared(p, centre);
        if d < best.1 {
            best = (c, d);
        }
    }
    best.0
}

/// A uniform draw from [0, 1).
fn unit(rng: &mut rand_pcg::Pcg64Mcg) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// k-means++ centres: the first uniformly, each next with probability ∝ squared distance.
fn seeds(points: &[Vec<f64>], k: usize, rng: &mut rand_pcg::Pcg64Mcg) -> Vec<Vec<f64>> {
    let n = points.len();
    let mut centres: Vec<Vec<f64>> = Vec::with_capacity(k);
    let first = (rng.next_u64() % n.max(1) as u64) as usize;
    centres.extend(points.get(first).cloned());
    while centres.len() < k.min(n) {
        let d: Vec<f64> = points
            .iter()
            .map(|p| {
                centres
                    .iter()
                    .map(|c| squared(p, c))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let total: f64 = d.iter().sum();
        if total <= 0.0 {
            break;
        }
        let mut r = unit(rng) * total;
        let mut pick = d.iter().rposition(|&x| x > 0.0).unwrap_or(0);
        for (i, &x) in d.iter().enumerate() {
            if r < x {
                pick = i;
                break;
            }
            r -= x;
        }
        centres.extend(points.get(pick).cloned());
    }
    centres
}

/// The clusters of `points` (as lists of point indices, in order; none empty) for `k` centres
/// seeded from `seed`.
pub(crate) fn clusters(points: &[Vec<f64>], k: usize, seed: u64) -> Vec<Vec<usize>> {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let mut centres = seeds(points, k, &mut rng);
    let mut labels: Vec<usize> = points.iter().map(|p| nearest(p, &centres)).collect();
    for _ in 0..MOST_ITERATIONS {
        for (c, centre) in centres.iter_mut().enumerate() {
            let members: Vec<&Vec<f64>> = points
                .iter()
                .zip(&labels)
                .filter(|(_, &l)| l == c)
                .map(|(p, _)| p)
                .collect();
            if members.is_empty() {
                continue;
            }
            for (k, x) in centre.iter_mut().enumerate() {
                *x = members.iter().filter_map(|p| p.get(k)).sum::<f64>() / members.len() as f64;
            }
        }
        let next: Vec<usize> = points.iter().map(|p| nearest(p, &centres)).collect();
        if next == labels {
            break;
        }
        labels = next;
    }
    (0..centres.len())
        .map(|c| {
            (0..points.len())
                .filter(|&i| labels.get(i) == Some(&c))
                .collect()
        })
        .filter(|m: &Vec<usize>| !m.is_empty())
        .collect()
}

/// The centroid rule of `members`: mean antecedents and q, the action snapped to the nearest
/// of the model's actions (a rule between two actions would be no expert's rule).
pub(crate) fn centroid(members: &[&RuleRow], ctx: &Context) -> RuleRow {
    let n = members.len().max(1) as f64;
    let d = members.first().map_or(0, |r| r.antecedents.len());
    // A don't care only where no member cares; elsewhere the mean of those that do.
    let dont_care = super::merged_dont_care(members);
    let mean = |k: usize| {
        let caring = members.iter().filter(|r| !r.dont_care.contains(k));
        let (sum, count) = caring
            .filter_map(|r| r.antecedents.get(k))
            .fold((0.0, 0usize), |(s, c), &x| (s + x, c + 1));
        if count == 0 {
            0.0
        } else {
            sum / count as f64
        }
    };
    let mut antecedents: Vec<f64> = (0..d).map(mean).collect();
    if let Some(a) = antecedents.last_mut() {
        let snapped = ctx
            .actions
            .iter()
            .copied()
            .min_by(|x, y| (x - *a).abs().total_cmp(&(y - *a).abs()));
        *a = snapped.unwrap_or(*a);
    }
    RuleRow {
        antecedents,
        dont_care,
        q: members.iter().map(|r| r.q).sum::<f64>() / n,
        provenance: Provenance::Learned,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::test_judge::{judge, rule};

    #[test]
    fn two_far_groups_are_two_clusters_for_any_seed_and_the_same_seed_gives_the_same() {
        let rules: Vec<RuleRow> = [0.0, 0.1, 0.2, 10.0, 10.1, 10.2]
            .iter()
            .map(|&x| rule(&[x, 0.0], -1.0))
            .collect();
        let p = points(&rules, &judge(|_| true));
        assert_eq!(p[5], [1.0, 0.0, 0.0]);
        for seed in 0..20 {
            let c = clusters(&p, 2, seed);
            let mut sorted = c.clone();
            sorted.sort();
            assert_eq!(sorted, [vec![0, 1, 2], vec![3, 4, 5]], "seed {seed}");
            assert_eq!(clusters(&p, 2, seed), c);
        }
        // As many clusters as points, at most: duplicates of one point make one cluster.
        assert_eq!(clusters(&p, 9, 1).len(), 6);
        assert_eq!(clusters(&vec![vec![1.0]; 4], 3, 1), [vec![0, 1, 2, 3]]);
    }

    #[test]
    fn a_centroid_has_the_mean_states_and_q_and_the_nearest_action() {
        let a = rule(&[0.0, 1.0, -1.0], -2.0);
        let b = rule(&[1.0, 3.0, 1.0], -4.0);
        let c = rule(&[2.0, 2.0, 1.0], -6.0);
        let ctx = Context {
            actions: vec![-1.0, 0.0, 1.0],
            ..Context::default()
        };
        let m = centroid(&[&a, &b, &c], &ctx);
        assert_eq!(m.antecedents, [1.0, 2.0, 0.0]);
        assert_eq!(m.q, -4.0);
        assert_eq!(centroid(&[&b, &c], &ctx).antecedents, [1.5, 2.5, 1.0]);
    }
}
