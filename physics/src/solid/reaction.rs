//! Tarver's chemistry in the solid: the stiff source split from the flow step.
//!
//! Order of the splitting, in one step of a level over `[t, t + dt]`:
//!
//! 1. the SSP-RK3 stages advance every conserved component, the species partial
//!    densities `rho Y_i` included (advected, no source), each stage followed by the
//!    plastic correction: this gives the paper's `e*` ("solving Eq. (S1.3) omitting
//!    Q_R") and with it `T* = T(rho, e*)` (eq. S1.5, [`crate::materials::Material::temperature`]);
//! 2. this split step ([`amr::physics::PhysicsModule::split_step`], Lie splitting):
//!    cell by cell, at constant density and velocity, the species and the
//!    temperature are integrated together over `dt` by the library's L-stable
//!    Rosenbrock method ([`TarverKinetics::advance`]), `dY/dt = w(Y, T)`,
//!    `Cv(T) dT/dt = Qdot(Y, T)`: eq. S1.11 integrated implicitly instead of by one
//!    explicit step. The released heat `q = -sum_j h_j (Y_j(t + dt) - Y_j(t))` raises
//!    the specific internal energy, `e = e* + q = e* + int_{T*}^{T^{n+1}} Cv dT`
//!    (eq. S1.12, with `Cv` constant or temperature dependent), and the pressure then
//!    follows from the same EOS for reactants and products, as in the paper;
//! 3. the framework's state check, then (if any) diffusion.
//!
//! Energy accounting: the `total_energy` component is `rho (e + u^2/2)` with the EOS's
//! internal energy, exactly as in the inert solid; the chemical energy is
//! `sum_j h_j rho Y_j` with Tarver's species enthalpies relative to HMX
//! ([`TarverKinetics::species_enthalpies`]: 0, Q1, Q1 + Q2, Q1 + Q2 + Q3). Transport
//! conserves both separately (conservative fluxes, refluxed); the split step moves
//! `rho q` from the second to the first, so the total `rho E + sum_j h_j rho Y_j` is
//! conserved to rounding whatever the accuracy of the ODE solve.
//!
//! Cells colder than [`ReactionOptions::threshold_temperature`] skip the solve: their
//! rates are negligible (at the default 400 K the fastest step, A -> B, has
//! `k1 = exp(48.7 - 52.7 kcal/mol / (R 400 K)) = 2.3e-8 /s`, so a cell held there for a
//! millisecond converts 2e-11 of its HMX). A solve that fails is a [`BadCell`] naming
//! the cell and its temperature.

use super::layout::SPECIES;
use super::state::{update_each_cell, CellState};
use super::Solid;
use crate::materials::reaction::{ReactionState, TarverKinetics};
use amr::patch::Patch;
use amr::physics::BadCell;

/// The deck's parameters of the chemistry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReactionOptions {
    /// Cells below this temperature (K) skip the chemistry (see the module docs).
    pub threshold_temperature: f64,
}

/// The default threshold temperature, K (see the module docs).
pub const DEFAULT_THRESHOLD_TEMPERATURE: f64 = 400.0;

impl Default for ReactionOptions {
    fn default() -> Self {
        ReactionOptions {
            threshold_temperature: DEFAULT_THRESHOLD_TEMPERATURE,
        }
    }
}

/// The kinetics of a reacting solid and its options.
#[derive(Clone, Debug, PartialEq)]
pub struct Chemistry {
    pub kinetics: TarverKinetics,
    pub options: ReactionOptions,
    /// `h_j` of the species, J/kg.
    enthalpies: [f64; 4],
}

impl Chemistry {
    pub fn new(kinetics: TarverKinetics, options: ReactionOptions) -> Self {
        let enthalpies = kinetics.species_enthalpies();
        Chemistry {
            kinetics,
            options,
            enthalpies,
        }
    }

    /// The chemical energy per volume `sum_j h_j rho Y_j` of partial densities
    /// `rho_y`, J/m^3.
    pub fn chemical_energy(&self, rho_y: &[f64]) -> f64 {
        (0..4).map(|j| self.enthalpies[j] * rho_y[j]).sum()
    }

    /// Mass fractions of a cell's partial densities (`u` the cell's components).
    pub fn mass_fractions(solid: &Solid, u: &[f64]) -> [f64; 4] {
        let inv_rho = 1.0 / u[0];
        std::array::from_fn(|i| u[solid.layout.species + i] * inv_rho)
    }

    /// Heat release per volume `rho Qdot(Y, T)` of a cell, W/m^3.
    pub fn heat_release_per_volume(&self, rho: f64, y: &[f64; 4], temperature: f64) -> f64 {
        rho * self.kinetics.heat_release_rate(y, temperature)
    }

    /// The split step over `dt` on the valid cells of `state` (see the module docs).
    pub fn split_step(&self, solid: &Solid, state: &mut Patch, dt: f64) -> Result<(), BadCell> {
        let layout = solid.layout;
        let valid = state.valid;
        let thermal = &solid.material.thermal;
        let mut failure: Option<BadCell> = None;
        update_each_cell(state, layout.ncomp, &valid, |p, u| {
            if failure.is_some() {
                return;
            }
            // An unphysical cell is left for the state check to report.
            if u[..layout.ncomp].iter().any(|v| !v.is_finite()) || u[0] <= 0.0 {
                return;
            }
            let c = CellState::new(&layout, u);
            let temperature = solid.temperature(&c);
            if temperature.is_nan() {
                failure = Some(BadCell::new(p, "temperature", temperature, "not a number"));
                return;
            }
            if temperature < self.options.threshold_temperature {
                return;
            }
            let mut rs = ReactionState {
                mass_fractions: Self::mass_fractions(solid, u),
                temperature,
            };
            match self.kinetics.advance(&mut rs, c.rho, dt, thermal) {
                Ok(step) => {
                    u[layout.energy] += c.rho * step.heat_released;
                    for (i, y) in rs.mass_fractions.iter().enumerate() {
                        u[layout.species + i] = c.rho * y;
                    }
                }
                Err(_) => {
                    failure = Some(BadCell::new(
                        p,
                        "temperature",
                        temperature,
                        "the implicit reaction solve failed over the step",
                    ));
                }
            }
        });
        failure.map_or(Ok(()), Err)
    }
}

/// Names of the species mass-fraction plot fields, `Y_hmx`.. (the paper's Y1-Y4).
pub fn mass_fraction_fields() -> impl Iterator<Item = String> {
    SPECIES.iter().map(|s| format!("Y_{s}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::load_material;
    use crate::solid::SolidOptions;
    use amr::IndexBox;

    fn hmx(threshold: f64) -> Solid {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../inputs/materials/hmx_epp.ron");
        let options = SolidOptions {
            reaction: Some(ReactionOptions {
                threshold_temperature: threshold,
            }),
            ..SolidOptions::default()
        };
        Solid::with_options(1, load_material(&path).expect("hmx_epp loads"), options)
    }

    /// Three cells of HMX at rest at the reference density, at temperatures `temps`,
    /// moving at 100 m/s (the kinetic energy must not enter the chemistry).
    fn cells(solid: &Solid, temps: &[f64]) -> Patch {
        let n = temps.len() as i64;
        let mut patch = Patch::new(IndexBox::new([0; 3], [n - 1, 0, 0]), [0; 3], solid.layout.ncomp);
        for (i, &t) in temps.iter().enumerate() {
            let u = solid.conserved_at_temperature(1900.0, [100.0, 0.0, 0.0], t);
            for (c, v) in u.into_iter().enumerate() {
                patch.set(c, [i as i64, 0, 0], v);
            }
        }
        patch
    }

    fn components(patch: &Patch, i: i64, n: usize) -> Vec<f64> {
        (0..n).map(|c| patch.get(c, [i, 0, 0])).collect()
    }

    /// A step keeps density and momentum, conserves `rho E + sum h_j rho Y_j` to
    /// rounding and the species' sum; the released heat raises the temperature by
    /// `q / Cv` (constant Cv); a cell below the threshold is left bit for bit.
    #[test]
    fn the_split_step_moves_chemical_energy_into_heat_and_skips_cold_cells() {
        let solid = hmx(400.0);
        let chemistry = solid.chemistry().unwrap();
        let l = solid.layout;
        let mut patch = cells(&solid, &[350.0, 1000.0, 1300.0]);
        let before: Vec<Vec<f64>> = (0..3).map(|i| components(&patch, i, l.ncomp)).collect();
        chemistry.split_step(&solid, &mut patch, 5e-8).unwrap();
        let after: Vec<Vec<f64>> = (0..3).map(|i| components(&patch, i, l.ncomp)).collect();
        assert_eq!(after[0], before[0], "the cold cell is untouched");
        let cv = 2359.0;
        for i in 1..3 {
            let (a, b) = (&after[i], &before[i]);
            assert_eq!((a[0], a[1]), (b[0], b[1]), "density and momentum");
            let total = |u: &[f64]| u[l.energy] + chemistry.chemical_energy(&u[l.species..l.species + 4]);
            let scale = 1900.0 * chemistry.enthalpies[3].abs();
            assert!((total(a) - total(b)).abs() < 1e-14 * scale, "cell {i}: energy");
            let sum: f64 = a[l.species..l.species + 4].iter().sum();
            assert!((sum - 1900.0).abs() < 1e-12 * 1900.0, "cell {i}: species sum {sum}");
            assert!(a[l.species] < b[l.species], "cell {i}: HMX decomposes");
            let t = |u: &[f64]| solid.temperature(&CellState::new(&l, u));
            let q = (a[l.energy] - b[l.energy]) / 1900.0;
            assert!(((t(a) - t(b)) - q / cv).abs() < 1e-9 * t(b), "cell {i}: dT = q / Cv");
        }
        // From 1300 K HMX has run away within 50 ns (the explosion test: 2000 K after
        // 22 ns from 1200 K): heat released.
        assert!(after[2][l.energy] > before[2][l.energy]);
    }

    /// A solve that cannot finish (a step budget no integration of a runaway meets at
    /// this tolerance) is a bad cell naming the cell and its temperature.
    #[test]
    fn a_failed_solve_names_the_cell_and_the_temperature() {
        let mut solid = hmx(400.0);
        let chemistry = solid.reaction.as_mut().unwrap();
        chemistry.kinetics.rtol = 1e-300;
        let solid = solid;
        let mut patch = cells(&solid, &[300.0, 1500.0]);
        let bad = solid
            .chemistry()
            .unwrap()
            .split_step(&solid, &mut patch, 1e-3)
            .expect_err("the solve fails");
        assert_eq!(bad.cell, [1, 0, 0]);
        assert_eq!(bad.variable, "temperature");
        assert!((bad.value - 1500.0).abs() < 1e-6, "{}", bad.value);
    }
}
