//! A minimal physics module, and the template to copy when writing one: a passive level
//! set `phi` advected at a constant velocity, a `clock` that integrates a
//! time-dependent source, and a `decay` that a split source step integrates. It
//! exercises the hooks the framework calls (see ARCHITECTURE.md, "Writing a module")
//! with exact answers:
//!
//! - `rhs` (first-order upwind fluxes, which the framework refluxes at coarse-fine
//!   faces): the integral of `phi` stays constant to round-off on any hierarchy;
//! - `rhs` at the stage time `t`: `d clock/dt = cos(omega t)` gives `sin(omega t) /
//!   omega` to the third-order error of SSP-RK3 only if every stage sees its own time;
//! - `split_step`, once per step of a level, over its dt: `decay` is multiplied by
//!   `exp(-k dt)`, the exact solution of `d decay/dt = -k decay`, so every cell holds
//!   `exp(-k t)` to round-off; a step that would end after `fail_after` cannot be
//!   taken (a `BadCell`, as stiff chemistry reports a cell it cannot advance);
//! - `level_passes` and `level_pass`, after each step and after a regrid: `hops`, the
//!   number of face-neighbour hops from the nearest cell inside the circle (`phi < 0`)
//!   counted by Jacobi sweeps, one hop per pass, exact up to `hop_passes` hops and
//!   `FAR` beyond; a sweep reads its neighbours in other patches from the ghost
//!   cells, so it is exact only if the framework fills them before every pass (the
//!   pattern of level-set reinitialisation and interface-value extension);
//! - `after_prolongation`: a hop count prolonged from the coarser level counts that
//!   level's cells, so the prolonged cells (ghost cells at coarse-fine faces, new
//!   cells at a regrid) get `FAR`, an upper bound the passes lower; the counts of a
//!   fine level are then exact right up to its edge;
//! - `after_reflux`: `refluxed` counts how often refluxing has changed each cell;
//! - `diffusion_rhs` and `diffusion_max_dt`: `heat` diffuses with a constant
//!   diffusivity (the 3-point Laplacian per axis, as face fluxes the framework
//!   refluxes), integrated by RKL2 super-time-stepping at the advection's step.
//!
//! The framework knows nothing of these equations beyond the component list.

use amr::component::ComponentInfo;
use amr::component::Interpolation;
use amr::patch::Patch;
pub use amr::physics::flux_divergence;
use amr::physics::{BadCell, FaceFluxes, LevelEvent, PatchGeometry, PhysicsModule};
use amr::{IndexBox, IntVect};
use ndarray::{Array4, Axis};

/// Component indices.
pub const PHI: usize = 0;
pub const CLOCK: usize = 1;
pub const DECAY: usize = 2;
pub const HOPS: usize = 3;
pub const REFLUXED: usize = 4;
pub const HEAT: usize = 5;
const GHOST: i64 = 1;
/// The hop count of a cell more than `hop_passes` hops from the circle.
pub const FAR: f64 = 1e9;

pub struct Advection {
    pub dim: usize,
    /// The advection velocity of `phi`.
    pub velocity: [f64; 3],
    /// Angular frequency of the clock's source `cos(omega t)`.
    pub omega: f64,
    /// Rate `k` of the split step's decay.
    pub decay_rate: f64,
    /// The split step refuses a step that ends after this time.
    pub fail_after: f64,
    /// Hops counted by the level passes (their number is one more: the first sets the
    /// cells inside the circle to zero and the others to `FAR`).
    pub hop_passes: usize,
    /// Diffusivity of `heat` (0: no diffusion).
    pub diffusivity: f64,
    /// Whether the hops are counted after each step, and after a regrid.
    pub hops_after_step: bool,
    pub hops_after_regrid: bool,
    components: Vec<ComponentInfo>,
}

impl Advection {
    pub fn new(dim: usize, velocity: [f64; 3], omega: f64, decay_rate: f64) -> Self {
        Advection {
            dim,
            velocity,
            omega,
            decay_rate,
            fail_after: f64::INFINITY,
            diffusivity: 0.0,
            hop_passes: 4,
            hops_after_step: true,
            hops_after_regrid: true,
            components: vec![
                // Advected by a divergence-free velocity: a conservation law, refluxed.
                ComponentInfo::conserved_scalar("phi"),
                // No fluxes: nothing to reflux.
                ComponentInfo::pointwise_scalar("clock"),
                ComponentInfo::pointwise_scalar("decay"),
                // Counts, copied into fine cells rather than interpolated (and so kept
                // out of the limiter `phi`'s prolongation uses).
                ComponentInfo {
                    interpolation: Interpolation::PiecewiseConstant,
                    ..ComponentInfo::pointwise_scalar("hops")
                },
                ComponentInfo {
                    interpolation: Interpolation::PiecewiseConstant,
                    ..ComponentInfo::pointwise_scalar("refluxed")
                },
                // Conserved and refluxed; limited apart from `phi`.
                ComponentInfo {
                    interpolation: Interpolation::ConservativeLinear { group: 1 },
                    ..ComponentInfo::conserved_scalar("heat")
                },
            ],
        }
    }

    /// One Jacobi sweep of the hop count on the valid cells of `state`: each cell takes
    /// the least of its count and its face neighbours' counts plus one, all as they
    /// were before the sweep (ghost cells included).
    fn sweep_hops(&self, state: &mut Patch) {
        let before = state.clone();
        for p in state.valid.cells() {
            let mut hops = before.get(HOPS, p);
            for d in 0..self.dim {
                for side in [-1, 1] {
                    let mut q = p;
                    q[d] += side;
                    hops = hops.min(before.get(HOPS, q) + 1.0);
                }
            }
            state.set(HOPS, p, hops);
        }
    }
}

impl PhysicsModule for Advection {
    fn components(&self) -> &[ComponentInfo] {
        &self.components
    }

    /// First-order upwind reads one neighbour.
    fn ghost_width(&self) -> i64 {
        GHOST
    }

    fn rhs(&self, state: &Patch, geom: &PatchGeometry, t: f64, rhs: &mut Array4<f64>, fluxes: &mut FaceFluxes) {
        rhs.fill(0.0);
        rhs.index_axis_mut(Axis(0), CLOCK).fill((self.omega * t).cos());
        fluxes.axes.iter_mut().for_each(|a| a.fill(0.0));
        flux_divergence(state.valid.lo, geom, PHI, fluxes, rhs, |d, below, above| {
            let a = self.velocity[d];
            a * state.get(PHI, if a >= 0.0 { below } else { above })
        });
    }

    fn max_dt(&self, _state: &Patch, geom: &PatchGeometry) -> f64 {
        let rate: f64 = (0..self.dim).map(|d| self.velocity[d].abs() / geom.dx[d]).sum();
        1.0 / rate
    }

    fn diffusion_rhs(
        &self,
        state: &Patch,
        geom: &PatchGeometry,
        _t: f64,
        rhs: &mut Array4<f64>,
        fluxes: &mut FaceFluxes,
    ) {
        rhs.fill(0.0);
        fluxes.axes.iter_mut().for_each(|a| a.fill(0.0));
        flux_divergence(state.valid.lo, geom, HEAT, fluxes, rhs, |d, below, above| {
            -self.diffusivity * (state.get(HEAT, above) - state.get(HEAT, below)) / geom.dx[d]
        });
    }

    fn diffusion_max_dt(&self, _state: &Patch, geom: &PatchGeometry) -> f64 {
        if self.diffusivity == 0.0 {
            return f64::INFINITY;
        }
        let stiffness: f64 = (0..self.dim).map(|d| 1.0 / (geom.dx[d] * geom.dx[d])).sum();
        1.0 / (2.0 * self.diffusivity * stiffness)
    }

    fn split_step(&self, state: &mut Patch, _geom: &PatchGeometry, t: f64, dt: f64) -> Result<(), BadCell> {
        if t + dt > self.fail_after {
            let first = state.valid.lo;
            return Err(BadCell::new(
                first,
                "decay",
                state.get(DECAY, first),
                "past the time the source accepts",
            ));
        }
        let factor = (-self.decay_rate * dt).exp();
        let mut valid = state.valid_view_mut();
        valid.index_axis_mut(Axis(0), DECAY).mapv_inplace(|v| v * factor);
        Ok(())
    }

    fn level_passes(&self, event: LevelEvent) -> usize {
        let counted = match event {
            LevelEvent::Stepped { .. } => self.hops_after_step,
            LevelEvent::Regridded => self.hops_after_regrid,
        };
        if counted {
            self.hop_passes + 1
        } else {
            0
        }
    }

    fn level_pass(
        &self,
        _event: LevelEvent,
        pass: usize,
        state: &mut Patch,
        _geom: &PatchGeometry,
        _t: f64,
    ) -> Result<(), BadCell> {
        if pass > 0 {
            self.sweep_hops(state);
            return Ok(());
        }
        for p in state.valid.cells() {
            let inside = state.get(PHI, p) < 0.0;
            state.set(HOPS, p, if inside { 0.0 } else { FAR });
        }
        Ok(())
    }

    fn after_prolongation(&self, state: &mut Patch, _geom: &PatchGeometry, regions: &[IndexBox]) {
        for region in regions {
            for p in region.cells() {
                state.set(HOPS, p, FAR);
            }
        }
    }

    fn after_reflux(
        &self,
        state: &mut Patch,
        _geom: &PatchGeometry,
        cells: &[IntVect],
        _dt: f64,
    ) -> Result<(), BadCell> {
        for &p in cells {
            state.set(REFLUXED, p, state.get(REFLUXED, p) + 1.0);
        }
        Ok(())
    }

    fn check_state(&self, state: &Patch) -> Result<(), BadCell> {
        for p in state.valid.cells() {
            for (c, info) in self.components.iter().enumerate() {
                let v = state.get(c, p);
                if !v.is_finite() {
                    return Err(BadCell::new(p, &info.name, v, "not finite"));
                }
            }
        }
        Ok(())
    }

    fn plot_fields(&self) -> Vec<String> {
        self.components.iter().map(|c| c.name.clone()).collect()
    }

    fn derive_plot_fields(&self, state: &Patch, region: &IndexBox, out: &mut Array4<f64>) {
        for p in region.cells() {
            let (i, j, k) = (
                (p[0] - region.lo[0]) as usize,
                (p[1] - region.lo[1]) as usize,
                (p[2] - region.lo[2]) as usize,
            );
            for c in 0..self.components.len() {
                out[[c, k, j, i]] = state.get(c, p);
            }
        }
    }
}
