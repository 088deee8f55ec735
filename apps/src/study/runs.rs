//! Running a study's runs, each as a child process of this program (`amr run ... --out
//! DIR`): a run that fails, or crashes, ends its own process only, the others go on;
//! each run's memory is measured in its own process (`max_rss_bytes` of its
//! `run_summary.json`), not mixed with the study's or another run's; and a run is
//! exactly what `amr run` with the same arguments does, so any of its folders can be
//! reproduced, restarted or compared by hand.
//!
//! A run's folder holds a complete result when it has `run_summary.json` and the
//! study's marker ([`MARKER`], written after the run succeeded) records the same
//! arguments and resolved deck: that run is reused, not run again. Any other folder the
//! study made (it has `run.log`, the child's output) is emptied and run again; a failed
//! run is retried on the next study.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The marker of a finished run: the arguments and resolved deck it ran with.
const MARKER: &str = "study_run.json";
/// The child's output (stdout and stderr; its progress lines and any error).
const LOG: &str = "run.log";

/// One `amr run` of the study.
#[derive(Clone, Debug)]
pub(crate) struct Job {
    pub name: String,
    pub dir: PathBuf,
    /// The program's arguments.
    pub args: Vec<String>,
    /// The resolved deck the run will write as `inputs.ron`.
    pub resolved: String,
}

#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct Marker {
    args: Vec<String>,
    deck: String,
}

/// What a finished run cost, from its `run_summary.json`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cost {
    /// This run's own: a restarted run's total minus the checkpoint's.
    pub cell_updates: u64,
    pub peak_cells: u64,
    pub wall_seconds: f64,
    pub max_rss_bytes: Option<u64>,
}

/// How a variant ended.
#[derive(Clone, Debug)]
pub(crate) enum Outcome {
    /// Run now.
    Ran(Cost),
    /// Finished by an earlier study.
    Reused(Cost),
    /// The run failed: why, as its error says.
    Failed(String),
    /// Not run: its deck was refused.
    Refused(String),
}

/// Runs `jobs`, `parallel` at a time, and returns their outcomes in order. With
/// several at a time each run gets an equal share of the cores as its rayon threads
/// (unless `RAYON_NUM_THREADS` says otherwise), so that they do not oversubscribe.
pub(crate) fn run_jobs(jobs: &[Job], exe: &Path, parallel: usize, quiet: bool) -> Vec<Outcome> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = (parallel > 1 && std::env::var_os("RAYON_NUM_THREADS").is_none()).then(|| (cores / parallel).max(1));
    let next = AtomicUsize::new(0);
    let outcomes: Mutex<Vec<Option<Outcome>>> = Mutex::new(vec![None; jobs.len()]);
    std::thread::scope(|s| {
        for _ in 0..parallel.clamp(1, jobs.len().max(1)) {
            s.spawn(|| loop {
                let n = next.fetch_add(1, Ordering::SeqCst);
                let Some(job) = jobs.get(n) else { break };
                let outcome = run_job(job, exe, threads, quiet);
                outcomes.lock().expect("no job panics holding the lock")[n] = Some(outcome);
            });
        }
    });
    outcomes
        .into_inner()
        .expect("no job panics holding the lock")
        .into_iter()
        .map(|o| o.expect("every job ran"))
        .collect()
}

fn run_job(job: &Job, exe: &Path, threads: Option<usize>, quiet: bool) -> Outcome {
    let marker = Marker {
        args: job.args.clone(),
        deck: job.resolved.clone(),
    };
    let say = |what: &str| {
        if !quiet {
            eprintln!("study: `{}` {what}", job.name);
        }
    };
    if finished(&job.dir, &marker) {
        if let Ok(cost) = cost(&job.dir) {
            say("finished before, reused");
            return Outcome::Reused(cost);
        }
    }
    say("running");
    match run_child(job, exe, threads).and_then(|()| {
        let cost = cost(&job.dir)?;
        let text = serde_json::to_string_pretty(&marker).expect("a marker serialises");
        std::fs::write(job.dir.join(MARKER), text).map_err(|e| format!("{}: {e}", job.dir.display()))?;
        Ok(cost)
    }) {
        Ok(cost) => {
            say(&format!("done in {:.2} s", cost.wall_seconds));
            Outcome::Ran(cost)
        }
        Err(why) => {
            say(&format!("failed: {why}"));
            Outcome::Failed(why)
        }
    }
}

/// Whether `dir` holds the complete result of the run `marker` describes.
fn finished(dir: &Path, marker: &Marker) -> bool {
    let recorded = std::fs::read_to_string(dir.join(MARKER))
        .ok()
        .and_then(|text| serde_json::from_str::<Marker>(&text).ok());
    recorded.as_ref() == Some(marker) && dir.join("run_summary.json").is_file()
}

/// Runs the job's `amr run` into its emptied folder; the error is the run's own
/// message (its last `error:` line) with its exit status and log.
fn run_child(job: &Job, exe: &Path, threads: Option<usize>) -> Result<(), String> {
    let dir = &job.dir;
    if dir.exists() {
        if !dir.join(LOG).exists() {
            return Err(format!(
                "{} exists and the study did not make it; remove it or choose another study folder",
                dir.display()
            ));
        }
        std::fs::remove_dir_all(dir).map_err(|e| format!("emptying {}: {e}", dir.display()))?;
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let log_path = dir.join(LOG);
    let log = std::fs::File::create(&log_path).map_err(|e| format!("{}: {e}", log_path.display()))?;
    let log_err = log.try_clone().map_err(|e| format!("{}: {e}", log_path.display()))?;
    let mut command = Command::new(exe);
    command.args(&job.args).stdin(Stdio::null()).stdout(log).stderr(log_err);
    if let Some(n) = threads {
        command.env("RAYON_NUM_THREADS", n.to_string());
    }
    let status = command
        .status()
        .map_err(|e| format!("cannot start {}: {e}", exe.display()))?;
    if status.success() {
        return Ok(());
    }
    let text = std::fs::read_to_string(&log_path).unwrap_or_default();
    let error = text
        .lines()
        .rev()
        .find_map(|l| l.strip_prefix("error: "))
        .unwrap_or("no error message");
    use std::os::unix::process::ExitStatusExt;
    let how = match (status.code(), status.signal()) {
        (Some(code), _) => format!("exit {code}"),
        (None, Some(signal)) => format!("killed by signal {signal}"),
        (None, None) => "ended abnormally".to_string(),
    };
    Err(format!("{error} ({how}; log: {})", log_path.display()))
}

/// The cost of the finished run in `dir`.
fn cost(dir: &Path) -> Result<Cost, String> {
    let path = dir.join("run_summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let s: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let missing = |what: &str| format!("{}: no `{what}`", path.display());
    let total = s["cell_updates"]["total"]
        .as_u64()
        .ok_or_else(|| missing("cell_updates.total"))?;
    let before = s["restarted_from"]["cell_updates"].as_u64().unwrap_or(0);
    Ok(Cost {
        cell_updates: total - before,
        peak_cells: s["peak_cells"].as_u64().ok_or_else(|| missing("peak_cells"))?,
        wall_seconds: s["wall_seconds"]["total"]
            .as_f64()
            .ok_or_else(|| missing("wall_seconds.total"))?,
        max_rss_bytes: s["max_rss_bytes"].as_u64(),
    })
}

/// The newest checkpoint (`chkNNNNN.h5`, by step) in `dir`.
pub(crate) fn newest_checkpoint(dir: &Path) -> Result<PathBuf, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            name.starts_with("chk") && name.ends_with(".h5")
        })
        .max()
        .ok_or_else(|| format!("{}: the run wrote no checkpoint", dir.display()))
}
