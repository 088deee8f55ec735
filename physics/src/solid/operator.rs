//! The spatial operator on one patch: a sweep per axis (gather each line in the
//! rotated frame, reconstruct, solve Riemann problems, difference the fluxes), the
//! velocity gradients from the face velocities, then the stress sources.

use super::layout::{line_slots, stress_slots, EEL, ENERGY, EPL, NSLOT, P, PLASTIC_STRAIN, RHO, UN, UT1};
use super::sources::{add_sources, VelocityGradients};
use super::sweep::{Line, GHOST};
use super::Solid;
use crate::line_sweep::LineSweep;
use amr::patch::Patch;
use amr::physics::{FaceFluxes, PatchGeometry};
use ndarray::Array4;
use std::cell::Cell;

thread_local! {
    /// This thread's line work arrays, kept from call to call: `rhs` runs on every
    /// patch every RK stage, and allocating them each time costs about 2 % of a run.
    static LINE: Cell<Option<Line>> = const { Cell::new(None) };
}

/// dU/dt on the valid cells of `state` and the face fluxes; `NT` = dim - 1.
pub fn rhs<const NT: usize>(
    solid: &Solid,
    state: &Patch,
    geom: &PatchGeometry,
    rhs: &mut Array4<f64>,
    fluxes: &mut FaceFluxes,
) {
    rhs.fill(0.0);
    let layout = solid.layout;
    let dim = layout.dim;
    let data = state.data.as_slice().expect("patch data is contiguous");
    let ncells = state.valid.num_cells() as usize;
    let mut gradients = VelocityGradients::new(ncells);
    let rhs_data = rhs.as_slice_mut().expect("rhs is contiguous");
    let mut line = LINE.take().unwrap_or_default();

    for d in 0..dim {
        let lines = LineSweep::new(state, dim, d, GHOST);
        // Axes of the rotated frame: normal first.
        let perm = lines.perm;
        // Storage component of every rotated slot (momenta, stresses, the rest).
        let mut slot_comp = [usize::MAX; NSLOT];
        slot_comp[RHO] = 0;
        slot_comp[UN] = 1 + perm[0];
        for t in 0..NT {
            slot_comp[UT1 + t] = 1 + perm[1 + t];
        }
        slot_comp[ENERGY] = layout.energy;
        for &(slot, (a, b)) in stress_slots(NT) {
            slot_comp[slot] = layout
                .stress_component(perm[a], perm[b])
                .expect("every rotated stress slot is stored");
        }
        slot_comp[PLASTIC_STRAIN] = layout.plastic_strain;
        slot_comp[EPL] = layout.plastic_energy;
        slot_comp[EEL] = layout.elastic_energy;
        let slots = line_slots::<NT>();

        line.resize(lines.len);
        let nspecies = layout.nspecies;
        if nspecies > 0 {
            line.resize_species(lines.len);
        }
        let fdata = fluxes.axes[d].as_slice_mut().expect("flux array is contiguous");
        let inv_dx = 1.0 / geom.dx[d];

        lines.for_each_line(|start| {
            for m in 0..lines.len + 2 * GHOST {
                let o = start.grown + m * lines.step.grown;
                gather_cell::<NT>(solid, &mut line, m, data, o, lines.comp.grown, &slot_comp);
            }
            line.fluxes::<NT>(solid);
            if nspecies > 0 {
                for m in 0..lines.len + 2 * GHOST {
                    let o = start.grown + m * lines.step.grown;
                    let inv_rho = 1.0 / data[o];
                    for i in 0..nspecies {
                        line.species[i][m] = data[(layout.species + i) * lines.comp.grown + o] * inv_rho;
                    }
                }
                line.species_fluxes();
                for (f, fl) in line.species_flux.iter().enumerate() {
                    let o = start.face + f * lines.step.face;
                    for (i, v) in fl.iter().enumerate() {
                        fdata[(layout.species + i) * lines.comp.face + o] = *v;
                    }
                }
                for m in 0..lines.len {
                    let o = start.cell + m * lines.step.cell;
                    let (lo, hi) = (&line.species_flux[m], &line.species_flux[m + 1]);
                    for i in 0..nspecies {
                        rhs_data[(layout.species + i) * lines.comp.cell + o] -= (hi[i] - lo[i]) * inv_dx;
                    }
                }
            }

            for (f, fl) in line.flux.iter().enumerate() {
                let o = start.face + f * lines.step.face;
                for &s in slots {
                    fdata[slot_comp[s] * lines.comp.face + o] = fl[s];
                }
            }
            for m in 0..lines.len {
                let o = start.cell + m * lines.step.cell;
                let (lo, hi) = (&line.flux[m], &line.flux[m + 1]);
                for &s in slots {
                    rhs_data[slot_comp[s] * lines.comp.cell + o] -= (hi[s] - lo[s]) * inv_dx;
                }
                let (vlo, vhi) = (&line.velocity[m], &line.velocity[m + 1]);
                for a in 0..=NT {
                    gradients.set(o, perm[a], d, (vhi[a] - vlo[a]) * inv_dx);
                }
            }
        });
        // Components no flux carries (the plastic strain rate) have zero flux.
        for c in 0..layout.species {
            if !slots.iter().any(|&s| slot_comp[s] == c) {
                fdata[c * lines.comp.face..(c + 1) * lines.comp.face].fill(0.0);
            }
        }
    }
    LINE.set(Some(line));
    add_sources(solid, state, &gradients, rhs_data, ncells);
}

/// Fills slot arrays of cell `m` of `line` from the storage at offset `o`: the rotated
/// primitive state, its energy, longitudinal sound speed and shear modulus.
/// `slot_comp` maps slots to storage components.
#[inline(always)]
fn gather_cell<const NT: usize>(
    solid: &Solid,
    line: &mut Line,
    m: usize,
    data: &[f64],
    o: usize,
    gcomp: usize,
    slot_comp: &[usize; NSLOT],
) {
    let rho = data[o];
    let inv_rho = 1.0 / rho;
    let cells = &mut line.cells;
    for &s in line_slots::<NT>() {
        cells[s][m] = data[slot_comp[s] * gcomp + o] * inv_rho;
    }
    cells[RHO][m] = rho;
    let mut v2 = cells[UN][m] * cells[UN][m];
    for t in 0..NT {
        v2 += cells[UT1 + t][m] * cells[UT1 + t][m];
    }
    // The P slot holds the total energy per mass so far.
    let e = cells[P][m] - 0.5 * v2;
    let p = solid.pressure(rho, e);
    cells[P][m] = p;
    let (cl2, g) = solid.longitudinal_sound_speed_sq(rho, e, p);
    line.e[m] = e;
    line.cl2[m] = cl2;
    line.g[m] = g;
}
