//! # friq-host
//!
//! The std side of friq: profiles, runs, files and the `friq` command line. No learning logic
//! lives here; it drives [`friq_core`].
//!
//! ```no_run
//! let profile = friq_host::config::Profile::builtin("reference")?;
//! let run = friq_host::train::train(&profile, &friq_host::train::TrainOptions::default(), &mut |_| {}, None)?;
//! assert_eq!(run.rules.len(), 110);
//! # Ok::<(), friq_host::error::HostError>(())
//! ```

pub mod bench;
pub mod cache;
pub mod config;
pub mod deploy;
pub mod distill;
pub mod error;
pub mod escape;
pub mod eval;
pub mod expert;
pub mod heuristic;
pub mod input;
pub mod output;
pub mod plots;
pub mod reduce;
pub mod setup;
pub mod starts;
pub mod study;
pub mod train;
pub mod tsv;

/// Rule capacity compiled into the host (the reference's 16384).
pub const RULE_CAPACITY: usize = 16384;
/// Universe capacity compiled into the host (cart-pole needs 1001 points).
pub const UNIVERSE_CAPACITY: usize = 1024;

/// The host's agent type for `D` antecedents (with memoised greedy-action weights).
pub type HostAgent<const D: usize> =
    friq_core::run::Agent<f64, D, RULE_CAPACITY, UNIVERSE_CAPACITY, cache::StateWeightCache<f64>>;

/// `sin`/`cos` of the platform C library through `std` (glibc on linux-gnu, as the C reference).
#[derive(Clone, Copy, Debug, Default)]
pub struct StdTrig;

impl friq_core::env::Trig for StdTrig {
    #[inline]
    fn sin(x: f64) -> f64 {
        x.sin()
    }
    #[inline]
    fn cos(x: f64) -> f64 {
        x.cos()
    }
}
