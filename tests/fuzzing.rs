//! Entry points of the fuzz targets (`fuzz/fuzz_targets/*.rs`), shared with the stable test that
//! replays the seed corpus in `fixtures/fuzz/<target>/` (`tests/tests/fuzz_corpus.rs`), so both run
//! exactly the same code.
//!
//! Each entry point takes arbitrary bytes, must never panic on its own account and never loop
//! without bound; errors of the code under test are expected outcomes. Where an invariant must
//! hold it is checked with `assert!`, so a violation is a crash the fuzzer reports.
//!
//! | target | entry point | what it drives |
//! |---|---|---|
//! | `config_parse` | [`config_parse`] | [`Profile::parse`], then the profile's agent, quantizer and plant |
//! | `expert_parse` | [`expert_parse`] | [`ExpertFile::parse`] against the built-in `paper` profile, then the merge |
//! | `five_eval` | [`five_eval`] | FIVE conclusion, weights, action values and greedy action, cached and uncached |
//! | `learn` | [`learn`] | the learner's update on arbitrary observations, and short construction runs |

use friq_core::env::{Environment, Quantizer, Transition};
use friq_core::five::{self, Five, Weighting};
use friq_core::learner::{Experience, Grid, Known, Learner, LearnerConfig, UpdateMode};
use friq_core::policy::Policy;
use friq_core::rule::{DontCare, Provenance, Rule};
use friq_core::rulebase::RuleBase;
use friq_core::run::{construct, run_episode, Agent, ConstructConfig, Plant, StopCriterion};
use friq_core::space::{PowerMode, Shepard, Space};
use friq_core::universe::{ScalingPoint, Universe};
use friq_host::cache::StateWeightCache;
use friq_host::config::Profile;
use friq_host::expert::{ExpertFile, DEFAULT_ETA};
use friq_host::setup;
use rand_core::SeedableRng;
use std::sync::OnceLock;

/// A fuzz entry point.
pub type Entry = fn(&[u8]);

/// The names of the fuzz targets, each with its entry point (what the corpus test replays).
pub const TARGETS: &[(&str, Entry)] = &[
    ("config_parse", config_parse),
    ("expert_parse", expert_parse),
    ("five_eval", five_eval),
    ("learn", learn),
    ("model_decode", model_decode),
];

/// Reads structured values from fuzz bytes; past the end every read yields zero.
#[derive(Clone, Debug)]
pub struct Input<'a> {
    data: &'a [u8],
}

impl<'a> Input<'a> {
    /// Reads from `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Self { data }
    }

    /// Whether every byte has been read.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// One byte.
    pub fn u8(&mut self) -> u8 {
        match self.data.split_first() {
            Some((&b, rest)) => {
                self.data = rest;
                b
            }
            None => 0,
        }
    }

    /// A little-endian `u64` of up to eight bytes.
    pub fn u64(&mut self) -> u64 {
        let mut v = 0u64;
        for k in 0..8 {
            v |= u64::from(self.u8()) << (8 * k);
        }
        v
    }

    /// A value in `lo..=hi`.
    pub fn range(&mut self, lo: usize, hi: usize) -> usize {
        let span = hi.saturating_sub(lo).saturating_add(1);
        lo + usize::from(self.u8()) % span.max(1)
    }

    /// A boolean.
    pub fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }

    /// Any `f64`, NaN, ±∞ and subnormals included: raw bits most of the time, otherwise one of
    /// the edge values.
    pub fn any_f64(&mut self) -> f64 {
        const EDGES: [f64; 12] = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::MAX,
            f64::MIN,
        ];
        let tag = self.u8();
        if tag < 0x80 {
            EDGES
                .get(usize::from(tag) % EDGES.len())
                .copied()
                .unwrap_or(0.0)
        } else {
            f64::from_bits(self.u64())
        }
    }

    /// A "tame" value in `[lo, hi]` (one byte of resolution).
    pub fn tame(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * f64::from(self.u8()) / 255.0
    }
}

/// `config_parse`: the bytes (lossily as UTF-8) as a profile; a profile that parses must also
/// yield its agent, quantizer and plant or a [`friq_host::error::HostError`].
pub fn config_parse(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let Ok(profile) = Profile::parse(&text, "fuzz") else {
        return;
    };
    match profile.antecedents() {
        3 => {
            let _ = setup::agent::<3>(&profile, &setup::corner_rules::<3>(&profile));
        }
        5 => {
            let _ = setup::agent::<5>(&profile, &setup::corner_rules::<5>(&profile));
        }
        _ => {}
    }
    let _ = setup::quantizer(&profile);
    let _ = setup::plant(&profile);
}

fn paper_profile() -> Option<&'static Profile> {
    static PAPER: OnceLock<Option<Profile>> = OnceLock::new();
    PAPER
        .get_or_init(|| Profile::builtin("paper").ok())
        .as_ref()
}

/// `expert_parse`: the bytes (lossily as UTF-8) as an expert-rule file for the built-in `paper`
/// profile; a file that parses must merge with the corner rules at the default η.
pub fn expert_parse(data: &[u8]) {
    let Some(profile) = paper_profile() else {
        panic!("the built-in paper profile does not load");
    };
    let text = String::from_utf8_lossy(data);
    if let Ok(file) = ExpertFile::parse(&text, "fuzz", profile) {
        assert!(
            !file.rules.is_empty(),
            "an expert file parsed without rules"
        );
        if let Ok((rows, summary)) = file.merged(profile, DEFAULT_ETA) {
            assert_eq!(rows.len(), summary.total(), "merge summary disagrees");
        }
    }
}

/// Universe capacity of the fuzzed spaces.
const FP: usize = 48;
/// Rule capacity of the fuzzed rule bases.
const FN: usize = 64;

/// A space of two states and the action, from the input: `tame` keeps every parameter where the
/// FIVE results must be finite (steps and slopes in [1e-3, 10], so no weight overflows).
fn fuzz_space(input: &mut Input<'_>, tame: bool) -> Option<Space<f64, 3, FP>> {
    let mut universes = Vec::with_capacity(3);
    for dim in 0..3u8 {
        let n = input.range(if tame { 2 } else { 0 }, FP + 1);
        let step = if tame {
            input.tame(1e-3, 1.0)
        } else {
            input.any_f64()
        };
        let mut scaling = Vec::new();
        let points = input.range(0, 4);
        let half = (n as f64 - 1.0) * step / 2.0;
        for k in 0..points {
            let (point, left, right) = if tame {
                (
                    -half + 2.0 * half * (k as f64 + input.tame(0.0, 0.9)) / points as f64,
                    input.tame(1e-3, 10.0),
                    input.tame(1e-3, 10.0),
                )
            } else {
                (input.any_f64(), input.any_f64(), input.any_f64())
            };
            scaling.push(ScalingPoint { point, left, right });
        }
        universes.push(Universe::<f64, FP>::generate(n, step, &scaling, dim).ok()?);
    }
    let action_universe = universes.last()?;
    let mut actions = Vec::new();
    for _ in 0..input.range(if tame { 1 } else { 0 }, 5) {
        let a = if tame || input.bool() {
            let pts = action_universe.points();
            pts.get(input.range(0, pts.len().saturating_sub(1)))
                .copied()
                .unwrap_or(0.0)
        } else {
            input.any_f64()
        };
        if !actions.contains(&a) {
            actions.push(a);
        }
    }
    let power = u32::from(input.u8() % 8);
    let mode = if input.bool() {
        PowerMode::Exact
    } else {
        PowerMode::Multiplied
    };
    let universes: [Universe<f64, FP>; 3] = universes.try_into().ok()?;
    Space::new(universes, &actions, Shepard { power, mode }).ok()
}

/// An antecedent vector: on universe points (tame) or arbitrary values.
fn fuzz_point(input: &mut Input<'_>, space: &Space<f64, 3, FP>, tame: bool) -> [f64; 3] {
    let mut x = [0.0; 3];
    for (k, slot) in x.iter_mut().enumerate() {
        let pts = space.universe(k).map(|u| u.points()).unwrap_or(&[]);
        *slot = if k == 2 && (tame || input.bool()) {
            let acts = space.actions();
            acts.get(input.range(0, acts.len().saturating_sub(1)))
                .copied()
                .unwrap_or(0.0)
        } else if tame || input.bool() {
            let i = input.range(0, pts.len().saturating_sub(1));
            let base = pts.get(i).copied().unwrap_or(0.0);
            // Sometimes nudged off the point (still inside the universe's span).
            if input.u8() < 64 {
                let next = pts.get(i + 1).copied().unwrap_or(base);
                base + (next - base) * input.tame(0.0, 1.0)
            } else {
                base
            }
        } else {
            input.any_f64()
        };
    }
    x
}

fn same_bits(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits()
}

/// `five_eval`: a rule base on a fuzzed space (some rules with don't-care antecedents), then queries through every FIVE entry point,
/// checking that cached and uncached results agree bit for bit, that exact hits return the rule's
/// q, that the greedy action is the argmax of the action values and — for tame inputs — that the
/// results are finite, the conclusion lies within [min q, max q] and the weights sum to one.
pub fn five_eval(data: &[u8]) {
    let mut input = Input::new(data);
    let tame = input.bool();
    let Some(space) = fuzz_space(&mut input, tame) else {
        return;
    };
    let mut rules: Box<RuleBase<f64, 3, FN>> = Box::default();
    let mut cache = StateWeightCache::<f64>::default();
    let mut out = vec![0.0; FN];
    let mut values = vec![0.0; space.actions().len()];
    let mut cached_values = vec![0.0; space.actions().len()];
    // Rounds of "add some rules, ask some questions", so the cache sees a growing rule base.
    for _round in 0..input.range(1, 4) {
        for _ in 0..input.range(0, 24) {
            let antecedents = fuzz_point(&mut input, &space, tame);
            let q = if tame {
                input.tame(-1e6, 1e6)
            } else {
                input.any_f64()
            };
            let provenance = if input.bool() {
                Provenance::Expert(rules.len() as u16)
            } else {
                Provenance::Learned
            };
            // One rule in sixteen with a don't-care set, the action's bit and one past the last
            // antecedent included (refused).
            let bits = input.u8();
            let dont_care = if bits & 0xf0 == 0xf0 {
                DontCare::from_bits(bits & 0x0f)
            } else {
                DontCare::NONE
            };
            let before = rules.len();
            match rules.push_dont_care(
                &space,
                Rule {
                    antecedents,
                    q,
                    provenance,
                },
                dont_care,
            ) {
                Ok(id) => assert_eq!(id, before, "push returned a wrong index"),
                Err(_) => assert_eq!(rules.len(), before, "a refused push changed the rules"),
            }
            assert!(rules.len() <= FN, "rule base beyond its capacity");
        }
        let (qmin, qmax) = rules
            .q()
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &q| {
                (lo.min(q), hi.max(q))
            });
        let slack = 1e-9 * qmin.abs().max(qmax.abs()).max(1.0);
        for _ in 0..input.range(1, 6) {
            let x = fuzz_point(&mut input, &space, tame);
            let five = Five::new(&space, &rules);
            let c = five.conclusion(&x);
            if let Ok(c) = c {
                if let Some(h) = c.hit {
                    let q = rules.q().get(h).copied();
                    assert!(
                        q.is_some_and(|q| same_bits(q, c.value)),
                        "exact hit {h} returned {} instead of its q {q:?}",
                        c.value
                    );
                }
                if tame {
                    assert!(c.value.is_finite(), "conclusion {} at {x:?}", c.value);
                    assert!(
                        c.value >= qmin - slack && c.value <= qmax + slack,
                        "conclusion {} outside [{qmin}, {qmax}]",
                        c.value
                    );
                }
                if let Ok(located) = space.locate(&x) {
                    let cc = five.with_cache(&mut cache).conclusion(&located);
                    assert!(
                        cc.is_ok_and(|cc| cc.hit == c.hit && same_bits(cc.value, c.value)),
                        "cached conclusion {cc:?} differs from {c:?}"
                    );
                }
            }
            match five.weights(&x, &mut out) {
                Ok(Weighting::Hit(h)) => assert!(h < rules.len(), "hit {h} beyond the rules"),
                Ok(Weighting::Spread) => {
                    let w = out.get(..rules.len()).unwrap_or(&[]);
                    if tame {
                        assert!(
                            w.iter().all(|&w| w.is_finite() && w >= 0.0),
                            "weights {w:?}"
                        );
                        let sum: f64 = w.iter().sum();
                        assert!((sum - 1.0).abs() < 1e-9, "weights sum to {sum}");
                    }
                }
                Err(_) => {}
            }
            let state = [x[0], x[1]];
            let plain = five.action_values(&state, &mut values);
            let memo = five
                .with_cache(&mut cache)
                .action_values(&state, &mut cached_values);
            assert_eq!(plain.is_ok(), memo.is_ok(), "{plain:?} vs {memo:?}");
            if plain.is_ok() {
                for (a, (&v, &m)) in values.iter().zip(&cached_values).enumerate() {
                    assert!(same_bits(v, m), "action {a}: {v} uncached, {m} cached");
                    let at = [x[0], x[1], space.actions().get(a).copied().unwrap_or(0.0)];
                    if let Ok(c) = five.conclusion(&at) {
                        assert!(
                            same_bits(c.value, v),
                            "action {a}: action value {v}, conclusion {}",
                            c.value
                        );
                    }
                    if tame {
                        assert!(v.is_finite(), "action value {v}");
                    }
                }
                let g = five::argmax(&values);
                let best = five.best_action(&state);
                let best_cached = five.with_cache(&mut cache).best_action(&state);
                for b in [best, best_cached] {
                    assert!(
                        b.is_ok_and(|b| b.action == g.action && same_bits(b.value, g.value)),
                        "best action {b:?}, argmax {g:?}"
                    );
                }
            }
        }
        if input.u8() == 0xff {
            rules.clear();
        }
    }
}

/// Rule capacity of the learning runs (small, so capacity is reached).
const LN: usize = 16;

/// A plant whose every state and reward comes from the fuzz input (bounded: it ends the episode
/// when the input runs out).
struct BytePlant<'a, 'b> {
    input: &'b mut Input<'a>,
    state: [f64; 2],
    tame: bool,
    ranges: [(f64, f64); 2],
}

impl Environment for BytePlant<'_, '_> {
    fn state_dims(&self) -> usize {
        2
    }

    fn reset(&mut self, start: &[f64]) -> friq_core::Result<()> {
        for (s, &x) in self.state.iter_mut().zip(start) {
            *s = x;
        }
        Ok(())
    }

    fn state(&self) -> &[f64] {
        &self.state
    }

    fn step(&mut self, _action: f64) -> Transition {
        for (s, &(lo, hi)) in self.state.iter_mut().zip(&self.ranges) {
            *s = if self.tame {
                self.input.tame(lo, hi)
            } else {
                self.input.any_f64()
            };
        }
        let reward = if self.tame {
            self.input.tame(-10.0, 10.0)
        } else {
            self.input.any_f64()
        };
        let end = self.input.is_empty() || self.input.u8() < 8;
        Transition {
            reward,
            done: end,
            success: end && reward > 0.0,
        }
    }
}

/// Passes states through unchanged (the plant already produces universe values).
struct Identity;

impl Quantizer for Identity {
    fn quantize(&self, state: &[f64], out: &mut [f64]) -> friq_core::Result<()> {
        for (o, &s) in out.iter_mut().zip(state) {
            *o = s;
        }
        Ok(())
    }
}

fn check_grids(learner: &Learner<f64, 3, FP>) {
    for (k, g) in learner.grids().iter().enumerate() {
        assert!(
            g.values().windows(2).all(|w| matches!(w, [a, b] if a < b)),
            "grid {k} is not sorted and unique: {:?}",
            g.values()
        );
    }
}

/// `learn`: a learner with fuzzed parameters, capacity and grids, updated on arbitrary
/// observations (NaN, ±∞ and subnormals included), then — if the input asks — a short
/// construction run on a plant fed by the input. Errors are expected; the rule base must never
/// exceed the learner's capacity or its own, and the grids must stay sorted and unique.
pub fn learn(data: &[u8]) {
    let mut input = Input::new(data);
    let tame = input.bool();
    let Some(space) = fuzz_space(&mut input, tame) else {
        return;
    };
    let config = LearnerConfig {
        alpha: if tame {
            input.tame(0.01, 1.0)
        } else {
            input.any_f64()
        },
        gamma: if tame {
            input.tame(0.0, 1.0)
        } else {
            input.any_f64()
        },
        insert_above: if tame {
            input.tame(0.0, 10.0)
        } else {
            input.any_f64()
        },
        insert_below: if tame {
            input.tame(-10.0, 0.0)
        } else {
            input.any_f64()
        },
        weight_threshold: if tame {
            input.tame(0.0, 0.99)
        } else {
            input.any_f64()
        },
        exclude_newest: input.bool(),
        mode: if input.bool() {
            UpdateMode::Paper
        } else {
            UpdateMode::Reference
        },
        capacity: input.range(0, LN + 8),
    };
    let mut grids = Vec::with_capacity(3);
    for k in 0..3u8 {
        let values: Vec<f64> = if k == 2 {
            space.actions().to_vec()
        } else {
            let pts = space
                .universe(usize::from(k))
                .map(|u| u.points())
                .unwrap_or(&[]);
            let n = input.range(1, 6);
            let mut v: Vec<f64> = (0..n)
                .map(|_| {
                    if tame || input.bool() {
                        pts.get(input.range(0, pts.len().saturating_sub(1)))
                            .copied()
                            .unwrap_or(0.0)
                    } else {
                        input.any_f64()
                    }
                })
                .collect();
            if input.bool() {
                v.sort_by(f64::total_cmp);
                v.dedup();
            }
            v
        };
        let epsilon = if tame {
            input.tame(1e-4, 0.5)
        } else {
            input.any_f64()
        };
        match Grid::<f64, FP>::new(&values, epsilon, k) {
            Ok(g) => grids.push(g),
            Err(_) => return,
        }
    }
    let Ok(grids) = <[Grid<f64, FP>; 3]>::try_from(grids) else {
        return;
    };
    let Ok(learner) = Learner::new(config, grids) else {
        return;
    };
    let capacity = config.capacity.min(LN);
    let mut agent: Box<Agent<f64, 3, LN, FP, StateWeightCache<f64>>> = Box::new(Agent::new(
        space,
        learner,
        match input.u8() % 3 {
            0 => Policy::Greedy,
            1 => Policy::EpsilonGreedy {
                epsilon: if tame {
                    input.tame(0.0, 1.0)
                } else {
                    input.any_f64()
                },
            },
            _ => Policy::Heuristic,
        },
        StateWeightCache::default(),
    ));
    for k in 0..input.range(0, 8) {
        let antecedents = fuzz_point(&mut input, &agent.space, tame);
        let q = input.tame(-100.0, 100.0);
        let _ = agent.rules.push(
            &agent.space,
            Rule {
                antecedents,
                q,
                provenance: Provenance::Expert(k as u16),
            },
        );
    }
    let seeded = agent.rules.len();
    let limit = capacity.max(seeded);
    // Direct updates on arbitrary observations.
    for _ in 0..input.range(0, 32) {
        let prev = fuzz_point(&mut input, &agent.space, tame);
        let next = fuzz_point(&mut input, &agent.space, tame);
        let reward = if tame {
            input.tame(-10.0, 10.0)
        } else {
            input.any_f64()
        };
        let q_next = if input.bool() {
            Some(input.any_f64())
        } else {
            None
        };
        let a = &mut *agent;
        let before = a.rules.len();
        let t = Experience {
            prev: &prev,
            reward,
            next: &next,
        };
        let known = match q_next {
            Some(q) => Known::default().q_next(q),
            None => Known::default(),
        };
        let result = if input.bool() {
            a.learner.update(&a.space, &mut a.rules, t, known)
        } else {
            a.learner
                .update_with(&a.space, &mut a.rules, t, known, &mut a.cache, |_| {})
        };
        assert!(
            a.rules.len() <= limit && a.rules.len() <= before + 1,
            "{} rules after an update from {before} (capacity {capacity}): {result:?}",
            a.rules.len()
        );
        check_grids(&a.learner);
    }
    // A short construction run on a plant fed by the remaining input.
    if input.bool() {
        let ranges = [0usize, 1].map(|k| {
            agent
                .space
                .universe(k)
                .map_or((0.0, 0.0), |u| (u.min(), u.max()))
        });
        let start = [
            input.tame(ranges[0].0, ranges[0].1),
            input.tame(ranges[1].0, ranges[1].1),
        ];
        let mut rng = rand_pcg::Pcg64::seed_from_u64(input.u64());
        let config = ConstructConfig {
            max_steps: input.range(1, 64) as u32,
            max_episodes: input.range(1, 3) as u32,
            stop: StopCriterion::frirl(input.any_f64(), input.any_f64()),
        };
        let one_episode = input.bool();
        let mut plant = BytePlant {
            input: &mut input,
            state: [0.0; 2],
            tame,
            ranges,
        };
        if one_episode {
            let _ = run_episode(
                &mut *agent,
                Plant {
                    env: &mut plant,
                    quantizer: &Identity,
                    start: &start,
                },
                config.max_steps,
                1,
                &mut rng,
                &mut (),
            );
        } else {
            let _ = construct(
                &mut *agent,
                Plant {
                    env: &mut plant,
                    quantizer: &Identity,
                    start: &start,
                },
                &config,
                &mut rng,
                &mut (),
                |_| {},
            );
        }
        assert!(
            agent.rules.len() <= limit,
            "{} rules after a run (capacity {capacity})",
            agent.rules.len()
        );
        check_grids(&agent.learner);
    }
}

/// `model_decode`: the bytes as a `.friq` model file, for every scalar kind the host loads. With
/// the first byte odd, the rest is first *sealed*: its length field and CRC trailer are rewritten
/// to match, so the fuzzer reaches the decoder behind the checksum instead of stopping at it.
/// Every input must be accepted or rejected with a [`friq_host::error::HostError`]; an accepted
/// model must answer a decision at its first observation grid point without panicking.
pub fn model_decode(data: &[u8]) {
    use friq_core::model::{crc32, FIXED_HEADER, TRAILER};
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let mut bytes = rest.to_vec();
    if mode & 1 == 1 && bytes.len() >= FIXED_HEADER + TRAILER {
        let len = bytes.len() as u32;
        bytes[9..13].copy_from_slice(&len.to_le_bytes());
        let body = bytes.len() - TRAILER;
        let crc = crc32(&bytes[..body]);
        bytes[body..].copy_from_slice(&crc.to_le_bytes());
    }
    if let Ok(model) = friq_host::deploy::load(&bytes, "fuzz") {
        let observation: Vec<f64> = model
            .grids()
            .iter()
            .map(|(g, _)| g.first().copied().unwrap_or(0.0))
            .collect();
        let _ = model.decide(&observation);
        let _ = model.rules();
    }
}
