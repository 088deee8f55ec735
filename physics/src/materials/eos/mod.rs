//! Equations of state behind one trait.
//!
//! Every model gives the pressure from density and specific internal energy, the
//! inverse (energy from density and pressure), the partial derivatives needed for the
//! sound speed, and a cold (athermal) curve `p_c(rho)` with its energy
//! `e_c(rho) = int_{rho0}^{rho} p_c / rho'^2 drho'` (eq. S1.8 without `e0`), which the
//! thermal model subtracts from `e` to get the temperature (eq. S1.5), and the
//! temperature of that reference curve itself ([`Eos::reference_temperature_ratio`]):
//! where the curve is the isentrope through the ambient state it heats under
//! compression, and measuring `T` from a constant `T0` along it would make every
//! compressed state too cold.

mod birch_murnaghan;
mod ideal_gas;
mod mie_gruneisen;
mod stiffened_gas;

pub use birch_murnaghan::{BirchMurnaghan, Expansion, Gruneisen};
pub use ideal_gas::IdealGas;
pub use mie_gruneisen::{ColdCurve, MieGruneisen, Tension};
pub use stiffened_gas::StiffenedGas;

use serde::{Deserialize, Serialize};

use crate::materials::error::InvalidParameter;

/// An equation of state `p(rho, e)` with its thermodynamic companions.
pub trait Eos {
    /// Ambient (reference) density `rho0`, kg/m^3.
    fn reference_density(&self) -> f64;

    /// Specific internal energy of the ambient state `e0`, J/kg.
    fn reference_energy(&self) -> f64;

    /// Pressure, Pa.
    fn pressure(&self, rho: f64, e: f64) -> f64;

    /// Specific internal energy at which `pressure(rho, e) == p`, J/kg.
    fn energy(&self, rho: f64, p: f64) -> f64;

    /// `((dp/drho)_e, (dp/de)_rho)`.
    fn pressure_derivatives(&self, rho: f64, e: f64) -> (f64, f64);

    /// Cold (athermal) pressure `p_c(rho)`, Pa.
    fn cold_pressure(&self, rho: f64) -> f64;

    /// `int_{rho0}^{rho} p_c(r) / r^2 dr`, J/kg (eq. S1.8 without `e0`).
    fn cold_energy(&self, rho: f64) -> f64;

    /// Temperature of the reference state `e = e0 + e_c(rho)` at density `rho`, as a
    /// multiple of its ambient value `T0`; the thermal model measures the temperature
    /// from it, `T = T0 ratio(rho) + (e - e0 - e_c)/Cv`.
    ///
    /// Where the reference curve is the isentrope through the ambient state
    /// (`de_c = p_c / rho^2 drho` with `p_c` the pressure on it), thermodynamics fixes
    /// the ratio: `T dS = de + p dV = 0` and `(dp/dT)_V = Gamma rho Cv` give
    /// `dT/T = Gamma drho/rho` along it, whatever `Cv`, so the ratio is
    /// `exp(int_{rho0}^{rho} Gamma(r)/r dr)`. Where the reference curve is an isotherm
    /// (ideal and stiffened gas) or the temperature follows the paper's constant-reference
    /// law (Mie-Gruneisen with `ColdCurve::Ambient`, eq. S2.14), it is 1.
    fn reference_temperature_ratio(&self, rho: f64) -> f64;

    /// Density beyond which no shock from the ambient state exists (the Hugoniot's
    /// limiting compression or the model's singularity); exclusive bound for searches.
    fn max_shock_density(&self) -> f64;

    /// Pressure of the ambient state.
    fn reference_pressure(&self) -> f64 {
        self.pressure(self.reference_density(), self.reference_energy())
    }

    /// Hydrodynamic athermal energy `e_c,hydro = e0 + int p_c / rho^2` (eq. S1.8).
    fn athermal_energy(&self, rho: f64) -> f64 {
        self.reference_energy() + self.cold_energy(rho)
    }

    /// Square of the isentropic sound speed,
    /// `c^2 = (dp/drho)_e + p / rho^2 (dp/de)_rho`. May be negative in a
    /// thermodynamically unstable (e.g. strongly tensile) state.
    fn sound_speed_squared(&self, rho: f64, e: f64) -> f64 {
        let p = self.pressure(rho, e);
        let (dp_drho, dp_de) = self.pressure_derivatives(rho, e);
        dp_drho + p / (rho * rho) * dp_de
    }

    /// Isentropic sound speed, m/s (zero where `c^2 <= 0`).
    fn sound_speed(&self, rho: f64, e: f64) -> f64 {
        self.sound_speed_squared(rho, e).max(0.0).sqrt()
    }
}

/// The equations of state a material file can choose, written in RON as e.g.
/// `MieGruneisen(rho0: 2785.0, c0: 5386.0, s: 1.339, gamma0: 1.99, ...)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum EosModel {
    IdealGas(IdealGas),
    StiffenedGas(StiffenedGas),
    MieGruneisen(MieGruneisen),
    BirchMurnaghan(BirchMurnaghan),
}

macro_rules! dispatch {
    ($self:ident, $m:ident => $body:expr) => {
        match $self {
            EosModel::IdealGas($m) => $body,
            EosModel::StiffenedGas($m) => $body,
            EosModel::MieGruneisen($m) => $body,
            EosModel::BirchMurnaghan($m) => $body,
        }
    };
}

impl EosModel {
    /// Check parameter ranges; field paths are relative to the `eos` field.
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        dispatch!(self, m => m.validate())
    }

    /// The RON variant name, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            EosModel::IdealGas(_) => "IdealGas",
            EosModel::StiffenedGas(_) => "StiffenedGas",
            EosModel::MieGruneisen(_) => "MieGruneisen",
            EosModel::BirchMurnaghan(_) => "BirchMurnaghan",
        }
    }
}

impl Eos for EosModel {
    fn reference_density(&self) -> f64 {
        dispatch!(self, m => m.reference_density())
    }
    fn reference_energy(&self) -> f64 {
        dispatch!(self, m => m.reference_energy())
    }
    fn pressure(&self, rho: f64, e: f64) -> f64 {
        dispatch!(self, m => m.pressure(rho, e))
    }
    fn energy(&self, rho: f64, p: f64) -> f64 {
        dispatch!(self, m => m.energy(rho, p))
    }
    fn pressure_derivatives(&self, rho: f64, e: f64) -> (f64, f64) {
        dispatch!(self, m => m.pressure_derivatives(rho, e))
    }
    fn cold_pressure(&self, rho: f64) -> f64 {
        dispatch!(self, m => m.cold_pressure(rho))
    }
    fn cold_energy(&self, rho: f64) -> f64 {
        dispatch!(self, m => m.cold_energy(rho))
    }
    fn reference_temperature_ratio(&self, rho: f64) -> f64 {
        dispatch!(self, m => m.reference_temperature_ratio(rho))
    }
    fn max_shock_density(&self) -> f64 {
        dispatch!(self, m => m.max_shock_density())
    }
}

/// Shared range check: `value` must be finite and strictly positive.
pub(crate) fn positive(field: &str, value: f64) -> Result<(), InvalidParameter> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(InvalidParameter::new(
            field,
            format!("must be finite and > 0, got {value}"),
        ))
    }
}

/// Shared range check: `value` must be finite and non-negative.
pub(crate) fn non_negative(field: &str, value: f64) -> Result<(), InvalidParameter> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(InvalidParameter::new(
            field,
            format!("must be finite and >= 0, got {value}"),
        ))
    }
}

/// Shared range check: `value` must be finite.
pub(crate) fn finite(field: &str, value: f64) -> Result<(), InvalidParameter> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(InvalidParameter::new(field, format!("must be finite, got {value}")))
    }
}
