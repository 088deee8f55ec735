//! The Berger-Oliger step of the hierarchy (`step_to`, and `advance`, the recursion over
//! levels with subcycling, the module's level passes, refluxing and average-down), the
//! stable step, and the rollback of a failed step to the last good state
//! (`save_last_good`, `restore_last_good`).

use super::fill::LevelFill;
use super::{Activity, Hierarchy, HierarchyError};
use crate::integrator::{advance_level, max_dt};
use crate::patch::Patch;
use crate::physics::LevelEvent;
use ndarray::Array4;
use rayon::prelude::*;

impl Hierarchy<'_> {
    /// The stable level-0 step: the smallest over levels of cfl * (stable step of the
    /// level) times the number of its steps per level-0 step.
    pub fn stable_dt(&self, cfl: f64) -> f64 {
        let mut steps_per_coarse = 1.0;
        let mut dt = f64::INFINITY;
        for (l, lev) in self.levels.iter().enumerate() {
            if l > 0 && self.params.subcycling {
                steps_per_coarse *= self.params.ref_ratios[l - 1] as f64;
            }
            dt = dt.min(cfl * max_dt(&lev.level, self.physics) * steps_per_coarse);
        }
        dt
    }

    /// Advances the whole hierarchy by one level-0 step to exactly `t_end`, regridding
    /// first when due. On an unphysical state the hierarchy is put back as it was
    /// before the step, so it holds the last good state.
    pub fn step_to(&mut self, t_end: f64) -> Result<(), HierarchyError> {
        let t = self.time();
        self.save_last_good();
        self.regrid_if_due(0, t)?;
        let result = self.advance(0, t, t_end);
        if result.is_err() {
            self.restore_last_good()?;
        }
        result
    }

    /// Keeps the current state as the last good one, reusing the arrays of the last.
    fn save_last_good(&mut self) {
        let saved = &mut self.last_good;
        saved.levels.truncate(self.levels.len());
        for (l, lev) in self.levels.iter().enumerate() {
            if saved.levels.len() == l {
                saved.levels.push(crate::checkpoint::LevelState {
                    boxes: Vec::new(),
                    data: Vec::new(),
                    t_old: 0.0,
                    t_new: 0.0,
                    steps: 0,
                });
            }
            let ls = &mut saved.levels[l];
            ls.boxes = lev.level.boxes();
            (ls.t_old, ls.t_new, ls.steps) = (lev.t_old, lev.t_new, lev.steps);
        }
        self.levels
            .par_iter()
            .zip(saved.levels.par_iter_mut())
            .for_each(|(lev, ls)| save_valid(&lev.level.patches, &mut ls.data));
        saved.steps_per_level.clone_from(&self.steps_per_level);
        saved.cell_updates_per_level.clone_from(&self.cell_updates_per_level);
        saved.last_regrid.clone_from(&self.last_regrid);
        saved.regrids = self.regrids;
        saved.tag_counts.clone_from(&self.tag_counts);
    }

    /// Puts the hierarchy back to the state at the start of the last level-0 step
    /// ([`Hierarchy::step_to`]): levels rebuilt from the saved boxes and valid cells,
    /// with times and counters as they were; the timers keep counting. Collective.
    pub fn restore_last_good(&mut self) -> Result<(), HierarchyError> {
        let mut rebuilt = Self::from_state(
            self.geoms[0].clone(),
            self.params.clone(),
            self.physics,
            self.bcs.clone(),
            self.comm.clone(),
            self.last_good.clone(),
        )?;
        rebuilt.timers = std::mem::take(&mut self.timers);
        std::mem::swap(&mut rebuilt.last_good, &mut self.last_good);
        *self = rebuilt;
        Ok(())
    }

    /// Steps level `l` from `t` to exactly `t_end`, and the finer levels inside.
    fn advance(&mut self, l: usize, t: f64, t_end: f64) -> Result<(), HierarchyError> {
        self.activity = Activity {
            level: l,
            what: "stepping",
        };
        let dt = t_end - t;
        let has_finer = l < self.finest();
        let physics = self.physics;
        // The step fills the ghost cells for t and keeps the state then in
        // `step_start_state`: the RK stages' u0, and for a level with a finer one the old
        // state that level interpolates from.
        self.levels[l].finer_stepping_inside = false;
        if l > 0 {
            self.prolong_interval(l);
        }
        if let Some(r) = self.levels[l].register.as_mut().filter(|_| has_finer) {
            r.reset();
        }
        // The step adds its fluxes to the coarser level's register, which the fill
        // (reading the coarser level) does not use: out of that level meanwhile.
        let mut coarser_register = l.checked_sub(1).and_then(|c| self.levels[c].register.take());
        let stepped = {
            let (coarser, rest) = self.levels.split_at_mut(l);
            let this = &mut rest[0];
            let mut fill = LevelFill::new(
                this.coarse_fill.as_ref(),
                coarser.last(),
                this.interval.as_ref(),
                &this.level,
                &self.bcs,
                &self.comps,
                physics,
            );
            advance_level(
                &mut this.level,
                l,
                physics,
                &mut fill,
                t,
                dt,
                &mut this.step_start_state,
                &mut self.timers,
                &mut this.work,
                coarser_register.as_mut(),
            )
        };
        if let Some(r) = coarser_register {
            self.levels[l - 1].register = Some(r);
        }
        stepped?;
        {
            let this = &mut self.levels[l];
            this.t_new = t_end;
            this.steps += 1;
            self.steps_per_level[l] += 1;
            self.cell_updates_per_level[l] += this.level.num_cells();
        }
        self.run_level_passes(l, LevelEvent::Stepped { dt }, t_end)?;
        let start = std::time::Instant::now();
        {
            let this = &mut self.levels[l];
            if has_finer {
                let (sums, boxes) = (this.work.flux_sums(), this.level.boxes());
                let register = this.register.as_mut().expect("a level with a finer one has a register");
                register.add_coarse(&sums, &boxes);
            }
        }
        self.timers.reflux += start.elapsed();
        if has_finer {
            self.levels[l].finer_stepping_inside = true;
            self.levels[l].t_old = t;
            let start = std::time::Instant::now();
            self.fill_ghosts(l, t_end);
            self.timers.ghost_exchange += start.elapsed();
            let substeps = if self.params.subcycling {
                self.params.ref_ratios[l]
            } else {
                1
            };
            let dt_fine = dt / substeps as f64;
            for k in 0..substeps {
                // The last substep ends exactly at the coarse level's new time.
                let t_k = t + k as f64 * dt_fine;
                let t_k_end = if k + 1 == substeps {
                    t_end
                } else {
                    t + (k + 1) as f64 * dt_fine
                };
                // Levels above l + 1 follow their features: regrid them every regrid_int
                // steps of level l + 1 (AMReX's rule), not only at level-0 steps.
                if self.params.subcycling && l + 1 < self.finest() + 1 {
                    self.regrid_if_due(l + 1, t_k)?;
                }
                self.advance(l + 1, t_k, t_k_end)?;
            }
            let start = std::time::Instant::now();
            self.activity = Activity {
                level: l,
                what: "refluxing",
            };
            let dx = self.geoms[l].dx();
            let (coarser, finer) = self.levels.split_at_mut(l + 1);
            let lev = &mut coarser[l];
            let fine_owners = &finer[0].level.owners;
            lev.register.as_ref().expect("register").reflux(
                &mut lev.level.patches,
                &lev.level.owners,
                fine_owners,
                &self.comm,
                dx,
            );
            lev.finer_stepping_inside = false;
            self.correct_refluxed_cells(l, dt)?;
            self.average_down(l + 1);
            self.timers.reflux += start.elapsed();
        }
        Ok(())
    }
}

/// Copies the valid cells of this rank's `patches` into `to`, one array per patch (empty
/// for the others), reusing `to`'s arrays while the shapes stay. Ghost cells are not
/// kept: whatever uses a restored state fills them first.
fn save_valid(patches: &[Patch], to: &mut Vec<Array4<f64>>) {
    to.resize_with(patches.len(), || Array4::zeros((0, 0, 0, 0)));
    to.par_iter_mut().zip(patches).for_each(|(saved, p)| {
        if p.data.is_empty() {
            *saved = Array4::zeros((0, 0, 0, 0));
            return;
        }
        let valid = p.valid_view();
        if saved.dim() == valid.dim() {
            saved.assign(&valid);
        } else {
            *saved = valid.to_owned();
        }
    });
}
