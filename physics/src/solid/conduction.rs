//! Heat conduction `chi lap T` in the energy equation (eq. S1.3), as the module's
//! diffusion operator: the framework integrates it once per step of a level, after the
//! RK stages and the chemistry's split step, by RKL2 super-time-stepping
//! ([`amr::physics::PhysicsModule::diffusion_rhs`]), so that its limit does not set the
//! hyperbolic step, and refluxes its face fluxes with the hyperbolic ones.
//!
//! Discretisation: the conductive flux through a face is `-chi_f (T_R - T_L) / dx`
//! (second order), with `chi_f` the mean of the two cells' conductivities, each the
//! material's at the cell's temperature and, for a reacting solid, mixed by mass
//! fraction ([`crate::materials::thermal::Conductivity::mixture`]: Table S2's four
//! species for HMX). It changes `total_energy` only: the internal energy, hence the
//! temperature through `Cv`. The forward-Euler limit is `1 / (2 D sum_d 1/dx_d^2)` with
//! the largest diffusivity `D = chi / (rho Cv)` of the patch.

use super::reaction::Chemistry;
use super::state::{for_each_cell, CellState};
use super::Solid;
use amr::patch::Patch;
use amr::physics::{flux_divergence, FaceFluxes, PatchGeometry};
use ndarray::Array4;

/// Temperature and conductivity of a cell's components `u`.
fn thermal_state(solid: &Solid, u: &[f64]) -> (CellState, f64, f64) {
    let c = CellState::new(&solid.layout, u);
    let t = solid.temperature(&c);
    let chi = match solid.chemistry() {
        Some(_) => solid
            .material
            .conductivity
            .mixture(t, &Chemistry::mass_fractions(solid, u)),
        None => solid.material.conductivity.mixture(t, &[]),
    };
    (c, t, chi)
}

/// The conduction term on the valid cells of `state` (one ghost layer filled) and its
/// face fluxes (energy slot; every other slot zero).
pub fn rhs(solid: &Solid, state: &Patch, geom: &PatchGeometry, rhs: &mut Array4<f64>, fluxes: &mut FaceFluxes) {
    rhs.fill(0.0);
    fluxes.axes.iter_mut().for_each(|a| a.fill(0.0));
    let dim = solid.dim();
    let energy = solid.layout.energy;
    let mut one = [0; 3];
    one[..dim].fill(1);
    let region = state.valid.grow(one);
    let mut cells = Vec::with_capacity(region.num_cells() as usize);
    for_each_cell(state, solid.layout.ncomp, &region, |_, u| {
        let (_, t, chi) = thermal_state(solid, u);
        cells.push((t, chi));
    });
    flux_divergence(state.valid.lo, geom, energy, fluxes, rhs, |d, below, above| {
        let ((tb, cb), (ta, ca)) = (cells[region.offset(below)], cells[region.offset(above)]);
        -0.5 * (cb + ca) * (ta - tb) / geom.dx[d]
    });
}

/// The forward-Euler limit of [`rhs`] on the valid cells of `state`.
pub fn max_dt(solid: &Solid, state: &Patch, geom: &PatchGeometry) -> f64 {
    let mut diffusivity: f64 = 0.0;
    for_each_cell(state, solid.layout.ncomp, &state.valid, |_, u| {
        let (c, t, chi) = thermal_state(solid, u);
        diffusivity = diffusivity.max(chi / (c.rho * solid.material.thermal.cv(c.rho, t)));
    });
    let stiffness: f64 = (0..solid.dim()).map(|d| 1.0 / (geom.dx[d] * geom.dx[d])).sum();
    1.0 / (2.0 * diffusivity * stiffness)
}
