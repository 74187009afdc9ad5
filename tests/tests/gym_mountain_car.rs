//! friq's `gym_mountain_car` plant against Gymnasium's own MountainCar-v0: the trajectories of
//! `fixtures/gym/mountain_car_v0_trajectory.csv` (written by the real `gymnasium` package through
//! `ci/gym_trajectory.py`) replayed action for action, every state compared bit for bit.

use friq_core::env::gym_mountain_car::{GymMountainCar, GymMountainCarParams};
use friq_core::env::{Environment, LibmTrig, Trig};
use friq_host::config::Profile;
use friq_host::StdTrig;

/// One row: a reset (no action) or a step.
struct Row {
    episode: String,
    action: Option<f64>,
    state: [f64; 2],
    observed: [f64; 2],
    terminated: bool,
    truncated: bool,
}

fn rows() -> Vec<Row> {
    let text = friq_tests::read_fixture("gym/mountain_car_v0_trajectory.csv");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(
        lines.next(),
        Some("seed,rule,step,action,position,velocity,obs_position,obs_velocity,reward,terminated,truncated")
    );
    let real = |s: &str| s.parse::<f64>().unwrap_or_else(|e| panic!("{s}: {e}"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 11, "{l}");
            if !f[8].is_empty() {
                assert_eq!(real(f[8]), -1.0, "{l}");
            }
            Row {
                episode: format!("seed {} {}", f[0], f[1]),
                // Gymnasium's actions 0, 1, 2 are friq's action values −1, 0, +1.
                action: (!f[3].is_empty()).then(|| real(f[3]) - 1.0),
                state: [real(f[4]), real(f[5])],
                observed: [real(f[6]), real(f[7])],
                terminated: f[9] == "1",
                truncated: f[10] == "1",
            }
        })
        .collect()
}

/// What replaying the file on a plant found: steps compared, the first step whose state differs
/// (episode, step, friq's, Gymnasium's) and how many differ.
#[derive(Debug, Default)]
struct Replay {
    steps: usize,
    wall: usize,
    goals: usize,
    first_difference: Option<String>,
    differences: usize,
    /// The largest difference of a state value.
    largest: f64,
    /// Episodes with a difference.
    episodes: usize,
}

/// Replays every episode on `plant`: the reset to Gymnasium's start, then its actions, comparing
/// `seen(plant)` (the state in `f64`, or the observation) with the row's after every step, and
/// the episode's end with Gymnasium's `terminated` (`truncated` is the 200-step limit).
fn replay<E: Environment>(
    plant: &mut E,
    seen: impl Fn(&E) -> [f64; 2],
    expected: impl Fn(&Row) -> [f64; 2],
) -> Replay {
    let mut r = Replay::default();
    let mut step = 0;
    let mut differed = false;
    for row in rows() {
        let (got, done) = match row.action {
            None => {
                plant.reset(&row.state).unwrap();
                step = 0;
                differed = false;
                (seen(plant), false)
            }
            Some(a) => {
                step += 1;
                let t = plant.step(a);
                assert_eq!(t.reward, -1.0);
                assert_eq!(t.success, t.done);
                r.steps += 1;
                (seen(plant), t.done)
            }
        };
        let want = expected(&row);
        if got.map(f64::to_bits) != want.map(f64::to_bits) {
            r.differences += 1;
            r.episodes += usize::from(!differed);
            differed = true;
            for (g, w) in got.iter().zip(want) {
                r.largest = r.largest.max((g - w).abs());
            }
            r.first_difference.get_or_insert_with(|| {
                format!(
                    "{} step {step}: friq {got:?}, Gymnasium {want:?}",
                    row.episode
                )
            });
        }
        assert_eq!(done, row.terminated, "{} step {step}", row.episode);
        assert_eq!(row.truncated, step == 200 && !done, "{}", row.episode);
        r.wall += usize::from(row.state[0] == -1.2 && row.action.is_some());
        r.goals += usize::from(row.terminated);
    }
    r
}

fn core_plant<T: Trig>() -> GymMountainCar<T> {
    GymMountainCar::new(GymMountainCarParams::default())
}

#[test]
fn the_plant_steps_as_gymnasium_bit_for_bit_with_the_platform_cos() {
    let r = replay(
        &mut core_plant::<StdTrig>(),
        |p| p.internal(),
        |row| row.state,
    );
    assert_eq!(r.first_difference, None, "{r:?}");
    // The file reaches what it is there to test: the wall, the goal, many steps.
    assert!(r.steps > 3000 && r.wall > 0 && r.goals > 0, "{r:?}");
    let r = replay(
        &mut core_plant::<StdTrig>(),
        |p| p.state().try_into().unwrap(),
        |row| row.observed,
    );
    assert_eq!(r.first_difference, None, "{r:?}");
}

/// libm's `cos` (musl's) is not glibc's: it differs in the last bit for some arguments, and a
/// trajectory that meets one goes on a few units of 1e-16 apart. The episodes still end where
/// Gymnasium's do (`replay` checks every end), and the `f32` observations, all that a controller
/// sees, are Gymnasium's bit for bit.
#[test]
fn with_libm_cos_the_observations_and_the_ends_are_gymnasiums() {
    let r = replay(
        &mut core_plant::<LibmTrig>(),
        |p| p.internal(),
        |row| row.state,
    );
    assert!(r.differences > 0 && r.largest < 1e-15, "{r:?}");
    let r = replay(
        &mut core_plant::<LibmTrig>(),
        |p| p.state().try_into().unwrap(),
        |row| row.observed,
    );
    assert_eq!(r.first_difference, None, "{r:?}");
}

#[test]
fn the_builtin_profile_drives_the_same_plant() {
    let profile = Profile::builtin("gym_mountain_car").unwrap();
    assert_eq!(profile.run.max_steps, 200);
    let mut plant = friq_host::setup::plant(&profile).unwrap();
    let r = replay(
        &mut plant,
        |p| p.state().try_into().unwrap(),
        |row| row.observed,
    );
    assert_eq!(r.first_difference, None, "{r:?}");
}

/// `friq eval --starts gym-seeds:K`'s starts are Gymnasium's: the first reset of every seed of
/// the file is `reset(seed=s)`.
#[test]
fn gym_seeds_are_the_starts_of_gymnasiums_reset() {
    let space = friq_host::starts::StartSpace {
        names: vec!["position".into(), "velocity".into()],
        state_box: vec![(-1.2, 0.5), (-0.07, 0.07)],
        gym_box: vec![(-0.6, -0.4), (0.0, 0.0)],
        start: vec![-0.5, 0.0],
    };
    let text = friq_tests::read_fixture("gym/mountain_car_v0_trajectory.csv");
    let mut seen = 0;
    for line in text.lines().filter(|l| l.contains(",random,0,,")) {
        let f: Vec<&str> = line.split(',').collect();
        let seed: u64 = f[0].parse().unwrap();
        let set = friq_host::starts::StartSet::GymSeeds(1);
        let starts = space.generate(&set, seed, "--starts").unwrap();
        let want = [f[4].parse::<f64>().unwrap(), f[5].parse().unwrap()];
        assert_eq!(starts, [want], "seed {seed}");
        seen += 1;
    }
    assert_eq!(seen, 8);
}
