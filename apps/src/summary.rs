//! `run_summary.json`: what a run did and where its time went.

use serde::Serialize;
use std::collections::BTreeMap;

#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    pub title: String,
    pub dim: usize,
    /// Coarse (level 0) steps.
    pub steps: u64,
    pub steps_per_level: Vec<u64>,
    pub final_time: f64,
    pub cells_per_level: Vec<u64>,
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
