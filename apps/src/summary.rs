//! `run_summary.json`: what a run did and where its time went.

use crate::totals::Totals;
use amr::hierarchy::Hierarchy;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    pub title: String,
    pub dim: usize,
    /// Coarse (level 0) steps.
    pub steps: u64,
    pub steps_per_level: Vec<u64>,
    pub final_time: f64,
    pub cells_per_level: Vec<u64>,
    /// The most cells (all levels) the hierarchy held at the start or after any
    /// level-0 step of this run.
    pub peak_cells: u64,
    pub patches_per_level: Vec<usize>,
    /// One cell-update is one cell advanced one full time step of its level.
    pub cell_updates: CellUpdates,
    pub wall_seconds: WallSeconds,
    /// Share of the wall time spent on anything but physics and I/O.
    pub amr_bookkeeping_fraction: f64,
    /// Cell-updates per wall-clock second over the time-stepping loop.
    pub cell_updates_per_second: f64,
    pub threads: usize,
    pub cell_updates_per_second_per_thread: f64,
    pub regrids: u64,
    /// Cells each refinement criterion tagged, per level, summed over all regrids.
    pub tagged_cells: BTreeMap<String, Vec<u64>>,
    pub plotfiles: Vec<String>,
    /// How the patches were spread over the MPI ranks (one rank without MPI).
    pub ranks: RankSummary,
    /// The largest resident memory of this process (rank 0's under MPI) so far: Linux's
    /// `VmHWM` of `/proc/self/status`; `null` where the system does not report it.
    pub max_rss_bytes: Option<u64>,
    /// The checkpoint this run continued, and the counters it held: the run's own
    /// cell-updates are `cell_updates.total` minus those (`null` for a run from t = 0).
    pub restarted_from: Option<RestartSummary>,
    /// The module's totals over the run's level-0 steps (`null` for a module without
    /// them): the mass of each material and the total energy of a multi-material run.
    pub totals: Option<Totals>,
}

/// Where a restarted run began.
#[derive(Clone, Debug, Serialize)]
pub struct RestartSummary {
    pub checkpoint: String,
    pub step: u64,
    pub time: f64,
    /// The cell-updates counted before the checkpoint (included in `cell_updates`).
    pub cell_updates: u64,
}

impl RunSummary {
    /// The summary of a run titled `title` that took `steps` level-0 steps to the state
    /// `h` holds: the run started at `start`, its time-stepping loop took `loop_seconds`
    /// and writing output `io_seconds`; the hierarchy held at most `peak_cells` cells.
    /// Collective (every rank's communication time).
    #[allow(clippy::too_many_arguments)]
    pub fn of_run(
        title: &str,
        h: &Hierarchy,
        steps: u64,
        start: Instant,
        loop_seconds: f64,
        io_seconds: f64,
        plotfiles: &[PathBuf],
        peak_cells: u64,
        restarted_from: Option<RestartSummary>,
        totals: Option<Totals>,
    ) -> RunSummary {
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
            io_seconds,
        );
        let rate = total_updates as f64 / loop_seconds.max(1e-300);
        RunSummary {
            title: title.to_string(),
            dim: h.geoms[0].dim,
            steps,
            steps_per_level: h.steps_per_level[..=deepest].to_vec(),
            final_time: h.time(),
            cells_per_level: h.levels.iter().map(|l| l.level.num_cells()).collect(),
            peak_cells,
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
            ranks: rank_summary(h),
            max_rss_bytes: max_rss_bytes(),
            restarted_from,
            totals,
        }
    }
}

/// `VmHWM` (the peak resident set) of this process, from `/proc/self/status` in kB.
fn max_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line
        .trim_start_matches("VmHWM:")
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb * 1024)
}

#[derive(Clone, Debug, Serialize)]
pub struct RankSummary {
    pub ranks: usize,
    /// Cells each rank owns at the end of the run, all levels.
    pub cells_per_rank: Vec<u64>,
    /// Largest over mean of `cells_per_rank` (1 is perfect balance).
    pub imbalance: f64,
    /// Wall time each rank spent in exchanges with other ranks, waiting included.
    pub communication_seconds: Vec<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct CellUpdates {
    pub total: u64,
    pub per_level: Vec<u64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct WallSeconds {
    pub physics: f64,
    /// Same-level exchange, coarse-fine interpolation, physical boundaries.
    pub ghost_exchange: f64,
    /// Tagging, clustering, rebuilding levels.
    pub regrid: f64,
    /// Flux registers, refluxing, average-down.
    pub reflux: f64,
    pub io: f64,
    /// Everything else inside the run: set-up, time-step reduction, bookkeeping.
    pub other: f64,
    pub total: f64,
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
