//! The spatial operator on one patch: a sweep per axis (gather each line in the
//! rotated frame, reconstruct, solve Riemann problems, difference the fluxes), the
//! velocity gradients from the face velocities, then the stress sources.

use super::layout::{line_slots, stress_slots, EEL, ENERGY, EPL, EPS, NSLOT, P, RHO, UN, UT1};
use super::sources::{add_sources, VelocityGradients};
use super::sweep::{Line, GHOST};
use super::Solid;
use amr::patch::Patch;
use amr::physics::{FaceFluxes, PatchGeometry};
use ndarray::Array4;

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
    let gsz = state.grown().size();
    let gstride = [1, gsz[0] as usize, (gsz[0] * gsz[1]) as usize];
    let gcomp = gstride[2] * gsz[2] as usize;
    let vsz = state.valid.size().map(|v| v as usize);
    let vstride = [1, vsz[0], vsz[0] * vsz[1]];
    let vcomp = vstride[2] * vsz[2];
    let ghost = state.ghost.map(|g| g as usize);
    let mut gradients = VelocityGradients::new(vsz[0] * vsz[1] * vsz[2]);
    let rhs_data = rhs.as_slice_mut().expect("rhs is contiguous");

    for d in 0..dim {
        assert!(ghost[d] >= GHOST, "patch has too few ghost cells");
        // Axes of the rotated frame: normal first.
        let mut perm = [d, 0, 0];
        let mut n = 1;
        for a in 0..dim {
            if a != d {
                perm[n] = a;
                n += 1;
            }
        }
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
        slot_comp[EPS] = layout.plastic_strain;
        slot_comp[EPL] = layout.plastic_energy;
        slot_comp[EEL] = layout.elastic_energy;
        let slots = line_slots::<NT>();

        let len = vsz[d];
        let mut line = Line::default();
        line.resize(len);
        let mut fsz = vsz;
        fsz[d] += 1;
        let fstride = [1, fsz[0], fsz[0] * fsz[1]];
        let fcomp = fstride[2] * fsz[2];
        let fdata = fluxes.axes[d].as_slice_mut().expect("flux array is contiguous");
        let inv_dx = 1.0 / geom.dx[d];

        let mut tsz = vsz;
        tsz[d] = 1;
        for k in 0..tsz[2] {
            for j in 0..tsz[1] {
                for i in 0..tsz[0] {
                    let v = [i, j, k];
                    // Grown offset of the first cell of the line (GHOST before valid).
                    let mut g0 = 0;
                    for a in 0..3 {
                        let idx = if a == d { ghost[a] - GHOST } else { v[a] + ghost[a] };
                        g0 += idx * gstride[a];
                    }
                    for m in 0..len + 2 * GHOST {
                        let o = g0 + m * gstride[d];
                        gather_cell::<NT>(solid, &mut line, m, data, o, gcomp, &slot_comp);
                    }
                    line.fluxes::<NT>(solid);

                    let mut f0 = 0;
                    let mut r0 = 0;
                    for a in 0..3 {
                        let idx = if a == d { 0 } else { v[a] };
                        f0 += idx * fstride[a];
                        r0 += idx * vstride[a];
                    }
                    for (f, fl) in line.flux.iter().enumerate() {
                        let o = f0 + f * fstride[d];
                        for &s in slots {
                            fdata[slot_comp[s] * fcomp + o] = fl[s];
                        }
                    }
                    for m in 0..len {
                        let o = r0 + m * vstride[d];
                        let (lo, hi) = (&line.flux[m], &line.flux[m + 1]);
                        for &s in slots {
                            rhs_data[slot_comp[s] * vcomp + o] -= (hi[s] - lo[s]) * inv_dx;
                        }
                        let (vlo, vhi) = (&line.velocity[m], &line.velocity[m + 1]);
                        for a in 0..=NT {
                            gradients.set(o, perm[a], d, (vhi[a] - vlo[a]) * inv_dx);
                        }
                    }
                }
            }
        }
        // Components no flux carries (the plastic strain rate) have zero flux.
        for c in 0..layout.ncomp {
            if !slots.iter().any(|&s| slot_comp[s] == c) {
                fdata[c * fcomp..(c + 1) * fcomp].fill(0.0);
            }
        }
    }
    add_sources(solid, state, &gradients, rhs_data, vcomp);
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
