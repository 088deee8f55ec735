//! An HLLC-type approximate Riemann solver for hypo-elastoplastic solids, with shear
//! waves, for states in the rotated frame of a face.
//!
//! The fan has five waves: the two longitudinal waves `S_L < S_R` (Davis's estimates
//! with the longitudinal sound speed `c_L = sqrt(c^2 + 4 G / (3 rho))`), the contact
//! `S*`, and between them one shear wave on each side, `S* - c_s,L` and `S* + c_s,R`,
//! with `c_s = sqrt(G / rho*)` of the star density of that side. This is the HLLC of
//! Toro, Spruce & Speares (Shock Waves 4, 1994) with the inner waves added the way the
//! HLLD solver of Miyoshi & Kusano (J. Comput. Phys. 208, 2005) adds the Alfvén waves
//! to it for MHD; here the shear waves play their part.
//!
//! - Across the longitudinal waves the star states follow HLLC with the normal stress
//!   `P = p - S_nn` in the place of the gas pressure (normal velocity and normal
//!   traction continuous at the contact); the deviatoric stress, plastic strain,
//!   athermal energies and transverse velocity are carried per unit mass.
//! - Across a shear wave only the transverse velocity `u_t`, the shear traction `S_nt`
//!   and the energy change. Of a linear shear wave, `S_nt - Z_L u_t` is continuous
//!   across the left one and `S_nt + Z_R u_t` across the right one (shear impedances
//!   `Z = rho* c_s`), so between them
//!   `u_t** = (S_nt,R - S_nt,L + Z_R u_t,R + Z_L u_t,L) / (Z_L + Z_R)` and
//!   `S_nt** = (Z_R S_nt,L + Z_L S_nt,R + Z_L Z_R (u_t,R - u_t,L)) / (Z_L + Z_R)`,
//!   one pair per transverse axis. These jumps satisfy the Rankine-Hugoniot relation of
//!   the transverse momentum exactly, and the energy jump `c_s [E] = +/- [S_nt u_t]`
//!   is the one the energy's relation requires.
//!
//! The mass, momentum and energy fluxes are the Rankine-Hugoniot fluxes of the region
//! at the face. The stress components are not conservative: their fluxes are the
//! advection `rho S u_n` of the face state, and the elastic part `2 rho G D^d` comes
//! from the returned face velocity (fluxes of it in the sweep, the rest as a cell
//! source), so the shear-wave jump `[rho S_nt] = rho G [u_t] / c_s` is not counted
//! twice. Without the shear waves the transverse velocity and the shear traction of
//! the face would be those of the side upwind of the contact, and pure shear would be
//! differenced one-sided and without dissipation (one family downwind, which grows).
//! Where a side has no shear stiffness (melted) its shear wave vanishes (`c_s = 0`),
//! and the solid's side meets a traction-free interface. In uniaxial strain this is the
//! gas HLLC in `P`, exact for an isolated contact.

use super::layout::{line_slots, stress_slots, EEL, ENERGY, EPL, NSLOT, P, PLASTIC_STRAIN, RHO, SNN, SNT1, UN, UT1};

/// A reconstructed face state: rotated primitive slots (pressure in `P`), the specific
/// internal energy that goes with them, the longitudinal sound speed and the shear
/// modulus.
#[derive(Clone, Copy, Debug)]
pub struct FaceState {
    pub w: [f64; NSLOT],
    pub e: f64,
    pub cl: f64,
    pub g: f64,
}

/// The flux between `l` and `r` in the slot layout (total energy in `ENERGY`, the
/// density-weighted stress, plastic strain and energies in their slots), and the
/// velocity at the face (normal, then transverse): that of the fan's region at the
/// face. `NT` is the number of transverse axes.
#[inline(always)]
pub fn hllc<const NT: usize>(l: &FaceState, r: &FaceState) -> ([f64; NSLOT], [f64; 3]) {
    let (wl, wr) = (&l.w, &r.w);
    let sl = (wl[UN] - l.cl).min(wr[UN] - r.cl);
    let sr = (wl[UN] + l.cl).max(wr[UN] + r.cl);
    if sl >= 0.0 {
        return (physical_flux::<NT>(l), velocity::<NT>(wl, wl[UN]));
    }
    if sr <= 0.0 {
        return (physical_flux::<NT>(r), velocity::<NT>(wr, wr[UN]));
    }
    let (pl, pr) = (wl[P] - wl[SNN], wr[P] - wr[SNN]);
    let ml = wl[RHO] * (sl - wl[UN]);
    let mr = wr[RHO] * (sr - wr[UN]);
    let s_star = (pr - pl + wl[UN] * ml - wr[UN] * mr) / (ml - mr);
    // Star densities, and the shear speeds relative to the contact (never beyond the
    // longitudinal waves, so the fan stays ordered).
    let (rho_l, rho_r) = (ml / (sl - s_star), mr / (sr - s_star));
    let cs_l = (l.g / rho_l).sqrt().min(s_star - sl);
    let cs_r = (r.g / rho_r).sqrt().min(sr - s_star);
    // At a contact at rest the face takes a side with shear stiffness, so that a solid
    // next to a melted cell sees the traction and velocity of its own shear wave.
    let from_left = if s_star == 0.0 {
        cs_l > 0.0 || cs_r == 0.0
    } else {
        s_star > 0.0
    };
    let (k, sk, mk, pk, rho_k, cs_k) = if from_left {
        (l, sl, ml, pl, rho_l, cs_l)
    } else {
        (r, sr, mr, pr, rho_r, cs_r)
    };
    let w = &k.w;
    let mut f = physical_flux::<NT>(k);
    let u = conserved::<NT>(k);
    // U*_K = rho_K (S_K - u_K) / (S_K - S*) [1, S*, u_t, E/rho + (S* - u)(S* + P/(rho (S_K - u))), S_ij, ...]
    let mut star = u;
    star[RHO] = rho_k;
    star[UN] = rho_k * s_star;
    for t in 0..NT {
        star[UT1 + t] = rho_k * w[UT1 + t];
    }
    star[ENERGY] = rho_k * (u[ENERGY] / w[RHO] + (s_star - w[UN]) * (s_star + pk / mk));
    for &(slot, _) in stress_slots(NT) {
        star[slot] = rho_k * w[slot];
    }
    for slot in [PLASTIC_STRAIN, EPL, EEL] {
        star[slot] = rho_k * w[slot];
    }
    for c in line_slots::<NT>().iter().copied() {
        f[c] += sk * (star[c] - u[c]);
    }
    let mut v = velocity::<NT>(w, s_star);
    // The shear wave of side K lies between the face and the contact: the face sees the
    // double-star state.
    let shear_speed = if from_left { s_star - cs_k } else { s_star + cs_k };
    let crossed = if from_left {
        shear_speed < 0.0
    } else {
        shear_speed > 0.0
    };
    if NT > 0 && crossed {
        let (zl, zr) = (rho_l * cs_l, rho_r * cs_r);
        let inv_z = 1.0 / (zl + zr);
        let mut work_jump = 0.0;
        for t in 0..NT {
            let (ut, snt) = (UT1 + t, SNT1 + t);
            let ut2 = (wr[snt] - wl[snt] + zr * wr[ut] + zl * wl[ut]) * inv_z;
            let snt2 = (zr * wl[snt] + zl * wr[snt] + zl * zr * (wr[ut] - wl[ut])) * inv_z;
            f[ut] += shear_speed * rho_k * (ut2 - w[ut]);
            f[snt] = rho_k * snt2 * s_star;
            work_jump += snt2 * ut2 - w[snt] * w[ut];
            v[1 + t] = ut2;
        }
        let energy_jump = if from_left { work_jump } else { -work_jump } / cs_k;
        f[ENERGY] += shear_speed * energy_jump;
    }
    (f, v)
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
    for slot in [PLASTIC_STRAIN, EPL, EEL] {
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
        w[PLASTIC_STRAIN] = 0.01;
        FaceState {
            w,
            e: 2.0e3 + p / (2.0 * rho),
            cl: 4.7e3,
            g: 45e9,
        }
    }

    /// Equal states give the flux of the conservation laws, written out here: mass
    /// `rho u_n`, momenta `rho u_n^2 + p - S_nn` and `rho u_t u_n - S_nt`, energy
    /// `(rho E + p - S_nn) u_n - S_nt u_t`, stresses advected.
    #[test]
    fn equal_states_give_the_flux_of_the_equations() {
        let (rho, un, ut, p, snn, snt) = (8930.0, 3.0, -2.0, 1e8, -4e7, 2e7);
        let s = state(rho, un, ut, p, snn, snt);
        let (f, v) = hllc::<1>(&s, &s);
        let energy = rho * (s.e + 0.5 * (un * un + ut * ut));
        let want = [
            (RHO, rho * un),
            (UN, rho * un * un + p - snn),
            (UT1, rho * ut * un - snt),
            (ENERGY, (energy + p - snn) * un - snt * ut),
            (SNN, rho * snn * un),
            (SNT1, rho * snt * un),
            (PLASTIC_STRAIN, rho * 0.01 * un),
        ];
        for (c, value) in want {
            assert!(
                (f[c] - value).abs() <= 1e-12 * value.abs().max(1e8),
                "slot {c}: {} vs {value}",
                f[c]
            );
        }
        assert!((v[0] - un).abs() < 1e-12 && (v[1] - ut).abs() < 1e-12, "{v:?}");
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
        for (c, scale) in [(RHO, 1e-9), (ENERGY, 1e-3), (SNN, 1e-3), (PLASTIC_STRAIN, 1e-12)] {
            assert!(f[c].abs() < scale, "slot {c}: {}", f[c]);
        }
    }

    /// Pure shear between two halves of one material at rest: the exact (linear)
    /// solution at the face is the mean velocity and traction plus the other's jump
    /// over the shear impedance `Z = sqrt(rho G)`: `u_t = (u_L + u_R) / 2 + (S_R - S_L)
    /// / (2 Z)`, `S_nt = (S_L + S_R) / 2 + Z (u_R - u_L) / 2`. The face then carries the
    /// traction `-S_nt` in the transverse momentum and the work `-S_nt u_t`.
    #[test]
    fn pure_shear_gives_the_exact_face_velocity_and_traction() {
        let z = (8930.0f64 * 45e9).sqrt();
        for (ul, ur, sl, sr) in [(1.0, -0.5, 0.0, 0.0), (0.0, 0.0, 3e6, -1e6), (0.3, 2.0, -2e6, 5e6)] {
            let l = state(8930.0, 0.0, ul, 1e8, 0.0, sl);
            let r = state(8930.0, 0.0, ur, 1e8, 0.0, sr);
            let (f, v) = hllc::<1>(&l, &r);
            let u_face = 0.5 * (ul + ur) + (sr - sl) / (2.0 * z);
            let s_face = 0.5 * (sl + sr) + 0.5 * z * (ur - ul);
            assert!((v[1] - u_face).abs() < 1e-12, "u_t {} vs {u_face}", v[1]);
            assert!(
                (f[UT1] + s_face).abs() < 1e-9 * s_face.abs().max(1.0),
                "traction {}",
                f[UT1]
            );
            assert!((f[ENERGY] + s_face * u_face).abs() < 1e-6, "work {}", f[ENERGY]);
            assert_eq!(f[SNT1], 0.0, "no advection at rest");
        }
    }

    /// Across a face between different solids, the face state lies on both shear
    /// waves: `S_nt - Z_L u_t = S_L - Z_L u_L` and `S_nt + Z_R u_t = S_R + Z_R u_R`
    /// with each side's `Z = sqrt(rho* G)` of its star density, for the face on either
    /// side of a moving contact.
    #[test]
    fn a_face_between_two_solids_lies_on_both_shear_waves() {
        for un in [40.0, -40.0] {
            let mut l = state(8930.0, un, 1.5, 2e8, -1e7, 4e6);
            let mut r = state(2785.0, un, -0.5, 2.1e8, 2e7, -3e6);
            r.g = 26e9;
            r.cl = 6.4e3;
            l.cl = 4.7e3;
            let (f, v) = hllc::<1>(&l, &r);
            // Star densities from the HLLC's own relations (same speeds).
            let sl = (un - l.cl).min(un - r.cl);
            let sr = (un + l.cl).max(un + r.cl);
            let (pl, pr) = (2e8 + 1e7, 2.1e8 - 2e7);
            let (ml, mr) = (8930.0 * (sl - un), 2785.0 * (sr - un));
            let s_star = (pr - pl + un * ml - un * mr) / (ml - mr);
            let zl = ((ml / (sl - s_star)) * l.g).sqrt();
            let zr = ((mr / (sr - s_star)) * r.g).sqrt();
            let rho_face = if s_star >= 0.0 {
                ml / (sl - s_star)
            } else {
                mr / (sr - s_star)
            };
            // Transverse momentum flux rho u_t u_n - S_nt at the face.
            let s_face = rho_face * v[1] * s_star - f[UT1];
            assert!(
                (s_face - zl * v[1] - (4e6 - zl * 1.5)).abs() < 1e-6 * 4e6,
                "left wave, u_n {un}"
            );
            assert!(
                (s_face + zr * v[1] - (-3e6 + zr * -0.5)).abs() < 1e-6 * 4e6,
                "right wave, u_n {un}"
            );
            assert!((v[0] - s_star).abs() < 1e-12);
        }
    }

    /// A solid against a melted (shear-free) neighbour: the face's shear traction is
    /// the liquid's, zero, so the solid's shear stress meets a free surface.
    #[test]
    fn a_melted_neighbour_takes_no_shear_traction() {
        let mut l = state(8930.0, 0.0, 0.0, 1e8, 0.0, 0.0);
        l.g = 0.0;
        let r = state(8930.0, 0.0, 2.0, 1e8, 0.0, 5e6);
        let (f, v) = hllc::<1>(&l, &r);
        assert!(f[UT1].abs() < 1e-6, "traction {}", f[UT1]);
        let z = (8930.0f64 * 45e9).sqrt();
        assert!((v[1] - (2.0 + 5e6 / z)).abs() < 1e-12, "u_t {}", v[1]);
    }
}
