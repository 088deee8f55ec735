//! An HLLC approximate Riemann solver for hypo-elastoplastic solids, for states in the
//! rotated frame of a face.
//!
//! HLLC (Toro, Spruce & Speares, Shock Waves 4, 1994; Toro, "Riemann Solvers and
//! Numerical Methods for Fluid Dynamics", 3rd ed., 2009, ch. 10) with the solid's
//! contact conditions: across the middle wave the normal velocity and the normal
//! traction are continuous, so the normal stress `P = p - S_nn` takes the place of the
//! gas pressure in the star-speed and star-energy formulas. The deviatoric stress,
//! plastic strain and athermal energies are carried per unit mass like advected
//! scalars in each star region, and so is the transverse velocity. Then the shear
//! traction `S_nt` and the transverse velocity are those of the upwind side in each
//! star region: the shear work `S_nt u_t` in the energy flux and the shear traction in
//! the transverse momentum flux jump only with the mass flux, and the Rankine-Hugoniot
//! relations `F*_K = F_K + S_K (U*_K - U_K)` hold for every component. In uniaxial
//! strain (no shear) this is the gas HLLC in `P`, exact for an isolated contact.
//! Wave speeds are Davis's estimates with the longitudinal sound speed
//! `c_L = sqrt(c^2 + 4 G / (3 rho))`.

use super::layout::{line_slots, stress_slots, EEL, ENERGY, EPL, EPS, NSLOT, P, RHO, SNN, SNT1, UN, UT1};

/// A reconstructed face state: rotated primitive slots (pressure in `P`), the specific
/// internal energy that goes with them and the longitudinal sound speed.
#[derive(Clone, Copy, Debug)]
pub struct FaceState {
    pub w: [f64; NSLOT],
    pub e: f64,
    pub cl: f64,
}

/// The flux between `l` and `r` in the slot layout (total energy in `ENERGY`, the
/// density-weighted stress, plastic strain and energies in their slots), and the
/// velocity at the face (normal, then transverse): the star velocity of the middle
/// wave, or the upwind state's when all waves go one way. `NT` is the number of
/// transverse axes.
#[inline(always)]
pub fn hllc<const NT: usize>(l: &FaceState, r: &FaceState) -> ([f64; NSLOT], [f64; 3]) {
    let (wl, wr) = (&l.w, &r.w);
    let sl = (wl[UN] - l.cl).min(wr[UN] - r.cl);
    let sr = (wl[UN] + l.cl).max(wr[UN] + r.cl);
    let (pl, pr) = (wl[P] - wl[SNN], wr[P] - wr[SNN]);
    let ml = wl[RHO] * (sl - wl[UN]);
    let mr = wr[RHO] * (sr - wr[UN]);
    let s_star = (pr - pl + wl[UN] * ml - wr[UN] * mr) / (ml - mr);

    if sl >= 0.0 {
        return (physical_flux::<NT>(l), velocity::<NT>(wl, wl[UN]));
    }
    if sr <= 0.0 {
        return (physical_flux::<NT>(r), velocity::<NT>(wr, wr[UN]));
    }
    let (k, sk, mk, pk) = if s_star >= 0.0 {
        (l, sl, ml, pl)
    } else {
        (r, sr, mr, pr)
    };
    let w = &k.w;
    let mut f = physical_flux::<NT>(k);
    let u = conserved::<NT>(k);
    // U*_K = rho_K (S_K - u_K) / (S_K - S*) [1, S*, u_t, E/rho + (S* - u)(S* + P/(rho (S_K - u))), S_ij, ...]
    let factor = mk / (sk - s_star);
    let mut star = u;
    star[RHO] = factor;
    star[UN] = factor * s_star;
    for t in 0..NT {
        star[UT1 + t] = factor * w[UT1 + t];
    }
    star[ENERGY] = factor * (u[ENERGY] / w[RHO] + (s_star - w[UN]) * (s_star + pk / mk));
    for &(slot, _) in stress_slots(NT) {
        star[slot] = factor * w[slot];
    }
    for slot in [EPS, EPL, EEL] {
        star[slot] = factor * w[slot];
    }
    for c in line_slots::<NT>().iter().copied() {
        f[c] += sk * (star[c] - u[c]);
    }
    (f, velocity::<NT>(w, s_star))
}

#[inline(always)]
fn velocity<const NT: usize>(w: &[f64; NSLOT], normal: f64) -> [f64; 3] {
    let mut v = [normal, 0.0, 0.0];
    v[1..=NT].copy_from_slice(&w[UT1..UT1 + NT]);
    v
}

/// Conserved slots (rho, rho u, E, rho S, rho eps, rho e_pl, rho e_el) of a face state.
#[inline(always)]
pub fn conserved<const NT: usize>(s: &FaceState) -> [f64; NSLOT] {
    let w = &s.w;
    let rho = w[RHO];
    let mut u = [0.0; NSLOT];
    u[RHO] = rho;
    u[UN] = rho * w[UN];
    let mut v2 = w[UN] * w[UN];
    for t in 0..NT {
        u[UT1 + t] = rho * w[UT1 + t];
        v2 += w[UT1 + t] * w[UT1 + t];
    }
    u[ENERGY] = rho * (s.e + 0.5 * v2);
    for &(slot, _) in stress_slots(NT) {
        u[slot] = rho * w[slot];
    }
    for slot in [EPS, EPL, EEL] {
        u[slot] = rho * w[slot];
    }
    u
}

/// The flux of a face state along its normal: mass, momentum `rho u u_n - sigma_n`,
/// energy `(E + p) u_n - S_n . u` and advection of the rest.
#[inline(always)]
fn physical_flux<const NT: usize>(s: &FaceState) -> [f64; NSLOT] {
    let w = &s.w;
    let u = conserved::<NT>(s);
    let un = w[UN];
    let normal_stress = w[P] - w[SNN];
    let mut f = [0.0; NSLOT];
    for c in line_slots::<NT>().iter().copied() {
        f[c] = u[c] * un;
    }
    f[UN] += normal_stress;
    let mut shear_work = 0.0;
    for t in 0..NT {
        f[UT1 + t] -= w[SNT1 + t];
        shear_work += w[SNT1 + t] * w[UT1 + t];
    }
    f[ENERGY] = (u[ENERGY] + normal_stress) * un - shear_work;
    f
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solid::layout::{SNT1, ST1};

    fn state(rho: f64, un: f64, ut: f64, p: f64, snn: f64, snt: f64) -> FaceState {
        let mut w = [0.0; NSLOT];
        w[RHO] = rho;
        w[UN] = un;
        w[UT1] = ut;
        w[P] = p;
        w[SNN] = snn;
        w[ST1] = -0.5 * snn;
        w[SNT1] = snt;
        w[EPS] = 0.01;
        FaceState {
            w,
            e: 2.0e3 + p / (2.0 * rho),
            cl: 4.7e3,
        }
    }

    #[test]
    fn consistent_with_the_physical_flux() {
        let s = state(8930.0, 3.0, -2.0, 1e8, -4e7, 2e7);
        let (f, v) = hllc::<1>(&s, &s);
        let exact = physical_flux::<1>(&s);
        for c in 0..NSLOT {
            assert!((f[c] - exact[c]).abs() <= 1e-9 * exact[c].abs().max(1.0), "slot {c}");
        }
        assert!((v[0] - 3.0).abs() < 1e-12 && v[1] == -2.0);
    }

    /// A stationary contact between different densities in normal-traction balance
    /// (p - S_nn equal on both sides, different p and S_nn): no mass flux, only the
    /// normal traction, exactly.
    #[test]
    fn resolves_a_stationary_contact_in_traction_balance() {
        let l = state(8930.0, 0.0, 0.0, 2e8, -6e7, 0.0);
        let r = state(2785.0, 0.0, 0.0, 1.5e8, -1.1e8, 0.0);
        let (f, v) = hllc::<1>(&l, &r);
        assert_eq!(v[0], 0.0);
        assert!((f[UN] - 2.6e8).abs() < 1e-6, "{}", f[UN]);
        // Round-off of rho (E / rho) only: the energy flux scale is p c_L = 1e12.
        for (c, scale) in [(RHO, 1e-9), (ENERGY, 1e-3), (SNN, 1e-3), (EPS, 1e-12)] {
            assert!(f[c].abs() < scale, "slot {c}: {}", f[c]);
        }
    }
}
