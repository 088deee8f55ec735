//! A physics module built from parts: a base module (the state, its fluxes and
//! everything else of [`PhysicsModule`]) composed with operators that each add one piece
//! of physics over the base's components: an explicit pointwise source, a stiff source
//! split from the step, or a diffusion operator. A reaction or conduction model is then
//! written once, as an operator, and put on any module whose state holds what it needs
//! (the indices of its components are the operator's to know).

use crate::component::ComponentInfo;
use crate::geometry::{IndexBox, IntVect};
use crate::patch::Patch;
use crate::physics::{BadCell, FaceFluxes, LevelEvent, PatchGeometry, PhysicsModule};
use ndarray::Array4;

/// One piece of physics over a module's state. Every method adds to what the base
/// module and the operators before it have done; the defaults add nothing.
pub trait Operator: Send + Sync {
    /// Ghost cells its stencil reaches (0 for pointwise operators).
    fn ghost_width(&self) -> i64 {
        0
    }

    /// Adds an explicit source to `rhs` (the valid cells of `state`) at time `t`,
    /// within every RK stage, as [`PhysicsModule::rhs`].
    fn add_source(&self, state: &Patch, geom: &PatchGeometry, t: f64, rhs: &mut Array4<f64>) {
        let _ = (state, geom, t, rhs);
    }

    /// A split step over `[t, t + dt]` after the base module's and the earlier
    /// operators', as [`PhysicsModule::split_step`].
    fn split_step(&self, state: &mut Patch, geom: &PatchGeometry, t: f64, dt: f64) -> Result<(), BadCell> {
        let _ = (state, geom, t, dt);
        Ok(())
    }

    /// Adds a diffusion operator's derivative to `rhs` and its face fluxes to `fluxes`,
    /// as [`PhysicsModule::diffusion_rhs`].
    fn add_diffusion(
        &self,
        state: &Patch,
        geom: &PatchGeometry,
        t: f64,
        rhs: &mut Array4<f64>,
        fluxes: &mut FaceFluxes,
    ) {
        let _ = (state, geom, t, rhs, fluxes);
    }

    /// The forward-Euler limit of `add_diffusion` alone (infinite without one).
    fn diffusion_max_dt(&self, state: &Patch, geom: &PatchGeometry) -> f64 {
        let _ = (state, geom);
        f64::INFINITY
    }
}

/// A base module and operators in order: the module the framework sees.
pub struct Composed<M> {
    pub base: M,
    operators: Vec<Box<dyn Operator>>,
}

impl<M: PhysicsModule> Composed<M> {
    /// The base module with no operators yet.
    pub fn new(base: M) -> Self {
        Composed {
            base,
            operators: Vec::new(),
        }
    }

    /// Adds `operator` after those already there.
    pub fn with(mut self, operator: impl Operator + 'static) -> Self {
        self.operators.push(Box::new(operator));
        self
    }
}

impl<M: PhysicsModule> PhysicsModule for Composed<M> {
    fn components(&self) -> &[ComponentInfo] {
        self.base.components()
    }

    fn ghost_width(&self) -> i64 {
        self.operators
            .iter()
            .map(|o| o.ghost_width())
            .fold(self.base.ghost_width(), i64::max)
    }

    fn face_slots(&self) -> usize {
        self.base.face_slots()
    }

    fn rhs(&self, state: &Patch, geom: &PatchGeometry, t: f64, rhs: &mut Array4<f64>, fluxes: &mut FaceFluxes) {
        self.base.rhs(state, geom, t, rhs, fluxes);
        for o in &self.operators {
            o.add_source(state, geom, t, rhs);
        }
    }

    fn max_dt(&self, state: &Patch, geom: &PatchGeometry) -> f64 {
        self.base.max_dt(state, geom)
    }

    fn diffusion_rhs(
        &self,
        state: &Patch,
        geom: &PatchGeometry,
        t: f64,
        rhs: &mut Array4<f64>,
        fluxes: &mut FaceFluxes,
    ) {
        for axis in &mut fluxes.axes {
            axis.fill(0.0);
        }
        self.base.diffusion_rhs(state, geom, t, rhs, fluxes);
        for o in &self.operators {
            o.add_diffusion(state, geom, t, rhs, fluxes);
        }
    }

    /// The limit of the sum of the diffusion operators: their rates add (`1 / dt`, a
    /// bound on each one's largest eigenvalue), which holds whatever components they
    /// share.
    fn diffusion_max_dt(&self, state: &Patch, geom: &PatchGeometry) -> f64 {
        let rate: f64 = std::iter::once(self.base.diffusion_max_dt(state, geom))
            .chain(self.operators.iter().map(|o| o.diffusion_max_dt(state, geom)))
            .map(|dt| 1.0 / dt)
            .sum();
        1.0 / rate
    }

    fn check_state(&self, state: &Patch) -> Result<(), BadCell> {
        self.base.check_state(state)
    }

    fn plot_fields(&self) -> Vec<String> {
        self.base.plot_fields()
    }

    fn derive_plot_fields(&self, state: &Patch, region: &IndexBox, out: &mut Array4<f64>) {
        self.base.derive_plot_fields(state, region, out);
    }

    fn correct_state(&self, state: &mut Patch, geom: &PatchGeometry, dt: f64) {
        self.base.correct_state(state, geom, dt);
    }

    fn split_step(&self, state: &mut Patch, geom: &PatchGeometry, t: f64, dt: f64) -> Result<(), BadCell> {
        self.base.split_step(state, geom, t, dt)?;
        for o in &self.operators {
            o.split_step(state, geom, t, dt)?;
        }
        Ok(())
    }

    fn level_passes(&self, event: LevelEvent) -> usize {
        self.base.level_passes(event)
    }

    fn level_pass(
        &self,
        event: LevelEvent,
        pass: usize,
        state: &mut Patch,
        geom: &PatchGeometry,
        t: f64,
    ) -> Result<(), BadCell> {
        self.base.level_pass(event, pass, state, geom, t)
    }

    fn after_prolongation(&self, state: &mut Patch, geom: &PatchGeometry, regions: &[IndexBox]) {
        self.base.after_prolongation(state, geom, regions);
    }

    fn after_reflux(&self, state: &mut Patch, geom: &PatchGeometry, cells: &[IntVect], dt: f64) -> Result<(), BadCell> {
        self.base.after_reflux(state, geom, cells, dt)
    }

    fn criteria(&self) -> Vec<&'static str> {
        self.base.criteria()
    }

    fn tag(&self, name: &str, threshold: f64, state: &Patch, geom: &PatchGeometry) -> Option<Vec<bool>> {
        self.base.tag(name, threshold, state, geom)
    }
}
