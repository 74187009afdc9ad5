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
pub mod expert;
pub mod export;
pub mod inspect;
pub mod run;
pub mod study;
pub mod train;

/// A subcommand's arguments, defined only when clap parses that subcommand or renders its help.
///
/// clap builds every argument of every subcommand before it parses anything: for `friq train`
/// that is the arguments of five other subcommands as well, and the pages of code that build
/// them, on every start. Deferred, `friq profiles` takes 0.93 of the process time
/// (docs/performance-log.md, item 24).
#[derive(Debug, Default)]
pub struct Deferred<T>(pub T);

impl<T: clap::FromArgMatches> clap::FromArgMatches for Deferred<T> {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<Self, clap::Error> {
        T::from_arg_matches(m).map(Self)
    }
    fn from_arg_matches_mut(m: &mut clap::ArgMatches) -> Result<Self, clap::Error> {
        T::from_arg_matches_mut(m).map(Self)
    }
    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        self.0.update_from_arg_matches(m)
    }
    fn update_from_arg_matches_mut(&mut self, m: &mut clap::ArgMatches) -> Result<(), clap::Error> {
        self.0.update_from_arg_matches_mut(m)
    }
}

impl<T: Args> Args for Deferred<T> {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        cmd.defer(|cmd| keeping_about(cmd, T::augment_args))
    }
    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        cmd.defer(|cmd| keeping_about(cmd, T::augment_args_for_update))
    }
}

/// `augment(cmd)` with `cmd`'s help text: an `Args` struct's doc comment would otherwise replace
/// the subcommand's (its variant's), which the derive sets before the deferred call runs.
fn keeping_about(cmd: clap::Command, augment: fn(clap::Command) -> clap::Command) -> clap::Command {
    use clap::builder::{Resettable, StyledStr};
    // `None` resets a text the augmentation set.
    let about = Resettable::<StyledStr>::from(cmd.get_about().cloned());
    let long_about = Resettable::<StyledStr>::from(cmd.get_long_about().cloned());
    augment(cmd).about(about).long_about(long_about)
}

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

/// What [`ProfileArgs`] select: a file, or a built-in profile by name.
enum Selected<'a> {
    File(&'a Path),
    Builtin(&'a str),
}

impl ProfileArgs {
    /// The selection, `reference` when none is given.
    fn selected(&self) -> Selected<'_> {
        match (&self.profile, &self.config) {
            (_, Some(path)) => Selected::File(path),
            (Some(name), None) => Selected::Builtin(name),
            (None, None) => Selected::Builtin("reference"),
        }
    }

    /// The selected profile (`reference` when none is given).
    pub fn load(&self) -> Result<Profile, HostError> {
        match self.selected() {
            Selected::File(path) => Profile::load(path),
            Selected::Builtin(name) => Profile::builtin(name),
        }
    }

    /// The same selection as command-line arguments, for a child process of this binary.
    pub fn to_args(&self) -> Vec<std::ffi::OsString> {
        match self.selected() {
            Selected::File(path) => vec!["--config".into(), path.into()],
            Selected::Builtin(name) => vec!["--profile".into(), name.into()],
        }
    }
}

/// Writes `text` to `path`, naming the path on failure.
pub fn write_file(path: &Path, text: &str) -> Result<(), HostError> {
    std::fs::write(path, text).map_err(|e| HostError::io(path, &e))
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
