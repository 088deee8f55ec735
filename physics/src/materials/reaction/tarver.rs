//! Tarver's 3-step, 4-species thermal decomposition model of HMX (McGuire & Tarver
//! 1981; Tarver, Chidester & Nichols, J. Phys. Chem. 100 (1996) 5794), as used in the
//! paper (section 2.1.2):
//!
//! ```text
//! A (HMX) -> B (fragments)            r1 = Z1 exp(-E1/RT) Y_A      (1st order)
//! B -> C (intermediate gases)         r2 = Z2 exp(-E2/RT) Y_B      (1st order)
//! 2C -> D (final gases)               r3 = Z3 exp(-E3/RT) Y_C^2    (2nd order)
//! dY_A/dt = -r1, dY_B/dt = r1 - r2, dY_C/dt = r2 - r3, dY_D/dt = r3
//! ```
//!
//! with mass fractions `Y` (so all `Z` are in 1/s) and heats `Q_i` per unit mass
//! converted (positive = endothermic). The heat release rate is
//! `Qdot = -(Q1 r1 + Q2 r2 + Q3 r3)` per unit mass, i.e. `Qdot = -sum h_j dY_j/dt` with
//! species enthalpies `h_A = 0, h_B = Q1, h_C = Q1 + Q2, h_D = Q1 + Q2 + Q3`.
//!
//! The source is integrated at constant density (the split of eqs. S1.11-S1.12) with
//! the adaptive L-stable Rosenbrock method of [`super::rosenbrock`]. The energy it
//! returns, `-sum h_j (Y_j(t+dt) - Y_j(t))`, is exactly what the species change
//! released, and the returned temperature is recomputed from that energy, so the
//! split conserves energy to rounding whatever the integration error in `T`.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::rosenbrock::{integrate, RosenbrockOptions, RosenbrockStats};
use crate::materials::constants::{CAL_PER_GRAM, GAS_CONSTANT, KCAL_PER_MOL};
use crate::materials::eos::{finite, positive};
use crate::materials::error::InvalidParameter;
use crate::materials::thermal::Thermal;

/// One Arrhenius step, in the units of Tarver's tables.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArrheniusStep {
    /// Natural log of the frequency factor `Z` (Z in 1/s).
    pub ln_z: f64,
    /// Activation energy, kcal/mol.
    pub activation_energy_kcal_per_mol: f64,
    /// Heat of reaction, cal/g, positive = endothermic.
    pub heat_cal_per_g: f64,
}

impl ArrheniusStep {
    fn validate(&self) -> Result<(), InvalidParameter> {
        finite("ln_z", self.ln_z)?;
        positive("activation_energy_kcal_per_mol", self.activation_energy_kcal_per_mol)?;
        finite("heat_cal_per_g", self.heat_cal_per_g)
    }

    /// Rate constant and its temperature derivative, 1/s and 1/(s K).
    fn rate_constant(&self, t: f64) -> (f64, f64) {
        let e_over_r = self.activation_energy_kcal_per_mol * KCAL_PER_MOL / GAS_CONSTANT;
        if t <= 0.0 {
            return (0.0, 0.0);
        }
        let k = (self.ln_z - e_over_r / t).exp();
        (k, k * e_over_r / (t * t))
    }

    /// Heat of reaction, J/kg (positive = endothermic).
    pub fn heat(&self) -> f64 {
        self.heat_cal_per_g * CAL_PER_GRAM
    }
}

/// Mass fractions of species A, B, C, D and the temperature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReactionState {
    pub mass_fractions: [f64; 4],
    pub temperature: f64,
}

/// What one call of [`TarverKinetics::advance`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReactionStep {
    /// Energy released into the thermal energy, J/kg (eq. S1.12's `Cv (T^{n+1} - T*)`).
    pub heat_released: f64,
    pub stats: RosenbrockStats,
}

#[derive(Debug, Error, Clone, PartialEq)]
pub enum ReactionError {
    #[error("reaction integration failed over dt = {dt} s from T = {temperature} K")]
    IntegrationFailed { dt: f64, temperature: f64 },
    #[error("invalid reaction state: {0}")]
    BadState(String),
}

/// Tarver's HMX kinetics with integration tolerances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TarverKinetics {
    /// A -> B (first order).
    pub a_to_b: ArrheniusStep,
    /// B -> C (first order).
    pub b_to_c: ArrheniusStep,
    /// 2C -> D (second order in Y_C).
    pub c_to_d: ArrheniusStep,
    /// Relative tolerance of the implicit source integration.
    #[serde(default = "default_rtol")]
    pub rtol: f64,
}

fn default_rtol() -> f64 {
    1e-6
}

impl TarverKinetics {
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        for (name, s) in [
            ("a_to_b", &self.a_to_b),
            ("b_to_c", &self.b_to_c),
            ("c_to_d", &self.c_to_d),
        ] {
            s.validate()
                .map_err(|e| InvalidParameter::new(format!("{name}.{}", e.field), e.reason))?;
        }
        if !(self.rtol > 0.0 && self.rtol < 0.1) {
            return Err(InvalidParameter::new("rtol", "must be in (0, 0.1)"));
        }
        Ok(())
    }

    /// Species enthalpies `h_A..h_D`, J/kg, relative to species A.
    pub fn species_enthalpies(&self) -> [f64; 4] {
        let q1 = self.a_to_b.heat();
        let q2 = self.b_to_c.heat();
        let q3 = self.c_to_d.heat();
        [0.0, q1, q1 + q2, q1 + q2 + q3]
    }

    /// Step rates `r1, r2, r3`, 1/s.
    pub fn step_rates(&self, y: &[f64; 4], t: f64) -> [f64; 3] {
        let (k1, _) = self.a_to_b.rate_constant(t);
        let (k2, _) = self.b_to_c.rate_constant(t);
        let (k3, _) = self.c_to_d.rate_constant(t);
        let yc = y[2].max(0.0);
        [k1 * y[0].max(0.0), k2 * y[1].max(0.0), k3 * yc * yc]
    }

    /// `dY/dt` of the four species, 1/s.
    pub fn species_rates(&self, y: &[f64; 4], t: f64) -> [f64; 4] {
        let [r1, r2, r3] = self.step_rates(y, t);
        [-r1, r1 - r2, r2 - r3, r3]
    }

    /// Heat release rate per unit mass, W/kg.
    pub fn heat_release_rate(&self, y: &[f64; 4], t: f64) -> f64 {
        let [r1, r2, r3] = self.step_rates(y, t);
        -(self.a_to_b.heat() * r1 + self.b_to_c.heat() * r2 + self.c_to_d.heat() * r3)
    }

    /// Right-hand side in the integration variables `(Y_A, Y_B, Y_C, T)`.
    fn rhs(&self, u: &[f64; 4], rho: f64, thermal: &Thermal) -> [f64; 4] {
        let y = [u[0], u[1], u[2], 1.0 - u[0] - u[1] - u[2]];
        let t = u[3];
        let dy = self.species_rates(&y, t);
        let cv = thermal.cv(rho, t);
        [dy[0], dy[1], dy[2], self.heat_release_rate(&y, t) / cv]
    }

    /// Exact Jacobian of [`Self::rhs`].
    fn jacobian(&self, u: &[f64; 4], rho: f64, thermal: &Thermal) -> [[f64; 4]; 4] {
        let t = u[3];
        let (k1, dk1) = self.a_to_b.rate_constant(t);
        let (k2, dk2) = self.b_to_c.rate_constant(t);
        let (k3, dk3) = self.c_to_d.rate_constant(t);
        let ya = u[0].max(0.0);
        let yb = u[1].max(0.0);
        let yc = u[2].max(0.0);
        let da = if u[0] > 0.0 { k1 } else { 0.0 };
        let db = if u[1] > 0.0 { k2 } else { 0.0 };
        // Rows: d r_i / d (Y_A, Y_B, Y_C, T).
        let dr1 = [da, 0.0, 0.0, dk1 * ya];
        let dr2 = [0.0, db, 0.0, dk2 * yb];
        let dr3 = [0.0, 0.0, 2.0 * k3 * yc, dk3 * yc * yc];
        let (q1, q2, q3) = (self.a_to_b.heat(), self.b_to_c.heat(), self.c_to_d.heat());
        let r = [k1 * ya, k2 * yb, k3 * yc * yc];
        let q = -(q1 * r[0] + q2 * r[1] + q3 * r[2]);
        let cv = thermal.cv(rho, t);
        let dcv = thermal.specific_heat.dcv_dt(t, rho);
        let mut j = [[0.0; 4]; 4];
        for c in 0..4 {
            j[0][c] = -dr1[c];
            j[1][c] = dr1[c] - dr2[c];
            j[2][c] = dr2[c] - dr3[c];
            let dq = -(q1 * dr1[c] + q2 * dr2[c] + q3 * dr3[c]);
            j[3][c] = dq / cv;
        }
        j[3][3] -= q * dcv / (cv * cv);
        j
    }

    /// Advance the species and temperature over `dt` at constant density `rho`
    /// (adiabatic, no transport): the chemical half of the paper's split. Returns the
    /// heat released, which the caller adds to the specific internal energy.
    pub fn advance(
        &self,
        state: &mut ReactionState,
        rho: f64,
        dt: f64,
        thermal: &Thermal,
    ) -> Result<ReactionStep, ReactionError> {
        let y = state.mass_fractions;
        let t0 = state.temperature;
        if !(t0.is_finite() && t0 > 0.0) || y.iter().any(|v| !v.is_finite()) {
            return Err(ReactionError::BadState(format!("T = {t0}, Y = {y:?}")));
        }
        if dt <= 0.0 {
            return Ok(ReactionStep {
                heat_released: 0.0,
                stats: RosenbrockStats::default(),
            });
        }
        let u0 = [y[0], y[1], y[2], t0];
        let opts = RosenbrockOptions {
            rtol: self.rtol,
            atol: [1e-3 * self.rtol, 1e-3 * self.rtol, 1e-3 * self.rtol, 1e-3],
            max_steps: 200_000,
        };
        // First step: resolve the fastest initial time scale.
        let f0 = self.rhs(&u0, rho, thermal);
        let mut rate: f64 = f0[3].abs() / t0;
        for i in 0..3 {
            rate = rate.max(f0[i].abs() / (u0[i].abs() + 1e-3));
        }
        let h0 = if rate > 0.0 { (0.01 / rate).min(dt) } else { dt };
        let (u, stats) = integrate(
            |u| self.rhs(u, rho, thermal),
            |u| self.jacobian(u, rho, thermal),
            u0,
            dt,
            h0,
            &opts,
        )
        .ok_or(ReactionError::IntegrationFailed { dt, temperature: t0 })?;
        // Project onto the simplex of mass fractions with the incoming sum. Transport
        // can hand over a slightly negative fraction (a face's reconstructed fraction
        // above the cell's drains more than the cell holds; the sum stays 1), and
        // clipping it alone would create species, and chemical energy, from nothing:
        // the wall cell of the hydrodynamic hot spot in tests/tests/hot_spot.rs ended
        // with fractions summing to 1.07. So the clipped fractions are scaled back to
        // the incoming sum when they exceed it.
        let total = y.iter().sum::<f64>();
        let mut new_y = [u[0].max(0.0), u[1].max(0.0), u[2].max(0.0), 0.0];
        new_y[3] = total - new_y[0] - new_y[1] - new_y[2];
        if new_y[3] < 0.0 {
            new_y[3] = 0.0;
            let clipped: f64 = new_y.iter().sum();
            if clipped > 0.0 && total > 0.0 {
                new_y = new_y.map(|v| v * (total / clipped));
            }
        }
        let h = self.species_enthalpies();
        let heat: f64 = -(0..4).map(|j| h[j] * (new_y[j] - y[j])).sum::<f64>();
        state.mass_fractions = new_y;
        state.temperature = thermal.temperature_above(rho, t0, heat);
        Ok(ReactionStep {
            heat_released: heat,
            stats,
        })
    }
}
