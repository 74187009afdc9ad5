//! Deployment end to end: the committed model fixtures are what training exports, the f64 model
//! rebuilds the training space exactly, and the numeric table of `friq-core/README.md` (greedy
//! agreement, max |ΔQ|, closed-loop steps per scalar type against f64).

use friq_core::env::mountain_car::MountainCarParams;
use friq_core::fast_math::FastF32;
use friq_core::fixed_point::{Fx16, Fx32};
use friq_core::model::ModelScalar;
use friq_host::config::{Profile, TrigSource};
use friq_host::deploy::{self, HostController, ScalarType, TrainingView};
use friq_host::train::{train, TrainOptions};
use std::path::PathBuf;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures/models")
        .join(name)
}

fn model_bytes(scalar: ScalarType) -> Vec<u8> {
    let path = fixture(&format!("reference-{}.friq", scalar.name()));
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

const TYPES: [ScalarType; 4] = [
    ScalarType::F64,
    ScalarType::F32,
    ScalarType::I16f16,
    ScalarType::I32f32,
];

/// The committed models of `profile` (`fixtures/models/{prefix}-{scalar}.friq`) are what training
/// exports (`FRIQ_BLESS=1` rewrites them).
fn committed_models(profile: &str, prefix: &str, rules: usize) -> Vec<friq_host::train::RuleRow> {
    let profile = Profile::builtin(profile).unwrap();
    let run = train(&profile, &TrainOptions::default(), &mut |_| {}, None).unwrap();
    // What `--model-out` writes: the best evaluated rule base if the profile evaluates.
    let kept = run.kept_rules().to_vec();
    assert_eq!(kept.len(), rules);
    for t in TYPES {
        let bytes = deploy::export(&profile, &kept, t, "export").unwrap();
        let name = format!("{prefix}-{}.friq", t.name());
        if std::env::var_os("FRIQ_BLESS").is_some() {
            std::fs::write(fixture(&name), &bytes).unwrap();
        }
        let committed = std::fs::read(fixture(&name)).unwrap();
        assert_eq!(bytes, committed, "fixtures/models/{name} is stale");
    }
    kept
}

#[test]
fn committed_models_are_what_training_exports() {
    let rules = committed_models("reference", "reference", 110);
    // The f64 model holds the trained rules exactly.
    let model = deploy::load(&model_bytes(ScalarType::F64), "f64").unwrap();
    assert_eq!(model.rules(), rules);
    committed_models("cartpole", "cartpole", 182);
    committed_models("acrobot", "acrobot", 367);
    committed_models("tuned", "tuned", 171);
}

#[test]
fn f64_model_rebuilds_the_training_space_bit_for_bit() {
    let profile = Profile::builtin("reference").unwrap();
    let space = friq_host::setup::space::<3>(&profile).unwrap();
    let view = deploy::training_view::<f64, 3>(&model_bytes(ScalarType::F64), "f64").unwrap();
    for (a, b) in space.universes().iter().zip(view.space.universes()) {
        assert_eq!(a.points(), b.points());
        assert_eq!(a.ve(), b.ve());
    }
    assert_eq!(space.actions(), view.space.actions());
    assert_eq!(space.shepard(), view.space.shepard());
    // The controller streamed the universes: every level sits where the training space puts it,
    // and every rule where the training space's rule base puts it.
    let c = &view.controller;
    assert_eq!(c.action_indices(), space.action_indices());
    assert_eq!(c.action_ves(), space.action_ves());
    for &p in c.levels(0) {
        for &v in c.levels(1) {
            let training = space.locate_state(&[p, v]).unwrap();
            assert_eq!(c.locate(&[p, v]).unwrap(), training);
        }
    }
    assert_eq!(c.rules().indices(), view.rules.indices());
    let rows = |r: &friq_core::rulebase::RuleBase<f64, 3, 4096>| r.ve_rows().collect::<Vec<_>>();
    assert_eq!(rows(c.rules()), rows(&view.rules));
}

/// One row of the numeric table.
struct Row {
    name: &'static str,
    agree: usize,
    total: usize,
    max_dq: f64,
    steps: u32,
    success: bool,
    /// Decisions equal to the f64 model's over the grid of observations, with observations in
    /// `f64` (quantized in `f64`) and in the controller's scalar type.
    decide_f64_agree: usize,
    decide_agree: usize,
    /// Closed-loop steps with `f64` observations.
    steps_f64: u32,
}

/// A greedy closed loop from (−0.5, 0): observations in `S` ([`Controller::decide`], as a device
/// and `friq run` decide) or in `f64` (`decide_f64`).
fn closed_loop<S: ModelScalar>(c: &HostController<S>, f64_observations: bool) -> (u32, bool) {
    use friq_core::env::Environment;
    let mut env = friq_core::env::mountain_car::MountainCar::<friq_core::env::LibmTrig>::new(
        MountainCarParams::default(),
    );
    env.reset(&[-0.5, 0.0]).unwrap();
    for step in 1..=1000 {
        let d = if f64_observations {
            c.decide_f64(env.state()).unwrap()
        } else {
            let s: Vec<S> = env.state().iter().map(|&x| S::from_f64(x)).collect();
            c.decide(&s).unwrap()
        };
        let t = env.step(d.value.to_f64());
        if t.done {
            return (step, t.success);
        }
    }
    (1000, false)
}

const GRID: usize = 200;

fn grid_state(i: usize, j: usize) -> [f64; 2] {
    let p = -1.5 + (0.45 - -1.5) * i as f64 / (GRID - 1) as f64;
    let v = -0.07 + 0.14 * j as f64 / (GRID - 1) as f64;
    [p, v]
}

/// `Q(s, a)` at an unquantized state, over the model's training space (the controller evaluates
/// only quantized observations).
fn q_values<S: ModelScalar>(c: &TrainingView<S, 3>, state: [f64; 2]) -> Vec<f64> {
    let s = [S::from_f64(state[0]), S::from_f64(state[1])];
    let mut out = vec![S::ZERO; 3];
    c.action_values(&s, &mut out).unwrap();
    out.iter().map(|v| v.to_f64()).collect()
}

fn argmax(q: &[f64]) -> usize {
    let mut best = 0;
    for (a, &v) in q.iter().enumerate().skip(1) {
        if q[best] < v {
            best = a;
        }
    }
    best
}

fn measure<S: ModelScalar>(
    name: &'static str,
    bytes: &[u8],
    reference: &[Vec<f64>],
    decisions: &[usize],
) -> Row {
    let view = deploy::training_view::<S, 3>(bytes, name).unwrap();
    let c = &view.controller;
    let mut agree = 0;
    let mut decide_agree = 0;
    let mut decide_f64_agree = 0;
    let mut max_dq: f64 = 0.0;
    for i in 0..GRID {
        for j in 0..GRID {
            let state = grid_state(i, j);
            let q = q_values(&view, state);
            let r = &reference[i * GRID + j];
            if argmax(&q) == argmax(r) {
                agree += 1;
            }
            for (a, b) in q.iter().zip(r) {
                max_dq = max_dq.max((a - b).abs());
            }
            let d64 = c.decide_f64(&state).unwrap();
            let observation = state.map(S::from_f64);
            let d = c.decide(&observation).unwrap();
            // Quantized in `S`, an observation goes where its `f64` value goes.
            let widened = observation.map(|x| x.to_f64());
            assert_eq!(d, c.decide_f64(&widened).unwrap(), "{name} at {state:?}");
            decide_f64_agree += usize::from(d64.action == decisions[i * GRID + j]);
            decide_agree += usize::from(d.action == decisions[i * GRID + j]);
        }
    }
    let (steps, success) = closed_loop(c, false);
    let (steps_f64, _) = closed_loop(c, true);
    Row {
        name,
        agree,
        total: GRID * GRID,
        max_dq,
        steps,
        success,
        decide_f64_agree,
        decide_agree,
        steps_f64,
    }
}

#[test]
fn numeric_types_against_f64() {
    let f64_bytes = model_bytes(ScalarType::F64);
    let view = deploy::training_view::<f64, 3>(&f64_bytes, "f64").unwrap();
    let c = &view.controller;
    let reference: Vec<Vec<f64>> = (0..GRID * GRID)
        .map(|k| q_values(&view, grid_state(k / GRID, k % GRID)))
        .collect();
    let decisions: Vec<usize> = (0..GRID * GRID)
        .map(|k| {
            c.decide_f64(&grid_state(k / GRID, k % GRID))
                .unwrap()
                .action
        })
        .collect();
    let f32_bytes = model_bytes(ScalarType::F32);
    let rows = [
        measure::<f64>("f64", &f64_bytes, &reference, &decisions),
        measure::<f32>("f32", &f32_bytes, &reference, &decisions),
        measure::<FastF32>(
            "f32 + fast-math (micromath sqrt)",
            &f32_bytes,
            &reference,
            &decisions,
        ),
        measure::<Fx32>(
            "I32F32",
            &model_bytes(ScalarType::I32f32),
            &reference,
            &decisions,
        ),
        measure::<Fx16>(
            "I16F16",
            &model_bytes(ScalarType::I16f16),
            &reference,
            &decisions,
        ),
    ];
    println!("| scalar | greedy agreement (200×200) | max abs dQ | steps from (-0.5, 0) |");
    println!("|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {}/{} ({:.2} %) | {:.3e} | {}{} |",
            r.name,
            r.agree,
            r.total,
            100.0 * r.agree as f64 / r.total as f64,
            r.max_dq,
            r.steps,
            if r.success { " (goal)" } else { " (timeout)" }
        );
    }
    println!();
    println!("| scalar | decisions as f64's (200×200 observations), f64 / scalar-typed observations | closed-loop steps, f64 / scalar-typed observations |");
    println!("|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {} / {} | {} / {} |",
            r.name, r.decide_f64_agree, r.decide_agree, r.steps_f64, r.steps
        );
    }
    let f64_row = &rows[0];
    assert_eq!(f64_row.decide_agree, f64_row.total);
    assert_eq!(f64_row.steps_f64, f64_row.steps);
    assert_eq!(f64_row.agree, f64_row.total);
    assert_eq!(f64_row.max_dq, 0.0);
    assert!(f64_row.success);
    // f32 must make the f64 controller's closed loop exactly.
    assert_eq!(
        rows[1].steps, f64_row.steps,
        "f32 closed loop differs from f64"
    );
    // The plain model path of f64 is the training path: the closed loop via the CLI's runner
    // agrees with the controller's.
    let model = deploy::load(&f64_bytes, "f64").unwrap();
    let run = model
        .run(
            MountainCarParams::default(),
            TrigSource::Libm,
            &[-0.5, 0.0],
            1000,
        )
        .unwrap();
    assert_eq!(run.steps, f64_row.steps);
}

/// One row of the closed-loop table of `docs/deployment.md`.
struct Loop {
    steps: u32,
    outcome: &'static str,
    checksum: u32,
    /// Decisions equal to the f64 controller's, at the states of the f64 closed loop.
    agree: usize,
    of: usize,
}

/// A model's recorded episode with libm's `sin`/`cos` (what the firmware runs), and its decisions
/// at the states `states` against `reference`.
fn recorded_loop(bytes: &[u8], states: &[Vec<f64>], reference: &[usize]) -> Loop {
    let model = deploy::load(bytes, "model").unwrap();
    let run = model.run_recorded(TrigSource::Libm, None).unwrap();
    let mut agree = 0;
    for (s, &want) in states.iter().zip(reference) {
        let got = model.decide_in_scalar(s).unwrap();
        let widened: Vec<f64> = s.iter().map(|&x| model.scalar_round_trip(x)).collect();
        assert_eq!(
            got,
            model.decide(&widened).unwrap(),
            "decide(x) = decide_f64(x) at {s:?}"
        );
        agree += usize::from(got == want);
    }
    Loop {
        steps: run.steps,
        outcome: run.outcome(),
        checksum: deploy::action_checksum(&run.actions),
        agree,
        of: states.len(),
    }
}

/// The states of the f64 model's recorded closed loop, and its decisions there.
fn f64_trajectory(bytes: &[u8]) -> (Vec<Vec<f64>>, Vec<usize>) {
    use friq_core::env::Environment;
    let model = deploy::load(bytes, "f64").unwrap();
    let recorded = model.info.recorded.unwrap();
    let mut plant = deploy::plant(&recorded.plant, TrigSource::Libm).unwrap();
    plant.reset(recorded.start()).unwrap();
    let (mut states, mut actions) = (Vec::new(), Vec::new());
    let values = model.actions();
    for _ in 0..recorded.max_steps {
        let a = model.decide_in_scalar(plant.state()).unwrap();
        states.push(plant.state().to_vec());
        actions.push(a);
        if plant.step(values[a]).done {
            break;
        }
    }
    (states, actions)
}

#[test]
fn every_plant_and_scalar_runs_its_recorded_episode() {
    println!("| plant | scalar | model bytes | rules | steps | outcome | checksum | decisions as f64's |");
    println!("|---|---|---|---|---|---|---|---|");
    for (plant, rules) in [("reference", 110), ("cartpole", 182), ("acrobot", 367)] {
        let f64_bytes = std::fs::read(fixture(&format!("{plant}-f64.friq"))).unwrap();
        let (states, reference) = f64_trajectory(&f64_bytes);
        let mut rows = Vec::new();
        for t in TYPES {
            let bytes = std::fs::read(fixture(&format!("{plant}-{}.friq", t.name()))).unwrap();
            let row = recorded_loop(&bytes, &states, &reference);
            println!(
                "| {plant} | {} | {} | {rules} | {} | {} | `{:08x}` | {}/{} |",
                t.name(),
                bytes.len(),
                row.steps,
                row.outcome,
                row.checksum,
                row.agree,
                row.of
            );
            rows.push(row);
        }
        // The f64 model decides as itself along its own loop, which is the recorded episode.
        assert_eq!(rows[0].agree, rows[0].of, "{plant}");
        assert_eq!(rows[0].steps as usize, states.len(), "{plant}");
    }
}
