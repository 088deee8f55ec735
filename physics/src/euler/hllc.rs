//! The HLLC approximate Riemann solver (Toro, Spruce & Speares 1994; Toro 2009 ch. 10)
//! with Davis wave-speed estimates, for states in the rotated frame of a face.
//!
//! Advected mixture parameters (alpha, beta) follow Johnsen & Colonius (J. Comput. Phys.
//! 219, 2006): their face "flux" is u_face times the upwind value, where u_face is the
//! velocity consistent with the HLLC mass flux, and the solver returns u_face so that the
//! caller can add the non-conservative term phi du/dx.

use super::eos::{internal_energy, sound_speed_sq};
use super::layout::{ALPHA, BETA, ENERGY, NSLOT, P, RHO, UN, UT1};

/// The HLLC flux between rotated primitive states `l` and `r`, in the slot layout of
/// [`super::layout`] (energy in the pressure slot), and the face velocity for the
/// advected parameters. `NT` is the number of transverse velocity components.
#[inline(always)]
pub fn hllc<const NT: usize, const MULTI: bool>(l: &[f64; NSLOT], r: &[f64; NSLOT]) -> ([f64; NSLOT], f64) {
    let cl = sound_speed_sq(l[RHO], l[P], l[ALPHA], l[BETA]).sqrt();
    let cr = sound_speed_sq(r[RHO], r[P], r[ALPHA], r[BETA]).sqrt();
    let sl = (l[UN] - cl).min(r[UN] - cr);
    let sr = (l[UN] + cl).max(r[UN] + cr);

    let ml = l[RHO] * (sl - l[UN]);
    let mr = r[RHO] * (sr - r[UN]);
    let s_star = (r[P] - l[P] + l[UN] * ml - r[UN] * mr) / (ml - mr);

    if sl >= 0.0 {
        return (physical_flux::<NT, MULTI>(l), l[UN]);
    }
    if sr <= 0.0 {
        return (physical_flux::<NT, MULTI>(r), r[UN]);
    }
    let (k, sk, mk) = if s_star >= 0.0 { (l, sl, ml) } else { (r, sr, mr) };
    let mut f = physical_flux::<NT, MULTI>(k);
    let u = conserved::<NT>(k);
    // Star state U*_K = rho_K (S_K - u_K) / (S_K - S*) [1, S*, v, w, E/rho + (S* - u)(S* + p / (rho (S_K - u)))]
    let factor = mk / (sk - s_star);
    let mut star = [0.0; NSLOT];
    star[RHO] = factor;
    star[UN] = factor * s_star;
    for t in 0..NT {
        star[UT1 + t] = factor * k[UT1 + t];
    }
    star[ENERGY] = factor * (u[ENERGY] / k[RHO] + (s_star - k[UN]) * (s_star + k[P] / mk));
    for c in [RHO, UN, ENERGY] {
        f[c] += sk * (star[c] - u[c]);
    }
    for t in 0..NT {
        f[UT1 + t] += sk * (star[UT1 + t] - u[UT1 + t]);
    }
    let u_face = s_star * (sk - k[UN]) / (sk - s_star);
    if MULTI {
        f[ALPHA] = u_face * k[ALPHA];
        f[BETA] = u_face * k[BETA];
    }
    (f, u_face)
}

/// Conserved variables (rho, rho u, rho v, rho w, E) of a rotated primitive state.
#[inline(always)]
pub fn conserved<const NT: usize>(w: &[f64; NSLOT]) -> [f64; NSLOT] {
    let mut u = [0.0; NSLOT];
    u[RHO] = w[RHO];
    u[UN] = w[RHO] * w[UN];
    let mut v2 = w[UN] * w[UN];
    for t in 0..NT {
        u[UT1 + t] = w[RHO] * w[UT1 + t];
        v2 += w[UT1 + t] * w[UT1 + t];
    }
    u[ENERGY] = internal_energy(w[P], w[ALPHA], w[BETA]) + 0.5 * w[RHO] * v2;
    u
}

/// The Euler flux of a rotated primitive state along its normal.
#[inline(always)]
fn physical_flux<const NT: usize, const MULTI: bool>(w: &[f64; NSLOT]) -> [f64; NSLOT] {
    let u = conserved::<NT>(w);
    let un = w[UN];
    let mut f = [0.0; NSLOT];
    f[RHO] = u[UN];
    f[UN] = u[UN] * un + w[P];
    for t in 0..NT {
        f[UT1 + t] = u[UT1 + t] * un;
    }
    f[ENERGY] = (u[ENERGY] + w[P]) * un;
    if MULTI {
        f[ALPHA] = un * w[ALPHA];
        f[BETA] = un * w[BETA];
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(rho: f64, u: f64, v: f64, p: f64) -> [f64; NSLOT] {
        let mut w = [0.0; NSLOT];
        w[RHO] = rho;
        w[UN] = u;
        w[UT1] = v;
        w[P] = p;
        w[ALPHA] = 2.5;
        w
    }

    /// Equal subsonic states (so the star branch runs) give the Euler flux, written out
    /// here: mass `rho u`, momenta `rho u^2 + p` and `rho v u`, energy `(E + p) u` with
    /// `E = alpha p + beta + rho (u^2 + v^2) / 2` (stiffened gas, `alpha = 1 / (gamma -
    /// 1)`), the advected parameters `u alpha`, `u beta`; the face velocity is `u`.
    #[test]
    fn equal_states_give_the_flux_of_the_equations() {
        let (rho, u, v, p) = (1.3, 0.4, -0.2, 2.0);
        let mut w = state(rho, u, v, p);
        w[BETA] = 0.7;
        let energy = 2.5 * p + 0.7 + 0.5 * rho * (u * u + v * v);
        let want = [
            (RHO, rho * u),
            (UN, rho * u * u + p),
            (UT1, rho * v * u),
            (ENERGY, (energy + p) * u),
            (ALPHA, u * 2.5),
            (BETA, u * 0.7),
        ];
        let (f, uf) = hllc::<1, true>(&w, &w);
        for (c, value) in want {
            assert!((f[c] - value).abs() < 1e-14, "slot {c}: {} vs {value}", f[c]);
        }
        assert!((uf - u).abs() < 1e-15, "face velocity {uf}");
    }

    /// HLLC resolves an isolated stationary contact exactly: no mass flux, pressure only.
    #[test]
    fn resolves_a_stationary_contact_exactly() {
        let (f, uf) = hllc::<1, false>(&state(1.0, 0.0, 0.3, 1.0), &state(0.125, 0.0, -0.5, 1.0));
        assert_eq!(f[RHO], 0.0);
        assert_eq!(f[UN], 1.0);
        assert_eq!(f[ENERGY], 0.0);
        assert_eq!(uf, 0.0);
    }
}
