//! The physics module's work on a whole level between the steps of its patches: passes
//! that need the level's ghost cells filled before each one (after a step, after a
//! regrid), and the correction of the coarse cells refluxing has changed.

use super::{Activity, Hierarchy, HierarchyError};
use crate::integrator::{first_failure, patch_geometry};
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
            let rank = level.comm.rank();
            let owners = &level.owners;
            let checked: Vec<(usize, Result<(), BadCell>)> = level
                .patches
                .par_iter_mut()
                .enumerate()
                .filter(|(i, _)| owners[*i] == rank)
                .map(|(i, patch)| (i, physics.level_pass(event, pass, patch, &pg, t)))
                .collect();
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
        let rank = level.comm.rank();
        let owners = &level.owners;
        let checked: Vec<(usize, Result<(), BadCell>)> = level
            .patches
            .par_iter_mut()
            .enumerate()
            .filter(|(i, _)| owners[*i] == rank)
            .map(|(i, patch)| {
                let cells = register.corrected_cells(i);
                let result = if cells.is_empty() {
                    Ok(())
                } else {
                    physics.after_reflux(patch, &pg, cells, dt)
                };
                (i, result)
            })
            .collect();
        match first_failure(level, l, checked) {
            Some(failure) => Err(failure.into()),
            None => Ok(()),
        }
    }
}
