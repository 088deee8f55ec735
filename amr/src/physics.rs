//! The interface between the framework and a physics module.
//!
//! A module sees one patch at a time: its cells with filled ghost cells and the cell
//! size. It knows nothing of levels, ranks or files; the framework knows nothing of the
//! equations beyond the component metadata.

use crate::component::ComponentInfo;
use crate::geometry::{IndexBox, IntVect};
use crate::patch::Patch;
use ndarray::{Array4, Axis};
use std::fmt;

/// What a physics module sees of the grid a patch lives on.
#[derive(Clone, Copy, Debug)]
pub struct PatchGeometry {
    pub dim: usize,
    pub dx: [f64; 3],
    /// Physical coordinate of the low face of cell index 0 on each axis.
    pub prob_lo: [f64; 3],
}

impl PatchGeometry {
    pub fn cell_center(&self, p: IntVect) -> [f64; 3] {
        let mut x = [0.0; 3];
        for d in 0..3 {
            x[d] = self.prob_lo[d] + (p[d] as f64 + 0.5) * self.dx[d];
        }
        x
    }
}

/// Fluxes through the faces of a patch's valid box, one array per axis of the problem.
/// The array of axis `d` has shape `(ncomp, nz, ny, nx)` of the valid box with one more
/// face along `d`; entry `[c, k, j, i]` is the flux through the low face of cell
/// `valid.lo + (i, j, k)` (the high face of the last cell is the extra entry).
#[derive(Clone, Debug)]
pub struct FaceFluxes {
    /// Per axis, `(slot, nz, ny, nx)` over the faces normal to it.
    pub axes: Vec<Array4<f64>>,
}

impl FaceFluxes {
    /// Zeroed values of `nslots` slots on every face of box `valid`.
    pub fn new(valid: &IndexBox, dim: usize, nslots: usize) -> Self {
        let s = valid.size();
        let axes = (0..dim)
            .map(|d| {
                let mut n = [s[0] as usize, s[1] as usize, s[2] as usize];
                n[d] += 1;
                Array4::zeros((nslots, n[2], n[1], n[0]))
            })
            .collect();
        FaceFluxes { axes }
    }
}

/// Adds `flux(axis, cell below the face, cell above it)` to the face fluxes of
/// component `c` of the patch whose valid box starts at `lo`, and subtracts its
/// divergence from `c`'s `rhs`: a flux-form operator (diffusion, a face source) from
/// its face values alone.
pub fn flux_divergence(
    lo: IntVect,
    geom: &PatchGeometry,
    c: usize,
    fluxes: &mut FaceFluxes,
    rhs: &mut Array4<f64>,
    flux: impl Fn(usize, IntVect, IntVect) -> f64,
) {
    for d in 0..geom.dim {
        let faces = &mut fluxes.axes[d];
        // Face [c, k, j, i] of axis d is the low face of cell lo + (i, j, k).
        let (_, nz, ny, nx) = faces.dim();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let above = [lo[0] + i as i64, lo[1] + j as i64, lo[2] + k as i64];
                    let mut below = above;
                    below[d] -= 1;
                    faces[[c, k, j, i]] += flux(d, below, above);
                }
            }
        }
        // The flux through the cell's high face is one face further along d.
        let mut next = [0; 3];
        next[2 - d] = 1;
        let inv_dx = 1.0 / geom.dx[d];
        for ((k, j, i), r) in rhs.index_axis_mut(Axis(0), c).indexed_iter_mut() {
            let high = faces[[c, k + next[0], j + next[1], i + next[2]]];
            *r -= (high - faces[[c, k, j, i]]) * inv_dx;
        }
    }
}

/// A cell whose state is not physical (NaN, negative density...).
#[derive(Clone, Debug, PartialEq)]
pub struct BadCell {
    pub cell: IntVect,
    pub variable: String,
    pub value: f64,
    pub reason: &'static str,
}

impl BadCell {
    /// Cell `cell`, whose `variable` has the unphysical `value` for `reason`.
    pub fn new(cell: IntVect, variable: &str, value: f64, reason: &'static str) -> Self {
        BadCell {
            cell,
            variable: variable.to_string(),
            value,
            reason,
        }
    }
}

impl fmt::Display for BadCell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "cell ({}, {}, {}): {} = {:e} ({})",
            self.cell[0], self.cell[1], self.cell[2], self.variable, self.value, self.reason
        )
    }
}

/// The moments at which the framework runs a module's level passes
/// ([`PhysicsModule::level_passes`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LevelEvent {
    /// The level has just taken a step of `dt` (its RK stages and split step), before
    /// any finer level steps inside it.
    Stepped { dt: f64 },
    /// A regrid has just rebuilt the level: its new patches were filled by copying old
    /// data of the level and by prolongation from the coarser level. Also once on
    /// every level of the initial hierarchy, right after the initial data filled it
    /// (not on a restart: a checkpoint holds the state after the passes).
    Regridded,
}

/// A physics module: the equations the framework advances on every patch.
pub trait PhysicsModule: Send + Sync {
    /// Names and transfer rules of the state components, in storage order.
    fn components(&self) -> &[ComponentInfo];

    /// Ghost cells the spatial stencil reaches on each side.
    fn ghost_width(&self) -> i64;

    /// The time derivative of the state on the valid cells of `state`, whose ghost cells
    /// are filled, at time `t` (the time of the RK stage's input state, so that a
    /// time-dependent source is integrated to the scheme's order). `rhs` has the shape of
    /// the valid box; the face fluxes used go into
    /// `fluxes`, one slot per component, then the further face values of
    /// [`PhysicsModule::face_slots`] (the framework refluxes at coarse-fine faces with
    /// them, as each component's [`crate::component::Reflux`] says).
    fn rhs(&self, state: &Patch, geom: &PatchGeometry, t: f64, rhs: &mut Array4<f64>, fluxes: &mut FaceFluxes);

    /// Values per face that `rhs` writes: one flux per component, plus face values
    /// refluxing reads. The default counts the slots the components name (the face
    /// velocity of [`crate::component::Reflux::Advected`]); override it only for face
    /// values of the module's own.
    fn face_slots(&self) -> usize {
        let comps = self.components();
        comps
            .iter()
            .filter_map(|c| match c.reflux {
                crate::component::Reflux::Advected { face_velocity } => Some(face_velocity + 1),
                _ => None,
            })
            .fold(comps.len(), usize::max)
    }

    /// The largest stable time step on this patch at a CFL number of one.
    fn max_dt(&self, state: &Patch, geom: &PatchGeometry) -> f64;

    /// The diffusion (parabolic) part of the time derivative, kept out of `rhs` so that
    /// its stability limit does not set the step: the framework integrates it once per
    /// step of a level, after the RK stages and the split step, with RKL2
    /// super-time-stepping (see [`crate::integrator::super_step`]) in as many stages as
    /// [`PhysicsModule::diffusion_max_dt`] needs. Like `rhs`: the derivative on the
    /// valid cells of `state` (ghost cells filled) at time `t`, and the face fluxes
    /// used in the components' slots, which the framework refluxes. Default: none.
    fn diffusion_rhs(
        &self,
        state: &Patch,
        geom: &PatchGeometry,
        t: f64,
        rhs: &mut Array4<f64>,
        fluxes: &mut FaceFluxes,
    ) {
        let _ = (state, geom, t, fluxes);
        rhs.fill(0.0);
    }

    /// The largest stable forward-Euler step of `diffusion_rhs` on this patch (for
    /// conduction with diffusivity `D`, `1 / (2 D sum_d 1/dx_d^2)`); infinite, the
    /// default, where there is no diffusion. A level whose limit is infinite everywhere
    /// takes no diffusion stages.
    fn diffusion_max_dt(&self, state: &Patch, geom: &PatchGeometry) -> f64 {
        let _ = (state, geom);
        f64::INFINITY
    }

    /// The first valid cell whose state is not physical, if any.
    fn check_state(&self, state: &Patch) -> Result<(), BadCell>;

    /// Names of the fields written to plotfiles (conserved and derived).
    fn plot_fields(&self) -> Vec<String>;

    /// The plot fields on the cells `region` of `state` (the valid box, or more where
    /// ghost cells are filled), into `out` of shape `(plot_fields().len(), nz, ny, nx)`
    /// of `region`. Refinement criteria read any of these fields by name.
    fn derive_plot_fields(&self, state: &Patch, region: &IndexBox, out: &mut Array4<f64>);

    /// Pointwise correction after each RK stage update (plastic return, melting): the
    /// framework calls it on every patch right after the stage has updated the valid
    /// cells, before the state is checked or used again. `dt` is the time the stage's
    /// update advanced by (its weight in the SSP-RK3 step times the step: dt, dt / 4,
    /// 2 dt / 3), so an increment the correction makes divided by `dt` is a rate.
    /// Operator splitting of this kind keeps stiff, pointwise constraints out of the
    /// spatial operator. The default does nothing.
    fn correct_state(&self, state: &mut Patch, geom: &PatchGeometry, dt: f64) {
        let _ = (state, geom, dt);
    }

    /// A source integrated on its own once per step of the level, after the RK stages
    /// (Lie splitting): the state at `t + dt` from the hyperbolic step in, the state
    /// with the source over `[t, t + dt]` applied out. For stiff, pointwise sources
    /// (chemistry) that an explicit stage cannot take, and which `correct_state`, called
    /// after every stage (stage weights summing to 23/12 dt), would over-integrate. A
    /// cell it cannot advance is reported as a [`BadCell`]: the step fails like one
    /// with an unphysical state (the level is restored, the run stops with the cell
    /// named). The default does nothing.
    fn split_step(&self, state: &mut Patch, geom: &PatchGeometry, t: f64, dt: f64) -> Result<(), BadCell> {
        let _ = (state, geom, t, dt);
        Ok(())
    }

    /// How many passes over a level to run after `event`, each with every ghost cell of
    /// the level filled first (same-level exchange, coarse-fine interpolation, physical
    /// boundaries): for iterations whose values must cross patch boundaries between
    /// sweeps, such as reinitialising a level set to a distance or extending interface
    /// values along its normal, and (after a regrid) for restoring a property that
    /// prolongation does not keep (a prolonged level set is no longer a distance). The
    /// default is none.
    fn level_passes(&self, event: LevelEvent) -> usize {
        let _ = event;
        0
    }

    /// Pass `pass` (from 0) of the passes after `event` on one patch at time `t`: it may
    /// update the valid cells in place, reading its neighbours' values from the ghost
    /// cells, which hold the values before this pass. A cell it cannot handle is a
    /// [`BadCell`]: the step fails as with an unphysical state.
    fn level_pass(
        &self,
        event: LevelEvent,
        pass: usize,
        state: &mut Patch,
        geom: &PatchGeometry,
        t: f64,
    ) -> Result<(), BadCell> {
        let _ = (event, pass, state, geom, t);
        Ok(())
    }

    /// A pointwise correction of the coarse cells `cells` (valid cells of `state`) that
    /// refluxing has just changed, at the end of a coarse step of `dt`. The correction
    /// `correct_state` made after the last stage does not hold for them any more (a
    /// deviatoric stress refluxed past the yield surface); only these cells need it, and
    /// applying it again to every cell would be wrong where it is not idempotent (a
    /// rate-dependent return). The default does nothing.
    fn after_reflux(&self, state: &mut Patch, geom: &PatchGeometry, cells: &[IntVect], dt: f64) -> Result<(), BadCell> {
        let _ = (state, geom, cells, dt);
        Ok(())
    }

    /// An adjustment of the cells `regions` of `state` that prolongation from the coarser
    /// level has just filled (after every component is interpolated): the coarse-fine
    /// ghost cells at each ghost fill, and at a regrid the new cells of a rebuilt level
    /// that its old patches did not hold. For what interpolation does not keep: bounds
    /// (a volume fraction in [0, 1]), consistency between components (level sets that
    /// overlap after interpolation), or values that mean nothing on another level's
    /// cells. The default does nothing.
    fn after_prolongation(&self, state: &mut Patch, geom: &PatchGeometry, regions: &[IndexBox]) {
        let _ = (state, geom, regions);
    }

    /// Names of quantities the module reports integrated over the domain (for a module
    /// whose components are not each a conserved quantity: the mass of each material
    /// of the multi-material module). Default: none.
    fn totals(&self) -> Vec<String> {
        Vec::new()
    }

    /// The densities (per volume) of [`PhysicsModule::totals`] in cell `cell` of
    /// `state`, whose cells are `dx` in size, into `out`.
    fn total_densities(&self, state: &Patch, dx: [f64; 3], cell: IntVect, out: &mut [f64]) {
        let _ = (state, dx, cell);
        out.fill(0.0);
    }

    /// Refinement criteria the module supplies by name, for decks to use.
    fn criteria(&self) -> Vec<&'static str> {
        Vec::new()
    }

    /// The tags of criterion `name` at `threshold` on the valid cells of `state` (x
    /// fastest), whose ghost cells are filled; `None` if the module has no such criterion.
    fn tag(&self, name: &str, threshold: f64, state: &Patch, geom: &PatchGeometry) -> Option<Vec<bool>> {
        let _ = (name, threshold, state, geom);
        None
    }
}
