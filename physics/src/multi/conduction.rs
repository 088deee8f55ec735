//! Heat conduction in the multi-material module: each conducting material's own
//! diffusion operator (the solid module's `chi lap T`, eq. S1.3) on the cells it
//! occupies, with adiabatic interfaces.
//!
//! A face conducts when the cells on both sides hold the same material; every other
//! face (between two materials, or to void) carries no heat. The fluxes are the
//! material's own, so they are refluxed between levels like the single-material
//! module's, and each material's energy is conserved by conduction to round-off.
//!
//! Why adiabatic rather than flux-continuous: outside a material its state holds ghost
//! values extrapolated for the hyperbolic stencils, not a temperature field, so a flux
//! through them would not match the neighbour's; flux continuity needs the interface
//! temperature that the two conductivities set (a harmonic mean at the sub-cell
//! interface position), a solve of its own. Over the paper's times the heat that could
//! cross is small: HMX's diffusivity `chi / (rho Cv)` is about 1e-7 m^2/s (0.5 W/(m K),
//! 1900 kg/m^3, 2359 J/(kg K)), a diffusion length `sqrt(D t)` of 60 nm in 40 ns, a
//! small fraction of the crystal's micron-sized hot spots, and the hottest spots form
//! at collapsed pores, whose surfaces face void and are adiabatic anyway. The binder
//! conducts less than HMX, so holding the heat in the crystal errs on the hot side.

use super::cells::Cells;
use super::MultiMaterial;
use amr::patch::Patch;
use amr::physics::{flux_divergence, FaceFluxes, PatchGeometry};
use ndarray::{Array4, Axis};

/// The conduction term of every conducting material on the valid cells of `state` (one
/// ghost layer filled) and its face fluxes, in each material's components.
pub fn rhs(
    module: &MultiMaterial,
    state: &Patch,
    geom: &PatchGeometry,
    t: f64,
    rhs: &mut Array4<f64>,
    fluxes: &mut FaceFluxes,
) {
    rhs.fill(0.0);
    fluxes.axes.iter_mut().for_each(|a| a.fill(0.0));
    let cells = Cells::of(state.grown());
    let material = module.materials_present(state, &cells);
    let valid = state.valid;
    let shape = (rhs.shape()[1], rhs.shape()[2], rhs.shape()[3]);
    for (m, phase) in module.phases().iter().enumerate() {
        let mine = m as i32;
        if !phase.conducts() || !cells.each(valid).any(|(_, o)| material[o] == mine) {
            continue;
        }
        let solver = phase.solver();
        let own = module.material_patch(state, m);
        let n = own.ncomp();
        let mut own_rhs = Array4::zeros((n, shape.0, shape.1, shape.2));
        let mut own_fluxes = FaceFluxes::new(&valid, module.dim(), n);
        solver.diffusion_rhs(&own, geom, t, &mut own_rhs, &mut own_fluxes);
        let off = module.offset(m);
        for c in 0..n {
            // Most components do not diffuse (conduction changes the energy only).
            if own_fluxes
                .axes
                .iter()
                .all(|a| a.index_axis(Axis(0), c).iter().all(|&v| v == 0.0))
            {
                continue;
            }
            flux_divergence(valid.lo, geom, off + c, fluxes, rhs, |d, below, above| {
                if material[cells.at(below)] != mine || material[cells.at(above)] != mine {
                    return 0.0;
                }
                let face = [above[0] - valid.lo[0], above[1] - valid.lo[1], above[2] - valid.lo[2]];
                own_fluxes.axes[d][[c, face[2] as usize, face[1] as usize, face[0] as usize]]
            });
        }
    }
}

/// The forward-Euler limit of [`rhs`]: the least over the conducting materials of
/// their solver's limit on the cells they occupy.
pub fn max_dt(module: &MultiMaterial, state: &Patch, geom: &PatchGeometry) -> f64 {
    let cells = Cells::of(state.grown());
    let material = module.materials_present(state, &cells);
    let mut dt = f64::INFINITY;
    for (m, phase) in module.phases().iter().enumerate() {
        if !phase.conducts() || !cells.each(state.valid).any(|(_, o)| material[o] == m as i32) {
            continue;
        }
        let own = module.own_cells_only(state, &material, m);
        dt = dt.min(phase.solver().diffusion_max_dt(&own, geom));
    }
    dt
}
