//! Ghost-cell fills of a level: same-level exchange, the coarse-fine fill from the
//! coarser level (interpolated in time and space, or blended between the two ends of the
//! coarse interval prolonged once), and the physical boundaries.

use super::{AmrLevel, Hierarchy};
use crate::boundary::Boundaries;
use crate::coarse_fine::{CoarseFinePlan, Prolonged, RemoteSources};
use crate::component::ComponentInfo;
use crate::geometry::Geometry;
use crate::integrator::StageFill;
use crate::level::Level;
use crate::patch::Patch;
use crate::physics::{PatchGeometry, PhysicsModule};

/// Both ends of a coarse interval prolonged onto a fine level's coarse-fine regions. A
/// fine level fills its coarse-fine ghost cells 6 to 8 times per coarse step (three RK
/// stages per substep, plus the fills before finer levels step); prolonging the two
/// coarse states once and blending the results in time costs a fraction of prolonging a
/// blended coarse state at every fill. (The limiter then acts on each state alone.)
pub(super) struct IntervalProlongation {
    times: (f64, f64),
    old: Prolonged,
    new: Prolonged,
}

impl Hierarchy<'_> {
    /// Fills every ghost cell of level `l` for data at time `t`: same-level exchange,
    /// coarse-fine interpolation (space and time) from level l - 1, physical boundaries.
    pub fn fill_ghosts(&mut self, l: usize, t: f64) {
        let comps = &self.comps;
        let (coarser, rest) = self.levels.split_at_mut(l);
        let this = &mut rest[0];
        fill_level_ghosts(
            &mut this.level,
            this.coarse_fill.as_ref(),
            coarser.last(),
            this.interval.as_ref(),
            &self.bcs,
            comps,
            self.physics,
            t,
        );
    }

    /// Prolongs level l - 1's old and new states onto level l's coarse-fine regions,
    /// once per interval of level l - 1 (collective).
    pub(super) fn prolong_interval(&mut self, l: usize) {
        let (coarser, rest) = self.levels.split_at_mut(l);
        let (c, this) = (&coarser[l - 1], &mut rest[0]);
        if !c.finer_stepping_inside || c.t_new == c.t_old {
            return;
        }
        let times = (c.t_old, c.t_new);
        if this.interval.as_ref().is_some_and(|p| p.times == times) {
            return;
        }
        let start = std::time::Instant::now();
        let plan = this.coarse_fill.as_ref().expect("a fine level has a coarse-fine plan");
        let (owners, dim, comps) = (&this.level.owners, self.geoms[l].dim, &self.comps);
        // The storage of the last interval's, reused (the plan has not changed since).
        let mut iv = this.interval.take().unwrap_or(IntervalProlongation {
            times,
            old: Prolonged::default(),
            new: Prolonged::default(),
        });
        iv.times = times;
        plan.prolong_states(
            owners,
            [&c.step_start_state, &c.level.patches],
            &c.level.owners,
            dim,
            comps,
            &self.comm,
            [&mut iv.old, &mut iv.new],
        );
        this.interval = Some(iv);
        self.timers.ghost_exchange += start.elapsed();
    }
}

/// Fills the ghost cells of `level` at time `t`: exchange, coarse-fine fill from
/// `coarse` (time-interpolated between its old and new states), boundaries.
#[allow(clippy::too_many_arguments)]
fn fill_level_ghosts(
    level: &mut Level,
    plan: Option<&CoarseFinePlan>,
    coarse: Option<&AmrLevel>,
    interval: Option<&IntervalProlongation>,
    bcs: &Boundaries,
    comps: &[ComponentInfo],
    physics: &dyn PhysicsModule,
    t: f64,
) {
    let mut fill = LevelFill::new(plan, coarse, interval, level, bcs, comps, physics);
    fill.prepare(t);
    level.fill_ghosts_with(|i, p| fill.fill(i, p, t));
}

/// The fill of a level's ghost cells that the same-level exchange leaves: from the
/// coarser level where `plan` says (interpolated in time between its old and new
/// states, then in space; pieces of other ranks' coarse patches gathered once per fill
/// time in `prepare`), the module's adjustment of the prolonged cells, then the
/// physical boundaries.
pub(super) struct LevelFill<'a> {
    coarse: Option<(&'a CoarseFinePlan, &'a AmrLevel)>,
    interval: Option<&'a IntervalProlongation>,
    fine_owners: Vec<usize>,
    bcs: &'a Boundaries,
    comps: &'a [ComponentInfo],
    physics: &'a dyn PhysicsModule,
    geom: Geometry,
    remote: RemoteSources,
}

impl<'a> LevelFill<'a> {
    pub(super) fn new(
        plan: Option<&'a CoarseFinePlan>,
        coarse: Option<&'a AmrLevel>,
        interval: Option<&'a IntervalProlongation>,
        fine: &Level,
        bcs: &'a Boundaries,
        comps: &'a [ComponentInfo],
        physics: &'a dyn PhysicsModule,
    ) -> Self {
        LevelFill {
            coarse: plan.zip(coarse),
            interval,
            fine_owners: fine.owners.clone(),
            bcs,
            comps,
            physics,
            geom: fine.geom.clone(),
            remote: RemoteSources::default(),
        }
    }
}

/// The coarse states a fill at `t` blends, and the weight of the new one.
fn coarse_states(c: &AmrLevel, t: f64) -> (&[Patch], f64) {
    if !c.finer_stepping_inside || c.t_new == c.t_old {
        (&c.level.patches, 1.0)
    } else {
        (&c.step_start_state, (t - c.t_old) / (c.t_new - c.t_old))
    }
}

impl LevelFill<'_> {
    /// What the module sees of the fine level's grid.
    fn patch_geometry(&self) -> PatchGeometry {
        PatchGeometry {
            dim: self.geom.dim,
            dx: self.geom.dx(),
            prob_lo: self.geom.prob_lo,
        }
    }

    /// The interval's prolonged states, when they are those of the coarse level's
    /// current interval.
    fn current_interval(&self) -> Option<&IntervalProlongation> {
        let (_, c) = self.coarse?;
        self.interval
            .filter(|p| c.finer_stepping_inside && c.t_new != c.t_old && p.times == (c.t_old, c.t_new))
    }
}

impl StageFill for LevelFill<'_> {
    fn prepare(&mut self, t: f64) {
        if self.current_interval().is_some() {
            return;
        }
        if let Some((plan, c)) = self.coarse {
            let (old, alpha) = coarse_states(c, t);
            let (owners, ncomp) = (&c.level.owners, self.comps.len());
            self.remote = plan.gather_remote(
                &self.fine_owners,
                owners,
                old,
                &c.level.patches,
                alpha,
                ncomp,
                &c.level.comm,
            );
        }
    }

    fn fill(&self, i: usize, p: &mut Patch, t: f64) {
        if let Some((plan, c)) = self.coarse {
            let (old, alpha) = coarse_states(c, t);
            match self.current_interval() {
                Some(iv) => plan.fill_patch_between(i, p, &iv.old, &iv.new, alpha),
                None => plan.fill_patch(
                    i,
                    p,
                    old,
                    &c.level.patches,
                    alpha,
                    self.geom.dim,
                    self.comps,
                    &self.remote,
                ),
            }
            let regions = plan.fine_regions(i);
            if !regions.is_empty() {
                self.physics.after_prolongation(p, &self.patch_geometry(), &regions);
            }
        }
        self.bcs.fill(p, &self.geom, self.comps, t);
    }
}
