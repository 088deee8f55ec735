//! The Riemann problem across a material interface, along its normal: the star
//! pressure and normal velocity two materials reach when their states meet, and the
//! density each side's wave leaves behind. The ghost-fluid method gives each material
//! its own star state as ghost values beyond the interface (Liu, Khoo & Yeo, J.
//! Comput. Phys. 190, 2003; Wang, Liu & Khoo, J. Comput. Phys. 218, 2006), so the
//! impedance mismatch of the two materials sets the interface, not one material's
//! state copied across.
//!
//! Each side is a [`WaveCurve`]: Toro's pressure function f_K(p), the velocity jump
//! across the wave that side's state sends into itself at star pressure p (a shock
//! above the side's pressure, a rarefaction below). The star pressure is the root of
//!
//! ```text
//!     g(p) = f_L(p) + f_R(p) + u_R - u_L = 0,
//! ```
//!
//! increasing in p, found by Newton's method kept inside a bracket (a step leaving it
//! bisects). Solved exactly rather than with HLLC's wave-speed estimates: the estimate
//! errs by several per cent on strong shocks into water, which the plateaus of a
//! ghost-fluid run inherit. Against void the star pressure is the void's, and only the
//! material's own wave remains.

use super::solid_side::SolidSide;
use crate::euler::eos::StiffenedGas;

/// One side of an interface Riemann problem, as its waves see it.
pub trait WaveCurve {
    /// The side's pressure.
    fn pressure(&self) -> f64;
    /// The lowest star pressure the side admits (exclusive): -p_inf for a stiffened
    /// gas, where its sound speed vanishes.
    fn lowest_pressure(&self) -> f64;
    /// A pressure scale of the side (rho c^2): the least bracket the star pressure is
    /// searched in.
    fn stiffness(&self) -> f64;
    /// Toro's f_K(p) and its derivative df/dp.
    fn jump(&self, p: f64) -> (f64, f64);
    /// The density behind the side's wave at star pressure `p`.
    fn density_behind(&self, p: f64) -> f64;
}

/// A stiffened-gas state on one side of an interface: density, pressure, material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GasSide {
    pub rho: f64,
    pub p: f64,
    pub gas: StiffenedGas,
}

impl WaveCurve for GasSide {
    fn pressure(&self) -> f64 {
        self.p
    }

    fn lowest_pressure(&self) -> f64 {
        -self.gas.p_inf
    }

    fn stiffness(&self) -> f64 {
        self.gas.gamma * (self.p + self.gas.p_inf)
    }

    /// Toro, "Riemann Solvers and Numerical Methods for Fluid Dynamics", 3rd ed., eqs.
    /// 4.6-4.7, with every pressure shifted by p_inf (the stiffened gas is an ideal gas
    /// in p + p_inf).
    fn jump(&self, p: f64) -> (f64, f64) {
        let g = self.gas.gamma;
        let (big_p, big_pk) = (p + self.gas.p_inf, self.p + self.gas.p_inf);
        if big_p > big_pk {
            let a = 2.0 / ((g + 1.0) * self.rho);
            let b = (g - 1.0) / (g + 1.0) * big_pk;
            let root = (a / (big_p + b)).sqrt();
            let f = (big_p - big_pk) * root;
            (f, root * (1.0 - 0.5 * (big_p - big_pk) / (big_p + b)))
        } else {
            let c = (g * big_pk / self.rho).sqrt();
            let ratio = big_p / big_pk;
            let f = 2.0 * c / (g - 1.0) * (ratio.powf((g - 1.0) / (2.0 * g)) - 1.0);
            (f, ratio.powf(-(g + 1.0) / (2.0 * g)) / (self.rho * c))
        }
    }

    /// Rankine-Hugoniot density behind a shock, the isentrope behind a rarefaction
    /// (Toro eqs. 4.50, 4.53 with shifted pressures).
    fn density_behind(&self, p: f64) -> f64 {
        let g = self.gas.gamma;
        let ratio = (p + self.gas.p_inf) / (self.p + self.gas.p_inf);
        if ratio > 1.0 {
            let m = (g - 1.0) / (g + 1.0);
            self.rho * (ratio + m) / (m * ratio + 1.0)
        } else {
            self.rho * ratio.powf(1.0 / g)
        }
    }
}

/// Either kind of side, so that the ghost-fluid pass pairs any two materials.
#[derive(Clone, Copy, Debug)]
pub enum Side<'a> {
    Gas(GasSide),
    Solid(SolidSide<'a>),
}

macro_rules! either {
    ($self:ident, $s:ident => $body:expr) => {
        match $self {
            Side::Gas($s) => $body,
            Side::Solid($s) => $body,
        }
    };
}

impl WaveCurve for Side<'_> {
    fn pressure(&self) -> f64 {
        either!(self, s => s.pressure())
    }
    fn lowest_pressure(&self) -> f64 {
        either!(self, s => s.lowest_pressure())
    }
    fn stiffness(&self) -> f64 {
        either!(self, s => s.stiffness())
    }
    fn jump(&self, p: f64) -> (f64, f64) {
        either!(self, s => s.jump(p))
    }
    fn density_behind(&self, p: f64) -> f64 {
        either!(self, s => s.density_behind(p))
    }
}

/// The solution at the interface: star pressure, normal velocity, and the density
/// behind each side's wave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Star {
    pub p: f64,
    pub u: f64,
    pub rho_left: f64,
    pub rho_right: f64,
}

/// The interface state of `left` (normal velocity `u_left`) meeting `right` (normal
/// velocity `u_right`), the normal pointing from left to right, if they stay in
/// contact: `None` where the star pressure would be at or below `floor` (the void's
/// pressure, or the lowest pressure a side admits if that is higher), so that the
/// two sides pull apart and the caller separates them.
pub fn solve(left: &impl WaveCurve, u_left: f64, right: &impl WaveCurve, u_right: f64, floor: f64) -> Option<Star> {
    if u_left == u_right && left.pressure() == right.pressure() {
        // Nothing to resolve: an interface in equilibrium stays in it exactly.
        let p = left.pressure();
        return (p > floor).then(|| Star {
            p,
            u: u_left,
            rho_left: left.density_behind(p),
            rho_right: right.density_behind(p),
        });
    }
    let du = u_right - u_left;
    let g = |p: f64| {
        let (fl, dl) = left.jump(p);
        let (fr, dr) = right.jump(p);
        (fl + fr + du, dl + dr)
    };
    let floor = floor.max(left.lowest_pressure()).max(right.lowest_pressure());
    let scale = (left.pressure() - floor)
        .max(right.pressure() - floor)
        .max(1e-3 * left.stiffness().min(right.stiffness()));
    let mut lo = floor + 1e-14 * scale;
    if g(lo).0 >= 0.0 {
        return None;
    }
    // g grows without bound: double the distance above the floor until it is positive.
    let mut hi = floor + scale;
    while g(hi).0 < 0.0 {
        lo = hi;
        hi = floor + 2.0 * (hi - floor);
    }
    let mut p = 0.5 * (lo + hi);
    for _ in 0..100 {
        let (value, slope) = g(p);
        if value < 0.0 {
            lo = p;
        } else {
            hi = p;
        }
        let newton = p - value / slope;
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        let converged = (next - p).abs() <= 1e-14 * (next - floor).abs();
        p = next;
        if converged || hi - lo <= 1e-15 * (hi - floor) {
            break;
        }
    }
    Some(star(left, u_left, right, u_right, p))
}

fn star(left: &impl WaveCurve, u_left: f64, right: &impl WaveCurve, u_right: f64, p: f64) -> Star {
    let (fl, _) = left.jump(p);
    let (fr, _) = right.jump(p);
    Star {
        p,
        u: 0.5 * (u_left + u_right) + 0.5 * (fr - fl),
        rho_left: left.density_behind(p),
        rho_right: right.density_behind(p),
    }
}

/// The state of `side` (normal velocity `u`, normal pointing out of it) at an interface
/// held at pressure `p_void`: its normal velocity and density there.
pub fn against_pressure(side: &impl WaveCurve, u: f64, p_void: f64) -> (f64, f64) {
    let (f, _) = side.jump(p_void);
    (u - f, side.density_behind(p_void))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gas(rho: f64, p: f64, gamma: f64, p_inf: f64) -> GasSide {
        GasSide {
            rho,
            p,
            gas: StiffenedGas { gamma, p_inf },
        }
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs()
    }

    /// The star states of ../shared/references/multimaterial.md (computed there with an
    /// exact two-material solver), to their 6 printed digits.
    #[test]
    fn reference_star_states() {
        let cases = [
            // (left, u_l, right, u_r, p*, u*, rho*L, rho*R)
            (
                gas(1.0, 1.0, 1.4, 0.0),
                0.0,
                gas(0.125, 0.1, 1.667, 0.0),
                0.0,
                0.314397,
                0.901378,
                0.437578,
                0.237508,
            ),
            (
                gas(1.0, 1e5, 1.4, 0.0),
                0.0,
                gas(0.125, 1e4, 1.2, 0.0),
                0.0,
                29380.7,
                300.31,
                0.416912,
                0.298811,
            ),
            (
                gas(0.00596521, 1000.0, 1.4, 0.0),
                911.8821,
                gas(1.0, 1.0, 7.15, 3309.0),
                0.0,
                7527.99,
                32.2898,
                0.0203579,
                1.16079,
            ),
            (
                gas(1000.0, 1e9, 4.4, 6e8),
                0.0,
                gas(50.0, 1e5, 1.4, 0.0),
                0.0,
                1.41905e7,
                482.61,
                804.445,
                288.168,
            ),
        ];
        for (l, ul, r, ur, p, u, rl, rr) in cases {
            let s = solve(&l, ul, &r, ur, f64::NEG_INFINITY).expect("in contact");
            assert!(close(s.p, p, 5e-6), "p* {} vs {p}", s.p);
            assert!(close(s.u, u, 5e-5), "u* {} vs {u}", s.u);
            assert!(close(s.rho_left, rl, 5e-6), "rho*L {} vs {rl}", s.rho_left);
            assert!(close(s.rho_right, rr, 5e-6), "rho*R {} vs {rr}", s.rho_right);
        }
    }

    /// Equal states meet at their own pressure and velocity; mirrored states at rest.
    #[test]
    fn trivial_and_symmetric_problems() {
        let water = gas(1.0, 1.0, 7.0, 3000.0);
        let s = solve(&water, 3.0, &water, 3.0, f64::NEG_INFINITY).unwrap();
        // The pressure converges relative to p + p_inf.
        assert!(close(s.p + 3000.0, 3001.0, 1e-13) && close(s.u, 3.0, 1e-12), "{s:?}");
        let s = solve(&water, 5.0, &water, -5.0, f64::NEG_INFINITY).unwrap();
        assert!(s.u.abs() < 1e-9 && s.p > 1.0);
    }

    /// The release to zero pressure of a stiffened gas moves its surface outward by the
    /// Riemann invariant's change, 2 c / (gamma - 1) ((P0 / P)^... - 1).
    #[test]
    fn release_against_a_fixed_pressure() {
        let water = gas(1.0, 1000.0, 7.0, 3000.0);
        let (u, rho) = against_pressure(&water, 0.0, 0.0);
        let c = (7.0f64 * 4000.0).sqrt();
        let want = -2.0 * c / 6.0 * ((3000.0f64 / 4000.0).powf(6.0 / 14.0) - 1.0);
        assert!(close(u, want, 1e-12) && u > 0.0);
        assert!(close(rho, (0.75f64).powf(1.0 / 7.0), 1e-12));
    }
}
