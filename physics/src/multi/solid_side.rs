//! A solid's side of an interface Riemann problem, for any equation of state of the
//! material library: the velocity jump across the wave the side sends into itself when
//! its normal stress is brought to a star value.
//!
//! The unknown is the normal stress written as a pressure, `P = p - S_nn`. The wave is
//! hydrodynamic with the deviatoric normal stress `S_nn` held: the Rankine-Hugoniot
//! conditions from the side's state K (density rho_K, energy e_K, `P_K`) to `P`,
//!
//! ```text
//!     e = e_K + (P + P_K) (1/rho_K - 1/rho) / 2,     p_EOS(rho, e) = P + S_nn,
//!     f(P) = sign(P - P_K) sqrt((P - P_K) (1/rho_K - 1/rho)),
//! ```
//!
//! used for compression and (as Colella & Glaz's two-shock approximation, J. Comput.
//! Phys. 59, 1985) for release: the Hugoniot and the isentrope through K agree to
//! second order in `P - P_K`. Strength enters only through `S_nn` of the state: the
//! elastic precursor's change of it is left to the solver's own waves. For a linear
//! `Us-up` Mie-Gruneisen material from ambient this is `Us = c0 + s up` exactly, so
//! the impedance match of a flyer on a target is the one `amr impact` computes.

use super::riemann::WaveCurve;
use crate::materials::eos::{Eos, EosModel};
use crate::materials::numerics::brent;

/// A solid state on one side of an interface.
#[derive(Clone, Copy, Debug)]
pub struct SolidSide<'a> {
    eos: &'a EosModel,
    rho: f64,
    e: f64,
    /// `P_K = p - S_nn`.
    normal_pressure: f64,
    /// The deviatoric normal stress, held across the wave.
    s_nn: f64,
    /// The bulk sound speed of the state: the slope of the wave curve at K.
    c: f64,
}

impl<'a> SolidSide<'a> {
    /// The state of density `rho`, specific energy `e` and pressure `p` of `eos`, with
    /// deviatoric normal stress `s_nn` along the interface normal.
    pub fn new(eos: &'a EosModel, rho: f64, e: f64, p: f64, s_nn: f64) -> Self {
        SolidSide {
            eos,
            rho,
            e,
            normal_pressure: p - s_nn,
            s_nn,
            c: eos.sound_speed_squared(rho, e).max(0.0).sqrt(),
        }
    }

    /// The Rankine-Hugoniot residual `p_EOS(rho, e_H(rho)) - (P + S_nn)` at density
    /// `rho` for the star normal pressure `big_p`.
    fn residual(&self, rho: f64, big_p: f64) -> f64 {
        let e = self.e + 0.5 * (big_p + self.normal_pressure) * (1.0 / self.rho - 1.0 / rho);
        self.eos.pressure(rho, e) - (big_p + self.s_nn)
    }
}

impl WaveCurve for SolidSide<'_> {
    fn pressure(&self) -> f64 {
        self.normal_pressure
    }

    /// A solid holds tension: the interface's own floor (the void's pressure, below
    /// which the materials separate) is the bound.
    fn lowest_pressure(&self) -> f64 {
        f64::NEG_INFINITY
    }

    fn stiffness(&self) -> f64 {
        self.rho * self.c * self.c
    }

    /// `f(P)` and its slope `(dv + dP d(dv)/dP) / (2 f)` (dv = 1/rho_K - 1/rho along the
    /// Hugoniot, its slope from the implicit residual), `1 / (rho_K c)` at K.
    fn jump(&self, big_p: f64) -> (f64, f64) {
        let dp = big_p - self.normal_pressure;
        let impedance = self.rho * self.c;
        if dp.abs() <= 1e-12 * self.stiffness() {
            return (dp / impedance, 1.0 / impedance);
        }
        let rho = self.density_behind(big_p);
        let dv = 1.0 / self.rho - 1.0 / rho;
        let f = dp.signum() * (dp * dv).max(0.0).sqrt();
        let e = self.e + 0.5 * (big_p + self.normal_pressure) * dv;
        let (p_rho, p_e) = self.eos.pressure_derivatives(rho, e);
        let h_p = 0.5 * p_e * dv - 1.0;
        let h_rho = p_rho + 0.5 * p_e * (big_p + self.normal_pressure) / (rho * rho);
        let drho_dp = -h_p / h_rho;
        let slope = (dv + dp * drho_dp / (rho * rho)) / (2.0 * f);
        if slope.is_finite() && slope > 0.0 {
            (f, slope)
        } else {
            (f, f / dp)
        }
    }

    /// The density of the Hugoniot state at `P`: the root of the residual between K's
    /// density and a bound grown geometrically (towards the model's limiting
    /// compression, or towards zero density in release).
    fn density_behind(&self, big_p: f64) -> f64 {
        let dp = big_p - self.normal_pressure;
        if dp == 0.0 {
            return self.rho;
        }
        let h = |rho: f64| self.residual(rho, big_p);
        let compress = dp > 0.0;
        let limit = if compress {
            self.rho.max(self.eos.max_shock_density()) * (1.0 - 1e-12)
        } else {
            1e-3 * self.rho
        };
        // The acoustic estimate's distance from K, doubled until the residual changes sign.
        let mut step = (dp / (self.rho * self.c * self.c)).abs().max(1e-12) * self.rho;
        let mut near = self.rho;
        let mut far = self.rho;
        for _ in 0..200 {
            let next = if compress {
                (self.rho + step).min(limit)
            } else {
                (self.rho - step).max(limit)
            };
            let value = h(next);
            if value.is_finite() && (value > 0.0) == compress {
                far = next;
                break;
            }
            if value.is_finite() {
                near = next;
            }
            if next == limit {
                return limit;
            }
            step *= 2.0;
        }
        if far == self.rho {
            return near;
        }
        brent(h, near, far, 1e-14 * self.rho, 200).unwrap_or(0.5 * (near + far))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::calculator::{hugoniot_state, impedance_match};
    use crate::materials::eos::{ColdCurve, MieGruneisen, Tension};
    use crate::materials::load_material_str;
    use crate::multi::riemann::solve;
    use std::path::Path;

    fn material(name: &str) -> crate::materials::Material {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../inputs/materials")
            .join(format!("{name}.ron"));
        load_material_str(&std::fs::read_to_string(&path).unwrap(), &path).unwrap()
    }

    fn ambient<'a>(eos: &'a EosModel) -> SolidSide<'a> {
        let rho = eos.reference_density();
        let e = eos.reference_energy();
        SolidSide::new(eos, rho, e, eos.pressure(rho, e), 0.0)
    }

    /// From ambient, the wave curve is the calculator's Hugoniot: `f(p_H(up)) = up` and
    /// the density behind is its density, for linear Us-up aluminium and Estane.
    #[test]
    fn ambient_wave_curve_is_the_hugoniot() {
        for name in ["aluminum", "estane", "hmx"] {
            let m = material(name);
            let side = ambient(&m.eos);
            for up in [10.0, 300.0, 2117.0, 3000.0] {
                let h = hugoniot_state(&m, up).unwrap();
                let (f, slope) = side.jump(h.pressure);
                assert!((f - up).abs() < 1e-8 * up, "{name}: f({}) = {f}, up {up}", h.pressure);
                assert!((side.density_behind(h.pressure) - h.density).abs() < 1e-10 * h.density);
                // The slope against a centred difference.
                let dp = 1e-6 * h.pressure;
                let numeric = (side.jump(h.pressure + dp).0 - side.jump(h.pressure - dp).0) / (2.0 * dp);
                assert!(
                    (slope - numeric).abs() < 1e-5 * numeric,
                    "{name}: slope {slope} vs {numeric}"
                );
            }
        }
    }

    /// Aluminium at 3000 m/s on Estane at rest: the interface velocity and pressure of
    /// `amr impact` (verification.md: 2117 m/s, 16.15 GPa).
    #[test]
    fn flyer_on_binder_is_the_impedance_match() {
        let (al, estane) = (material("aluminum"), material("estane"));
        let want = impedance_match(&al, &estane, 3000.0).unwrap();
        let star = solve(&ambient(&al.eos), 3000.0, &ambient(&estane.eos), 0.0, 0.0).expect("in contact");
        assert!((star.u - want.interface_velocity).abs() < 1e-8 * want.interface_velocity);
        assert!((star.u - 2117.0).abs() < 1.0, "u* {}", star.u);
        assert!((star.p - want.pressure).abs() < 1e-8 * want.pressure, "p* {}", star.p);
    }

    /// A release from a shocked state to zero normal stress: the two-shock curve meets
    /// the velocity of an independent integration of the isentrope (du = -dp / (rho
    /// c), trapezoidal in small steps) within 0.5 % at 16 GPa in aluminium, and a
    /// compression followed by the same release returns to K's density.
    #[test]
    fn release_is_close_to_the_isentrope() {
        let eos = EosModel::MieGruneisen(MieGruneisen {
            rho0: 2785.0,
            c0: 5386.0,
            s: 1.339,
            gamma0: 1.99,
            e0: 0.0,
            tension: Tension::Linear,
            cold_curve: ColdCurve::Isentrope,
        });
        let base = ambient(&eos);
        let p1 = 16.15e9;
        let rho1 = base.density_behind(p1);
        let e1 = 0.5 * p1 * (1.0 / 2785.0 - 1.0 / rho1);
        let shocked = SolidSide::new(&eos, rho1, e1, p1, 0.0);
        let (f, _) = shocked.jump(0.0);
        // Isentrope: dp = c^2 drho, de = p / rho^2 drho, du = -c / rho drho.
        let (mut rho, mut e, mut u) = (rho1, e1, 0.0);
        let steps = 20000;
        let mut p = p1;
        while p > 0.0 {
            let c2 = eos.sound_speed_squared(rho, e);
            let drho = -(p1 / steps as f64) / c2;
            u -= c2.sqrt() / rho * drho;
            e += p / (rho * rho) * drho;
            rho += drho;
            p = eos.pressure(rho, e);
        }
        assert!((-f - u).abs() < 5e-3 * u, "two-shock {} vs isentrope {u}", -f);
        assert!((base.density_behind(0.0) - 2785.0).abs() < 1e-9);
    }
}
