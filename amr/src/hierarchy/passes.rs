//! The physics module's work on a whole level between the steps of its patches: passes
//! that need the level's ghost cells filled before each one (after a step, after a
//! regrid), and the correction of the coarse cells refluxing has changed.

use super::{Activity, Hierarchy, HierarchyError};
use crate::integrator::{first_failure, patch_geometry};
use crate::level::Level;
use crate::patch::Patch;
use crate::physics::{BadCell, LevelEvent};
use rayon::prelude::*;
use std::time::Instant;

impl Hierarchy<'_> {
    /// Runs the module's passes after `event` on level `l`, whose data are at time `t`:
    /// each pass fills every ghost cell of the level, then runs on every patch
    /// (collective). A pass that fails on a cell fails the step.
    pub(super) fn run_level_passes(&mut self, l: usize, event: LevelEvent, t: f64) -> Result<(), HierarchyError> {
        let physics = self.physics;
        let passes = physics.level_passes(event);
        if passes == 0 {
            return Ok(());
        }
        self.activity = Activity {
            level: l,
            what: "running the physics module's level passes",
        };
        for pass in 0..passes {
            let start = Instant::now();
            self.fill_ghosts(l, t);
            self.timers.ghost_exchange += start.elapsed();
            let start = Instant::now();
            let level = &mut self.levels[l].level;
            let pg = patch_geometry(level);
            let checked = on_local_patches(level, |_, patch| physics.level_pass(event, pass, patch, &pg, t));
            let failed = first_failure(level, l, checked);
            self.timers.physics += start.elapsed();
            if let Some(failure) = failed {
                return Err(failure.into());
            }
        }
        Ok(())
    }

    /// Lets the module correct the cells of level `l` that refluxing from level l + 1
    /// has just changed, at the end of the level's step of `dt` (collective: a failure
    /// anywhere fails the step on every rank).
    pub(super) fn correct_refluxed_cells(&mut self, l: usize, dt: f64) -> Result<(), HierarchyError> {
        let physics = self.physics;
        let lev = &mut self.levels[l];
        let register = lev.register.as_ref().expect("a level with a finer one has a register");
        let level = &mut lev.level;
        let pg = patch_geometry(level);
        let checked = on_local_patches(level, |i, patch| match register.corrected_cells(i) {
            [] => Ok(()),
            cells => physics.after_reflux(patch, &pg, cells, dt),
        });
        match first_failure(level, l, checked) {
            Some(failure) => Err(failure.into()),
            None => Ok(()),
        }
    }
}

/// `work` on each of this rank's patches of `level` in parallel, with its result per
/// patch index.
fn on_local_patches(
    level: &mut Level,
    work: impl Fn(usize, &mut Patch) -> Result<(), BadCell> + Sync,
) -> Vec<(usize, Result<(), BadCell>)> {
    let rank = level.comm.rank();
    let owners = &level.owners;
    level
        .patches
        .par_iter_mut()
        .enumerate()
        .filter(|(i, _)| owners[*i] == rank)
        .map(|(i, patch)| (i, work(i, patch)))
        .collect()
}
