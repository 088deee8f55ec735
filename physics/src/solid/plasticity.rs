//! The corrector of the paper's two-step split for eq. S1.4: after the elastic
//! predictor (an RK stage with `D^pl = 0`), every cell's deviatoric stress is returned
//! radially onto the yield surface of the material's yield model (the library's
//! [`Strength::correct`]), or set to zero where the material is molten (an inviscid
//! liquid). The plastic strain increment `d eps` goes into the transported plastic
//! strain, and the plastic work `sigma_y d eps` (the `S_vM epsdot_pl dt` of eqs.
//! S1.9b-S1.10b) leaves the elastic athermal energy, a fraction `1 - beta` of it
//! entering the plastic athermal energy (`beta` = Taylor-Quinney). Melting, or a shear
//! modulus that has dropped to zero, releases the stored elastic energy as heat: the
//! stress and the elastic athermal energy are set to zero.
//!
//! The M-JC localization of a cell is a latch kept in the state (`localized`, not
//! transported): set the first time the criterion holds, never cleared. A stage's input
//! is a convex combination of the step's start and the previous stage (SSP-RK3), so a
//! latch set in one stage reaches the next as a positive fraction; any positive value
//! counts as latched and is stored back as 1. Recomputing the branch from each stage's
//! state instead would flip it: the softened flow stress of the localized branch takes
//! the von Mises stress back below the threshold that switched it on. The latch belongs
//! to the cell, not to the material (this Eulerian module transports no such flag), so
//! material flowing into a latched cell takes its localized flow stress.
//!
//! [`Strength::correct`]: crate::materials::strength::Strength::correct

use super::state::{store_stress, update_each_cell, CellState};
use super::Solid;
use crate::materials::strength::SymTensor;
use amr::patch::Patch;
use amr::{IndexBox, IntVect};

/// Corrects the valid cells of `state` after a stage that advanced by `dt`.
pub fn correct(solid: &Solid, state: &mut Patch, dt: f64) {
    let valid = state.valid;
    correct_region(solid, state, &valid, dt, true);
}

/// Corrects the cells `cells` of `state` that refluxing changed at the end of a coarse
/// step of `dt`: a stress the flux correction took past the yield surface is returned
/// onto it, and a molten cell's stress set back to zero. A cell the correction left
/// inside the surface keeps its state, including the plastic strain rate of the
/// step's last stage (a return of an elastic state would set that rate to zero).
pub fn correct_refluxed(solid: &Solid, state: &mut Patch, cells: &[IntVect], dt: f64) {
    for &p in cells {
        correct_region(solid, state, &IndexBox::new(p, p), dt, false);
    }
}

/// The return of the cells `region` of `state` over `dt`; an elastic cell's plastic
/// strain rate is set to zero when `elastic_rate_is_zero`, kept otherwise.
fn correct_region(solid: &Solid, state: &mut Patch, region: &IndexBox, dt: f64, elastic_rate_is_zero: bool) {
    let Some(strength) = solid.strength() else {
        return;
    };
    let layout = solid.layout;
    let ncomp = layout.ncomp;
    let t_ref = solid.material.thermal.reference_temperature;
    update_each_cell(state, ncomp, region, |_, u| {
        // An unphysical cell is left for the state check to report.
        if u[..ncomp].iter().any(|v| !v.is_finite()) || u[0] <= 0.0 {
            return;
        }
        let c = CellState::new(&layout, u);
        let p = solid.pressure(c.rho, c.e);
        let temperature = if solid.thermal_strength {
            solid.temperature(&c)
        } else {
            t_ref
        };
        let latched = u[layout.localized] > 0.0;
        let out = strength.correct(c.stress, c.plastic_strain, temperature, p, dt, latched);
        if out.released {
            store_stress(&layout, u, c.rho, &SymTensor::ZERO);
            u[layout.elastic_energy] = 0.0;
        } else if out.plastic_strain_increment > 0.0 {
            store_stress(&layout, u, c.rho, &out.stress);
            let work = out.yield_stress.unwrap_or(0.0) * out.plastic_strain_increment;
            u[layout.plastic_strain] += c.rho * out.plastic_strain_increment;
            u[layout.elastic_energy] -= work;
            u[layout.plastic_energy] += (1.0 - strength.taylor_quinney) * work;
        } else if !elastic_rate_is_zero {
            return;
        }
        u[layout.strain_rate] = out.plastic_strain_rate;
        u[layout.localized] = if out.localized { 1.0 } else { 0.0 };
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::eos::Eos;
    use crate::materials::load_material;
    use crate::materials::strength::{critical_von_mises, Melt, ShearModulus, YieldModel};
    use amr::IndexBox;

    fn solid(name: &str, dim: usize) -> Solid {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../inputs/materials/{name}.ron"));
        Solid::new(dim, load_material(&path).expect("the material loads"))
    }

    /// One cell at rest at density `rho` and specific internal energy `e`, with
    /// deviatoric stress `s` and elastic athermal energy `e_el` (per mass).
    fn cell(solid: &Solid, rho: f64, e: f64, s: &SymTensor, e_el: f64) -> Patch {
        let l = solid.layout;
        let mut patch = Patch::new(IndexBox::new([0; 3], [0; 3]), [0; 3], l.ncomp);
        let mut u = vec![0.0; l.ncomp];
        u[0] = rho;
        u[l.energy] = rho * e;
        store_stress(&l, &mut u, rho, s);
        u[l.elastic_energy] = rho * e_el;
        for (c, v) in u.into_iter().enumerate() {
            patch.set(c, [0; 3], v);
        }
        patch
    }

    /// A trial stress at 1.5 times the yield stress of copper (EPP, Y = 90 MPa, G = 45
    /// GPa) returns to the yield surface exactly, with the plastic strain increment
    /// `(q - Y) / (3 G)`, its rate over `dt`, and the plastic work leaving the elastic
    /// energy (Taylor-Quinney 1: none kept as plastic athermal energy).
    #[test]
    fn radial_return_lands_on_the_yield_surface_and_moves_the_plastic_work() {
        let cu = solid("copper", 2);
        let (y, g) = (90e6, 45e9);
        let trial = SymTensor {
            xx: -1.5 * 2.0 * y / 3.0,
            yy: 1.5 * y / 3.0,
            zz: 1.5 * y / 3.0,
            ..SymTensor::ZERO
        };
        assert!((trial.von_mises() - 1.5 * y).abs() < 1e-6);
        let (rho, dt) = (8940.0, 1e-7);
        let mut patch = cell(&cu, rho, 20.0, &trial, 100.0);
        correct(&cu, &mut patch, dt);
        let l = cu.layout;
        let get = |c: usize| patch.get(c, [0; 3]);
        let after = CellState::new(&l, &(0..l.ncomp).map(get).collect::<Vec<f64>>());
        assert!(
            (after.stress.von_mises() - y).abs() < 1e-12 * y,
            "{}",
            after.stress.von_mises()
        );
        assert!(
            (after.stress.xx / trial.xx - 1.0 / 1.5).abs() < 1e-14,
            "radial: the direction is kept"
        );
        let d_eps = 0.5 * y / (3.0 * g);
        assert!((after.plastic_strain - d_eps).abs() < 1e-12 * d_eps);
        assert!((get(l.strain_rate) - d_eps / dt).abs() < 1e-9 * d_eps / dt);
        let work = y * d_eps;
        assert!((get(l.elastic_energy) - (rho * 100.0 - work)).abs() < 1e-9 * work);
        assert_eq!(get(l.plastic_energy), 0.0);
        assert_eq!(after.e, 20.0, "the total energy is untouched");
    }

    /// Inside the yield surface nothing changes and the plastic strain rate is zero.
    #[test]
    fn an_elastic_state_is_left_alone() {
        let cu = solid("copper", 1);
        let s = SymTensor {
            xx: -40e6,
            yy: 20e6,
            zz: 20e6,
            ..SymTensor::ZERO
        };
        let mut patch = cell(&cu, 8935.0, 5.0, &s, 3.0);
        let before = patch.clone();
        correct(&cu, &mut patch, 1e-7);
        assert_eq!(patch.data, before.data);
    }

    /// Aluminium (melt at 933.47 K) heated above its melt temperature becomes an
    /// inviscid liquid: no deviatoric stress, and the stored elastic energy released.
    #[test]
    fn a_molten_cell_loses_its_deviatoric_stress() {
        let al = solid("aluminum", 2);
        let rho = 2785.0;
        let e_hot = al.material.energy_at_temperature(rho, 1200.0, 0.0);
        let e_cold = al.material.energy_at_temperature(rho, 400.0, 0.0);
        let s = SymTensor {
            xx: -1e8,
            yy: 5e7,
            zz: 5e7,
            xy: 2e7,
            ..SymTensor::ZERO
        };
        let l = al.layout;
        for (e, molten) in [(e_hot, true), (e_cold, false)] {
            let mut patch = cell(&al, rho, e, &s, 0.0);
            correct(&al, &mut patch, 1e-8);
            let stress: Vec<f64> = (0..l.nstress).map(|n| patch.get(l.stress + n, [0; 3])).collect();
            assert_eq!(
                stress.iter().all(|&v| v == 0.0),
                molten,
                "T = {}",
                if molten { 1200 } else { 400 }
            );
        }
        assert!(al.material.eos.pressure(rho, e_hot).is_finite());
    }

    /// The components of the single cell of `patch`.
    fn components(solid: &Solid, patch: &Patch) -> Vec<f64> {
        (0..solid.layout.ncomp).map(|c| patch.get(c, [0; 3])).collect()
    }

    /// Where the shear modulus has dropped to zero the cell holds no deviatoric stress:
    /// a copper cell whose modulus is made `G = 45 GPa + 45 p` (zero at p = -1 GPa, a
    /// test modulus) is stretched to p = -1.9 GPa; its stress (inside the yield
    /// surface) and elastic energy are released, with no plastic strain; at ambient
    /// the same cell is left alone.
    #[test]
    fn a_cell_without_shear_stiffness_holds_no_stress() {
        let mut cu =
            load_material(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../inputs/materials/copper.ron"))
                .expect("the material loads");
        cu.strength.as_mut().expect("copper has strength").shear_modulus = ShearModulus::Polynomial {
            c0: 45e9,
            c1: 45.0,
            c2: 0.0,
        };
        let cu = Solid::new(1, cu);
        let s = SymTensor {
            xx: -40e6,
            yy: 20e6,
            zz: 20e6,
            ..SymTensor::ZERO
        };
        let l = cu.layout;
        let stretched = 0.985 * 8930.0;
        assert!(cu.pressure(stretched, 0.0) < -1.5e9);
        let mut patch = cell(&cu, stretched, 0.0, &s, 50.0);
        correct(&cu, &mut patch, 1e-8);
        let u = components(&cu, &patch);
        assert_eq!(u[l.stress], 0.0);
        assert_eq!(u[l.elastic_energy], 0.0);
        assert_eq!(u[l.plastic_strain], 0.0);
        assert_eq!(u[l.plastic_energy], 0.0);
        let mut ambient = cell(&cu, 8930.0, 0.0, &s, 50.0);
        let before = ambient.clone();
        correct(&cu, &mut ambient, 1e-8);
        assert_eq!(ambient.data, before.data);
    }

    /// The localization latch: a cell of hmx.ron with a test Johnson-Cook set (not
    /// material data; flow stress 1.5 sigma_e^c at the cell's pressure, no softening)
    /// whose elastic state meets both criteria is latched (1) and returned onto the
    /// softer eq. S2.5 flow stress. After that return its von Mises stress is below
    /// sigma_e^c, so re-testing would unlatch it; it stays latched through further
    /// corrections, also from the fraction 1/4 that the second RK stage's combination
    /// 3/4 u0 + 1/4 u1 leaves of a latch set in the first. A cell that never met the
    /// criterion stays at 0.
    #[test]
    fn localization_is_latched_per_cell() {
        let mut hmx =
            load_material(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../inputs/materials/hmx.ron"))
                .expect("the material loads");
        let probe = Solid::new(1, hmx.clone());
        let rho = 1.18 * 1900.0;
        let e = probe.material.eos.athermal_energy(rho) + 2.0e4;
        let p = probe.pressure(rho, e);
        let sc = critical_von_mises(p);
        let strength = hmx.strength.as_mut().expect("hmx has strength");
        strength.melt = Melt::Never;
        let YieldModel::ModifiedJohnsonCook(m) = &mut strength.yield_model else {
            panic!("hmx.ron uses the M-JC model");
        };
        let eps_c = m.critical_plastic_strain;
        m.jc.a = 1.5 * sc;
        m.jc.b = 0.0;
        m.jc.c = 0.0;
        let solid = Solid::new(1, hmx);
        let l = solid.layout;
        let uniaxial = |q: f64| SymTensor {
            xx: -2.0 * q / 3.0,
            yy: q / 3.0,
            zz: q / 3.0,
            ..SymTensor::ZERO
        };
        let dt = 1e-9;
        let mut patch = cell(&solid, rho, e, &uniaxial(1.2 * sc), 0.0);
        patch.set(l.plastic_strain, [0; 3], rho * (eps_c + 0.05));
        let mut quiet = patch.clone();
        quiet.set(l.plastic_strain, [0; 3], 0.0);
        correct(&solid, &mut patch, dt);
        let u = components(&solid, &patch);
        assert_eq!(u[l.localized], 1.0);
        let after = CellState::new(&l, &u);
        assert!(after.stress.von_mises() < sc, "{} vs {sc}", after.stress.von_mises());
        assert!(u[l.strain_rate] > 0.0, "the softened branch yields");
        // Stage 2 of the next RK step: the latch arrives as 1/4 and stays.
        patch.set(l.localized, [0; 3], 0.25);
        correct(&solid, &mut patch, dt);
        assert_eq!(patch.get(l.localized, [0; 3]), 1.0);
        // Below the plastic strain threshold the same stress never latches.
        correct(&solid, &mut quiet, dt);
        assert_eq!(quiet.get(l.localized, [0; 3]), 0.0);
        assert_eq!(quiet.get(l.strain_rate, [0; 3]), 0.0, "elastic under the JC surface");
    }
}
