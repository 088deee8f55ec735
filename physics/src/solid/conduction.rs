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

/// The forward-Euler limit of [`rhs`] on the valid cells of `state` that hold material
/// (positive density: the multi-material module zeroes the density of the cells of
/// other materials in a material's copy of the state).
pub fn max_dt(solid: &Solid, state: &Patch, geom: &PatchGeometry) -> f64 {
    let mut diffusivity: f64 = 0.0;
    for_each_cell(state, solid.layout.ncomp, &state.valid, |_, u| {
        if u[0] <= 0.0 || u[0].is_nan() {
            return;
        }
        let (c, t, chi) = thermal_state(solid, u);
        diffusivity = diffusivity.max(chi / (c.rho * solid.material.thermal.cv(c.rho, t)));
    });
    let stiffness: f64 = (0..solid.dim()).map(|d| 1.0 / (geom.dx[d] * geom.dx[d])).sum();
    1.0 / (2.0 * diffusivity * stiffness)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::load_material;
    use crate::solid::{ReactionOptions, SolidOptions};
    use amr::IndexBox;

    /// Two cells of reacting HMX, half HMX and half fragments, at 293 and 433 K (Table
    /// S2's first two temperatures): the face flux is `-chi_f (T_R - T_L) / dx` with
    /// `chi_f` the mean of the mass-fraction mixtures of Table S2 (cal/(cm s K), 1
    /// cal/(cm s K) = 418.4 W/(m K)), and the cells' energies change by its divergence.
    #[test]
    fn the_face_flux_uses_the_mixed_conductivities_of_table_s2() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../inputs/materials/hmx_epp.ron");
        let options = SolidOptions {
            reaction: Some(ReactionOptions::default()),
            conduction: true,
        };
        let solid = Solid::with_options(1, load_material(&path).unwrap(), options);
        let l = solid.layout;
        // Valid cells 0 and 1, one ghost each side repeating the end cells.
        let mut patch = Patch::new(IndexBox::new([0; 3], [1, 0, 0]), [1, 0, 0], l.ncomp);
        for (i, t) in [(-1, 293.0), (0, 293.0), (1, 433.0), (2, 433.0)] {
            let mut u = solid.conserved_at_temperature(1900.0, [0.0; 3], t);
            u[l.species] = 950.0;
            u[l.species + 1] = 950.0;
            for (c, v) in u.into_iter().enumerate() {
                patch.set(c, [i, 0, 0], v);
            }
        }
        let dx = 1e-4;
        let geom = PatchGeometry {
            dim: 1,
            dx: [dx, 1.0, 1.0],
            prob_lo: [0.0; 3],
        };
        let mut out = Array4::zeros((l.ncomp, 1, 1, 2));
        let mut fluxes = FaceFluxes::new(&patch.valid, 1, l.ncomp);
        rhs(&solid, &patch, &geom, &mut out, &mut fluxes);
        let cold = 0.5 * (1.23e-3 + 6.5e-4) * 418.4;
        let hot = 0.5 * (9.7e-4 + 5.0e-4) * 418.4;
        let want = -0.5 * (cold + hot) * (433.0 - 293.0) / dx;
        let face = fluxes.axes[0][[l.energy, 0, 0, 1]];
        assert!((face - want).abs() < 1e-9 * want.abs(), "{face} vs {want}");
        // No flux through the outer faces (equal temperatures), none in other slots.
        assert_eq!(fluxes.axes[0][[l.energy, 0, 0, 0]], 0.0);
        assert_eq!(fluxes.axes[0][[0, 0, 0, 1]], 0.0);
        // The cold cell gains what the hot one loses.
        assert!((out[[l.energy, 0, 0, 0]] + want / dx).abs() < 1e-9 * (want / dx).abs());
        assert!((out[[l.energy, 0, 0, 1]] - want / dx).abs() < 1e-9 * (want / dx).abs());
        // The limit with the largest diffusivity, the cold cell's.
        let limit = max_dt(&solid, &patch, &geom);
        let want_dt = dx * dx / (2.0 * cold / (1900.0 * 2359.0));
        assert!((limit - want_dt).abs() < 1e-12 * want_dt, "{limit} vs {want_dt}");
    }
}
