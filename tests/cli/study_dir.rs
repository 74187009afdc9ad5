//! `friq study --out DIR` replaces DIR whole: a study killed at any point leaves the previous
//! set of files or the new one, never a mix; a second study on DIR while one runs fails at once.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A study's files, by name (`summary.md` without its wall time, which differs run to run).
type Set = BTreeMap<String, Vec<u8>>;

/// `friq study --runs 2 --seed SEED --out OUT` (`--runs 6 --jobs 1` with `long`).
fn study(out: &Path, seed: u32, long: bool) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_friq"));
    let runs = if long { "6" } else { "2" };
    c.args([
        "study",
        "--runs",
        runs,
        "--seed",
        &seed.to_string(),
        "--out",
    ])
    .arg(out)
    .args(if long { &["--jobs", "1"][..] } else { &[] })
    .stdin(Stdio::null())
    .stdout(Stdio::null())
    .stderr(Stdio::piped());
    c
}

fn run(mut c: Command) -> Output {
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// `Wall time 0.3 s.` removed.
fn without_wall_time(text: &[u8]) -> Vec<u8> {
    let text = String::from_utf8_lossy(text);
    match text.find("Wall time ") {
        Some(at) => {
            let end = text[at..].find(" s.").map_or(text.len(), |e| at + e + 3);
            format!("{}{}", &text[..at], &text[end..]).into_bytes()
        }
        None => text.into_owned().into_bytes(),
    }
}

fn read_set(dir: &Path) -> Set {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Set::new();
    };
    entries
        .map(|e| {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            let bytes = std::fs::read(e.path()).unwrap();
            let bytes = if name == "summary.md" {
                without_wall_time(&bytes)
            } else {
                bytes
            };
            (name, bytes)
        })
        .collect()
}

/// Which of `old` and `new` `dir` holds, or what is wrong with it.
fn which(dir: &Path, old: &Set, new: &Set) -> Result<&'static str, String> {
    let now = read_set(dir);
    if &now == old {
        return Ok("old");
    }
    if &now == new {
        return Ok("new");
    }
    let mixed: Vec<String> = now
        .iter()
        .map(|(name, bytes)| {
            let from = if old.get(name) == Some(bytes) {
                "old"
            } else if new.get(name) == Some(bytes) {
                "new"
            } else {
                "neither"
            };
            format!("{name} ({} bytes): {from}", bytes.len())
        })
        .collect();
    Err(format!("a mix: {mixed:?}"))
}

/// Kills `child` once `runs.csv` in `dir` is no longer `old`'s (or it ended).
fn kill_when_changed(child: &mut Child, dir: &Path, old: &Set) {
    let path = dir.join("runs.csv");
    while child.try_wait().unwrap().is_none() {
        if std::fs::read(&path).ok().as_ref() != old.get("runs.csv") {
            break;
        }
        std::thread::yield_now();
    }
    let _ = child.kill();
    let _ = child.wait();
}

#[test]
fn a_killed_study_leaves_the_old_set_or_the_new_one() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path().join("study");
    // The new set, made elsewhere (another DIR name gives the same files).
    let elsewhere = scratch.path().join("elsewhere");
    run(study(&elsewhere, 2, false));
    let new = read_set(&elsewhere);
    run(study(&dir, 1, false));
    let old = read_set(&dir);
    assert_eq!(old.len(), 6);
    assert_ne!(old.get("runs.csv"), new.get("runs.csv"));
    let began = Instant::now();
    run(study(&dir, 1, false));
    let whole = began.elapsed();
    // Kills spread over a whole run (its write phase included), then one as soon as DIR changes.
    for k in 0..=16 {
        if which(&dir, &old, &new) != Ok("old") {
            run(study(&dir, 1, false));
        }
        let mut child = study(&dir, 2, false).spawn().unwrap();
        if k < 16 {
            std::thread::sleep(whole * k / 12);
            let _ = child.kill();
            let _ = child.wait();
        } else {
            kill_when_changed(&mut child, &dir, &old);
        }
        if let Err(e) = which(&dir, &old, &new) {
            panic!("killed after {k}/12 of a run: {e}");
        }
    }
    // What a killed study leaves beside DIR neither blocks the next one nor outlives it.
    run(study(&dir, 2, false));
    assert_eq!(which(&dir, &old, &new), Ok("new"));
    let mut beside: Vec<String> = std::fs::read_dir(scratch.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("study"))
        .collect();
    beside.sort();
    assert_eq!(beside, [".study.lock", "study"]);
}

#[test]
fn a_second_study_on_the_same_out_fails_at_once() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path().join("study");
    // Long enough (one thread, more runs) to be still running when the second starts.
    let mut first = study(&dir, 1, true).spawn().unwrap();
    // The first holds the lock once its staging directory exists (on old code it never does).
    let waiting = Instant::now();
    while waiting.elapsed() < Duration::from_secs(2) {
        let staged = std::fs::read_dir(scratch.path()).unwrap().any(|e| {
            e.unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with(".study.new-")
        });
        if staged {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let began = Instant::now();
    let second = study(&dir, 2, false).output().unwrap();
    let took = began.elapsed();
    let still_running = first.try_wait().unwrap().is_none();
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with(&format!(
            "error: {}: another friq process is writing it",
            dir.display()
        )),
        "{stderr}"
    );
    assert!(
        still_running && took < Duration::from_secs(1),
        "took {took:?}"
    );
    let first = first.wait_with_output().unwrap();
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert_eq!(read_set(&dir).len(), 6);
}

#[test]
fn a_study_does_not_replace_a_directory_holding_other_files() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path().join("results");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let began = Instant::now();
    let out = study(&dir, 1, false).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("holds `notes.txt`"), "{stderr}");
    // Refused before the runs, not after them.
    assert!(began.elapsed() < Duration::from_secs(1));
    assert_eq!(read_set(&dir).len(), 1);
}

#[cfg(unix)]
#[test]
fn a_study_whose_write_fails_keeps_the_old_set() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path().join("study");
    run(study(&dir, 1, false));
    let old = read_set(&dir);
    // Files limited to 512 or 1024 bytes (by the shell): the plots cannot be written.
    let out = Command::new("sh")
        .arg("-c")
        .arg("ulimit -f 1 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_friq"))
        .args(["study", "--runs", "2", "--seed", "2", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(read_set(&dir) == old, "the old set was changed");
}
