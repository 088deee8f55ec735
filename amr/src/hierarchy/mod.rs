//! The patch hierarchy: levels of increasing resolution, Berger-Oliger time stepping
//! with Berger-Colella refluxing, and regridding.
//!
//! Level 0 covers the domain; level l + 1 is `ratio[l]` times finer and properly nested
//! in level l. Each level keeps its new state and, while a finer level steps inside its
//! interval, its old state (ghost cells included) for time interpolation.
//!
//! One coarse step of level l from t to t + dt (subcycled):
//! 1. fill ghosts at t, keep the old state, step level l (SSP-RK3), keeping the
//!    step-integrated fluxes for the flux registers; run the module's level passes;
//! 2. fill ghosts at t + dt (the new state finer levels interpolate to);
//! 3. step level l + 1 `ratio[l]` times by dt / ratio (recursively);
//! 4. reflux level l from the register, let the module correct the refluxed cells,
//!    then average level l + 1 down onto it.
//!
//! Without subcycling every level takes the same dt and one step per coarse step.
//!
//! This file holds the types and the construction of a hierarchy; the other files of the
//! module do one job each: `step.rs` (the Berger-Oliger step and its rollback),
//! `fill.rs` (ghost and coarse-fine fills), `passes.rs` (the module's level passes and
//! its correction of refluxed cells), `regrid.rs` (tagging and regridding),
//! `average_down.rs` (average-down, and copying where two patch lists overlap),
//! `state.rs` (the state a checkpoint stores) and `diagnostics.rs` (composite integrals,
//! what the hierarchy was doing).

mod average_down;
mod diagnostics;
mod fill;
mod passes;
mod regrid;
mod state;
mod step;

use crate::boundary::Boundaries;
use crate::boxops::chop_aligned;
use crate::checkpoint::HierarchyState;
use crate::cluster::{distribute, RegridParams};
use crate::coarse_fine::{CoarseFinePlan, NestingError};
use crate::comm::Comm;
use crate::component::ComponentInfo;
use crate::geometry::{Geometry, IndexBox};
use crate::integrator::{StepFailure, StepWork};
use crate::level::Level;
use crate::patch::Patch;
use crate::physics::{LevelEvent, PhysicsModule};
use crate::tagging::NamedCriterion;
use crate::timers::PhaseTimers;
use diagnostics::Activity;
use fill::IntervalProlongation;
use std::collections::BTreeMap;

/// How the hierarchy refines and steps.
#[derive(Clone, Debug)]
pub struct RefinementParams {
    /// Finest level allowed (0: a single level).
    pub max_level: usize,
    /// `ref_ratios[l]` between level l and l + 1 (2 or 4).
    pub ref_ratios: Vec<i64>,
    /// Regrid the levels above each level every this many steps of that level (with
    /// subcycling; without it, only level 0's steps count).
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
    step_start_state: Vec<Patch>,
    /// Whether a finer level is stepping inside this level's last step (from `t_old` to
    /// `t_new`): then `step_start_state` is the old state of that interval, which the
    /// finer level's coarse-fine fills interpolate from in time.
    finer_stepping_inside: bool,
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

/// A criterion's flags on every patch of a level.
#[derive(Clone, Debug, PartialEq)]
pub struct CriterionFlags {
    pub name: String,
    /// Per patch, per valid cell (x fastest): whether the criterion tags it.
    pub per_patch: Vec<Vec<bool>>,
}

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
    /// initial data) and then passed through the module's `Regridded` level passes (the
    /// level was just built, as a regrid builds one), and finally averaged down so that
    /// the levels agree.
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
        h.run_level_passes(0, LevelEvent::Regridded, 0.0)?;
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
            h.run_level_passes(l + 1, LevelEvent::Regridded, 0.0)?;
        }
        for l in (1..h.levels.len()).rev() {
            h.average_down(l);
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

    /// Ghost cells every patch stores: the module's stencil width, and at least what a
    /// finer level's coarse-fine fill reads of this level beyond a periodic face. There
    /// the coarse cells come from the coarse patches' ghost cells (the periodic images
    /// of the other side), and a fine ghost cell `g` cells out needs coarse cells
    /// `ceil(g / ratio) + 1` out (one more for the slopes): 2 for a one-cell stencil.
    /// Stencils of 2 or more cells already reach that far.
    fn ghost(&self, l: usize) -> [i64; 3] {
        let stencil = self.physics.ghost_width();
        let smallest_ratio = self.params.ref_ratios.iter().copied().min().unwrap_or(2);
        let interpolation_reach = (stencil + smallest_ratio - 1) / smallest_ratio + 1;
        self.geoms[l].ghost_vect(stencil.max(interpolation_reach))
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
            step_start_state: Vec::new(),
            finer_stepping_inside: false,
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
}
