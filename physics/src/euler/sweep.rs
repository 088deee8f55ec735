//! One line of cells along a sweep axis: reconstruction and fluxes at every face.
//!
//! Reconstruction is WENO-Z on the characteristic variables of the primitive system,
//! projected with the eigenvectors of the arithmetic mean of the two cells at each face:
//! a1 = p - Z u_n and a5 = p + Z u_n (acoustic, Z = rho c), a2 = rho - p / c^2
//! (entropy), and the transverse velocities and mixture parameters as they are.
//! Characteristic variables avoid the oscillations that component-wise reconstruction
//! makes at strong shocks; primitive (not conserved) ones keep pressure and velocity
//! uniform across a material interface. Where a reconstructed state has no positive
//! density or squared sound speed, that face falls back to first order.
//!
//! The line is held as one array per slot (structure of arrays) and each stage is a
//! branch-free loop over faces, which the compiler turns into SIMD code.

use super::eos::sound_speed_sq;
use super::hllc::hllc;
use super::layout::{ALPHA, BETA, NSLOT, P, RHO, UN, UT1};
use super::weno::{reconstruct_plain, weno_left, weno_right};

/// Ghost cells the stencil needs on each side of a line.
pub const GHOST: usize = crate::euler::weno::STENCIL_GHOST;

/// Work arrays for one line, reused from line to line.
#[derive(Default)]
pub struct Line {
    /// Rotated primitive states of the cells, slot by slot (`GHOST` ghosts each end).
    pub cells: [Vec<f64>; NSLOT],
    /// Squared sound speed of each cell.
    pub c2: Vec<f64>,
    left: [Vec<f64>; NSLOT],
    right: [Vec<f64>; NSLOT],
    /// Flux through each face (face `f` is below valid cell `f`), in the slot layout.
    pub flux: Vec<[f64; NSLOT]>,
    /// Face velocity for the advected mixture parameters.
    pub u_face: Vec<f64>,
}

impl Line {
    /// Sizes the arrays for `ncells` valid cells.
    pub fn resize(&mut self, ncells: usize) {
        let n = ncells + 2 * GHOST;
        for v in self.cells.iter_mut().chain([&mut self.c2]) {
            v.resize(n, 0.0);
        }
        for v in self
            .left
            .iter_mut()
            .chain(self.right.iter_mut())
            .chain([&mut self.u_face])
        {
            v.resize(ncells + 1, 0.0);
        }
        self.flux.resize(ncells + 1, [0.0; NSLOT]);
    }

    /// Computes `flux` and `u_face` from `cells` and `c2`. `NT` is the number of
    /// transverse velocity components; `MULTI` says whether alpha and beta vary.
    pub fn fluxes<const NT: usize, const MULTI: bool>(&mut self) {
        let nf = self.flux.len();
        self.reconstruct_acoustic_entropy(nf);
        for t in 0..NT {
            reconstruct_plain(
                &self.cells[UT1 + t],
                &mut self.left[UT1 + t],
                &mut self.right[UT1 + t],
                nf,
            );
        }
        if MULTI {
            for slot in [ALPHA, BETA] {
                reconstruct_plain(&self.cells[slot], &mut self.left[slot], &mut self.right[slot], nf);
            }
        } else {
            for slot in [ALPHA, BETA] {
                let v = self.cells[slot][0];
                self.left[slot].fill(v);
                self.right[slot].fill(v);
            }
        }
        for f in 0..nf {
            let mut l = [0.0; NSLOT];
            let mut r = [0.0; NSLOT];
            for s in 0..NSLOT {
                l[s] = self.left[s][f];
                r[s] = self.right[s][f];
            }
            if !(admissible(&l) && admissible(&r)) {
                for s in 0..NSLOT {
                    l[s] = self.cells[s][f + GHOST - 1];
                    r[s] = self.cells[s][f + GHOST];
                }
            }
            let (fl, uf) = hllc::<NT, MULTI>(&l, &r);
            self.flux[f] = fl;
            self.u_face[f] = uf;
        }
    }

    /// Density, normal velocity and pressure at every face through the characteristic
    /// variables of the face's reference state.
    fn reconstruct_acoustic_entropy(&mut self, nf: usize) {
        let n = nf + 2 * GHOST - 1;
        let rho = &self.cells[RHO][..n];
        let un = &self.cells[UN][..n];
        let p = &self.cells[P][..n];
        let c2 = &self.c2[..n];
        let [lr, lu, lp] = self.left.get_disjoint_mut([RHO, UN, P]).expect("distinct slots");
        let [rr, ru, rp] = self.right.get_disjoint_mut([RHO, UN, P]).expect("distinct slots");
        let (lr, lu, lp) = (&mut lr[..nf], &mut lu[..nf], &mut lp[..nf]);
        let (rr, ru, rp) = (&mut rr[..nf], &mut ru[..nf], &mut rp[..nf]);
        for f in 0..nf {
            // Cells f..f+5 surround the face between cells f+2 and f+3.
            let rho_ref = 0.5 * (rho[f + 2] + rho[f + 3]);
            let c2_ref = 0.5 * (c2[f + 2] + c2[f + 3]);
            let z = rho_ref * c2_ref.sqrt();
            let inv_c2 = 1.0 / c2_ref;
            let mut a1 = [0.0; 6];
            let mut a2 = [0.0; 6];
            let mut a5 = [0.0; 6];
            for k in 0..6 {
                a1[k] = p[f + k] - z * un[f + k];
                a5[k] = p[f + k] + z * un[f + k];
                a2[k] = rho[f + k] - p[f + k] * inv_c2;
            }
            let (l1, l2, l5) = (weno_left(&a1), weno_left(&a2), weno_left(&a5));
            let (r1, r2, r5) = (weno_right(&a1), weno_right(&a2), weno_right(&a5));
            let inv_2z = 0.5 / z;
            lp[f] = 0.5 * (l1 + l5);
            lu[f] = (l5 - l1) * inv_2z;
            lr[f] = l2 + lp[f] * inv_c2;
            rp[f] = 0.5 * (r1 + r5);
            ru[f] = (r5 - r1) * inv_2z;
            rr[f] = r2 + rp[f] * inv_c2;
        }
    }
}

/// A state the Riemann solver can take: positive density, alpha and squared sound speed.
#[inline(always)]
fn admissible(w: &[f64; NSLOT]) -> bool {
    w[RHO] > 0.0 && w[ALPHA] > 0.0 && sound_speed_sq(w[RHO], w[P], w[ALPHA], w[BETA]) > 0.0
}
