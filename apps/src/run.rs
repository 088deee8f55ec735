//! The driver of `amr run`: set up, step the hierarchy to the final time, write output.

use crate::deck::{load_deck, Deck, DeckError};
use crate::failure::{exit_code, panic_message, PanicInjector};
use crate::problems::{initialize, setup, Physics, Setup};
use crate::progress::Progress;
use crate::summary::{CellUpdates, RankSummary, RunSummary, WallSeconds};
use crate::validate::Refusal;
use amr::cluster::RegridParams;
use amr::comm::Comm;
use amr::hierarchy::{Hierarchy, HierarchyError, RefinementParams};
use amr::level::Level;
use amr::physics::PhysicsModule;
use amr::plotfile::{write_plotfile, PlotLevel, PlotMeta};
use ndarray::Array4;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How `amr run` was asked to run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Output directory; the deck's `output.dir` when absent.
    pub out: Option<PathBuf>,
    /// `KEY=VALUE` overrides of deck fields, applied in order.
    pub overrides: Vec<String>,
    pub quiet: bool,
    /// Record the composite integrals of every component after each level-0 step
    /// (conservation checks; it costs a pass over all cells per step).
    pub record_integrals: bool,
    /// Continue from this checkpoint instead of the initial conditions.
    pub restart: Option<PathBuf>,
    /// Set (by a signal handler) to stop at the end of the current level-0 step after
    /// writing a checkpoint.
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// The ranks the run is distributed over (one process unless run under MPI).
    pub comm: Comm,
}

impl RunError {
    /// The exit code of `amr run` for this error ([`exit_code`]).
    pub fn exit_code(&self) -> u8 {
        match self {
            RunError::Failed { .. } => exit_code::UNPHYSICAL,
            RunError::Internal { .. } => exit_code::INTERNAL,
            RunError::Output { .. } => exit_code::OUTPUT,
            RunError::Interrupted { .. } => exit_code::INTERRUPTED,
            _ => exit_code::INPUT,
        }
    }

    /// Whether this rank knows more of the error than rank 0 does (the cell of a
    /// failure in a patch it owns).
    pub fn has_local_detail(&self) -> bool {
        matches!(self, RunError::Failed { failure, .. }
            if matches!(&**failure, HierarchyError::Step(f) if f.bad.is_some()))
    }
}

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Deck(#[from] Box<DeckError>),
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("step {step} (t = {time:e}) failed: {failure}; the last good state is in {} and {}", last_good.display(), checkpoint.display())]
    Failed {
        step: u64,
        time: f64,
        failure: Box<HierarchyError>,
        last_good: PathBuf,
        checkpoint: PathBuf,
    },
    #[error("step {step} (t = {time:e}) failed inside the program, {during}: {what}; the last good state is in {} and {}", last_good.display(), checkpoint.display())]
    Internal {
        step: u64,
        time: f64,
        /// Where the step was: level and phase.
        during: String,
        what: String,
        last_good: PathBuf,
        checkpoint: PathBuf,
    },
    #[error("after step {step}: {source}; the state of that step is in {}", checkpoint.display())]
    Output {
        step: u64,
        source: Box<RunError>,
        checkpoint: PathBuf,
    },
    #[error("setting up the hierarchy: {0}")]
    Setup(Box<HierarchyError>),
    #[error(transparent)]
    Checkpoint(#[from] Box<amr::checkpoint::CheckpointError>),
    #[error("{}: cannot restart from it: {what}", path.display())]
    Incompatible { path: PathBuf, what: String },
    #[error("interrupted at step {step} (t = {time:e}); continue with --restart {}", checkpoint.display())]
    Interrupted { step: u64, time: f64, checkpoint: PathBuf },
    #[error("time.fixed_dt = {fixed:e} exceeds the stable step {stable:e} (CFL 1) at step {step}")]
    UnstableFixedDt { fixed: f64, stable: f64, step: u64 },
}

/// The result of a finished run.
pub struct RunOutcome {
    pub deck: Deck,
    pub summary: RunSummary,
    pub physics: Physics,
    /// The final state, one level per entry (level 0 first).
    pub levels: Vec<Level>,
    /// With `record_integrals`: integrals of every component over the composite grid
    /// after each level-0 step (the initial state first).
    pub integrals: Vec<Vec<f64>>,
    pub out_dir: PathBuf,
}

impl RunOutcome {
    /// The final state of level 0.
    pub fn level(&self) -> &Level {
        &self.levels[0]
    }
}

/// Loads the deck at `path` and runs it.
pub fn run_file(path: &Path, options: &RunOptions) -> Result<RunOutcome, RunError> {
    let (deck, resolved) = load_deck(path, &options.overrides).map_err(Box::new)?;
    let physics = setup(&deck).physics;
    check_criteria(&deck, physics.module()).map_err(|Refusal { field, reason }| {
        RunError::Deck(Box::new(DeckError::Invalid {
            path: path.to_path_buf(),
            line: None,
            field,
            reason,
        }))
    })?;
    run_deck(deck, &resolved, options)
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Checks that every criterion reads fields and physics criteria the module has; a
/// refusal names the criterion's field path and says why.
fn check_criteria(deck: &Deck, physics: &dyn PhysicsModule) -> Result<(), Refusal> {
    let fields = physics.plot_fields();
    let known = physics.criteria();
    for (index, c) in deck.amr.criteria.iter().enumerate() {
        let error = |reason: String| Refusal {
            field: format!("amr.criteria.{index}.criterion"),
            reason: format!("(`{}`): {reason}", c.name),
        };
        if let Some(f) = c
            .criterion
            .fields()
            .into_iter()
            .find(|f| !fields.iter().any(|x| x == f))
        {
            return Err(error(format!("no field `{f}`; the fields are {}", fields.join(", "))));
        }
        if let Some(n) = c.criterion.physics_names().into_iter().find(|n| !known.contains(n)) {
            return Err(error(format!(
                "the physics module has no criterion `{n}`; it has {known:?}"
            )));
        }
    }
    Ok(())
}

/// Runs a parsed, validated deck; `resolved` is its text as written into the outputs.
///
/// The run executes on a thread of the rayon pool: the many short parallel loops of a
/// step then start without waking a pool thread and putting the caller to sleep each
/// time (which costs several percent of the wall time on small patches).
pub fn run_deck(deck: Deck, resolved: &str, options: &RunOptions) -> Result<RunOutcome, RunError> {
    rayon::scope(|_| run_in_pool(deck, resolved, options))
}

fn run_in_pool(deck: Deck, resolved: &str, options: &RunOptions) -> Result<RunOutcome, RunError> {
    let start = Instant::now();
    let out_dir = options.out.clone().unwrap_or_else(|| deck.output.dir.clone());
    let comm = &options.comm;
    // Rank 0 writes every file; the others compute and send it their data.
    let root = comm.rank() == 0;
    if root {
        std::fs::create_dir_all(&out_dir).map_err(io_error(&out_dir))?;
        std::fs::write(out_dir.join("inputs.ron"), resolved).map_err(io_error(&out_dir))?;
    }

    let Setup {
        geometry,
        physics,
        boundaries,
        initial,
    } = setup(&deck);
    let a = &deck.amr;
    let params = RefinementParams {
        max_level: a.max_level,
        ref_ratios: (0..a.max_level.max(1)).map(|l| a.ratio(l)).collect(),
        regrid_int: a.regrid_int,
        regrid: RegridParams {
            grid_eff: a.grid_eff,
            n_error_buf: a.n_error_buf,
            blocking_factor: a.blocking_factor,
            max_grid_size: a.max_grid_size,
            n_proper: a.n_proper,
        },
        max_grid_size: a.max_grid_size,
        subcycling: a.subcycling,
        criteria: a.criteria.clone(),
        interpolation: a.interpolation.map(|i| match i {
            crate::deck::Interpolation::ConservativeLinear => amr::component::Interpolation::ConservativeLinear,
            crate::deck::Interpolation::PiecewiseConstant => amr::component::Interpolation::PiecewiseConstant,
        }),
    };
    let injector = PanicInjector::from_env(physics.module());
    let module: &dyn PhysicsModule = match &injector {
        Some(hook) => hook,
        None => physics.module(),
    };
    let restart = match &options.restart {
        Some(path) => Some((path.clone(), load_restart(path, &deck)?)),
        None => None,
    };
    let (mut h, mut step, mut next_plot_time) = match restart {
        None => {
            let init = |level: &mut Level| initialize(level, &initial);
            let h = Hierarchy::new(geometry, params, module, boundaries, comm.clone(), &init)
                .map_err(|e| RunError::Setup(Box::new(e)))?;
            (
                h,
                0u64,
                deck.output.plot_every_time.map(|dt| dt.min(deck.time.final_time)),
            )
        }
        Some((path, (chk, old_deck))) => {
            let mut h = Hierarchy::from_state(geometry, params, module, boundaries, comm.clone(), chk.hierarchy)
                .map_err(|e| RunError::Setup(Box::new(e)))?;
            if old_deck.amr != deck.amr {
                // New refinement settings take effect at once.
                let t = h.time();
                h.regrid(0, t).map_err(|e| RunError::Setup(Box::new(e)))?;
                if !options.quiet && root {
                    eprintln!(
                        "restart from {}: the refinement settings changed, regridded at t = {t:e}",
                        path.display()
                    );
                }
            }
            let next = if old_deck.output.plot_every_time == deck.output.plot_every_time {
                chk.next_plot_time
            } else {
                deck.output
                    .plot_every_time
                    .map(|every| (((h.time() / every).floor() + 1.0) * every).min(deck.time.final_time))
            };
            (h, chk.step, next)
        }
    };
    let restarted = options.restart.is_some();

    let writer = PlotWriter {
        dir: &out_dir,
        resolved,
        title: &deck.title,
        plot_tags: deck.amr.plot_tags,
    };
    let io_time = std::cell::Cell::new(Duration::ZERO);
    let mut plotfiles = Vec::new();
    let write = |h: &mut Hierarchy, plotfiles: &mut Vec<PathBuf>| -> Result<PathBuf, RunError> {
        let t0 = Instant::now();
        let path = writer.write(h, physics.module())?;
        io_time.set(io_time.get() + t0.elapsed());
        plotfiles.push(path.clone());
        Ok(path)
    };
    if deck.output.plot_initial && !restarted {
        write(&mut h, &mut plotfiles)?;
    }
    let mut integrals = Vec::new();
    if options.record_integrals {
        integrals.push(h.composite_integrals());
    }

    let final_time = deck.time.final_time;
    let mut progress = Progress::new(final_time, options.quiet || !root);
    let loop_start = Instant::now();
    // A restart does not write again the plotfile of the step it starts from.
    let mut last_plotted_step = (deck.output.plot_initial || restarted).then_some(step);
    let mut checkpoints = Checkpointer::new(&deck, &out_dir, resolved, h.time(), comm.clone());
    while h.time() < final_time && step < deck.time.max_steps {
        let time = h.time();
        let stable = h.stable_dt(1.0);
        let dt = match deck.time.fixed_dt {
            Some(fixed) if fixed > stable => {
                return Err(RunError::UnstableFixedDt { fixed, stable, step });
            }
            Some(fixed) => fixed,
            None => deck.time.cfl * stable,
        };
        // Land exactly on the next output time and on the final time.
        let target = next_plot_time.unwrap_or(final_time).min(final_time);
        let t_end = if time + dt * (1.0 + 1e-12) >= target {
            target
        } else {
            time + dt
        };
        if let Some(hook) = &injector {
            hook.set_step(step + 1);
        }
        // A panic inside the step (a broken invariant, a worker thread's panic) ends the
        // run as an unphysical state does, from the state before the step.
        let stepped = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| h.step_to(t_end)));
        if let Err(panic) = &stepped {
            let what = panic_message(panic.as_ref());
            let during = h.activity();
            if comm.size() > 1 {
                // The other ranks wait in a collective this rank will never enter: the
                // state cannot be gathered. Exiting makes the MPI launcher end the job.
                eprintln!(
                    "error: rank {}: step {} (t = {t_end:e}) failed inside the program, {during}: {what}; \
                     the last checkpoint written is the last good state",
                    comm.rank(),
                    step + 1
                );
                std::process::exit(exit_code::INTERNAL as i32);
            }
            h.restore_last_good().map_err(|e| RunError::Setup(Box::new(e)))?;
            let last_good = write(&mut h, &mut plotfiles)?;
            let checkpoint = checkpoints.write(&h, step, next_plot_time)?;
            return Err(RunError::Internal {
                step: step + 1,
                time: t_end,
                during,
                what,
                last_good,
                checkpoint,
            });
        }
        if let Ok(Err(failure)) = stepped {
            let last_good = write(&mut h, &mut plotfiles)?;
            let checkpoint = checkpoints.write(&h, step, next_plot_time)?;
            return Err(RunError::Failed {
                step: step + 1,
                time: t_end,
                failure: Box::new(failure),
                last_good,
                checkpoint,
            });
        }
        step += 1;
        if options.record_integrals {
            integrals.push(h.composite_integrals());
        }
        let cells: u64 = h.levels.iter().map(|l| l.level.num_cells()).sum();
        progress.step(step, t_end, t_end - time, cells);

        let time_due = next_plot_time.is_some_and(|t| t_end >= t);
        let step_due = deck.output.plot_every_steps.is_some_and(|n| step % n == 0);
        if time_due {
            let every = deck.output.plot_every_time.expect("time_due implies an interval");
            next_plot_time = next_plot_time.map(|t| (t + every).min(final_time));
        }
        if time_due || step_due || t_end >= final_time {
            // A plotfile that cannot be written stops the run with this step checkpointed.
            let path = match write(&mut h, &mut plotfiles) {
                Ok(path) => path,
                Err(e) => {
                    let checkpoint = checkpoints.write(&h, step, next_plot_time)?;
                    return Err(RunError::Output {
                        step,
                        source: Box::new(e),
                        checkpoint,
                    });
                }
            };
            progress.note(&format!("wrote {}", path.display()));
            last_plotted_step = Some(step);
        }
        let last_step = t_end >= final_time || step >= deck.time.max_steps;
        // A signal may reach some ranks only; all stop if any was asked to.
        let stop = comm.any(
            options
                .stop
                .as_ref()
                .is_some_and(|s| s.load(std::sync::atomic::Ordering::SeqCst)),
        );
        if stop {
            let t0 = Instant::now();
            let checkpoint = checkpoints.write(&h, step, next_plot_time)?;
            io_time.set(io_time.get() + t0.elapsed());
            progress.finish();
            return Err(RunError::Interrupted {
                step,
                time: t_end,
                checkpoint,
            });
        }
        if checkpoints.due(step, t_end, last_step) {
            let t0 = Instant::now();
            let path = checkpoints.write(&h, step, next_plot_time)?;
            io_time.set(io_time.get() + t0.elapsed());
            progress.note(&format!("wrote {}", path.display()));
        }
    }
    if last_plotted_step != Some(step) {
        write(&mut h, &mut plotfiles)?;
    }
    progress.finish();
    let loop_seconds = loop_start.elapsed().as_secs_f64();

    // Levels that ever existed (a level may have been removed by the end).
    let deepest = h.steps_per_level.iter().rposition(|&n| n > 0).unwrap_or(0);
    let per_level: Vec<u64> = h.cell_updates_per_level[..=deepest].to_vec();
    let total_updates: u64 = per_level.iter().sum();
    let threads = rayon::current_num_threads();
    let total = start.elapsed().as_secs_f64();
    let t = &h.timers;
    let secs = |d: Duration| d.as_secs_f64();
    let (ph, gh, rg, rf, io) = (
        secs(t.physics),
        secs(t.ghost_exchange),
        secs(t.regrid),
        secs(t.reflux),
        secs(io_time.get()),
    );
    let rate = total_updates as f64 / loop_seconds.max(1e-300);
    let summary = RunSummary {
        title: deck.title.clone(),
        dim: h.geoms[0].dim,
        steps: step,
        steps_per_level: h.steps_per_level[..=deepest].to_vec(),
        final_time: h.time(),
        cells_per_level: h.levels.iter().map(|l| l.level.num_cells()).collect(),
        patches_per_level: h.levels.iter().map(|l| l.level.patches.len()).collect(),
        cell_updates: CellUpdates {
            total: total_updates,
            per_level,
        },
        wall_seconds: WallSeconds {
            physics: ph,
            ghost_exchange: gh,
            regrid: rg,
            reflux: rf,
            io,
            other: (total - ph - gh - rg - rf - io).max(0.0),
            total,
        },
        amr_bookkeeping_fraction: ((total - ph - io) / total).max(0.0),
        cell_updates_per_second: rate,
        threads,
        cell_updates_per_second_per_thread: rate / threads as f64,
        regrids: h.regrids,
        tagged_cells: h.tag_counts.clone(),
        plotfiles: plotfiles.iter().map(|p| p.display().to_string()).collect(),
        ranks: rank_summary(&h),
    };
    if root {
        let summary_path = out_dir.join("run_summary.json");
        let json = serde_json::to_string_pretty(&summary).expect("the summary serialises");
        std::fs::write(&summary_path, json + "\n").map_err(io_error(&summary_path))?;
    }
    let levels = h.levels.into_iter().map(|l| l.level).collect();
    Ok(RunOutcome {
        deck,
        summary,
        physics,
        levels,
        integrals,
        out_dir,
    })
}

/// Cells per rank, their imbalance and every rank's communication time (collective).
fn rank_summary(h: &Hierarchy) -> RankSummary {
    let comm = &h.comm;
    let mut cells_per_rank = vec![0u64; comm.size()];
    for lev in &h.levels {
        for (p, &owner) in lev.level.patches.iter().zip(&lev.level.owners) {
            cells_per_rank[owner] += p.valid.num_cells();
        }
    }
    let mean = cells_per_rank.iter().sum::<u64>() as f64 / comm.size() as f64;
    let max = cells_per_rank.iter().copied().max().unwrap_or(0) as f64;
    let communication_seconds = comm
        .all_gather(&[comm.seconds_communicating()])
        .iter()
        .map(|v| v[0])
        .collect();
    RankSummary {
        ranks: comm.size(),
        cells_per_rank,
        imbalance: if mean > 0.0 { max / mean } else { 1.0 },
        communication_seconds,
    }
}

/// Writes plotfiles of the current state, with provenance beside the data.
struct PlotWriter<'a> {
    dir: &'a Path,
    resolved: &'a str,
    title: &'a str,
    plot_tags: bool,
}

impl PlotWriter<'_> {
    fn write(&self, h: &mut Hierarchy, physics: &dyn PhysicsModule) -> Result<PathBuf, RunError> {
        let mut names = physics.plot_fields();
        let nphys = names.len();
        let time = h.time();
        let tag_names: Vec<String> = if self.plot_tags {
            h.params.criteria.iter().map(|c| c.name.clone()).collect()
        } else {
            Vec::new()
        };
        names.extend(tag_names.iter().map(|n| format!("tag_{n}")));
        let mut tags_per_level = Vec::new();
        for l in 0..h.levels.len() {
            tags_per_level.push(if tag_names.is_empty() {
                Vec::new()
            } else {
                h.fill_ghosts(l, time);
                h.evaluate_criteria(l, time).map_err(|e| RunError::Setup(Box::new(e)))?
            });
        }
        let mut levels = Vec::new();
        for (l, tags) in tags_per_level.iter().enumerate() {
            let level = &h.levels[l].level;
            let local: Vec<Option<Array4<f64>>> = level
                .patches
                .par_iter()
                .enumerate()
                .map(|(i, p)| {
                    if !level.is_local(i) {
                        return None;
                    }
                    let s = p.valid.size();
                    let mut out = Array4::zeros((names.len(), s[2] as usize, s[1] as usize, s[0] as usize));
                    physics.derive_plot_fields(p, &p.valid, &mut out);
                    for (n, name) in tag_names.iter().enumerate() {
                        if let Some((_, flags)) = tags.iter().find(|(c, _)| c == name) {
                            let slot = out.index_axis_mut(ndarray::Axis(0), nphys + n);
                            for (v, f) in slot.into_iter().zip(&flags[i]) {
                                *v = if *f { 1.0 } else { 0.0 };
                            }
                        }
                    }
                    Some(out)
                })
                .collect();
            levels.push(PlotLevel {
                geom: &h.geoms[l],
                boxes: level.boxes(),
                data: local,
                owners: level.owners.clone(),
                step: h.steps_per_level[l],
            });
        }
        let step = h.steps_per_level[0];
        let path = self.dir.join(format!("plt{step:05}"));
        let job_info = format!(
            "==== AMReX-layout plotfile written by amr {} ====\ntitle = {}\nstep = {step}\ntime = {time:.17e}\nthreads = {}\n",
            env!("CARGO_PKG_VERSION"),
            self.title,
            rayon::current_num_threads()
        );
        let meta = PlotMeta {
            names: &names,
            time,
            ref_ratios: &h.params.ref_ratios,
            extra_files: vec![
                ("job_info".into(), job_info),
                ("inputs.ron".into(), self.resolved.to_string()),
            ],
        };
        // Every rank writes its patches; rank 0 also the headers.
        write_plotfile(&path, &meta, &levels, &h.comm).map_err(io_error(&path))?;
        Ok(path)
    }
}

/// Reads a checkpoint and checks that the deck can continue it: the same geometry,
/// boundaries and physics (refinement and output settings may change).
fn load_restart(path: &Path, deck: &Deck) -> Result<(amr::checkpoint::Checkpoint, Deck), RunError> {
    let chk = amr::checkpoint::read_checkpoint(path).map_err(Box::new)?;
    let (old, _) = crate::deck::parse_deck(&chk.deck, path, &[]).map_err(|e| RunError::Incompatible {
        path: path.to_path_buf(),
        what: format!("its deck does not parse: {e}"),
    })?;
    for (section, same) in [
        ("geometry", old.geometry == deck.geometry),
        ("boundaries", old.boundaries == deck.boundaries),
        ("physics", old.physics == deck.physics),
    ] {
        if !same {
            return Err(RunError::Incompatible {
                path: path.to_path_buf(),
                what: format!(
                    "the deck's `{section}` differs from the checkpointed run's, and a run cannot change it midway"
                ),
            });
        }
    }
    Ok((chk, old))
}

/// When to write checkpoints, and the newest ones kept.
struct Checkpointer<'a> {
    every_steps: Option<u64>,
    every_time: Option<f64>,
    every_seconds: Option<f64>,
    keep: usize,
    dir: &'a Path,
    deck: &'a str,
    next_time: Option<f64>,
    last_wall: Instant,
    comm: Comm,
}

impl<'a> Checkpointer<'a> {
    fn new(deck: &Deck, dir: &'a Path, resolved: &'a str, time: f64, comm: Comm) -> Self {
        let o = &deck.output;
        Checkpointer {
            every_steps: o.checkpoint_every_steps,
            every_time: o.checkpoint_every_time,
            every_seconds: o.checkpoint_every_seconds,
            keep: o.checkpoint_keep,
            dir,
            deck: resolved,
            next_time: o
                .checkpoint_every_time
                .map(|every| ((time / every).floor() + 1.0) * every),
            last_wall: Instant::now(),
            comm,
        }
    }

    /// Whether the step just taken is checkpointed (always the last one when the deck
    /// asks for checkpoints at all).
    fn due(&mut self, step: u64, time: f64, last_step: bool) -> bool {
        let any = self.every_steps.is_some() || self.every_time.is_some() || self.every_seconds.is_some();
        let by_steps = self.every_steps.is_some_and(|n| step % n == 0);
        let by_time = self.next_time.is_some_and(|t| time >= t);
        if by_time {
            let every = self.every_time.expect("by_time implies an interval");
            self.next_time = Some(((time / every).floor() + 1.0) * every);
        }
        // Wall clocks differ between ranks: all checkpoint when any one is due.
        let by_wall = self.every_seconds.is_some()
            && self.comm.any(
                self.every_seconds
                    .is_some_and(|s| self.last_wall.elapsed().as_secs_f64() >= s),
            );
        any && (by_steps || by_time || by_wall || last_step)
    }

    /// Writes `DIR/chkNNNNN.h5` and deletes all but the newest `keep` checkpoints.
    fn write(&mut self, h: &Hierarchy, step: u64, next_plot_time: Option<f64>) -> Result<PathBuf, RunError> {
        let path = self.dir.join(format!("chk{step:05}.h5"));
        self.last_wall = Instant::now();
        // Gathered on rank 0, which writes the one file (serial HDF5: see ARCHITECTURE).
        let Some(hierarchy) = h.state() else {
            return Ok(path);
        };
        let chk = amr::checkpoint::Checkpoint {
            program_version: env!("CARGO_PKG_VERSION").to_string(),
            deck: self.deck.to_string(),
            step,
            next_plot_time,
            hierarchy,
        };
        amr::checkpoint::write_checkpoint(&path, &chk).map_err(Box::new)?;
        let mut existing: Vec<PathBuf> = std::fs::read_dir(self.dir)
            .map_err(io_error(self.dir))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
                name.starts_with("chk") && name.ends_with(".h5")
            })
            .collect();
        existing.sort();
        let excess = existing.len().saturating_sub(self.keep);
        for old in &existing[..excess] {
            std::fs::remove_file(old).map_err(io_error(old))?;
        }
        Ok(path)
    }
}
