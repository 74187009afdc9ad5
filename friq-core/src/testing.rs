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
