//! `amr study STUDY.ron`: the variants of one base deck run side by side and measured
//! against one reference: a refinement-criterion experiment (variants of `amr.*`
//! branched from one checkpoint), a resolution study (an order of accuracy between
//! successive variants) or a physics case matrix (variants of physics run from t = 0).
//!
//! A study file names the base deck, overrides applied to every run, where the variants
//! start (`branch`), the reference, the fields, times and norm of the errors, and the
//! variants, each a list of `KEY=VALUE` deck overrides as `amr run` takes them. The study
//! runs each variant into its own folder (`runs`), then measures each against the
//! reference with [`crate::compare`] and writes the table and the plot (`table`,
//! `chart`). A study file is read like a deck: closed structs, errors with file, line
//! and field, and `KEY=VALUE` overrides of its own fields on the command line.
//!
//! Paths: `deck` is relative to the study file's folder (the two are inputs kept
//! together); `output`, a `Checkpoint` branch and a `Run` or `Plotfile` reference are
//! relative to the current directory, like a deck's `output.dir` (they are outputs of
//! runs).

use crate::compare::{Grid, Norm};
use crate::deck::{apply_overrides, load_deck, parse_deck, ron_options, syntax_error, Deck, DeckError};
use crate::ron_text::field_line;
use crate::validate::Refusal;
use runs::{run_jobs, Job, Outcome};
use serde::Deserialize;
use std::path::{Path, PathBuf};

mod chart;
mod runs;
mod table;

/// A study file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Printed over the table (default: empty).
    #[serde(default)]
    pub title: String,
    /// The base deck, relative to the study file's folder.
    pub deck: PathBuf,
    /// `KEY=VALUE` overrides of the base deck for every run (the branch run too), before
    /// each variant's own (default: none).
    #[serde(default)]
    pub overrides: Vec<String>,
    /// Where the variants start (default: absent, every variant from t = 0).
    #[serde(default)]
    pub branch: Option<Branch>,
    /// What the variants' errors are measured against (default: `MostRefined`).
    #[serde(default)]
    pub reference: Reference,
    /// The plot fields whose errors the table gives.
    pub fields: Vec<String>,
    /// The times at which they are measured; each run must write a plotfile there
    /// (default: the base deck's final time).
    #[serde(default)]
    pub times: Vec<f64>,
    /// The norm of the errors (default: `L1`).
    #[serde(default)]
    pub norm: Norm,
    /// The grid of each comparison (default: `Finer`; `Coarser` for orders of accuracy,
    /// see [`Grid`]).
    #[serde(default)]
    pub grid: Grid,
    /// Fields (of `fields`) whose order of convergence between successive variants the
    /// table gives: log(e_prev / e) / log(h_prev / h), e the error and h the finest cell
    /// size along x (default: none).
    #[serde(default)]
    pub order: Vec<String>,
    pub variants: Vec<Variant>,
    /// The study's folder: `variants/NAME/`, `branch/`, `study.csv`, `study.png`
    /// (default: `out/study`).
    #[serde(default = "default_output")]
    pub output: PathBuf,
}

fn default_output() -> PathBuf {
    PathBuf::from("out/study")
}

/// Where the variants start.
#[derive(Clone, Debug, Deserialize)]
pub enum Branch {
    /// From the state at this time: the study runs the base deck (with the study's
    /// overrides) to it into `branch/`, with a checkpoint there.
    At(f64),
    /// From this checkpoint (`amr run --restart`).
    Checkpoint(PathBuf),
}

/// The reference of the errors.
#[derive(Clone, Debug, Default, Deserialize)]
pub enum Reference {
    /// The variant whose deck allows the finest grid (base cells times the ratios up
    /// to `max_level`); of equals, the one that did the most cell-updates.
    #[default]
    MostRefined,
    /// The variant of this name.
    Variant(String),
    /// The plotfiles of this run's folder, at each time measured.
    Run(PathBuf),
    /// This plotfile, at every time measured.
    Plotfile(PathBuf),
}

/// One variant: the base deck with these overrides.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    /// Its folder's name: letters, digits, `_`, `-` and `.`.
    pub name: String,
    /// `KEY=VALUE` deck overrides, after the study's (default: none).
    #[serde(default)]
    pub overrides: Vec<String>,
    /// Run from t = 0 even when the study branches (default: false): a variant of
    /// other geometry, boundaries or physics cannot continue the branch's checkpoint.
    #[serde(default)]
    pub from_start: bool,
}

/// How `amr study` was asked to run.
#[derive(Clone, Debug)]
pub struct StudyOptions {
    /// The `amr` program the runs are made with (this one).
    pub exe: PathBuf,
    /// The study's folder instead of its `output`.
    pub out: Option<PathBuf>,
    /// Runs at a time.
    pub jobs: usize,
    /// `KEY=VALUE` overrides of the study file's fields.
    pub overrides: Vec<String>,
    pub quiet: bool,
}

/// Why a study stopped before its table.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A bad study file, a deck or checkpoint it cannot use, a failed branch run.
    #[error("{0}")]
    Input(String),
    /// The table or the plot could not be written.
    #[error("{0}")]
    Output(String),
}

/// A finished study: its printed table, the files written, and how many variants
/// failed.
pub struct StudyReport {
    pub table: String,
    pub csv: PathBuf,
    pub png: PathBuf,
    pub failed: usize,
}

/// Reads the study file at `path` with `KEY=VALUE` overrides of its fields, and checks
/// it; errors name the file, line and field as a deck's do.
pub fn load_study(path: &Path, overrides: &[String]) -> Result<Study, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read the study: {e}", path.display()))?;
    let parse = |text: &str| ron_options().from_str::<Study>(text);
    let text = apply_overrides(&text, path, overrides, parse).map_err(|e| e.to_string())?;
    let study = parse(&text).map_err(|e| syntax_error(path, &e).to_string())?;
    check(&study).map_err(|Refusal { field, reason }| {
        DeckError::Invalid {
            path: path.to_path_buf(),
            line: field_line(&text, &field),
            field,
            reason,
        }
        .to_string()
    })?;
    Ok(study)
}

/// What the deck's types cannot say: names usable as folders, once each; fields to
/// compare; known names where the study refers to them.
fn check(study: &Study) -> Result<(), Refusal> {
    let refuse = |field: String, reason: &str| {
        Err(Refusal {
            field,
            reason: reason.to_string(),
        })
    };
    if study.fields.is_empty() {
        return refuse("fields".into(), "names no field to compare");
    }
    if study.variants.is_empty() {
        return refuse("variants".into(), "is empty: a study needs a variant");
    }
    for (n, f) in study.order.iter().enumerate() {
        if !study.fields.contains(f) {
            return refuse(format!("order.{n}"), "is not one of `fields`");
        }
    }
    for (n, t) in study.times.iter().enumerate() {
        if !(t.is_finite() && *t >= 0.0) {
            return refuse(format!("times.{n}"), "must be a time >= 0");
        }
    }
    if let Some(Branch::At(t)) = study.branch {
        if !(t.is_finite() && t > 0.0) {
            return refuse("branch".into(), "must branch at a time > 0");
        }
    }
    for (n, v) in study.variants.iter().enumerate() {
        let usable = |c: char| c.is_ascii_alphanumeric() || "_-.".contains(c);
        if v.name.is_empty() || v.name.starts_with('.') || !v.name.chars().all(usable) {
            return refuse(
                format!("variants.{n}.name"),
                "must be letters, digits, `_`, `-` and `.` (not first): it names the variant's folder",
            );
        }
        if study.variants[..n].iter().any(|w| w.name == v.name) {
            return refuse(format!("variants.{n}.name"), "names an earlier variant too");
        }
    }
    if let Reference::Variant(name) = &study.reference {
        if !study.variants.iter().any(|v| &v.name == name) {
            return refuse("reference".into(), "names no variant of the study");
        }
    }
    Ok(())
}

/// Refuses a field to compare that the base deck's plotfiles will not have (its
/// physics module's plot fields, and its criteria's `tag_NAME` with `plot_tags`).
fn check_fields(path: &Path, study: &Study, base: &Deck) -> Result<(), String> {
    let mut known = crate::problems::setup(base).physics.module().plot_fields();
    if base.amr.plot_tags {
        known.extend(base.amr.criteria.iter().map(|c| format!("tag_{}", c.name)));
    }
    match study.fields.iter().position(|f| !known.contains(f)) {
        None => Ok(()),
        Some(n) => Err(format!(
            "{}{}: `fields.{n}` is not a field of the base deck's plotfiles; they have {}",
            path.display(),
            study_line(path, &format!("fields.{n}")),
            known.join(", ")
        )),
    }
}

/// A variant as the study runs it: its deck and resolved deck text (or why the deck
/// was refused), every override it runs with, and whether it starts at t = 0.
struct Planned {
    deck: Result<(Deck, String), String>,
    overrides: Vec<String>,
    from_start: bool,
}

/// Runs the study at `path`: every variant not finished before, then the table (CSV and
/// printed) and the plot. A variant that fails is a row with its status; the study
/// fails only when it cannot start (a bad study file, base deck or branch).
pub fn run_study(path: &Path, options: &StudyOptions) -> Result<StudyReport, StudyError> {
    let study = load_study(path, &options.overrides).map_err(StudyError::Input)?;
    let deck_path = path.parent().unwrap_or(Path::new("")).join(&study.deck);
    let out = options.out.clone().unwrap_or_else(|| study.output.clone());
    let (base, _) = load_deck(&deck_path, &study.overrides).map_err(|e| {
        let line = study_line(path, "overrides");
        StudyError::Input(format!("{}{line}: the base deck with `overrides`: {e}", path.display()))
    })?;
    check_fields(path, &study, &base).map_err(StudyError::Input)?;
    let times = if study.times.is_empty() {
        vec![base.time.final_time]
    } else {
        study.times.clone()
    };

    let planned: Vec<Planned> = study
        .variants
        .iter()
        .map(|v| {
            let overrides: Vec<String> = study.overrides.iter().chain(&v.overrides).cloned().collect();
            let deck = load_deck(&deck_path, &overrides).map_err(|e| e.to_string());
            Planned {
                deck,
                overrides,
                from_start: v.from_start || study.branch.is_none(),
            }
        })
        .collect();

    let checkpoint = branch_checkpoint(path, &study, &planned, &deck_path, &base, &out, options)?;
    let jobs: Vec<Job> = study
        .variants
        .iter()
        .zip(&planned)
        .filter_map(|(v, p)| {
            let (_, resolved) = p.deck.as_ref().ok()?;
            let dir = out.join("variants").join(&v.name);
            let mut args = vec!["run".to_string(), deck_path.display().to_string()];
            args.extend(["--out".to_string(), dir.display().to_string()]);
            if let (Some(chk), false) = (&checkpoint, p.from_start) {
                args.extend(["--restart".to_string(), chk.display().to_string()]);
            }
            args.extend(p.overrides.iter().cloned());
            Some(Job {
                name: v.name.clone(),
                dir,
                args,
                resolved: resolved.clone(),
            })
        })
        .collect();
    let mut outcomes = run_jobs(&jobs, &options.exe, options.jobs.max(1), options.quiet).into_iter();
    let rows = study
        .variants
        .iter()
        .zip(&planned)
        .map(|(v, p)| {
            let outcome = match &p.deck {
                Err(why) => Outcome::Refused(why.clone()),
                Ok(_) => outcomes.next().expect("one outcome per job"),
            };
            table::Row::new(&v.name, out.join("variants").join(&v.name), outcome)
        })
        .collect();

    let decks: Vec<Option<&Deck>> = planned.iter().map(|p| p.deck.as_ref().ok().map(|(d, _)| d)).collect();
    let measured = table::measure(&study, &times, rows, &decks);
    std::fs::create_dir_all(&out).map_err(|e| StudyError::Output(format!("{}: {e}", out.display())))?;
    let csv = out.join("study.csv");
    std::fs::write(&csv, measured.csv()).map_err(|e| StudyError::Output(format!("{}: {e}", csv.display())))?;
    let png = out.join("study.png");
    crate::image::write_png(&png, &measured.chart()).map_err(StudyError::Output)?;
    Ok(StudyReport {
        table: measured.printed(&study.title, &out),
        csv,
        png,
        failed: measured.failed(),
    })
}

/// The checkpoint the branching variants continue, once each of them can: the study's
/// `Checkpoint`, or the one the run to the `At` time writes (run first, or reused).
fn branch_checkpoint(
    path: &Path,
    study: &Study,
    planned: &[Planned],
    deck_path: &Path,
    base: &Deck,
    out: &Path,
    options: &StudyOptions,
) -> Result<Option<PathBuf>, StudyError> {
    match &study.branch {
        None => Ok(None),
        Some(Branch::Checkpoint(chk)) => {
            let deck = checkpoint_deck(chk).map_err(StudyError::Input)?;
            check_branches(path, study, planned, &deck, chk).map_err(StudyError::Input)?;
            Ok(Some(chk.clone()))
        }
        Some(Branch::At(t)) => {
            let (job, deck) = branch_job(deck_path, &study.overrides, base, *t, &out.join("branch"))?;
            let chk_name = format!("the checkpoint at t = {t:e} of {}", job.dir.display());
            check_branches(path, study, planned, &deck, Path::new(&chk_name)).map_err(StudyError::Input)?;
            match run_jobs(std::slice::from_ref(&job), &options.exe, 1, options.quiet).remove(0) {
                Outcome::Failed(why) => Err(StudyError::Input(format!(
                    "the run to the branch point t = {t:e} failed: {why}"
                ))),
                _ => Ok(Some(runs::newest_checkpoint(&job.dir).map_err(StudyError::Input)?)),
            }
        }
    }
}

/// `:LINE` where the study file writes `field`, or nothing.
fn study_line(path: &Path, field: &str) -> String {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|text| field_line(&text, field))
        .map_or(String::new(), |l| format!(":{l}"))
}

/// The deck of the run that wrote checkpoint `chk`.
fn checkpoint_deck(chk: &Path) -> Result<Deck, String> {
    let state = amr::checkpoint::read_checkpoint(chk).map_err(|e| format!("the study's branch: {e}"))?;
    parse_deck(&state.deck, chk, &[])
        .map(|(deck, _)| deck)
        .map_err(|e| format!("the study's branch: {}: its deck does not parse: {e}", chk.display()))
}

/// The run to the branch time `t` and its deck: the base deck with the study's
/// overrides, ending at `t` with a checkpoint (one, unless the deck asks for
/// checkpoints itself).
fn branch_job(
    deck_path: &Path,
    overrides: &[String],
    base: &Deck,
    t: f64,
    dir: &Path,
) -> Result<(Job, Deck), StudyError> {
    let mut overrides = overrides.to_vec();
    overrides.push(format!("time.final_time={t:e}"));
    if !base.output.checkpoints() {
        overrides.extend([
            format!("output.checkpoint_every_time={t:e}"),
            "output.checkpoint_keep=1".into(),
        ]);
    }
    let (deck, resolved) = load_deck(deck_path, &overrides).map_err(|e| StudyError::Input(e.to_string()))?;
    let mut args = vec!["run".to_string(), deck_path.display().to_string()];
    args.extend(["--out".to_string(), dir.display().to_string()]);
    args.extend(overrides);
    let job = Job {
        name: "branch".into(),
        dir: dir.to_path_buf(),
        args,
        resolved,
    };
    Ok((job, deck))
}

/// Refuses, naming each, the variants that would branch from the checkpoint `chk` (of
/// a run of `deck`) with other geometry, boundaries or physics: a run cannot change
/// them midway (`amr run --restart` refuses it too, after the branch run).
fn check_branches(path: &Path, study: &Study, planned: &[Planned], deck: &Deck, chk: &Path) -> Result<(), String> {
    let value =
        |d: &Deck| serde_json::json!({"geometry": d.geometry, "boundaries": d.boundaries, "physics": d.physics});
    let mut refused = Vec::new();
    for (n, (v, p)) in study.variants.iter().zip(planned).enumerate() {
        let Ok((variant, _)) = &p.deck else { continue };
        if p.from_start {
            continue;
        }
        if let Some((field, mine, theirs)) = first_difference(&value(variant), &value(deck), String::new()) {
            refused.push(format!(
                "{}{}: variant `{}` cannot branch from {}: its `{field}` is {mine}, the checkpoint's {theirs}, \
                 and a run cannot change its geometry, boundaries or physics midway; \
                 run it from t = 0 with `from_start: true` in its entry (variants.{n})",
                path.display(),
                study_line(path, &format!("variants.{n}")),
                v.name,
                chk.display()
            ));
        }
    }
    if refused.is_empty() {
        Ok(())
    } else {
        Err(refused.join("\n"))
    }
}

/// The dotted path (after `path`) of the first value where `a` and `b` differ, with
/// both values; an enum variant's name is looked through, as overrides do.
fn first_difference(a: &serde_json::Value, b: &serde_json::Value, path: String) -> Option<(String, String, String)> {
    use serde_json::Value;
    let join = |key: &str| {
        if path.is_empty() {
            key.to_string()
        } else {
            format!("{path}.{key}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) if x.len() == 1 && y.len() == 1 && x.keys().eq(y.keys()) => {
            let (key, va) = x.iter().next().expect("one entry");
            let variant = key.starts_with(|c: char| c.is_ascii_uppercase());
            first_difference(va, &y[key], if variant { path } else { join(key) })
        }
        (Value::Object(x), Value::Object(y)) => {
            x.keys().chain(y.keys().filter(|k| !x.contains_key(*k))).find_map(|k| {
                let (va, vb) = (x.get(k).unwrap_or(&Value::Null), y.get(k).unwrap_or(&Value::Null));
                first_difference(va, vb, join(k))
            })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(n, (va, vb))| first_difference(va, vb, join(&n.to_string()))),
        _ if a != b => Some((path, abbreviated(a), abbreviated(b))),
        _ => None,
    }
}

/// A JSON value as the message shows it: at most 60 characters.
fn abbreviated(v: &serde_json::Value) -> String {
    let text = v.to_string();
    match text.char_indices().nth(60) {
        Some((at, _)) => format!("{}...", &text[..at]),
        None => text,
    }
}
