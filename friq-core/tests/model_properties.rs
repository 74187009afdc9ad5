//! Properties of the model checks: every model the encoder writes from a valid spec loads, in
//! every scalar kind; and every model the loader accepts, an edited one included, passes the
//! checks a profile gets ([`friq_core::check`]).

use friq_core::check::{bounds, list};
use friq_core::fixed_point::Fx16;
use friq_core::model::{
    crc32, encode, Controller, DimSpec, ModelInfo, ModelScalar, ModelSpec, PlantSpec,
    QuantizerSpec, Recorded, Text,
};
use friq_core::prelude::*;
use friq_core::Error;
use proptest::prelude::*;

/// Points per universe of the controllers below.
const P: usize = 16;

/// A valid spec: one state dimension and the action, each universe's grid (or action set) a
/// subset of its points, rules on grid points and actions.
#[derive(Clone, Debug)]
struct Valid {
    power: u32,
    named: bool,
    points: [usize; 2],
    steps: [f64; 2],
    slopes: [f64; 2],
    /// Indices into the state universe.
    grid: Vec<usize>,
    /// Indices into the action universe.
    actions: Vec<usize>,
    /// `(grid index, action index, q)`.
    rules: Vec<(usize, usize, f64)>,
}

/// The points of a universe, as the host's profiles generate them.
fn universe_points(n: usize, step: f64) -> Vec<f64> {
    friq_core::universe::generate_points::<f64, P>(n, step, 0)
        .unwrap()
        .to_vec()
}

/// Valid specs; with `dyadic` steps (multiples of 1/64), whose universes every scalar kind
/// holds exactly: in another kind than `f64` a universe is generated in that kind, and an `f64`
/// grid end can lie an ulp outside it (the loader refuses that model, rightly: a decision at
/// that grid point would be outside the universe).
fn valid(dyadic: bool) -> impl Strategy<Value = Valid> {
    let step = move || {
        if dyadic {
            (1u32..=640).prop_map(|k| f64::from(k) / 64.0).boxed()
        } else {
            (0.01f64..10.0).boxed()
        }
    };
    let dim = move || (2..=P, step(), 0.1f64..100.0);
    (0u32..=64, any::<bool>(), dim(), dim())
        .prop_flat_map(|(power, named, (ns, ss, ls), (na, sa, la))| {
            let grid = proptest::sample::subsequence((0..ns).collect::<Vec<_>>(), 1..=ns);
            let actions = proptest::sample::subsequence((0..na).collect::<Vec<_>>(), 1..=na);
            (
                Just((power, named, [ns, na], [ss, sa], [ls, la])),
                grid,
                actions,
            )
        })
        .prop_flat_map(|(head, grid, actions)| {
            let rule = (0..grid.len(), 0..actions.len(), -1e3f64..1e3);
            let rules = proptest::collection::vec(rule, 1..12);
            (Just(head), Just(grid), Just(actions), rules)
        })
        .prop_map(
            |((power, named, points, steps, slopes), grid, actions, rules)| Valid {
                power,
                named,
                points,
                steps,
                slopes,
                grid,
                actions,
                rules,
            },
        )
}

/// The model of `v` computing in `S`.
fn encoded<S: ModelScalar>(v: &Valid) -> Vec<u8> {
    let state = universe_points(v.points[0], v.steps[0]);
    let action = universe_points(v.points[1], v.steps[1]);
    let grid: Vec<f64> = v.grid.iter().map(|&i| state[i]).collect();
    let actions: Vec<f64> = v.actions.iter().map(|&i| action[i]).collect();
    let flat = |slope| {
        [ScalingPoint {
            point: 0.0,
            left: slope,
            right: slope,
        }]
    };
    let scaling = [flat(v.slopes[0]), flat(v.slopes[1])];
    let names = if v.named { ["s", "a"] } else { ["", ""] };
    let dim = |k: usize, grid: &'static [f64]| DimSpec {
        name: names[k],
        universe_points: v.points[k] as u16,
        universe_step: v.steps[k],
        scaling: &scaling[k],
        grid,
        grid_step: v.steps[0],
        terms: &[],
    };
    let grid_static: &'static [f64] = grid.clone().leak();
    let dims = [dim(0, grid_static), dim(1, &[])];
    let spec = ModelSpec {
        quantizer: QuantizerSpec::Grid,
        recorded: Recorded::new(PlantSpec::External, &[0.0], 100),
        shepard: Shepard {
            power: v.power,
            mode: PowerMode::Multiplied,
        },
        dims: &dims,
        actions: &actions,
    };
    let rules: Vec<Rule<f64, 2>> = v
        .rules
        .iter()
        .map(|&(g, a, q)| Rule {
            antecedents: [grid[g], actions[a]],
            q,
            provenance: Provenance::Learned,
        })
        .collect();
    let mut buf = vec![0u8; 8192];
    let n = encode::<S, 2>(&spec, &rules, &mut buf).unwrap();
    buf.truncate(n);
    buf
}

type Small<S> = Controller<S, 2, 16, P>;

fn loads<S: ModelScalar>(bytes: &[u8]) -> Result<ModelInfo, Error> {
    let mut c: Box<Small<S>> = Box::default();
    c.load(bytes)
}

/// What the file says of each dimension: universe size and step, grid.
#[derive(Default)]
struct Dim {
    points: u16,
    step: f64,
    grid: Vec<f64>,
}

/// What a profile's checks say of the model `c` holds (`dims` and `names` as it loaded them).
fn profile_checks<S: ModelScalar>(c: &Small<S>, info: &ModelInfo, dims: &[Dim], names: &[&str]) {
    bounds::shepard_power(info.shepard.power).unwrap();
    // The universe's ends as `Universe::generate` computes them in `S` (its first point and
    // that point's mirror), for a universe of any size.
    let range = |d: &Dim| {
        let n = S::from_f64(f64::from(d.points) - 1.0);
        let from = -(n * S::from_f64(d.step)) / S::from_f64(2.0);
        (from, -(from + S::ZERO))
    };
    for (k, d) in dims.iter().enumerate() {
        bounds::universe(u64::from(d.points), d.step).unwrap_or_else(|e| panic!("{k}: {e}"));
    }
    let (state, action) = (range(&dims[0]), range(&dims[1]));
    list::increasing(&dims[0].grid).unwrap();
    list::inside(&dims[0].grid, state.0.to_f64(), state.1.to_f64()).unwrap();
    let actions = c.actions().iter().copied();
    list::increasing_in(actions.clone()).unwrap();
    list::inside_in(actions, action.0, action.1).unwrap();
    list::distinct(names).unwrap();
    assert!(!c.rules().is_empty());
    for r in 0..c.rules().len() {
        let rule = c.rules().rule(r).unwrap();
        assert!(c.actions().contains(&rule.antecedents[1]));
    }
}

/// Loads `bytes` into a controller and, if it loads, runs [`profile_checks`].
fn accepted_passes<S: ModelScalar>(bytes: &[u8]) -> bool {
    let mut c: Box<Small<S>> = Box::default();
    let mut names = Vec::new();
    let mut dims: Vec<Dim> = Vec::new();
    let loaded = c.load_with(bytes, &mut |t| match t {
        Text::Name { name, .. } => {
            names.push(name);
            dims.push(Dim::default());
        }
        Text::Universe { points, step, .. } => {
            let d = dims.last_mut().unwrap();
            (d.points, d.step) = (points, step);
        }
        Text::GridPoint { value, .. } => dims.last_mut().unwrap().grid.push(value),
        _ => {}
    });
    match loaded {
        Ok(info) => {
            profile_checks(&c, &info, &dims, &names);
            true
        }
        Err(_) => false,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    /// The encoder's models of valid specs load in f64 with every rule.
    #[test]
    fn every_model_of_a_valid_spec_loads(v in valid(false)) {
        let rules = v.rules.len() as u32;
        prop_assert_eq!(loads::<f64>(&encoded::<f64>(&v)).map(|i| i.rules), Ok(rules));
        prop_assert!(accepted_passes::<f64>(&encoded::<f64>(&v)));
    }

    /// The encoder's models of valid specs with dyadic steps load in f64, f32 and i16f16.
    #[test]
    fn every_model_of_a_valid_dyadic_spec_loads_in_every_kind(v in valid(true)) {
        let rules = v.rules.len() as u32;
        prop_assert_eq!(loads::<f64>(&encoded::<f64>(&v)).map(|i| i.rules), Ok(rules));
        prop_assert_eq!(loads::<f32>(&encoded::<f32>(&v)).map(|i| i.rules), Ok(rules));
        prop_assert_eq!(loads::<Fx16>(&encoded::<Fx16>(&v)).map(|i| i.rules), Ok(rules));
    }

    /// Whatever edits a model (its CRC resealed), what the loader accepts passes a profile's
    /// checks.
    #[test]
    fn every_accepted_model_passes_the_profile_checks(
        v in valid(false),
        edits in proptest::collection::vec((any::<prop::sample::Index>(), 1u8..=255), 1..4),
    ) {
        for bytes in [encoded::<f64>(&v), encoded::<f32>(&v)] {
            let mut b = bytes.clone();
            let n = b.len() - 4;
            // Past the fixed header: the scalar kind and length are the frame's checks.
            for (at, mask) in &edits {
                let i = 13 + at.index(n - 13);
                b[i] ^= mask;
            }
            let crc = crc32(&b[..n]);
            b[n..].copy_from_slice(&crc.to_le_bytes());
            // Whichever kind the file says, the controller of that kind reads it.
            let _ = accepted_passes::<f64>(&b) || accepted_passes::<f32>(&b);
        }
    }
}
