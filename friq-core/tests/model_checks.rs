//! A model is checked at load as a profile is: each refusal of the loader, on a model the encoder
//! writes from a spec that breaks one rule (or on bytes edited after it, their CRC resealed).

use friq_core::check::list::ListProblem;
use friq_core::check::Problem;
use friq_core::fixed_point::Fx16;
use friq_core::model::{
    crc32, encode, Controller, DimSpec, ModelError, ModelScalar, ModelSpec, PlantSpec,
    QuantizerSpec, Recorded,
};
use friq_core::prelude::*;
use friq_core::Error;

/// A small valid model, every part of it a field to break.
#[derive(Clone)]
struct Spec {
    power: u32,
    names: [&'static str; 2],
    points: [u16; 2],
    steps: [f64; 2],
    slope: f64,
    grid: Vec<f64>,
    actions: Vec<f64>,
    rules: Vec<([f64; 2], f64)>,
}

fn good() -> Spec {
    Spec {
        power: 2,
        names: ["x", "a"],
        points: [5, 3],
        steps: [0.5, 1.0],
        slope: 1.0,
        grid: vec![-1.0, 0.0, 1.0],
        actions: vec![-1.0, 1.0],
        rules: vec![([-1.0, -1.0], 1.0), ([1.0, 1.0], 2.0)],
    }
}

fn bytes_of<S: ModelScalar>(spec: &Spec) -> Result<Vec<u8>, ModelError> {
    let scaling = [ScalingPoint {
        point: 0.0,
        left: spec.slope,
        right: spec.slope,
    }];
    let dim = |k: usize, grid: &'static [f64]| DimSpec {
        name: spec.names[k],
        universe_points: spec.points[k],
        universe_step: spec.steps[k],
        scaling: &scaling,
        grid,
        grid_step: 1.0,
        terms: &[],
    };
    let grid: &'static [f64] = spec.grid.clone().leak();
    let dims = [dim(0, grid), dim(1, &[])];
    let model = ModelSpec {
        quantizer: QuantizerSpec::Grid,
        recorded: Recorded::new(PlantSpec::External, &[0.0], 100),
        shepard: Shepard {
            power: spec.power,
            mode: PowerMode::Multiplied,
        },
        dims: &dims,
        actions: &spec.actions,
    };
    let rules: Vec<Rule<f64, 2>> = spec
        .rules
        .iter()
        .map(|&(antecedents, q)| Rule {
            antecedents,
            q,
            provenance: Provenance::Learned,
        })
        .collect();
    let mut buf = vec![0u8; 4096];
    let n = encode::<S, 2>(&model, &rules, &mut buf)?;
    buf.truncate(n);
    Ok(buf)
}

/// Rewrites the CRC after an edit, so that the check after it is reached.
fn reseal(bytes: &mut [u8]) {
    let n = bytes.len() - 4;
    let crc = crc32(&bytes[..n]);
    bytes[n..].copy_from_slice(&crc.to_le_bytes());
}

fn load<S: ModelScalar>(bytes: &[u8]) -> Result<(), Error> {
    let mut c: Box<Controller<S, 2, 8, 16>> = Box::default();
    c.load(bytes).map(|_| ())
}

/// The loader's error for the model of `spec` in `f64`.
fn refusal(spec: &Spec) -> ModelError {
    match load::<f64>(&bytes_of::<f64>(spec).unwrap()) {
        Err(Error::Model(e)) => e,
        other => panic!("loaded or another error: {other:?}"),
    }
}

fn list_problem(e: ModelError, dim: u8, what: &str) -> ListProblem {
    match e {
        ModelError::List {
            dim: d,
            what: w,
            problem,
        } if d == dim && w == what => problem,
        other => panic!("not a {what} refusal of dimension {dim}: {other:?}"),
    }
}

#[test]
fn the_good_model_loads_in_every_kind() {
    assert_eq!(load::<f64>(&bytes_of::<f64>(&good()).unwrap()), Ok(()));
    assert_eq!(load::<f32>(&bytes_of::<f32>(&good()).unwrap()), Ok(()));
    assert_eq!(load::<Fx16>(&bytes_of::<Fx16>(&good()).unwrap()), Ok(()));
}

#[test]
fn a_shepard_power_out_of_bounds_is_refused() {
    for power in [65, u32::MAX] {
        let e = refusal(&Spec { power, ..good() });
        match e {
            ModelError::Refused { dim: None, invalid } => {
                assert_eq!(invalid.key, "shepard_power");
                assert_eq!(invalid.problem.value(), f64::from(power));
            }
            other => panic!("{other:?}"),
        }
        assert!(e.to_string().starts_with("`shepard_power`: "), "{e}");
    }
    assert_eq!(
        load::<f64>(
            &bytes_of::<f64>(&Spec {
                power: 64,
                ..good()
            })
            .unwrap()
        ),
        Ok(())
    );
}

#[test]
fn a_universe_too_wide_or_with_an_infinite_extent_is_refused() {
    let mut spec = good();
    spec.grid = vec![0.0];
    spec.rules = vec![([0.0, -1.0], 1.0)];
    // 4 · 1e100 is finite but wider than 1e100.
    spec.steps[0] = 1e100;
    let mut bytes = bytes_of::<f64>(&spec).unwrap();
    // 4 · 1e308 is infinite: the encoder refuses it, so the step is edited in (CRC resealed).
    spec.steps[0] = 1e308;
    assert!(matches!(
        bytes_of::<f64>(&spec),
        Err(ModelError::ValueOutOfRange { index: 0, .. })
    ));
    let at = bytes
        .windows(8)
        .position(|w| w == 1e100f64.to_le_bytes())
        .unwrap();
    let mut infinite = bytes.clone();
    infinite[at..at + 8].copy_from_slice(&1e308f64.to_le_bytes());
    reseal(&mut infinite);
    for (step, bytes) in [(1e100, &mut bytes), (1e308, &mut infinite)] {
        match load::<f64>(bytes) {
            Err(Error::Model(ModelError::Refused {
                dim: Some(0),
                invalid,
            })) => {
                assert_eq!(invalid.key, "universe_step");
                assert!(matches!(invalid.problem, Problem::WidthOutside { .. }));
                assert_eq!(invalid.problem.value(), step);
            }
            other => panic!("{step}: {other:?}"),
        }
    }
}

#[test]
fn unsorted_duplicate_or_outside_grid_points_are_refused() {
    let grid = |grid: Vec<f64>| refusal(&Spec { grid, ..good() });
    assert!(matches!(
        list_problem(grid(vec![0.0, -1.0, 1.0]), 0, "grid"),
        ListProblem::NotIncreasing { index: 1, .. }
    ));
    assert!(matches!(
        list_problem(grid(vec![-1.0, 0.0, 0.0]), 0, "grid"),
        ListProblem::NotIncreasing { index: 2, .. }
    ));
    assert!(matches!(
        list_problem(grid(vec![-1.0, 0.0, 5.0]), 0, "grid"),
        ListProblem::Outside { index: 2, value, .. } if value == 5.0
    ));
}

#[test]
fn unsorted_or_duplicate_actions_are_refused() {
    for (actions, index) in [(vec![1.0, -1.0], 1), (vec![1.0, 1.0], 1)] {
        let spec = Spec {
            actions,
            rules: vec![([-1.0, 1.0], 1.0)],
            ..good()
        };
        assert!(matches!(
            list_problem(refusal(&spec), 1, "actions"),
            ListProblem::NotIncreasing { index: i, .. } if i == index
        ));
    }
}

#[test]
fn a_rule_on_a_value_that_is_not_an_action_is_refused() {
    // 0 is a point of the action universe but not an action.
    let spec = Spec {
        rules: vec![([-1.0, -1.0], 1.0), ([1.0, 0.0], 2.0)],
        ..good()
    };
    assert_eq!(
        refusal(&spec),
        ModelError::NotAnAction {
            rule: 1,
            value: 0.0
        }
    );
}

#[test]
fn an_empty_rule_base_is_refused() {
    let spec = Spec {
        rules: vec![],
        ..good()
    };
    assert_eq!(refusal(&spec), ModelError::NoRules);
}

#[test]
fn two_dimensions_with_one_name_are_refused() {
    let spec = Spec {
        names: ["x", "x"],
        ..good()
    };
    assert!(matches!(
        list_problem(refusal(&spec), 1, "names"),
        ListProblem::SameName { index: 1, first: 0 }
    ));
    // Unnamed dimensions are not one name.
    let unnamed = Spec {
        names: ["", ""],
        ..good()
    };
    assert_eq!(load::<f64>(&bytes_of::<f64>(&unnamed).unwrap()), Ok(()));
}

#[test]
fn slopes_that_squeeze_or_stretch_the_vague_environment_are_refused() {
    for slope in [1e-300, 1e200] {
        let e = refusal(&Spec { slope, ..good() });
        assert!(matches!(
            list_problem(e, 0, "scaling"),
            ListProblem::SlopeOutside { index: 0, value } if value == slope
        ));
    }
}

#[test]
fn a_fixed_point_vague_environment_of_zero_width_is_refused() {
    // Each universe step of 2e-5 times a slope of 0.01 is below i16f16's resolution (2^-16):
    // every VE value rounds to zero.
    let spec = Spec {
        steps: [2e-5, 1.0],
        slope: 0.01,
        grid: vec![0.0],
        rules: vec![([0.0, -1.0], 1.0)],
        ..good()
    };
    let bytes = bytes_of::<Fx16>(&spec).unwrap();
    match load::<Fx16>(&bytes) {
        Err(Error::Model(e)) => assert!(matches!(
            list_problem(e, 0, "vague environment"),
            ListProblem::NotIncreasing { index: 1, .. }
        )),
        other => panic!("{other:?}"),
    }
    // In f64 the same model is fine.
    assert_eq!(load::<f64>(&bytes_of::<f64>(&spec).unwrap()), Ok(()));
}

#[test]
fn a_fixed_point_universe_wider_than_the_type_is_refused_at_export_and_at_load() {
    // 4 · 10000 = 40000 does not fit i16f16 (below 32768): the encoder refuses it.
    let mut spec = good();
    spec.steps[0] = 10_000.0;
    spec.grid = vec![0.0];
    spec.rules = vec![([0.0, -1.0], 1.0)];
    let wide = ModelError::ValueOutOfRange {
        what: "universe width of dimension",
        index: 0,
        value: 40_000.0,
    };
    assert_eq!(bytes_of::<Fx16>(&spec), Err(wide));
    assert_eq!(
        wide.to_string(),
        "universe width of dimension 0 (40000.0) cannot be represented in the model's scalar type"
    );
    // 4 · 8000 fits; one more point (byte 30, the universe size, CRC resealed) makes it 40000.
    spec.steps[0] = 8_000.0;
    let mut bytes = bytes_of::<Fx16>(&spec).unwrap();
    assert_eq!(load::<Fx16>(&bytes), Ok(()));
    assert_eq!(bytes[30], 5);
    bytes[30] = 6;
    reseal(&mut bytes);
    assert_eq!(load::<Fx16>(&bytes), Err(Error::Model(wide)));
}

#[test]
fn a_consequent_outside_fixed_point_is_refused_at_export() {
    let spec = Spec {
        rules: vec![([-1.0, -1.0], 1e6)],
        ..good()
    };
    assert_eq!(
        bytes_of::<Fx16>(&spec),
        Err(ModelError::ValueOutOfRange {
            what: "consequent of rule",
            index: 0,
            value: 1e6
        })
    );
}
