//! One line of cells along a sweep axis: reconstruction and fluxes at every face.
//!
//! Reconstruction is WENO-Z (the Euler module's [`crate::euler::weno::wenoz5`]) on characteristic
//! variables of the rotated 1-D hypo-elastic system, with the eigenvectors of the mean
//! of the two cells at each face (density `rho`, longitudinal sound speed `c_L`, shear
//! modulus `G`). With the normal stress `P = p - S_nn`, `Z = rho c_L`,
//! `k = G / (rho c_L^2)` and `Z_s = sqrt(rho G)` they are:
//!
//! - acoustic: `P -/+ Z u_n` (speeds `u_n -/+ c_L`);
//! - entropy: `rho - P / c_L^2`;
//! - the deviatoric stress along the flow, held by the normal strain rate:
//!   `S_nn + 4/3 k P` and `S_tt - 2/3 k P` (since `dS_nn/dt = 4/3 G du_n/dn`,
//!   `dS_tt/dt = -2/3 G du_n/dn` and `dP/dt = -rho c_L^2 du_n/dn`);
//! - shear: `S_nt +/- Z_s u_t` (speeds `u_n -/+ sqrt(G/rho)`), where `G > 0`;
//! - `S_t1t2`, plastic strain and athermal energies as they are.
//!
//! Characteristic (not component-wise) reconstruction keeps the elastic precursor and
//! the plastic shock free of oscillations. A face whose reconstructed state has no
//! positive density or squared longitudinal sound speed falls back to first order.
//!
//! Species mass fractions (a reacting solid, [`Line::species_fluxes`]) are passive
//! scalars of the same fan: WENO-Z on `Y_i` as they are, clipped at zero and
//! normalised to sum one at each face, and the flux `rho Y_i u` of the HLLC is the
//! face's mass flux times the `Y_i` of the side upwind of the contact (the star
//! state carries `Y` unchanged across the longitudinal wave, so
//! `F_K + S_K (U*_K - U_K) = Y_K (F_rho,K + S_K (rho*_K - rho_K))`), which is the
//! side the mass flux comes from. The species fluxes therefore add up to the mass
//! flux, and the partial densities to the density.

use super::hllc::{hllc, FaceState};
use super::layout::{line_slots, EEL, EPL, NSLOT, P, PLASTIC_STRAIN, RHO, SNN, SNT1, ST1, ST12, UN, UT1};
use super::Solid;
use crate::euler::weno::{reconstruct_plain, weno_left, weno_right};

/// Ghost cells the stencil needs on each side of a line.
pub const GHOST: usize = crate::euler::weno::STENCIL_GHOST;

/// Work arrays for one line, reused from line to line.
#[derive(Default)]
pub struct Line {
    /// Rotated primitive states of the cells, slot by slot (`GHOST` ghosts each end).
    pub cells: [Vec<f64>; NSLOT],
    /// Specific internal energy of each cell.
    pub e: Vec<f64>,
    /// Squared longitudinal sound speed of each cell.
    pub cl2: Vec<f64>,
    /// Shear modulus of each cell.
    pub g: Vec<f64>,
    left: [Vec<f64>; NSLOT],
    right: [Vec<f64>; NSLOT],
    /// Flux through each face (face `f` is below valid cell `f`), in the slot layout.
    pub flux: Vec<[f64; NSLOT]>,
    /// Velocity at each face in the rotated frame (normal first), for the gradients
    /// of the stress sources.
    pub velocity: Vec<[f64; 3]>,
    /// Whether each face fell back to first order (the cell states).
    first_order: Vec<bool>,
    /// Species mass fractions of the cells (a reacting solid only).
    pub species: [Vec<f64>; 4],
    species_left: [Vec<f64>; 4],
    species_right: [Vec<f64>; 4],
    /// Species partial-density flux through each face.
    pub species_flux: Vec<[f64; 4]>,
}

/// The eigenvector coefficients of the face between cells `a` and `b` (their mean
/// state).
struct Eigen {
    z: f64,
    zs: f64,
    inv_cl2: f64,
    /// `4/3 G / (rho c_L^2)`: weight of `P` in the characteristic variable of `S_nn`.
    k_nn: f64,
    /// `-2/3 G / (rho c_L^2)`: the same for `S_tt`.
    k_tt: f64,
}

impl Eigen {
    #[inline(always)]
    fn at_face(rho: &[f64], cl2: &[f64], g: &[f64], a: usize, b: usize) -> Self {
        let rho = 0.5 * (rho[a] + rho[b]);
        let cl2 = 0.5 * (cl2[a] + cl2[b]);
        let g = 0.5 * (g[a] + g[b]);
        let z = rho * cl2.sqrt();
        let inv_cl2 = 1.0 / cl2;
        let k_nn = (4.0 / 3.0) * g * inv_cl2 / rho;
        let zs = (rho * g).sqrt();
        Eigen {
            z,
            // Without shear stiffness any positive scale keeps the map invertible.
            zs: if zs > 0.0 { zs } else { z },
            inv_cl2,
            k_nn,
            k_tt: -0.5 * k_nn,
        }
    }
}

/// Adds the flux form of the stress sources' dominant part to a face flux: with a
/// constant reference stiffness `K0 = rho0 G0`, `2 K0 D^d` is a difference of face
/// velocities across each cell, i.e. fluxes `-4/3 K0 u_n` for `rho S_nn`,
/// `+2/3 K0 u_n` for `rho S_tt` and `-K0 u_t` for `rho S_nt` along the sweep.
/// As fluxes they are refluxed at coarse-fine faces like the rest, so the stress of a
/// coarse cell next to a finer level sees the fine level's face velocities; only the
/// small remainder `2 (rho G - K0) D^d` and the Jaumann terms stay cell sources
/// ([`super::sources`]). (With `G` ~ 1e3 times the stresses, a source from the coarse
/// face velocity alone makes errors of per cent where a front meets a coarse-fine
/// face.)
#[inline(always)]
fn add_stress_flux<const NT: usize>(flux: &mut [f64; NSLOT], velocity: &[f64; 3], k0: f64) {
    flux[SNN] -= (4.0 / 3.0) * k0 * velocity[0];
    for t in 0..NT {
        flux[ST1 + t] += (2.0 / 3.0) * k0 * velocity[0];
        flux[SNT1 + t] -= k0 * velocity[1 + t];
    }
}

impl Line {
    /// Sizes the arrays for `ncells` valid cells.
    pub fn resize(&mut self, ncells: usize) {
        let n = ncells + 2 * GHOST;
        for v in self.cells.iter_mut().chain([&mut self.e, &mut self.cl2, &mut self.g]) {
            v.resize(n, 0.0);
        }
        for v in self.left.iter_mut().chain(self.right.iter_mut()) {
            v.resize(ncells + 1, 0.0);
        }
        self.flux.resize(ncells + 1, [0.0; NSLOT]);
        self.velocity.resize(ncells + 1, [0.0; 3]);
        self.first_order.resize(ncells + 1, false);
    }

    /// Sizes the species arrays for `ncells` valid cells.
    pub fn resize_species(&mut self, ncells: usize) {
        for v in self.species.iter_mut() {
            v.resize(ncells + 2 * GHOST, 0.0);
        }
        for v in self.species_left.iter_mut().chain(self.species_right.iter_mut()) {
            v.resize(ncells + 1, 0.0);
        }
        self.species_flux.resize(ncells + 1, [0.0; 4]);
    }

    /// The species fluxes at every face (after [`Line::fluxes`], whose mass fluxes
    /// and first-order fallbacks they follow; see the module docs).
    pub fn species_fluxes(&mut self) {
        let nf = self.flux.len();
        for i in 0..4 {
            reconstruct_plain(
                &self.species[i],
                &mut self.species_left[i],
                &mut self.species_right[i],
                nf,
            );
        }
        for f in 0..nf {
            let mass = self.flux[f][RHO];
            let (side, cell) = if mass >= 0.0 {
                (&self.species_left, f + GHOST - 1)
            } else {
                (&self.species_right, f + GHOST)
            };
            let mut y = [0.0; 4];
            for (i, v) in y.iter_mut().enumerate() {
                *v = if self.first_order[f] {
                    self.species[i][cell]
                } else {
                    side[i][f]
                }
                .max(0.0);
            }
            let sum: f64 = y.iter().sum();
            if !(sum > 0.0 && sum.is_finite()) {
                // A reconstruction without any positive fraction: the upwind cell's.
                for (i, v) in y.iter_mut().enumerate() {
                    *v = self.species[i][cell].max(0.0);
                }
            }
            let scale = mass / y.iter().sum::<f64>();
            self.species_flux[f] = y.map(|v| v * scale);
        }
    }

    /// Computes `flux` and `velocity` from the cell arrays. `NT` is the number of
    /// transverse axes.
    pub fn fluxes<const NT: usize>(&mut self, solid: &Solid) {
        let nf = self.flux.len();
        self.reconstruct::<NT>(nf);
        for f in 0..nf {
            let mut l = [0.0; NSLOT];
            let mut r = [0.0; NSLOT];
            for &s in line_slots::<NT>() {
                l[s] = self.left[s][f];
                r[s] = self.right[s][f];
            }
            let (fl, fr) = match (solid.face_state(l), solid.face_state(r)) {
                (Some(a), Some(b)) => {
                    self.first_order[f] = false;
                    (a, b)
                }
                _ => {
                    self.first_order[f] = true;
                    (self.cell_state(f + GHOST - 1), self.cell_state(f + GHOST))
                }
            };
            let (mut flux, velocity) = hllc::<NT>(&fl, &fr);
            add_stress_flux::<NT>(&mut flux, &velocity, solid.reference_stiffness);
            self.flux[f] = flux;
            self.velocity[f] = velocity;
        }
    }

    /// The state of cell `i` of the line as a face state (first-order fallback).
    fn cell_state(&self, i: usize) -> FaceState {
        let mut w = [0.0; NSLOT];
        for (s, v) in w.iter_mut().enumerate() {
            *v = self.cells[s][i];
        }
        FaceState {
            w,
            e: self.e[i],
            cl: self.cl2[i].sqrt(),
            g: self.g[i],
        }
    }

    /// Left and right states at every face through the characteristic variables of
    /// the face's reference state, one group of variables per loop (each loop is
    /// branch-free over the faces, so it vectorises).
    fn reconstruct<const NT: usize>(&mut self, nf: usize) {
        self.reconstruct_normal(nf);
        for t in 0..NT {
            self.reconstruct_transverse(t, nf);
        }
        let plain: &[usize] = if NT == 2 {
            &[PLASTIC_STRAIN, EPL, EEL, ST12]
        } else {
            &[PLASTIC_STRAIN, EPL, EEL]
        };
        for &s in plain {
            reconstruct_plain(&self.cells[s], &mut self.left[s], &mut self.right[s], nf);
        }
    }

    /// Density, normal velocity, pressure and normal stress at every face, through the
    /// acoustic, entropy and normal-stress characteristic variables.
    fn reconstruct_normal(&mut self, nf: usize) {
        let n = nf + 2 * GHOST - 1;
        let c = &self.cells;
        let (rho, un, p, snn) = (&c[RHO][..n], &c[UN][..n], &c[P][..n], &c[SNN][..n]);
        let (cl2, g) = (&self.cl2[..n], &self.g[..n]);
        let [lr, lu, lp, ls] = self.left.get_disjoint_mut([RHO, UN, P, SNN]).expect("distinct slots");
        let [rr, ru, rp, rs] = self.right.get_disjoint_mut([RHO, UN, P, SNN]).expect("distinct slots");
        let (lr, lu, lp, ls) = (&mut lr[..nf], &mut lu[..nf], &mut lp[..nf], &mut ls[..nf]);
        let (rr, ru, rp, rs) = (&mut rr[..nf], &mut ru[..nf], &mut rp[..nf], &mut rs[..nf]);
        for f in 0..nf {
            // Cells f..f+5 surround the face between cells f+2 and f+3.
            let e = Eigen::at_face(rho, cl2, g, f + 2, f + 3);
            let mut a1 = [0.0; 6];
            let mut a5 = [0.0; 6];
            let mut a2 = [0.0; 6];
            let mut w = [0.0; 6];
            for k in 0..6 {
                let pn = p[f + k] - snn[f + k];
                a1[k] = pn - e.z * un[f + k];
                a5[k] = pn + e.z * un[f + k];
                a2[k] = rho[f + k] - pn * e.inv_cl2;
                w[k] = snn[f + k] + e.k_nn * pn;
            }
            let inv_2z = 0.5 / e.z;
            let (l1, l5) = (weno_left(&a1), weno_left(&a5));
            let pn = 0.5 * (l1 + l5);
            lu[f] = (l5 - l1) * inv_2z;
            lr[f] = weno_left(&a2) + pn * e.inv_cl2;
            ls[f] = weno_left(&w) - e.k_nn * pn;
            lp[f] = pn + ls[f];
            let (r1, r5) = (weno_right(&a1), weno_right(&a5));
            let pn = 0.5 * (r1 + r5);
            ru[f] = (r5 - r1) * inv_2z;
            rr[f] = weno_right(&a2) + pn * e.inv_cl2;
            rs[f] = weno_right(&w) - e.k_nn * pn;
            rp[f] = pn + rs[f];
        }
    }

    /// Transverse velocity `t`, its shear stress `S_nt` and normal stress `S_tt` at
    /// every face, through the shear and transverse-stress characteristic variables
    /// (after [`Line::reconstruct_normal`], whose normal stress they use).
    fn reconstruct_transverse(&mut self, t: usize, nf: usize) {
        let n = nf + 2 * GHOST - 1;
        let (su, ss, sn) = (UT1 + t, ST1 + t, SNT1 + t);
        let c = &self.cells;
        let (rho, p, snn) = (&c[RHO][..n], &c[P][..n], &c[SNN][..n]);
        let (ut, st, snt) = (&c[su][..n], &c[ss][..n], &c[sn][..n]);
        let (cl2, g) = (&self.cl2[..n], &self.g[..n]);
        let [lp, ls, lu, lt, ln] = self
            .left
            .get_disjoint_mut([P, SNN, su, ss, sn])
            .expect("distinct slots");
        let [rp, rs, ru, rt, rn] = self
            .right
            .get_disjoint_mut([P, SNN, su, ss, sn])
            .expect("distinct slots");
        let (lp, ls, rp, rs) = (&lp[..nf], &ls[..nf], &rp[..nf], &rs[..nf]);
        let (lu, lt, ln) = (&mut lu[..nf], &mut lt[..nf], &mut ln[..nf]);
        let (ru, rt, rn) = (&mut ru[..nf], &mut rt[..nf], &mut rn[..nf]);
        for f in 0..nf {
            let e = Eigen::at_face(rho, cl2, g, f + 2, f + 3);
            let mut wt = [0.0; 6];
            let mut bp = [0.0; 6];
            let mut bm = [0.0; 6];
            for k in 0..6 {
                wt[k] = st[f + k] + e.k_tt * (p[f + k] - snn[f + k]);
                bp[k] = snt[f + k] + e.zs * ut[f + k];
                bm[k] = snt[f + k] - e.zs * ut[f + k];
            }
            let inv_2zs = 0.5 / e.zs;
            let (qt, qp, qm) = (weno_left(&wt), weno_left(&bp), weno_left(&bm));
            lt[f] = qt - e.k_tt * (lp[f] - ls[f]);
            ln[f] = 0.5 * (qp + qm);
            lu[f] = (qp - qm) * inv_2zs;
            let (qt, qp, qm) = (weno_right(&wt), weno_right(&bp), weno_right(&bm));
            rt[f] = qt - e.k_tt * (rp[f] - rs[f]);
            rn[f] = 0.5 * (qp + qm);
            ru[f] = (qp - qm) * inv_2zs;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solid::layout::{SNT2, ST2};

    /// Data linear along the line are reconstructed exactly at every face (every
    /// candidate stencil is exact, and the characteristic map is linear and inverted
    /// exactly), so the transform and its inverse agree for every slot.
    #[test]
    fn linear_data_are_reconstructed_exactly() {
        let ncells = 8;
        let mut line = Line::default();
        line.resize(ncells);
        let base: [(usize, f64, f64); 13] = [
            (RHO, 8930.0, 1.5),
            (UN, 3.0, -0.25),
            (UT1, -2.0, 0.5),
            (UT1 + 1, 1.0, 0.125),
            (P, 2e8, 3e6),
            (SNN, -6e7, 1e6),
            (ST1, 3e7, -2e5),
            (ST2, 3e7, -8e5),
            (SNT1, 1e7, 5e5),
            (SNT2, 4e6, -1e5),
            (ST12, -2e7, 2e5),
            (PLASTIC_STRAIN, 0.01, 0.001),
            (EEL, 50.0, 2.0),
        ];
        for i in 0..ncells + 2 * GHOST {
            for &(s, v0, dv) in &base {
                line.cells[s][i] = v0 + dv * i as f64;
            }
            line.cl2[i] = 4.7e3 * 4.7e3 * (1.0 + 1e-3 * i as f64);
            line.g[i] = 45e9;
        }
        line.reconstruct::<2>(ncells + 1);
        for f in 0..=ncells {
            for &(s, v0, dv) in &base {
                let want = v0 + dv * (f as f64 + GHOST as f64 - 0.5);
                let scale = if want.abs() > 1e6 { 3e8 } else { want.abs().max(1.0) };
                for (side, got) in [("left", line.left[s][f]), ("right", line.right[s][f])] {
                    assert!(
                        (got - want).abs() <= 1e-12 * scale,
                        "slot {s} {side} face {f}: {got} vs {want}"
                    );
                }
            }
        }
    }
}
