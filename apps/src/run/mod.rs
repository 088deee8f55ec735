//! The driver of `amr run`: set up, step the hierarchy to the final time, write output.
//!
//! The output writers have their own files: plotfiles (`plotfile`), checkpoints and
//! restarts (`checkpoint`); `run_summary.json` is assembled in [`crate::summary`].

use crate::deck::{load_deck, AmrDeck, Deck, DeckError};
use crate::failure::{exit_code, panic_message, PanicInjector};
use crate::modules::Module;
use crate::problems::{initialize, setup, InitialState, Setup};
use crate::progress::Progress;
use crate::summary::{RestartSummary, RunSummary};
use crate::totals::Totals;
use amr::boundary::Boundaries;
use amr::cluster::RegridParams;
use amr::comm::Comm;
use amr::geometry::Geometry;
use amr::hierarchy::{Hierarchy, HierarchyError, RefinementParams};
use amr::level::Level;
use amr::physics::PhysicsModule;
use checkpoint::{load_restart, Checkpointer};
use plotfile::PlotWriter;
use std::path::{Path, PathBuf};
use std::time::Instant;

mod checkpoint;
mod plotfile;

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
    /// The module the deck named ([`crate::modules`]).
    pub physics: Box<dyn Module>,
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
    run_deck(deck, &resolved, options)
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    }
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
    let params = refinement_params(&deck.amr);
    let injector = PanicInjector::from_env(physics.module());
    let module: &dyn PhysicsModule = match &injector {
        Some(hook) => hook,
        None => physics.module(),
    };
    let (mut h, mut step, mut next_plot_time) =
        start_hierarchy(&deck, options, geometry, params, module, boundaries, &initial)?;
    let restarted = options.restart.is_some();
    let restarted_from = options.restart.as_ref().map(|path| RestartSummary {
        checkpoint: path.display().to_string(),
        step,
        time: h.time(),
        cell_updates: h.cell_updates_per_level.iter().sum(),
    });
    let total_cells = |h: &Hierarchy| -> u64 { h.levels.iter().map(|l| l.level.num_cells()).sum() };
    let mut peak_cells = total_cells(&h);

    let mut plots = PlotWriter::new(&out_dir, resolved, &deck);
    if deck.output.plot_initial && !restarted {
        plots.write(&mut h, physics.module())?;
    }
    let mut integrals = Vec::new();
    if options.record_integrals {
        integrals.push(h.composite_integrals());
    }
    let total_names = physics.module().totals();
    let mut totals = (!total_names.is_empty()).then(|| Totals::new(total_names));
    if let Some(totals) = totals.as_mut() {
        totals.record(step, h.time(), h.composite_totals(), false);
    }

    let final_time = deck.time.final_time;
    let mut progress = Progress::new(final_time, options.quiet || !root);
    let loop_start = Instant::now();
    // A restart does not write again the plotfile of the step it starts from.
    let mut last_plotted_step = (deck.output.plot_initial || restarted).then_some(step);
    let mut checkpoints = Checkpointer::new(&deck, &out_dir, resolved, h.time(), comm.clone());
    while h.time() < final_time && step < deck.time.max_steps {
        let time = h.time();
        let stable = with_moving_walls(&deck, time, h.stable_dt(1.0));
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
            let last_good = plots.write(&mut h, physics.module())?;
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
            let last_good = plots.write(&mut h, physics.module())?;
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
        if let Some(totals) = totals.as_mut() {
            totals.record(step, t_end, h.composite_totals(), false);
        }
        let cells = total_cells(&h);
        peak_cells = peak_cells.max(cells);
        progress.step(step, t_end, t_end - time, cells);

        let time_due = next_plot_time.is_some_and(|t| t_end >= t);
        let step_due = deck.output.plot_every_steps.is_some_and(|n| step % n == 0);
        if time_due {
            let every = deck.output.plot_every_time.expect("time_due implies an interval");
            next_plot_time = next_plot_time.map(|t| (t + every).min(final_time));
        }
        if time_due || step_due || t_end >= final_time {
            // A plotfile that cannot be written stops the run with this step checkpointed.
            let path = match plots.write(&mut h, physics.module()) {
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
            let checkpoint = checkpoints.write(&h, step, next_plot_time)?;
            progress.finish();
            return Err(RunError::Interrupted {
                step,
                time: t_end,
                checkpoint,
            });
        }
        if checkpoints.due(step, t_end, last_step) {
            let path = checkpoints.write(&h, step, next_plot_time)?;
            progress.note(&format!("wrote {}", path.display()));
        }
    }
    if last_plotted_step != Some(step) {
        plots.write(&mut h, physics.module())?;
    }
    progress.finish();
    let loop_seconds = loop_start.elapsed().as_secs_f64();

    let io_seconds = (plots.time + checkpoints.time).as_secs_f64();
    if let Some(totals) = totals.as_mut() {
        // The last step's row, whatever the history's stride.
        totals.record(step, h.time(), h.composite_totals(), true);
    }
    let summary = RunSummary::of_run(
        &deck.title,
        &h,
        step,
        start,
        loop_seconds,
        io_seconds,
        &plots.written,
        peak_cells,
        restarted_from,
        totals,
    );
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

/// The hierarchy the run steps from, its level-0 step and its next plot time: the
/// initial conditions, or the state of the checkpoint `options.restart` names (regridded
/// at once when the deck's refinement settings differ from the checkpointed run's).
fn start_hierarchy<'a>(
    deck: &Deck,
    options: &RunOptions,
    geometry: Geometry,
    params: RefinementParams,
    module: &'a dyn PhysicsModule,
    boundaries: Boundaries,
    initial: &InitialState,
) -> Result<(Hierarchy<'a>, u64, Option<f64>), RunError> {
    match &options.restart {
        None => {
            let init = |level: &mut Level| initialize(level, initial);
            let h = Hierarchy::new(geometry, params, module, boundaries, options.comm.clone(), &init)
                .map_err(|e| RunError::Setup(Box::new(e)))?;
            Ok((h, 0, deck.output.plot_every_time.map(|dt| dt.min(deck.time.final_time))))
        }
        Some(path) => {
            let (chk, old_deck) = load_restart(path, deck)?;
            let mut h = Hierarchy::from_state(
                geometry,
                params,
                module,
                boundaries,
                options.comm.clone(),
                chk.hierarchy,
            )
            .map_err(|e| RunError::Setup(Box::new(e)))?;
            if old_deck.amr != deck.amr {
                // New refinement settings take effect at once.
                let t = h.time();
                h.regrid(0, t).map_err(|e| RunError::Setup(Box::new(e)))?;
                if !options.quiet && options.comm.rank() == 0 {
                    eprintln!(
                        "restart from {}: the refinement settings changed, regridded at t = {t:e}",
                        path.display()
                    );
                }
            }
            // The checkpoint's next plot time, unless the interval changed or it is not
            // after the checkpoint's time (a checkpoint at the final time of its run,
            // continued to a later one: that plotfile was written).
            let time = h.time();
            let next = match chk.next_plot_time {
                Some(t) if old_deck.output.plot_every_time == deck.output.plot_every_time && t > time => Some(t),
                _ => deck.output.plot_every_time.map(|every| {
                    // The first multiple of `every` after `time`, an ulp-off multiple counting as reached.
                    (((time / every) * (1.0 + 1e-12)).floor() + 1.0) * every
                }),
            }
            .map(|t| t.min(deck.time.final_time));
            Ok((h, chk.step, next))
        }
    }
}

/// The hierarchy's refinement settings from the deck's.
fn refinement_params(a: &AmrDeck) -> RefinementParams {
    RefinementParams {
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
            crate::deck::Interpolation::ConservativeLinear => {
                amr::component::Interpolation::ConservativeLinear { group: 0 }
            }
            crate::deck::Interpolation::PiecewiseConstant => amr::component::Interpolation::PiecewiseConstant,
        }),
    }
}

/// The stable step `stable` (at CFL 1) with the moving walls of `Pulse` faces that
/// push at time `t`: the mirrored ghost state beside such a wall moves at 2 U - u, so
/// its cells see a relative speed larger by 2 |U| than the state inside shows, which
/// the module's own limit (over the valid cells) misses. Each such face adds
/// 2 |U| / dx (level 0's cells: subcycled finer levels take proportionally shorter
/// steps) to the step's rate. Without it a wall started at 2118 m/s into Estane at rest
/// broke the first step at CFL 0.4 in 1-D.
fn with_moving_walls(deck: &Deck, t: f64, stable: f64) -> f64 {
    let dim = deck.dim();
    let axes = [
        Some(&deck.boundaries.x),
        deck.boundaries.y.as_ref(),
        deck.boundaries.z.as_ref(),
    ];
    let mut rate = 1.0 / stable;
    for (d, axis) in axes.iter().enumerate().take(dim) {
        let Some(axis) = axis else { continue };
        let dx = (deck.geometry.prob_hi[d] - deck.geometry.prob_lo[d]) / deck.geometry.cells[d] as f64;
        for face in [&axis.lo, &axis.hi] {
            if let &crate::deck::BoundaryDeck::Pulse { velocity, duration, .. } = face {
                if t < duration {
                    rate += 2.0 * velocity.abs() / dx;
                }
            }
        }
    }
    1.0 / rate
}
