//! One module per subcommand; shared argument groups and helpers live here.

use clap::Args;
use friq_host::config::Profile;
use friq_host::error::HostError;
use std::path::{Path, PathBuf};

pub mod bench;
pub mod expert;
pub mod export;
pub mod inspect;
pub mod run;
pub mod study;
pub mod train;

/// `--profile NAME | --config FILE`.
#[derive(Args, Debug, Default)]
pub struct ProfileArgs {
    /// A profile compiled into the binary (see `friq profiles`).
    #[arg(long, conflicts_with = "config")]
    pub profile: Option<String>,
    /// A profile file (TOML).
    #[arg(long)]
    pub config: Option<PathBuf>,
}

impl ProfileArgs {
    /// The selected profile (`reference` when none is given).
    pub fn load(&self) -> Result<Profile, HostError> {
        match (&self.profile, &self.config) {
            (_, Some(path)) => Profile::load(path),
            (Some(name), None) => Profile::builtin(name),
            (None, None) => Profile::builtin("reference"),
        }
    }
}

/// Writes `text` to `path`, naming the path on failure.
pub fn write_file(path: &Path, text: &str) -> Result<(), HostError> {
    std::fs::write(path, text).map_err(|e| HostError::io(path, &e))
}
