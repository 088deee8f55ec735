//! Mie-Gruneisen EOS about a linear `Us = c0 + s up` reference Hugoniot, with the
//! paper's tensile treatments (eqs. (3) and (4)).
//!
//! With the volumetric strain `theta = 1 - V/V0 = 1 - rho0/rho`, `K0 = rho0 c0^2` and a
//! constant Gruneisen parameter `Gamma0` (the paper's `Gamma e / V` term),
//!
//! ```text
//! p = Gamma0 rho (e - e0) + F(rho)
//! F = K0 theta / (1 - s theta)^2 [1 - Gamma0 rho theta / (2 rho0)]       theta >= 0
//! ```
//!
//! so that on the reference Hugoniot `e - e0 = p theta / (2 rho0)` the pressure is
//! exactly `p_H = rho0 c0^2 theta / (1 - s theta)^2`. In tension (`theta < 0`) either
//!
//! - [`Tension::Linear`] (eq. (3)): `F = K0 (rho/rho0 - 1)`, linear in density; or
//! - [`Tension::Isentropic`] (eq. (4), after Robinson): the reference is an isentrope
//!   with fixed `K0`, `F = K0 theta [1 - Gamma0 rho theta / (2 rho0)]`, down to the
//!   cutoff `theta_min` (density `cutoff * rho0`, 0.85 for Estane), below which the
//!   reference sustains no further tension:
//!   `F = K0 theta_min [1 - Gamma0 rho (2 theta - theta_min) / (2 rho0)]`.
//!
//! Both branch points are continuous in value; eq. (4) is also continuous in slope at
//! `theta = 0`.

use serde::{Deserialize, Serialize};

use super::{finite, positive, Eos};
use crate::materials::error::InvalidParameter;
use crate::materials::numerics::gauss_legendre;

/// Reference curve used in tension.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Tension {
    /// Eq. (3): `F = K0 (rho/rho0 - 1)` for `rho < rho0`.
    Linear,
    /// Eq. (4): isentropic reference with fixed `K0` down to `rho = cutoff * rho0`.
    Isentropic {
        /// Tensile cutoff density as a fraction of `rho0` (0 < cutoff < 1).
        cutoff: f64,
    },
}

/// What the temperature is measured from (the athermal energy of eqs. S1.5-S1.8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ColdCurve {
    /// No cold compression energy: `T = T0 + (e - e0)/Cv` (eq. S2.14, the paper's
    /// Estane treatment).
    Ambient,
    /// The isentrope through the ambient state: `p_c` is the pressure on it and
    /// `e_c = int p_c / rho^2 drho` (eq. S1.8), so only entropy (shock, plastic work)
    /// adds thermal energy. The isentrope itself heats as the EOS says,
    /// `T_s = T0 (rho/rho0)^Gamma0` (`dT/T = Gamma0 drho/rho`), and the temperature is
    /// `T = T_s(rho) + (e - e0 - e_c)/Cv`.
    Isentrope,
}

/// Mie-Gruneisen EOS with a linear Us-up reference Hugoniot (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MieGruneisen {
    /// Ambient density, kg/m^3.
    pub rho0: f64,
    /// Bulk sound speed (Us intercept), m/s.
    pub c0: f64,
    /// Slope of the Us-up line.
    pub s: f64,
    /// Gruneisen parameter (constant).
    pub gamma0: f64,
    /// Ambient specific internal energy, J/kg.
    #[serde(default)]
    pub e0: f64,
    /// Tensile branch.
    pub tension: Tension,
    /// Athermal reference for the temperature.
    pub cold_curve: ColdCurve,
}

impl MieGruneisen {
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        positive("rho0", self.rho0)?;
        positive("c0", self.c0)?;
        positive("s", self.s)?;
        positive("gamma0", self.gamma0)?;
        finite("e0", self.e0)?;
        if let Tension::Isentropic { cutoff } = self.tension {
            if !(cutoff > 0.0 && cutoff < 1.0) {
                return Err(InvalidParameter::new(
                    "tension.cutoff",
                    format!("must be in (0, 1), got {cutoff}"),
                ));
            }
        }
        Ok(())
    }

    /// Bulk modulus of the reference curve at ambient, `K0 = rho0 c0^2`.
    pub fn k0(&self) -> f64 {
        self.rho0 * self.c0 * self.c0
    }

    /// Reference part `F(rho)` of the pressure and its density derivative.
    pub fn reference_curve(&self, rho: f64) -> (f64, f64) {
        let k0 = self.k0();
        let g = self.gamma0;
        let x = rho / self.rho0;
        let theta = 1.0 - 1.0 / x;
        let (f, df_dx) = if theta >= 0.0 {
            let denom = 1.0 - self.s * theta;
            let h = theta / (denom * denom);
            let dh = (1.0 + self.s * theta) / (denom * denom * denom);
            let corr = 1.0 - 0.5 * g * (x - 1.0);
            (k0 * h * corr, k0 * (dh / (x * x) * corr - 0.5 * g * h))
        } else {
            match self.tension {
                Tension::Linear => (k0 * (x - 1.0), k0),
                Tension::Isentropic { cutoff } => {
                    let theta_min = 1.0 - 1.0 / cutoff;
                    if theta > theta_min {
                        let corr = 1.0 - 0.5 * g * (x - 1.0);
                        (k0 * theta * corr, k0 * (corr / (x * x) - 0.5 * g * theta))
                    } else {
                        // x (2 theta - theta_min) = 2 (x - 1) - x theta_min.
                        let arg = 2.0 * (x - 1.0) - x * theta_min;
                        (
                            k0 * theta_min * (1.0 - 0.5 * g * arg),
                            -0.5 * k0 * theta_min * g * (2.0 - theta_min),
                        )
                    }
                }
            }
        };
        (f, df_dx / self.rho0)
    }

    /// Energy above `e0` on the isentrope through the ambient state. For
    /// `p = Gamma0 rho u + F(rho)`, `du/drho = p / rho^2` is linear in `u`, so
    /// `u(rho) = rho^Gamma0 int_{rho0}^{rho} F(r) r^(-2-Gamma0) dr`, integrated by
    /// Gauss-Legendre quadrature split at the tensile cutoff (where `F'` jumps). The
    /// integrand has poles at `r = 0` and, for `s > 1`, at the Hugoniot's limit
    /// `x = s / (s - 1)`; panels at most 0.15 `rho0` wide and at most 0.3 of the
    /// distance to that limit keep the 8-point rule's error near `(0.075 / 0.85)^16`,
    /// 1e-17, and below `(0.15 / 1.15)^16`, 7e-15, beside the limit (at most 8 panels,
    /// as before this rule). Most cells are within 0.15 `rho0` of the reference and take
    /// one panel of 16 points: this runs for every cell's temperature (Johnson-Cook,
    /// melting), and 8 fixed panels made it a fifth of a flyer run's time.
    fn isentrope_energy(&self, rho: f64) -> f64 {
        let g = self.gamma0;
        let integrand = |r: f64| self.reference_curve(r).0 * r.powf(-2.0 - g);
        let limit = (self.s > 1.0).then(|| self.s / (self.s - 1.0) * self.rho0);
        let panels = |a: f64, b: f64, most: usize| {
            let width = limit.map_or(0.15 * self.rho0, |l| (0.15 * self.rho0).min(0.3 * (l - a.max(b))));
            if width > 0.0 {
                (((b - a).abs() / width).ceil() as usize).clamp(1, most)
            } else {
                most
            }
        };
        let mut integral = 0.0;
        let mut lo = self.rho0;
        let hi = rho;
        if let Tension::Isentropic { cutoff } = self.tension {
            let rc = cutoff * self.rho0;
            if hi < rc {
                integral += gauss_legendre(integrand, lo, rc, panels(lo, rc, 4));
                lo = rc;
            }
        }
        integral += gauss_legendre(integrand, lo, hi, panels(lo, hi, 8));
        rho.powf(g) * integral
    }
}

impl Eos for MieGruneisen {
    fn reference_density(&self) -> f64 {
        self.rho0
    }
    fn reference_energy(&self) -> f64 {
        self.e0
    }
    fn pressure(&self, rho: f64, e: f64) -> f64 {
        self.gamma0 * rho * (e - self.e0) + self.reference_curve(rho).0
    }
    fn energy(&self, rho: f64, p: f64) -> f64 {
        self.e0 + (p - self.reference_curve(rho).0) / (self.gamma0 * rho)
    }
    fn pressure_derivatives(&self, rho: f64, e: f64) -> (f64, f64) {
        let (_, df) = self.reference_curve(rho);
        (self.gamma0 * (e - self.e0) + df, self.gamma0 * rho)
    }
    fn cold_pressure(&self, rho: f64) -> f64 {
        match self.cold_curve {
            ColdCurve::Ambient => 0.0,
            ColdCurve::Isentrope => self.gamma0 * rho * self.isentrope_energy(rho) + self.reference_curve(rho).0,
        }
    }
    fn cold_energy(&self, rho: f64) -> f64 {
        match self.cold_curve {
            ColdCurve::Ambient => 0.0,
            ColdCurve::Isentrope => self.isentrope_energy(rho),
        }
    }
    fn reference_temperature_ratio(&self, rho: f64) -> f64 {
        match self.cold_curve {
            ColdCurve::Ambient => 1.0,
            // Gamma0 constant in every branch: exp(int Gamma0 / r dr) = (rho/rho0)^Gamma0.
            ColdCurve::Isentrope => (rho / self.rho0).powf(self.gamma0),
        }
    }
    fn max_shock_density(&self) -> f64 {
        // The reference Hugoniot is singular at theta = 1/s, and the EOS's own shock
        // states stop at Gamma0 (rho/rho0 - 1)/2 = 1, where p - p_H changes sign
        // whatever the energy (p - p_Rayleigh = (p_H - p_R)(1 - Gamma0 (x - 1)/2)).
        let singular = if self.s > 1.0 {
            self.s / (self.s - 1.0)
        } else {
            f64::INFINITY
        };
        let gruneisen_limit = 1.0 + 2.0 / self.gamma0;
        self.rho0 * singular.min(gruneisen_limit).min(100.0)
    }
}
