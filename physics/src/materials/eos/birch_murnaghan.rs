//! Mie-Gruneisen EOS about a 3rd-order Birch-Murnaghan cold curve (the paper's HMX
//! EOS, eq. S2.11).
//!
//! ```text
//! p_c = 3/2 K0 [x^(7/3) - x^(5/3)] [1 + 3/4 (K0' - 4)(x^(2/3) - 1)],   x = rho/rho0
//! e_c = 9 K0 / (16 rho0) {(x^(2/3) - 1)^3 K0' + (x^(2/3) - 1)^2 (6 - 4 x^(2/3))}
//! p   = p_c + Gamma(rho) rho (e - e0 - e_c)
//! ```
//!
//! `e_c` is the closed form of eq. S1.8 for this `p_c` (the standard BM3 energy), so
//! the temperature of eq. S1.5 measures only the thermal part of the energy. On
//! `e = e0 + e_c` the pressure is `p_c` and `de = p_c / rho^2 drho`: the reference curve
//! of this EOS is the isentrope through the ambient state, whose temperature rises
//! under compression as `dT/T = Gamma drho/rho`
//! ([`Eos::reference_temperature_ratio`]).
//!
//! In expansion eq. S2.11 is an extrapolation of a finite-strain fit to compression,
//! and for a large `K0'` it fails badly. With `y = x^(1/3)`,
//! `dp_c/dy = 3/2 K0 y^4 q(x^(2/3))`, `q(z) = 9 xi z^2 + 7 (1 - 2 xi) z - 5 (1 - xi)`,
//! `xi = 3/4 (K0' - 4)` (differentiate `xi y^9 + (1 - 2 xi) y^7 - (1 - xi) y^5`), so the
//! cold pressure has its minimum (the spinodal) at the largest root `z_s < 1` of `q`
//! and `dp_c/drho < 0` below it. For `K0' > 16/3` (`xi > 1`) that is a van der
//! Waals-like loop: `p_c` changes sign where the bracket vanishes,
//! `x^(2/3) = 1 - 1/xi`, and rises to a second maximum at the other root of `q`, an
//! expanded "phase" at positive pressure, whose cold energy falls (for `K0' > 6`
//! below zero) to `e_c(0) = -9 K0 (K0' - 6) / (16 rho0)`.
//! For hmx_epp (`K0' = 9.8`): spinodal at 1630 kg/m^3 and -0.870 GPa, `p_c = 0` at
//! 1284 kg/m^3 (where `e_c` peaks at 0.139 MJ/kg), `p_c` = 2.10 GPa at 620 kg/m^3 and
//! `e_c(0)` = -15.0 MJ/kg, 2.6 times the 5.86 MJ/kg of Tarver's complete reaction
//! (the hydrodynamic hot spot of tests/tests/hot_spot.rs falls onto that branch).
//! [`Expansion::Spinodal`] removes the loop: below the spinodal density `rho_s` the
//! cold pressure stays at its minimum `p_s` (continuous in value and slope, as the
//! tensile cutoff of the Mie-Gruneisen EOS's eq. (4) "sustains no further tension"),
//! with `e_c = e_c(rho_s) + p_s (1/rho_s - 1/rho)` (eq. S1.8 integrated over the
//! constant pressure), so the reference curve is still an isentrope.

use serde::{Deserialize, Serialize};

use super::{finite, positive, Eos};
use crate::materials::error::InvalidParameter;

/// Gruneisen parameter as a function of density.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Gruneisen {
    /// `Gamma = Gamma0` (the paper's Table S1 value for HMX, 1.1).
    Constant(f64),
    /// `Gamma = a + b V/V0 = a + b rho0/rho` (Menikoff's PBX 9501 reactant form has
    /// `a = 0`, `b = 0.9`).
    LinearInVolume { a: f64, b: f64 },
}

impl Gruneisen {
    /// `Gamma rho` and its density derivative.
    fn gamma_rho(&self, rho: f64, rho0: f64) -> (f64, f64) {
        match *self {
            Gruneisen::Constant(g) => (g * rho, g),
            Gruneisen::LinearInVolume { a, b } => (a * rho + b * rho0, a),
        }
    }

    /// `exp(int_{rho0}^{rho} Gamma(r)/r dr)`: `x^Gamma0` for a constant Gamma,
    /// `x^a exp(b (1 - 1/x))` for `Gamma = a + b/x` (`x = rho/rho0`).
    fn isentrope_temperature_ratio(&self, x: f64) -> f64 {
        match *self {
            Gruneisen::Constant(g) => x.powf(g),
            Gruneisen::LinearInVolume { a, b } => x.powf(a) * (b * (1.0 - 1.0 / x)).exp(),
        }
    }

    /// Limiting compression `x = rho/rho0` of the Hugoniot: where
    /// `Gamma rho (V0 - V) / 2 = 1`, i.e. `(Gamma rho / rho0)(x - 1) = 2 x`.
    fn limiting_compression(&self) -> f64 {
        const CAP: f64 = 20.0;
        let (a, b) = match *self {
            Gruneisen::Constant(g) => (g, 0.0),
            Gruneisen::LinearInVolume { a, b } => (a, b),
        };
        // a x^2 + (b - a - 2) x - b = 0.
        let x = if a > 0.0 {
            let bb = b - a - 2.0;
            (-bb + (bb * bb + 4.0 * a * b).sqrt()) / (2.0 * a)
        } else if b > 2.0 {
            b / (b - 2.0)
        } else {
            CAP
        };
        x.min(CAP)
    }
}

/// Birch-Murnaghan / Mie-Gruneisen EOS (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BirchMurnaghan {
    /// Reference density `rho0 = 1/V0`, kg/m^3.
    pub rho0: f64,
    /// Bulk modulus at the reference state `K0`, Pa.
    pub k0: f64,
    /// Its pressure derivative `K0'`.
    pub k0_prime: f64,
    /// Gruneisen parameter.
    pub gruneisen: Gruneisen,
    /// Reference specific internal energy `e0`, J/kg.
    #[serde(default)]
    pub e0: f64,
    /// The cold curve below the spinodal (see the module docs); default
    /// [`Expansion::Extrapolated`], eq. S2.11 at every density.
    #[serde(default, skip_serializing_if = "Expansion::is_extrapolated")]
    pub expansion: Expansion,
}

/// The cold curve in expansion (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Expansion {
    /// Eq. S2.11 at every density, as in the paper: for `K0' > 4` its loop below the
    /// spinodal and its expanded branch at positive pressure included.
    #[default]
    Extrapolated,
    /// Below the spinodal density the cold pressure is held at its minimum.
    Spinodal,
}

impl Expansion {
    /// Whether this is the default (kept out of serialized material text).
    pub fn is_extrapolated(&self) -> bool {
        *self == Expansion::Extrapolated
    }
}

impl BirchMurnaghan {
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        positive("rho0", self.rho0)?;
        positive("k0", self.k0)?;
        finite("k0_prime", self.k0_prime)?;
        finite("e0", self.e0)?;
        match self.gruneisen {
            Gruneisen::Constant(g) => positive("gruneisen", g)?,
            Gruneisen::LinearInVolume { a, b } => {
                finite("gruneisen.a", a)?;
                finite("gruneisen.b", b)?;
                if a < 0.0 || b < 0.0 || a + b <= 0.0 {
                    return Err(InvalidParameter::new(
                        "gruneisen",
                        format!("a and b must be >= 0 with a + b > 0, got a = {a}, b = {b}"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Density of the spinodal, the minimum of eq. S2.11's cold pressure below `rho0`:
    /// `rho0 z_s^(3/2)` with `z_s` the largest root below 1 of
    /// `q(z) = 9 xi z^2 + 7 (1 - 2 xi) z - 5 (1 - xi)` (module docs). `q(1) = 2 > 0` and
    /// the discriminant `49 - 16 xi + 16 xi^2` is positive for every `xi`; `None` only
    /// if no root lies in (0, 1).
    pub fn spinodal_density(&self) -> Option<f64> {
        let xi = 0.75 * (self.k0_prime - 4.0);
        let (a, b, c) = (9.0 * xi, 7.0 * (1.0 - 2.0 * xi), -5.0 * (1.0 - xi));
        let roots = if a.abs() < 1e-12 {
            [-c / b, f64::NAN]
        } else {
            let sq = (b * b - 4.0 * a * c).sqrt();
            [(-b + sq) / (2.0 * a), (-b - sq) / (2.0 * a)]
        };
        roots
            .into_iter()
            .filter(|z| *z > 0.0 && *z < 1.0)
            .reduce(f64::max)
            .map(|z| self.rho0 * z.powf(1.5))
    }

    /// Where the cold curve is held below the spinodal: its density, pressure and
    /// eq. S2.11's cold energy there.
    fn held_spinodal(&self) -> Option<(f64, f64, f64)> {
        match self.expansion {
            Expansion::Extrapolated => None,
            Expansion::Spinodal => self.spinodal_density().map(|rho_s| {
                (
                    rho_s,
                    self.extrapolated_cold_curve(rho_s).0,
                    self.extrapolated_cold_energy(rho_s),
                )
            }),
        }
    }

    /// Cold pressure and its density derivative: eq. S2.11, held at the spinodal below
    /// it with [`Expansion::Spinodal`].
    pub fn cold_curve(&self, rho: f64) -> (f64, f64) {
        match self.held_spinodal() {
            Some((rho_s, p_s, _)) if rho < rho_s => (p_s, 0.0),
            _ => self.extrapolated_cold_curve(rho),
        }
    }

    /// `e_c` of eq. S2.11 (the closed form of eq. S1.8 for it).
    fn extrapolated_cold_energy(&self, rho: f64) -> f64 {
        let x23 = (rho / self.rho0).cbrt().powi(2);
        let f = x23 - 1.0;
        9.0 * self.k0 / (16.0 * self.rho0) * (f * f * f * self.k0_prime + f * f * (6.0 - 4.0 * x23))
    }

    /// Cold pressure of eq. S2.11 at every density, and its density derivative.
    fn extrapolated_cold_curve(&self, rho: f64) -> (f64, f64) {
        let x = rho / self.rho0;
        let x13 = x.cbrt();
        let x23 = x13 * x13;
        let x53 = x * x23;
        let x73 = x53 * x23;
        let xi = 0.75 * (self.k0_prime - 4.0);
        let bracket = 1.0 + xi * (x23 - 1.0);
        let lead = x73 - x53;
        let p = 1.5 * self.k0 * lead * bracket;
        // d/dx [x^(7/3) - x^(5/3)] = 7/3 x^(4/3) - 5/3 x^(2/3); d/dx x^(2/3) = 2/3 x^(-1/3).
        let dlead = 7.0 / 3.0 * x * x13 - 5.0 / 3.0 * x23;
        let dbracket = xi * 2.0 / 3.0 / x13;
        let dp_dx = 1.5 * self.k0 * (dlead * bracket + lead * dbracket);
        (p, dp_dx / self.rho0)
    }
}

impl Eos for BirchMurnaghan {
    fn reference_density(&self) -> f64 {
        self.rho0
    }
    fn reference_energy(&self) -> f64 {
        self.e0
    }
    fn pressure(&self, rho: f64, e: f64) -> f64 {
        let (pc, _) = self.cold_curve(rho);
        let (gr, _) = self.gruneisen.gamma_rho(rho, self.rho0);
        pc + gr * (e - self.e0 - self.cold_energy(rho))
    }
    fn energy(&self, rho: f64, p: f64) -> f64 {
        let (pc, _) = self.cold_curve(rho);
        let (gr, _) = self.gruneisen.gamma_rho(rho, self.rho0);
        self.e0 + self.cold_energy(rho) + (p - pc) / gr
    }
    fn pressure_derivatives(&self, rho: f64, e: f64) -> (f64, f64) {
        let (pc, dpc) = self.cold_curve(rho);
        let (gr, dgr) = self.gruneisen.gamma_rho(rho, self.rho0);
        let thermal = e - self.e0 - self.cold_energy(rho);
        // d e_c / d rho = p_c / rho^2 (eq. S1.7).
        (dpc + dgr * thermal - gr * pc / (rho * rho), gr)
    }
    fn cold_pressure(&self, rho: f64) -> f64 {
        self.cold_curve(rho).0
    }
    fn cold_energy(&self, rho: f64) -> f64 {
        match self.held_spinodal() {
            // int_{rho_s}^{rho} p_s / r^2 dr (eq. S1.8 at constant p_c).
            Some((rho_s, p_s, e_s)) if rho < rho_s => e_s + p_s * (1.0 / rho_s - 1.0 / rho),
            _ => self.extrapolated_cold_energy(rho),
        }
    }
    fn reference_temperature_ratio(&self, rho: f64) -> f64 {
        self.gruneisen.isentrope_temperature_ratio(rho / self.rho0)
    }
    fn max_shock_density(&self) -> f64 {
        self.rho0 * self.gruneisen.limiting_compression()
    }
}
