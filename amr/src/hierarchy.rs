//! The patch hierarchy: levels of increasing resolution, Berger-Oliger time stepping
//! with Berger-Colella refluxing, and regridding.
//!
//! Level 0 covers the domain; level l + 1 is `ratio[l]` times finer and properly nested
//! in level l. Each level keeps its new state and, while a finer level steps inside its
//! interval, its old state (ghost cells included) for time interpolation.
//!
//! One coarse step of level l from t to t + dt (subcycled):
//! 1. fill ghosts at t, keep the old state, step level l (SSP-RK3), keeping the
//!    step-integrated fluxes for the flux registers;
//! 2. fill ghosts at t + dt (the new state finer levels interpolate to);
//! 3. step level l + 1 `ratio[l]` times by dt / ratio (recursively);
//! 4. reflux level l from the register, then average level l + 1 down onto it.
//!
//! Without subcycling every level takes the same dt and one step per coarse step.

use crate::boundary::Boundaries;
use crate::boxops::chop_aligned;
use crate::checkpoint::HierarchyState;
use crate::cluster::{cover_for_finer, distribute, make_fine_boxes, morton_order, RegridParams, TagBitmap};
use crate::coarse_fine::{CoarseFinePlan, NestingError, Prolonged, RemoteSources};
use crate::comm::Comm;
use crate::component::ComponentInfo;
use crate::geometry::{Geometry, IndexBox};
use crate::integrator::{advance_level, max_dt, patch_geometry, StageFill, StepFailure, StepWork};
use crate::interpolate::restrict;
use crate::level::Level;
use crate::patch::Patch;
use crate::physics::PhysicsModule;
use crate::tagging::{evaluate, NamedCriterion, PatchFields};
use crate::timers::PhaseTimers;
use ndarray::Array4;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// How the hierarchy refines and steps.
#[derive(Clone, Debug)]
pub struct RefinementParams {
    /// Finest level allowed (0: a single level).
    pub max_level: usize,
    /// `ref_ratios[l]` between level l and l + 1 (2 or 4).
    pub ref_ratios: Vec<i64>,
    /// Regrid every this many steps of level 0.
    pub regrid_int: u64,
    pub regrid: RegridParams,
    /// Largest patch side on level 0.
    pub max_grid_size: i64,
    /// Berger-Oliger subcycling (each level steps ratio times per coarser step), or one
    /// dt for all levels.
    pub subcycling: bool,
    pub criteria: Vec<NamedCriterion>,
    /// Interpolation of every component from coarse to fine, overriding the physics
    /// module's choice (e.g. piecewise constant for experiments); `None` keeps it.
    pub interpolation: Option<crate::component::Interpolation>,
}

/// One level of the hierarchy with its time-stepping state.
pub struct AmrLevel {
    pub level: Level,
    /// The state at the start of the level's current step (`t_old`), ghost cells
    /// included: the RK stages' u0, and what a finer level interpolates from in time.
    start: Vec<Patch>,
    /// Whether `start` holds the old state of an interval a finer level is stepping in.
    has_old: bool,
    /// The integrator's work arrays, kept between steps.
    work: StepWork,
    pub t_old: f64,
    pub t_new: f64,
    /// Steps since this level was (re)created.
    pub steps: u64,
    /// Coarse-fine ghost fill from level l - 1 (none on level 0).
    coarse_fill: Option<CoarseFinePlan>,
    /// Register between this level and the next finer one.
    register: Option<crate::flux_register::FluxRegister>,
    /// The coarser level's old and new states prolonged onto this level's coarse-fine
    /// regions, for the coarse interval being stepped through (none on level 0).
    interval: Option<IntervalProlongation>,
}

/// Both ends of a coarse interval prolonged onto a fine level's coarse-fine regions. A
/// fine level fills its coarse-fine ghost cells 6 to 8 times per coarse step (three RK
/// stages per substep, plus the fills before finer levels step); prolonging the two
/// coarse states once and blending the results in time costs a fraction of prolonging a
/// blended coarse state at every fill. (The limiter then acts on each state alone.)
struct IntervalProlongation {
    times: (f64, f64),
    old: Prolonged,
    new: Prolonged,
}

/// Why the hierarchy could not go on.
#[derive(Debug, thiserror::Error)]
pub enum HierarchyError {
    #[error(transparent)]
    Step(#[from] StepFailure),
    #[error(transparent)]
    Nesting(#[from] NestingError),
    #[error("refinement criterion `{name}`: {reason}")]
    Criterion { name: String, reason: String },
}

/// A criterion's name and its flags on every patch of a level (valid cells, x fastest).
pub type CriterionFlags = (String, Vec<Vec<bool>>);

/// The levels, their geometry and everything needed to step and regrid them.
pub struct Hierarchy<'a> {
    pub levels: Vec<AmrLevel>,
    /// Geometry of every possible level, 0 to `max_level`.
    pub geoms: Vec<Geometry>,
    pub params: RefinementParams,
    physics: &'a dyn PhysicsModule,
    /// The physics module's components, with the interpolation override applied.
    comps: Vec<ComponentInfo>,
    bcs: Boundaries,
    /// Cells tagged per criterion and level, summed over all regrids.
    pub tag_counts: BTreeMap<String, Vec<u64>>,
    pub regrids: u64,
    /// Steps and cell-updates of every level over the whole run (a level that was
    /// removed and created again keeps counting).
    pub steps_per_level: Vec<u64>,
    pub cell_updates_per_level: Vec<u64>,
    /// The time of the last regrid based at each level, so that one regrid is not
    /// repeated at the same time from another level.
    last_regrid: Vec<Option<f64>>,
    pub timers: PhaseTimers,
    /// The ranks the patches are distributed over.
    pub comm: Comm,
    /// The state at the start of the current level-0 step, before its regrid: boxes,
    /// valid cells (empty for other ranks' patches), times and counters. A failed step,
    /// or one that panicked halfway, is undone by rebuilding the hierarchy from it
    /// ([`Hierarchy::restore_last_good`]), whatever the step had changed (data, or the
    /// layout of levels regridded inside it).
    last_good: HierarchyState,
    /// What the hierarchy was doing last, for the message of a step that fails inside
    /// the program.
    activity: Activity,
}

/// A level and what was being done on it.
#[derive(Clone, Copy, Debug)]
struct Activity {
    level: usize,
    what: &'static str,
}

impl<'a> Hierarchy<'a> {
    /// A hierarchy with no levels yet.
    fn empty(
        geom0: Geometry,
        params: RefinementParams,
        physics: &'a dyn PhysicsModule,
        bcs: Boundaries,
        comm: Comm,
    ) -> Result<Self, HierarchyError> {
        let mut geoms = vec![geom0];
        for l in 0..params.max_level {
            let g = geoms[l].refine(params.ref_ratios[l]);
            geoms.push(g);
        }
        let max_level = params.max_level;
        let tag_counts = params
            .criteria
            .iter()
            .map(|c| (c.name.clone(), vec![0; max_level + 1]))
            .collect();
        let comps = physics
            .components()
            .iter()
            .map(|c| ComponentInfo {
                interpolation: params.interpolation.unwrap_or(c.interpolation),
                ..c.clone()
            })
            .collect();
        Ok(Hierarchy {
            levels: Vec::new(),
            geoms,
            params,
            physics,
            comps,
            bcs,
            tag_counts,
            regrids: 0,
            steps_per_level: vec![0; max_level + 1],
            cell_updates_per_level: vec![0; max_level + 1],
            last_regrid: vec![None; max_level + 1],
            timers: PhaseTimers::default(),
            comm,
            last_good: HierarchyState {
                levels: Vec::new(),
                steps_per_level: Vec::new(),
                cell_updates_per_level: Vec::new(),
                last_regrid: Vec::new(),
                regrids: 0,
                tag_counts: BTreeMap::new(),
            },
            activity: Activity {
                level: 0,
                what: "setting up",
            },
        })
    }

    /// Builds the initial hierarchy: level 0 on the domain, then each finer level from
    /// the tags of the one below, each initialised by `init` (cell averages of the
    /// initial data), and finally averaged down so that the levels agree.
    pub fn new(
        geom0: Geometry,
        params: RefinementParams,
        physics: &'a dyn PhysicsModule,
        bcs: Boundaries,
        comm: Comm,
        init: &dyn Fn(&mut Level),
    ) -> Result<Self, HierarchyError> {
        let mut h = Self::empty(geom0.clone(), params, physics, bcs, comm)?;
        // Level 0: the domain in patches of at most max_grid_size, cut on the blocking
        // factor (on single cells if the patches are to be smaller than a block).
        let (mgs, bf) = (h.params.max_grid_size, h.params.regrid.blocking_factor);
        let boxes = chop_aligned(&geom0.domain, mgs, if mgs >= bf { bf } else { 1 }, geom0.dim);
        let mut level0 = h.new_level(0, &boxes);
        init(&mut level0);
        h.levels.push(h.wrap_level(level0, 0.0));
        for l in 0..h.params.max_level {
            h.fill_ghosts(l, 0.0);
            let tags = h.tag_level(l, 0.0)?;
            let fine = h.fine_boxes(l, &tags, &[]);
            if fine.is_empty() {
                break;
            }
            let mut level = h.new_level(l + 1, &fine);
            init(&mut level);
            h.levels.push(h.wrap_level(level, 0.0));
            h.rebuild_links(l + 1)?;
        }
        for l in (1..h.levels.len()).rev() {
            h.average_down(l);
        }
        Ok(h)
    }

    /// The state a checkpoint stores (valid cells only; ghost cells are refilled).
    /// Collective: the data are gathered on rank 0; the other ranks get `None`.
    pub fn state(&self) -> Option<crate::checkpoint::HierarchyState> {
        let ncomp = self.comps.len();
        let mut levels = Vec::new();
        for lev in &self.levels {
            let local = (0..lev.level.patches.len())
                .map(|i| {
                    lev.level
                        .is_local(i)
                        .then(|| lev.level.patches[i].valid_view().to_owned())
                })
                .collect();
            let data = lev.level.gather_to_root(local, ncomp);
            levels.push(data.map(|data| crate::checkpoint::LevelState {
                boxes: lev.level.boxes(),
                data,
                t_old: lev.t_old,
                t_new: lev.t_new,
                steps: lev.steps,
            }));
        }
        let levels = levels.into_iter().collect::<Option<Vec<_>>>()?;
        Some(crate::checkpoint::HierarchyState {
            levels,
            steps_per_level: self.steps_per_level.clone(),
            cell_updates_per_level: self.cell_updates_per_level.clone(),
            last_regrid: self.last_regrid.clone(),
            regrids: self.regrids,
            tag_counts: self.tag_counts.clone(),
        })
    }

    /// A hierarchy continuing from a checkpointed state. `params` may differ from the
    /// run that wrote it (more or fewer levels, other criteria); levels above the new
    /// `max_level` are dropped, and the caller regrids when the refinement changed.
    pub fn from_state(
        geom0: Geometry,
        params: RefinementParams,
        physics: &'a dyn PhysicsModule,
        bcs: Boundaries,
        comm: Comm,
        state: crate::checkpoint::HierarchyState,
    ) -> Result<Self, HierarchyError> {
        let mut h = Self::empty(geom0, params, physics, bcs, comm)?;
        let keep = state.levels.len().min(h.params.max_level + 1);
        for (l, ls) in state.levels.into_iter().take(keep).enumerate() {
            let mut level = h.new_level(l, &ls.boxes);
            let me = h.comm.rank();
            for ((p, a), _) in level
                .patches
                .iter_mut()
                .zip(&ls.data)
                .zip(&level.owners)
                .filter(|(_, &o)| o == me)
            {
                p.valid_view_mut().assign(a);
            }
            let mut wrapped = h.wrap_level(level, ls.t_new);
            (wrapped.t_old, wrapped.steps) = (ls.t_old, ls.steps);
            h.levels.push(wrapped);
            if l > 0 {
                h.rebuild_links(l)?;
            }
        }
        let n = h.params.max_level + 1;
        let fit = |mut v: Vec<u64>| {
            v.resize(n.max(v.len()), 0);
            v
        };
        h.steps_per_level = fit(state.steps_per_level);
        h.cell_updates_per_level = fit(state.cell_updates_per_level);
        h.last_regrid = state.last_regrid;
        h.last_regrid.resize(n.max(h.last_regrid.len()), None);
        h.regrids = state.regrids;
        for (name, counts) in state.tag_counts {
            if let Some(c) = h.tag_counts.get_mut(&name) {
                for (a, b) in c.iter_mut().zip(counts) {
                    *a = b;
                }
            }
        }
        Ok(h)
    }

    pub fn finest(&self) -> usize {
        self.levels.len() - 1
    }

    pub fn time(&self) -> f64 {
        self.levels[0].t_new
    }

    fn comps(&self) -> &[ComponentInfo] {
        &self.comps
    }

    fn ghost(&self, l: usize) -> [i64; 3] {
        self.geoms[l].ghost_vect(self.physics.ghost_width())
    }

    /// A zeroed level on `boxes`, distributed over the ranks in Morton order weighted
    /// by cell count.
    fn new_level(&self, l: usize, boxes: &[IndexBox]) -> Level {
        let (geom, ghost, ncomp) = (self.geoms[l].clone(), self.ghost(l), self.comps().len());
        Level::replacing(
            geom,
            boxes,
            ghost,
            ncomp,
            self.owners_for(boxes),
            self.comm.clone(),
            None,
        )
        .0
    }

    /// The ranks of patches `boxes`: the Morton order cut into runs of equal cell count.
    fn owners_for(&self, boxes: &[IndexBox]) -> Vec<usize> {
        let weights: Vec<u64> = boxes.iter().map(|b| b.num_cells()).collect();
        distribute(boxes, &weights, self.comm.size())
    }

    /// [`Hierarchy::new_level`] as the new layout of level `l`: the patches that keep
    /// their box and rank move over from the old level whole ([`Level::replacing`]);
    /// also returns which did.
    fn replacement_level(&mut self, l: usize, boxes: &[IndexBox]) -> (Level, Vec<bool>) {
        let owners = self.owners_for(boxes);
        let (geom, ghost, ncomp) = (self.geoms[l].clone(), self.ghost(l), self.comps().len());
        let old = self.levels.get_mut(l).map(|lev| &mut lev.level);
        Level::replacing(geom, boxes, ghost, ncomp, owners, self.comm.clone(), old)
    }

    fn wrap_level(&self, level: Level, t: f64) -> AmrLevel {
        AmrLevel {
            level,
            start: Vec::new(),
            has_old: false,
            work: StepWork::default(),
            t_old: t,
            t_new: t,
            steps: 0,
            coarse_fill: None,
            register: None,
            interval: None,
        }
    }

    /// Rebuilds the coarse-fine plan of level `l` and the flux register below it.
    fn rebuild_links(&mut self, l: usize) -> Result<(), NestingError> {
        let ratio = self.params.ref_ratios[l - 1];
        let fine_boxes = self.levels[l].level.boxes();
        let coarse_boxes = self.levels[l - 1].level.boxes();
        let plan = CoarseFinePlan::for_ghosts(
            &fine_boxes,
            self.ghost(l),
            &self.geoms[l],
            &coarse_boxes,
            self.ghost(l - 1),
            ratio,
        )?;
        self.levels[l].coarse_fill = Some(plan);
        self.levels[l].interval = None;
        self.levels[l - 1].register = Some(crate::flux_register::FluxRegister::new(
            &fine_boxes,
            &coarse_boxes,
            &self.geoms[l - 1],
            ratio,
            self.comps(),
        ));
        Ok(())
    }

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
            t,
        );
    }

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

    /// Where the hierarchy was last: the level and what was being done on it (after a
    /// panic, where the step failed).
    pub fn activity(&self) -> String {
        format!("level {}, {}", self.activity.level, self.activity.what)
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
        // The step fills the ghost cells for t and keeps the state then in `start`: the RK
        // stages' u0, and for a level with a finer one the old state that level
        // interpolates from.
        self.levels[l].has_old = false;
        if l > 0 {
            self.prolong_interval(l);
        }
        if let Some(r) = self.levels[l].register.as_mut().filter(|_| has_finer) {
            r.reset();
        }
        // The step adds its fluxes to the coarser level's register, which the fill
        // (reading the coarser level) does not use: out of that level meanwhile.
        let mut register = l.checked_sub(1).and_then(|c| self.levels[c].register.take());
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
            );
            advance_level(
                &mut this.level,
                l,
                physics,
                &mut fill,
                t,
                dt,
                &mut this.start,
                &mut self.timers,
                &mut this.work,
                register.as_mut(),
            )
        };
        if let Some(r) = register {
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
            self.levels[l].has_old = true;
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
            lev.has_old = false;
            self.average_down(l + 1);
            self.timers.reflux += start.elapsed();
        }
        Ok(())
    }

    /// Prolongs level l - 1's old and new states onto level l's coarse-fine regions,
    /// once per interval of level l - 1 (collective).
    fn prolong_interval(&mut self, l: usize) {
        let (coarser, rest) = self.levels.split_at_mut(l);
        let (c, this) = (&coarser[l - 1], &mut rest[0]);
        if !c.has_old || c.t_new == c.t_old {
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
            [&c.start, &c.level.patches],
            &c.level.owners,
            dim,
            comps,
            &self.comm,
            [&mut iv.old, &mut iv.new],
        );
        this.interval = Some(iv);
        self.timers.ghost_exchange += start.elapsed();
    }

    /// Replaces the data of level l - 1 under level l by volume averages of level l.
    fn average_down(&mut self, l: usize) {
        self.activity = Activity {
            level: l,
            what: "averaging down onto the coarser level",
        };
        let ratio = self.params.ref_ratios[l - 1];
        let dim = self.geoms[l].dim;
        let ncomp = self.comps.len();
        let (coarser, rest) = self.levels.split_at_mut(l);
        let fine = &rest[0].level;
        let coarse = &mut coarser[l - 1].level;
        let me = self.comm.rank();
        // Every fine patch of this rank averaged onto its coarsening, in parallel over
        // the fine patches (which balances better than over the coarse ones: a few
        // coarse patches hold most of the fine level)...
        let fine_owners = &fine.owners;
        let averages: Vec<Option<Patch>> = fine
            .patches
            .par_iter()
            .zip(fine_owners)
            .map(|(f, &o)| {
                (o == me).then(|| {
                    let cb = f.valid.coarsen(ratio, dim);
                    let mut a = Patch::new(cb, [0; 3], ncomp);
                    restrict(f, &mut a, &cb, ratio, dim);
                    a
                })
            })
            .collect();
        // ...then copied into the coarse patches of this rank...
        let coarsened: Vec<IndexBox> = fine.patches.iter().map(|f| f.valid.coarsen(ratio, dim)).collect();
        let under = crate::boxops::BoxIndex::new(&coarsened);
        let coarse_owners = coarse.owners.clone();
        coarse
            .patches
            .par_iter_mut()
            .zip(&coarse_owners)
            .filter(|(_, &o)| o == me)
            .for_each(|(c, _)| {
                for i in under.intersecting(&c.valid) {
                    if let Some(a) = &averages[i] {
                        c.blend_from(a, a, 1.0, &a.valid.intersect(&c.valid));
                    }
                }
            });
        if self.comm.size() == 1 {
            return;
        }
        // ...and sent to the other ranks' coarse patches.
        let coarse_index = crate::boxops::BoxIndex::new(&coarse.boxes());
        let mut pairs = Vec::new();
        for (i, cf) in coarsened.iter().enumerate() {
            for j in coarse_index.intersecting(cf) {
                if fine_owners[i] != coarse_owners[j] {
                    pairs.push((i, j, cf.intersect(&coarse.patches[j].valid)));
                }
            }
        }
        crate::comm::route(
            &self.comm,
            pairs.len(),
            |k| fine_owners[pairs[k].0],
            |k| coarse_owners[pairs[k].1],
            |k| ncomp * pairs[k].2.num_cells() as usize,
            |k, out| {
                let (i, _, region) = pairs[k];
                averages[i]
                    .as_ref()
                    .expect("the sender owns the fine patch")
                    .gather(&region, out);
            },
            |k, values| coarse.patches[pairs[k].1].scatter(&pairs[k].2, values),
        );
    }

    /// Tags of level `l` (ghost cells filled) at time `t` from every criterion that
    /// applies there, buffered by `n_error_buf`; adds to the per-criterion counts.
    fn tag_level(&mut self, l: usize, t: f64) -> Result<TagBitmap, HierarchyError> {
        let per_criterion = self.evaluate_criteria(l, t)?;
        let geom = &self.geoms[l];
        // The bitmap spans the level's patches and the buffer around them, not the whole
        // (possibly huge) domain of a fine level.
        let boxes = self.levels[l].level.boxes();
        let mut bbox = boxes[0];
        for b in &boxes[1..] {
            for d in 0..3 {
                bbox.lo[d] = bbox.lo[d].min(b.lo[d]);
                bbox.hi[d] = bbox.hi[d].max(b.hi[d]);
            }
        }
        let mut grow = [0; 3];
        grow[..geom.dim].fill(self.params.regrid.n_error_buf);
        let mut tags = TagBitmap::new(bbox.grow(grow).intersect(&geom.domain));
        let mut counts = Vec::new();
        for (_, patches) in &per_criterion {
            let mut count = 0;
            for (patch, flags) in self.levels[l].level.patches.iter().zip(patches) {
                let (lo, s) = (patch.valid.lo, patch.valid.size());
                for (i, _) in flags.iter().enumerate().filter(|(_, &flag)| flag) {
                    let i = i as i64;
                    tags.set([lo[0] + i % s[0], lo[1] + i / s[0] % s[1], lo[2] + i / (s[0] * s[1])]);
                    count += 1;
                }
            }
            counts.push(count);
        }
        if self.comm.size() > 1 {
            // Every rank tags its own patches; all ranks cluster the union.
            let mine: Vec<u64> = tags.tagged_cells().flat_map(|p| p.map(|x| x as u64)).collect();
            for cells in self.comm.all_gather_u64(&mine) {
                for p in cells.chunks_exact(3) {
                    tags.set([p[0] as i64, p[1] as i64, p[2] as i64]);
                }
            }
            let all = self.comm.all_gather_u64(&counts);
            counts = (0..counts.len()).map(|n| all.iter().map(|c| c[n]).sum()).collect();
        }
        for ((name, _), count) in per_criterion.iter().zip(counts) {
            self.tag_counts.get_mut(name).expect("every criterion is counted")[l] += count;
        }
        tags.buffer_periodic(self.params.regrid.n_error_buf, geom);
        Ok(tags)
    }

    /// For every criterion that applies on level `l`, its flags on every patch (valid
    /// cells, x fastest). Level `l`'s ghost cells must be filled.
    pub fn evaluate_criteria(&self, l: usize, t: f64) -> Result<Vec<CriterionFlags>, HierarchyError> {
        let level = &self.levels[l].level;
        let pg = patch_geometry(level);
        let applicable: Vec<&NamedCriterion> = self.params.criteria.iter().filter(|c| c.applies_on(l)).collect();
        if applicable.is_empty() {
            return Ok(Vec::new());
        }
        // Criteria that read only state components get them copied from the patch:
        // deriving every plot field of every patch would cost as much as the criteria.
        let components: Vec<String> = self.comps.iter().map(|c| c.name.clone()).collect();
        let derived = applicable
            .iter()
            .flat_map(|c| c.criterion.fields())
            .any(|f| !components.iter().any(|n| n == f));
        let names = if derived {
            self.physics.plot_fields()
        } else {
            components
        };
        let mut one = [0; 3];
        one[..pg.dim].fill(1);
        let flags: Vec<Vec<Vec<bool>>> = level
            .patches
            .par_iter()
            .enumerate()
            .map(|(i, patch)| {
                if !level.is_local(i) {
                    return Ok(vec![Vec::new(); applicable.len()]);
                }
                let region = patch.valid.grow(one);
                let s = region.size();
                let values = if derived {
                    let mut values = Array4::zeros((names.len(), s[2] as usize, s[1] as usize, s[0] as usize));
                    self.physics.derive_plot_fields(patch, &region, &mut values);
                    values.into_raw_vec_and_offset().0
                } else {
                    let mut values = Vec::new();
                    patch.gather(&region, &mut values);
                    values
                };
                let physics_tag = |name: &str, threshold: f64| self.physics.tag(name, threshold, patch, &pg);
                let pf = PatchFields {
                    valid: patch.valid,
                    region,
                    names: &names,
                    values: &values,
                    geom: &pg,
                    time: t,
                    physics: &physics_tag,
                };
                applicable
                    .iter()
                    .map(|c| {
                        evaluate(&c.criterion, &pf).map_err(|reason| HierarchyError::Criterion {
                            name: c.name.clone(),
                            reason,
                        })
                    })
                    .collect::<Result<Vec<Vec<bool>>, HierarchyError>>()
            })
            .collect::<Result<_, _>>()?;
        Ok(applicable
            .iter()
            .enumerate()
            .map(|(n, c)| {
                (
                    c.name.clone(),
                    flags.iter().map(|per_patch| per_patch[n].clone()).collect(),
                )
            })
            .collect())
    }

    /// New boxes of level l + 1 from the tags of level l, also covering (with the
    /// proper-nesting margin, wrapped across periodic boundaries: [`cover_for_finer`])
    /// the coarsened boxes `finer` of the new level l + 2, in Morton order.
    fn fine_boxes(&self, l: usize, tags: &TagBitmap, finer: &[IndexBox]) -> Vec<IndexBox> {
        let mut tags = tags.clone();
        let r1 = self.params.ref_ratios[l];
        if !finer.is_empty() {
            let r2 = self.params.ref_ratios[l + 1];
            let n_proper = self.params.regrid.n_proper;
            for need in cover_for_finer(finer, &self.geoms[l], r1, r2, n_proper) {
                for p in need.cells() {
                    tags.set(p);
                }
            }
        }
        let boxes = make_fine_boxes(
            &tags,
            &self.levels[l].level.boxes(),
            &self.geoms[l],
            r1,
            &self.params.regrid,
        );
        morton_order(&boxes).into_iter().map(|i| boxes[i]).collect()
    }

    /// Regrids the levels above `lbase` when `lbase` has taken a multiple of
    /// `regrid_int` steps and no regrid based at or below it happened at this time.
    fn regrid_if_due(&mut self, lbase: usize, t: f64) -> Result<(), HierarchyError> {
        let lev = &self.levels[lbase];
        let due = lbase < self.params.max_level
            && lev.steps > 0
            && lev.steps % self.params.regrid_int == 0
            && self.last_regrid[lbase] != Some(t);
        if due {
            self.regrid(lbase, t)?;
        }
        Ok(())
    }

    /// Regrids the levels above `lbase` at time `t` (levels `lbase` and up are
    /// synchronised there): tags, clusters from the finest level down, then rebuilds
    /// from level lbase + 1 up, filling new patches from old data of their level where
    /// it exists and from the coarser level elsewhere. Level `lbase` keeps its boxes.
    pub fn regrid(&mut self, lbase: usize, t: f64) -> Result<(), HierarchyError> {
        self.activity = Activity {
            level: lbase,
            what: "regridding the levels above it",
        };
        let start = std::time::Instant::now();
        // Ghost cells of the levels that are tagged (the finest level at max_level is
        // not; it only receives data).
        let top = self.finest().min(self.params.max_level - 1);
        for l in lbase..=top {
            self.fill_ghosts(l, t);
        }
        let mut tags = vec![None; top + 1];
        for (l, slot) in tags.iter_mut().enumerate().skip(lbase) {
            *slot = Some(self.tag_level(l, t)?);
        }
        let mut new_boxes: Vec<Vec<IndexBox>> = vec![Vec::new(); top + 2];
        for l in (lbase..=top).rev() {
            let finer = new_boxes[l + 2..].first().cloned().unwrap_or_default();
            new_boxes[l + 1] = self.fine_boxes(l, tags[l].as_ref().expect("tagged above"), &finer);
        }
        let new_finest = (lbase + 1..=top + 1)
            .take_while(|&l| !new_boxes[l].is_empty())
            .last()
            .unwrap_or(lbase);
        // Whether the level below the one being rebuilt changed its boxes.
        let mut coarser_changed = false;
        for (l, boxes) in new_boxes.iter().enumerate().take(new_finest + 1).skip(lbase + 1) {
            let coarser_rebuilt = coarser_changed;
            if l < self.levels.len() && self.levels[l].level.boxes() == *boxes {
                // Same layout: keep the data; relink only if the coarser level moved.
                if coarser_changed {
                    self.rebuild_links(l)?;
                }
                coarser_changed = false;
                continue;
            }
            coarser_changed = true;
            let (mut level, reused) = self.replacement_level(l, boxes);
            // Old data of this level where it exists (the patches that moved over whole
            // have all of theirs)...
            let mut remaining: Vec<Vec<IndexBox>> = boxes
                .iter()
                .zip(&reused)
                .map(|(b, &r)| if r { Vec::new() } else { vec![*b] })
                .collect();
            if l < self.levels.len() {
                let old = &self.levels[l].level;
                // Every overlap of a new patch with an old one, per new patch: copied in
                // parallel when one rank owns both, else sent by the old patch's owner.
                let old_boxes = old.boxes();
                let mut overlaps: Vec<Vec<(usize, IndexBox)>> = vec![Vec::new(); boxes.len()];
                let fresh = boxes
                    .iter()
                    .zip(remaining.iter_mut())
                    .zip(overlaps.iter_mut())
                    .zip(&reused);
                let old_index = crate::boxops::BoxIndex::new(&old_boxes);
                for (((b, rem), list), _) in fresh.filter(|(_, &r)| !r) {
                    for o in old_index.intersecting(b) {
                        let overlap = b.intersect(&old_boxes[o]);
                        list.push((o, overlap));
                        *rem = rem
                            .iter()
                            .flat_map(|r| crate::boxops::box_difference(r, &overlap))
                            .collect();
                    }
                }
                let me = self.comm.rank();
                let (new_owners, patches) = (&level.owners, &mut level.patches);
                patches
                    .par_iter_mut()
                    .zip(&overlaps)
                    .enumerate()
                    .filter(|(n, _)| new_owners[*n] == me)
                    .for_each(|(_, (p, list))| {
                        for (o, overlap) in list.iter().filter(|(o, _)| old.owners[*o] == me) {
                            p.blend_from(&old.patches[*o], &old.patches[*o], 1.0, overlap);
                        }
                    });
                let across: Vec<(usize, usize, IndexBox)> = overlaps
                    .iter()
                    .enumerate()
                    .flat_map(|(n, list)| list.iter().map(move |&(o, overlap)| (n, o, overlap)))
                    .filter(|&(n, o, _)| new_owners[n] != old.owners[o])
                    .collect();
                let ncomp = self.comps.len();
                crate::comm::route(
                    &self.comm,
                    across.len(),
                    |k| old.owners[across[k].1],
                    |k| new_owners[across[k].0],
                    |k| ncomp * across[k].2.num_cells() as usize,
                    |k, out| old.patches[across[k].1].gather(&across[k].2, out),
                    |k, values| patches[across[k].0].scatter(&across[k].2, values),
                );
            }
            // ...and interpolated from the coarser level elsewhere (whose ghost cells
            // were filled above, unless it was just rebuilt).
            if coarser_rebuilt {
                self.fill_ghosts(l - 1, t);
            }
            let coarse = &self.levels[l - 1].level;
            let plan = CoarseFinePlan::for_regions(
                remaining,
                self.geoms[l].dim,
                &coarse.boxes(),
                self.ghost(l - 1),
                self.params.ref_ratios[l - 1],
            )?;
            plan.fill(
                &mut level.patches,
                &level.owners,
                &coarse.patches,
                &coarse.patches,
                &coarse.owners,
                1.0,
                self.geoms[l].dim,
                self.comps(),
                &self.comm,
            );
            let mut wrapped = self.wrap_level(level, t);
            wrapped.steps = self.levels.get(l).map_or(0, |old| old.steps);
            if l < self.levels.len() {
                self.levels[l] = wrapped;
            } else {
                self.levels.push(wrapped);
            }
            self.rebuild_links(l)?;
        }
        self.levels.truncate(new_finest + 1);
        self.levels[new_finest].register = None;
        self.regrids += 1;
        for slot in &mut self.last_regrid[lbase..] {
            *slot = Some(t);
        }
        self.timers.regrid += start.elapsed();
        Ok(())
    }

    /// Integral of every component over the composite grid: each level's cells that no
    /// finer level covers, times their volume.
    pub fn composite_integrals(&self) -> Vec<f64> {
        let ncomp = self.comps().len();
        let mut sums = vec![0.0; ncomp];
        for (l, lev) in self.levels.iter().enumerate() {
            let dx = self.geoms[l].dx();
            let vol = dx[0] * dx[1] * dx[2];
            let dim = self.geoms[l].dim;
            let covered: Vec<IndexBox> = self
                .levels
                .get(l + 1)
                .map(|f| {
                    f.level
                        .boxes()
                        .iter()
                        .map(|b| b.coarsen(self.params.ref_ratios[l], dim))
                        .collect()
                })
                .unwrap_or_default();
            // Per-patch sums, gathered from every rank and added in patch order, so the
            // total is the same bits on any rank count.
            let mut mine = Vec::new();
            for (_, p) in lev
                .level
                .patches
                .iter()
                .enumerate()
                .filter(|(i, _)| lev.level.is_local(*i))
            {
                let mut part = vec![0.0; ncomp];
                for q in p.valid.cells() {
                    if covered.iter().any(|b| b.contains(q)) {
                        continue;
                    }
                    for (c, s) in part.iter_mut().enumerate() {
                        *s += p.get(c, q) * vol;
                    }
                }
                mine.extend(part);
            }
            let parts = self.comm.all_gather(&mine);
            let mut read = vec![0usize; self.comm.size()];
            for &owner in &lev.level.owners {
                for (c, s) in sums.iter_mut().enumerate() {
                    *s += parts[owner][read[owner] + c];
                }
                read[owner] += ncomp;
            }
        }
        sums
    }
}

/// Fills the ghost cells of `level` at time `t`: exchange, coarse-fine fill from
/// `coarse` (time-interpolated between its old and new states), boundaries.
fn fill_level_ghosts(
    level: &mut Level,
    plan: Option<&CoarseFinePlan>,
    coarse: Option<&AmrLevel>,
    interval: Option<&IntervalProlongation>,
    bcs: &Boundaries,
    comps: &[ComponentInfo],
    t: f64,
) {
    let mut fill = LevelFill::new(plan, coarse, interval, level, bcs, comps);
    fill.prepare(t);
    level.fill_ghosts_with(|i, p| fill.fill(i, p, t));
}

/// The fill of a level's ghost cells that the same-level exchange leaves: from the
/// coarser level where `plan` says (interpolated in time between its old and new
/// states, then in space; pieces of other ranks' coarse patches gathered once per fill
/// time in `prepare`), then the physical boundaries.
struct LevelFill<'a> {
    coarse: Option<(&'a CoarseFinePlan, &'a AmrLevel)>,
    interval: Option<&'a IntervalProlongation>,
    fine_owners: Vec<usize>,
    bcs: &'a Boundaries,
    comps: &'a [ComponentInfo],
    geom: Geometry,
    remote: RemoteSources,
}

impl<'a> LevelFill<'a> {
    fn new(
        plan: Option<&'a CoarseFinePlan>,
        coarse: Option<&'a AmrLevel>,
        interval: Option<&'a IntervalProlongation>,
        fine: &Level,
        bcs: &'a Boundaries,
        comps: &'a [ComponentInfo],
    ) -> Self {
        LevelFill {
            coarse: plan.zip(coarse),
            interval,
            fine_owners: fine.owners.clone(),
            bcs,
            comps,
            geom: fine.geom.clone(),
            remote: RemoteSources::default(),
        }
    }
}

/// The coarse states a fill at `t` blends, and the weight of the new one.
fn coarse_states(c: &AmrLevel, t: f64) -> (&[Patch], f64) {
    if !c.has_old || c.t_new == c.t_old {
        (&c.level.patches, 1.0)
    } else {
        (&c.start, (t - c.t_old) / (c.t_new - c.t_old))
    }
}

impl LevelFill<'_> {
    /// The interval's prolonged states, when they are those of the coarse level's
    /// current interval.
    fn current_interval(&self) -> Option<&IntervalProlongation> {
        let (_, c) = self.coarse?;
        self.interval
            .filter(|p| c.has_old && c.t_new != c.t_old && p.times == (c.t_old, c.t_new))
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
        }
        self.bcs.fill(p, &self.geom, self.comps, t);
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
