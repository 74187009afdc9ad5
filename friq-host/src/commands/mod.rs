//! One module per subcommand; shared argument groups and helpers live here.

use clap::Args;
use friq_host::config::Profile;
use friq_host::error::HostError;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `println!` through [`out`] (a closed stdout pipe ends the program quietly).
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::commands::out(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` through [`out`].
macro_rules! outp {
    ($($arg:tt)*) => {
        $crate::commands::out(format_args!($($arg)*))
    };
}

pub mod bench;
pub mod distill;
pub mod eval;
pub mod expert;
pub mod export;
pub mod inspect;
pub mod reduce;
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
        self.load_or("reference")
    }

    /// The selected profile, the built-in `default` when none is given.
    pub fn load_or(&self, default: &str) -> Result<Profile, HostError> {
        match (&self.profile, &self.config) {
            (_, Some(path)) => Profile::load(path),
            (Some(name), None) => Profile::builtin(name),
            (None, None) => Profile::builtin(default),
        }
    }
}

/// The start state of a greedy episode: `--start` if given, refused as the profile's own
/// `run.start` would be ([`Profile::start_problem`]), else the profile's.
pub fn start_state(profile: &Profile, start: Option<&[f64]>) -> Result<Vec<f64>, HostError> {
    let Some(start) = start else {
        return Ok(profile.run.start.clone());
    };
    match profile.start_problem(start) {
        None => Ok(start.to_vec()),
        Some(problem) => {
            let values: Vec<String> = start.iter().map(f64::to_string).collect();
            Err(HostError::Usage(format!(
                "--start {} (profile {}): {problem}",
                values.join(","),
                profile.origin
            )))
        }
    }
}

/// Writes `text` to `path` whole or not at all ([`friq_host::output::write`]), naming the path on
/// failure.
pub fn write_file(path: &Path, text: &str) -> Result<(), HostError> {
    friq_host::output::write(path, text.as_bytes())
}

/// Writes to standard output like `print!`, but a closed pipe (`friq train | head -1`) ends the
/// program quietly with status 0 instead of panicking, and any other write failure ends it with
/// the one-line error `error: stdout: …` and status 2.
pub fn out(args: std::fmt::Arguments<'_>) {
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_fmt(args).and_then(|()| stdout.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        report(&HostError::Io {
            path: "stdout".into(),
            message: e.to_string(),
        });
        std::process::exit(2);
    }
}

/// Prints `error: {e}` as one line on standard error (never panics, even on a closed stderr).
pub fn report(e: &HostError) {
    let _ = writeln!(std::io::stderr().lock(), "error: {e}");
}

/// Handles a command-line parse error: help and version go to stdout (status 0); a usage error
/// becomes the one line `error: …` on stderr with status 2 (clap's several lines joined, without
/// its usage block).
pub fn clap_error(e: &clap::Error) -> ExitCode {
    if !e.use_stderr() {
        out(format_args!("{e}"));
        return ExitCode::SUCCESS;
    }
    let text = e.to_string();
    let message: Vec<&str> = text
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty())
        .collect();
    let message = message.join(" ");
    let message = message.strip_prefix("error:").unwrap_or(&message).trim();
    report(&HostError::Usage(format!("{message} (see --help)")));
    ExitCode::from(2)
}
