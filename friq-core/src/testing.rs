//! What the unit tests of several modules share.

/// A xorshift generator (Marsaglia's 13/7/17) for the tests' random rules, states and actions:
/// the same sequence on every run and platform.
pub(crate) fn xorshift(mut state: u64) -> impl FnMut() -> u64 {
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    }
}

/// Drives `plant` with random actions from `actions` for `steps` steps, next to `oracle` (the
/// plant's equations written out), and asserts that every state is the oracle's, bit for bit.
/// Starts from the plant's own state and resets both to the next of `restarts` at the middle of
/// each of as many equal stretches, so that anything the plant keeps from the state before a
/// reset shows. Returns how many oracle states `count` counted, for the caller to check
/// that the run reached what it means to test.
pub(crate) fn compare_with_oracle<const K: usize>(
    plant: &mut impl crate::env::Environment,
    oracle: impl Fn([f64; K], f64) -> [f64; K],
    restarts: &[[f64; K]],
    actions: &[f64],
    steps: usize,
    count: impl Fn(&[f64; K]) -> bool,
) -> usize {
    let stretch = (steps / restarts.len().max(1)).max(1);
    let mut next = xorshift(0x2545_f491_4f6c_dd1d);
    let mut direct: [f64; K] = plant.state().try_into().unwrap();
    let mut counted = 0;
    for i in 0..steps {
        if let Some(&restart) = restarts
            .get(i / stretch)
            .filter(|_| i % stretch == stretch / 2)
        {
            direct = restart;
            plant.reset(&direct).unwrap();
        }
        let action = actions[(next() % actions.len() as u64) as usize];
        plant.step(action);
        direct = oracle(direct, action);
        for (&got, &want) in plant.state().iter().zip(&direct) {
            assert_eq!(got.to_bits(), want.to_bits(), "step {i}");
        }
        counted += usize::from(count(&direct));
    }
    counted
}
