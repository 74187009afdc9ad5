//! FIVE micro-benchmarks (conclusion, weights, greedy action) over synthetic rule bases of 8 to
//! 16384 rules, at exact hits and at interpolated points, in f64 and f32; and one whole reference
//! construction run (the mountain-car profile of the host).
//!
//! Throughput is reported in rule-distance evaluations (elements = rules × actions evaluated).

// criterion's macros generate undocumented items.
#![allow(missing_docs)]

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use friq_core::prelude::*;
use rand_core::{RngCore, SeedableRng};

const P: usize = 1024;
const N: usize = 16384;
const SIZES: [usize; 5] = [8, 110, 1024, 4096, 16384];

fn space<S: Scalar>() -> Space<S, 3, P> {
    let flat = |x: f64| ScalingPoint {
        point: S::from_f64(x),
        left: S::ONE,
        right: S::ONE,
    };
    let pos = Universe::generate(1001, S::from_f64(0.004), &[flat(0.0)], 0).unwrap();
    let vel = Universe::generate(1001, S::from_f64(0.0002), &[flat(0.0)], 1).unwrap();
    let act =
        Universe::generate(41, S::from_f64(0.1), &[flat(-1.0), flat(0.0), flat(1.0)], 2).unwrap();
    let actions = [S::from_f64(-1.0), S::ZERO, S::ONE];
    Space::new(
        [pos, vel, act],
        &actions,
        Shepard {
            power: 3,
            mode: PowerMode::Multiplied,
        },
    )
    .unwrap()
}

/// `n` rules on even universe indices (so odd indices are never exact hits), random Q.
fn rules<S: Scalar>(space: &Space<S, 3, P>, n: usize) -> Box<RuleBase<S, 3, N>> {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
    let mut rb: Box<RuleBase<S, 3, N>> = Box::default();
    let pick = |rng: &mut rand_pcg::Pcg64Mcg, k: usize| -> S {
        let u = space.universe(k).unwrap();
        let i = (rng.next_u32() as usize % (u.len() / 2)) * 2;
        u.points()[i]
    };
    while rb.len() < n {
        let a = space.actions()[rng.next_u32() as usize % 3];
        let r = Rule {
            antecedents: [pick(&mut rng, 0), pick(&mut rng, 1), a],
            q: S::from_f64((rng.next_u32() % 2000) as f64 - 1000.0),
            provenance: Provenance::Learned,
        };
        rb.push(space, r).unwrap();
    }
    rb
}

fn bench_type<S: Scalar>(c: &mut Criterion, name: &str) {
    let space = space::<S>();
    let pos = space.universe(0).unwrap().points().to_vec();
    let vel = space.universe(1).unwrap().points().to_vec();
    // Odd universe points: never a rule.
    let off = [pos[501], vel[499]];
    let mut weights = vec![S::ZERO; N];
    for &n in &SIZES {
        let rb = rules(&space, n);
        let hit = rb.rule(n / 2).unwrap().antecedents;
        let mut g = c.benchmark_group(format!("{name}/conclusion"));
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("exact", n), &n, |b, _| {
            b.iter(|| Five::new(&space, &rb).conclusion(black_box(&hit)).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("interpolated", n), &n, |b, _| {
            b.iter(|| {
                Five::new(&space, &rb)
                    .conclusion(black_box(&[off[0], off[1], S::ZERO]))
                    .unwrap()
            })
        });
        g.finish();
        let mut g = c.benchmark_group(format!("{name}/weights"));
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("interpolated", n), &n, |b, _| {
            b.iter(|| {
                Five::new(&space, &rb)
                    .weights(black_box(&[off[0], off[1], S::ZERO]), &mut weights)
                    .unwrap()
            })
        });
        g.finish();
        // An exact greedy step needs a rule for every action at the state: the other two
        // actions are added at one rule's state (n rules in all, every evaluation an exact hit).
        let mut every_action = rules(&space, n - 2);
        let base = every_action.rule((n - 2) / 2).unwrap();
        for &a in space.actions() {
            if a != base.antecedents[2] {
                let mut r = base;
                r.antecedents[2] = a;
                every_action.push(&space, r).unwrap();
            }
        }
        let all_hit = [base.antecedents[0], base.antecedents[1]];
        let mut g = c.benchmark_group(format!("{name}/best_action"));
        g.throughput(Throughput::Elements(3 * n as u64));
        g.bench_with_input(BenchmarkId::new("exact", n), &n, |b, _| {
            b.iter(|| {
                Five::new(&space, &every_action)
                    .best_action(black_box(&all_hit))
                    .unwrap()
            })
        });
        g.bench_with_input(BenchmarkId::new("interpolated", n), &n, |b, _| {
            b.iter(|| Five::new(&space, &rb).best_action(black_box(&off)).unwrap())
        });
        g.finish();
    }
}

fn five_f64(c: &mut Criterion) {
    bench_type::<f64>(c, "f64");
}

fn five_f32(c: &mut Criterion) {
    bench_type::<f32>(c, "f32");
}

fn reference_construction(c: &mut Criterion) {
    let profile = friq_host::config::Profile::builtin("reference").unwrap();
    let options = friq_host::train::TrainOptions::default();
    let mut g = c.benchmark_group("reference");
    g.sample_size(20);
    g.throughput(Throughput::Elements(15_548));
    g.bench_function("construction (elements = steps)", |b| {
        b.iter(|| {
            let run = friq_host::train::train(&profile, &options, &mut |_| {}, None).unwrap();
            assert_eq!(run.rules.len(), 110);
            run
        })
    });
    g.finish();
}

criterion_group!(benches, five_f64, five_f32, reference_construction);
criterion_main!(benches);
