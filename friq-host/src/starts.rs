//! Sets of start states: `friq eval --starts SET` and a profile's `run.eval_starts`.
//!
//! `grid:N1xN2…` (one count per state dimension, evenly over the plant's state box, ends
//! included), `random:K` (uniform over the box), `gym:K` (Gymnasium's start distribution),
//! `gym-seeds:K` (the starts Gymnasium's `reset(seed=s)` draws for `s` from the seed on),
//! `start` (the profile's start alone), the name of a CSV file with a header of the state
//! names and one start per row, or several of these joined by `+` (their starts one after the
//! other, e.g. `start+grid:5x3`).

mod gym_seeds;

use crate::error::HostError;
use rand_core::{RngCore, SeedableRng};
use std::path::{Path, PathBuf};

/// A set of starts, before it is generated.
#[derive(Clone, Debug, PartialEq)]
pub enum StartSet {
    /// The profile's (or model's) default start.
    Start,
    /// Evenly over the box, this many points per dimension.
    Grid(Vec<usize>),
    /// This many uniform draws over the box.
    Random(usize),
    /// This many draws from Gymnasium's start distribution.
    Gym(usize),
    /// The starts of Gymnasium's `reset(seed=s)` for this many seeds `s`, from the set's seed on
    /// (numpy's generator, in `starts/gym_seeds.rs`).
    GymSeeds(usize),
    /// Starts read from a CSV file.
    Csv(PathBuf),
    /// The starts of several sets, one after the other (`SET+SET…`).
    Union(Vec<StartSet>),
}

/// Most starts a set may have (a grid's product included).
pub const MOST_STARTS: usize = 1_000_000;

impl StartSet {
    /// Parses `text`; anything that is not one of the keywords names a CSV file.
    ///
    /// # Errors
    /// [`HostError::Usage`] naming `option` and the value: a count that is not a positive
    /// integer, or more than [`MOST_STARTS`] starts.
    ///
    /// ```
    /// use friq_host::starts::StartSet;
    /// assert_eq!(StartSet::parse("grid:21x15", "--starts").unwrap(), StartSet::Grid(vec![21, 15]));
    /// assert!(StartSet::parse("random:0", "--starts").is_err());
    /// ```
    pub fn parse(text: &str, option: &str) -> Result<Self, HostError> {
        let bad = |why: &str| HostError::Usage(format!("{option} `{text}`: {why}"));
        let count = |s: &str| -> Result<usize, HostError> {
            match s.parse::<usize>() {
                Ok(n) if (1..=MOST_STARTS).contains(&n) => Ok(n),
                _ => Err(bad(&format!(
                    "`{s}` is not a count from 1 to {MOST_STARTS}"
                ))),
            }
        };
        if text == "start" {
            return Ok(Self::Start);
        }
        if text.contains('+') {
            let parts = text
                .split('+')
                .map(|part| Self::parse(part, option))
                .collect::<Result<Vec<_>, _>>()?;
            return Ok(Self::Union(parts));
        }
        if let Some(rest) = text.strip_prefix("grid:") {
            let counts = rest.split('x').map(count).collect::<Result<Vec<_>, _>>()?;
            let total = counts
                .iter()
                .try_fold(1usize, |a, &n| a.checked_mul(n))
                .filter(|&t| t <= MOST_STARTS);
            if total.is_none() {
                return Err(bad(&format!("more than {MOST_STARTS} starts")));
            }
            return Ok(Self::Grid(counts));
        }
        if let Some(rest) = text.strip_prefix("random:") {
            return Ok(Self::Random(count(rest)?));
        }
        if let Some(rest) = text.strip_prefix("gym:") {
            return Ok(Self::Gym(count(rest)?));
        }
        if let Some(rest) = text.strip_prefix("gym-seeds:") {
            return Ok(Self::GymSeeds(count(rest)?));
        }
        if text.is_empty() {
            return Err(bad(
                "expected grid:N1xN2, random:K, gym:K, gym-seeds:K, start or a CSV file",
            ));
        }
        Ok(Self::Csv(PathBuf::from(text)))
    }
}

/// What a set is generated over: the plant's state names, box, Gymnasium box and default start.
#[derive(Clone, Debug, PartialEq)]
pub struct StartSpace {
    /// State names, the CSV header.
    pub names: Vec<String>,
    /// `(low, high)` per state dimension.
    pub state_box: Vec<(f64, f64)>,
    /// Gymnasium's start distribution, `(low, high)` per dimension.
    pub gym_box: Vec<(f64, f64)>,
    /// The default start.
    pub start: Vec<f64>,
}

impl StartSpace {
    /// The starts of `set` (random ones from `seed`), in a fixed order: a grid with its first
    /// dimension slowest.
    ///
    /// # Errors
    /// [`HostError::Usage`] for a grid whose count list does not match the state dimensions,
    /// [`HostError::Io`] or [`HostError::Config`] for a CSV file that cannot be read or parsed.
    pub fn generate(
        &self,
        set: &StartSet,
        seed: u64,
        option: &str,
    ) -> Result<Vec<Vec<f64>>, HostError> {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        match set {
            StartSet::Start => Ok(vec![self.start.clone()]),
            StartSet::Grid(counts) => {
                if counts.len() != self.names.len() {
                    return Err(HostError::Usage(format!(
                        "{option} grid:{}: {} counts for {} state dimensions ({})",
                        counts
                            .iter()
                            .map(usize::to_string)
                            .collect::<Vec<_>>()
                            .join("x"),
                        counts.len(),
                        self.names.len(),
                        self.names.join(", ")
                    )));
                }
                Ok(grid(&self.state_box, counts))
            }
            StartSet::Random(k) => Ok(draw(&self.state_box, *k, &mut rng)),
            StartSet::Gym(k) => Ok(draw(&self.gym_box, *k, &mut rng)),
            StartSet::GymSeeds(k) => Ok((0..*k as u64)
                .map(|i| gym_seeds::start(seed.wrapping_add(i), &self.gym_box))
                .collect()),
            StartSet::Csv(path) => read_csv(path, &self.names),
            StartSet::Union(sets) => {
                let mut all = Vec::new();
                for set in sets {
                    all.extend(self.generate(set, seed, option)?);
                }
                Ok(all)
            }
        }
    }
}

/// Evenly spaced points, both ends exactly included (one point: the middle).
fn linspace((lo, hi): (f64, f64), n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![lo + (hi - lo) / 2.0];
    }
    // `lo·(1 − t) + hi·t`, not `lo + (hi − lo)·t`: both ends exact.
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            lo * (1.0 - t) + hi * t
        })
        .collect()
}

fn grid(bounds: &[(f64, f64)], counts: &[usize]) -> Vec<Vec<f64>> {
    let axes: Vec<Vec<f64>> = bounds
        .iter()
        .zip(counts)
        .map(|(&b, &n)| linspace(b, n))
        .collect();
    let mut out = vec![Vec::new()];
    for axis in &axes {
        out = out
            .iter()
            .flat_map(|prefix| {
                axis.iter().map(move |&v| {
                    let mut p = prefix.clone();
                    p.push(v);
                    p
                })
            })
            .collect();
    }
    out
}

fn draw(bounds: &[(f64, f64)], k: usize, rng: &mut impl RngCore) -> Vec<Vec<f64>> {
    (0..k)
        .map(|_| {
            bounds
                .iter()
                .map(|&(lo, hi)| {
                    let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
                    if hi > lo {
                        lo + u * (hi - lo)
                    } else {
                        lo
                    }
                })
                .collect()
        })
        .collect()
}

/// A CSV of starts: a header of exactly the state names, then one start per row.
fn read_csv(path: &Path, names: &[String]) -> Result<Vec<Vec<f64>>, HostError> {
    let text = crate::input::read_text(path, crate::input::PROFILE)?;
    let file = path.display().to_string();
    let bad = |line: usize, message: String| HostError::Config {
        file: file.clone(),
        line,
        col: 1,
        message,
    };
    let mut lines = text.lines().enumerate();
    let header = lines.next().map(|(_, h)| h).unwrap_or("");
    let found: Vec<&str> = header.split(',').map(str::trim).collect();
    if found != names {
        return Err(bad(
            1,
            format!(
                "the header is `{header}`, expected the state names `{}`",
                names.join(",")
            ),
        ));
    }
    let mut starts = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let values: Vec<&str> = line.split(',').map(str::trim).collect();
        if values.len() != names.len() {
            return Err(bad(
                n + 1,
                format!("{} values, expected {}", values.len(), names.len()),
            ));
        }
        let row = values
            .iter()
            .zip(names)
            .map(|(v, name)| {
                v.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| bad(n + 1, format!("`{name}`: `{v}` is not a finite number")))
            })
            .collect::<Result<Vec<f64>, _>>()?;
        starts.push(row);
    }
    if starts.is_empty() {
        return Err(bad(1, "no starts after the header".into()));
    }
    Ok(starts)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn space() -> StartSpace {
        StartSpace {
            names: vec!["position".into(), "velocity".into()],
            state_box: vec![(-1.5, 0.45), (-0.07, 0.07)],
            gym_box: vec![(-0.6, -0.4), (0.0, 0.0)],
            start: vec![-0.5, 0.0],
        }
    }

    #[test]
    fn a_grid_covers_the_box_ends_included_first_dimension_slowest() {
        let g = space()
            .generate(&StartSet::Grid(vec![3, 2]), 0, "--starts")
            .unwrap();
        assert_eq!(g.len(), 6);
        assert_eq!(g[0], vec![-1.5, -0.07]);
        assert_eq!(g[1], vec![-1.5, 0.07]);
        assert_eq!(g[5], vec![0.45, 0.07]);
    }

    #[test]
    fn a_union_is_its_sets_one_after_the_other() {
        let set = StartSet::parse("start+grid:2x1", "--starts").unwrap();
        let all = space().generate(&set, 0, "--starts").unwrap();
        assert_eq!(all, vec![vec![-0.5, 0.0], vec![-1.5, 0.0], vec![0.45, 0.0]]);
    }

    #[test]
    fn gym_starts_lie_in_gymnasiums_range_and_a_seed_repeats_them() {
        let s = space();
        let a = s.generate(&StartSet::Gym(50), 4, "--starts").unwrap();
        assert!(a
            .iter()
            .all(|x| (-0.6..=-0.4).contains(&x[0]) && x[1] == 0.0));
        assert_eq!(a, s.generate(&StartSet::Gym(50), 4, "--starts").unwrap());
        assert_ne!(a, s.generate(&StartSet::Gym(50), 5, "--starts").unwrap());
    }

    #[test]
    fn bad_sets_name_the_option_and_the_value() {
        for bad in [
            "grid:0x3",
            "grid:3xa",
            "random:",
            "gym:-1",
            "",
            "grid:1000x1000x2",
        ] {
            let e = StartSet::parse(bad, "--starts").unwrap_err().to_string();
            assert!(e.contains(&format!("--starts `{bad}`")), "{e}");
        }
        let e = space()
            .generate(&StartSet::Grid(vec![3]), 0, "--starts")
            .unwrap_err()
            .to_string();
        assert!(e.contains("1 counts for 2 state dimensions"), "{e}");
        let e = StartSet::parse("start+gym:0", "--starts")
            .unwrap_err()
            .to_string();
        assert!(e.contains("--starts `gym:0`"), "{e}");
    }
}
