//! The corrector of the paper's two-step split for eq. S1.4: after the elastic
//! predictor (an RK stage with `D^pl = 0`), every cell's deviatoric stress is returned
//! radially onto the yield surface of the material's yield model (the library's
//! [`Strength::correct`]), or set to zero where the material is molten (an inviscid
//! liquid). The plastic strain increment `d eps` goes into the transported plastic
//! strain, and the plastic work `sigma_y d eps` (the `S_vM epsdot_pl dt` of eqs.
//! S1.9b-S1.10b) leaves the elastic athermal energy, a fraction `1 - beta` of it
//! entering the plastic athermal energy (`beta` = Taylor-Quinney). Melting releases
//! the stored elastic energy as heat: the elastic athermal energy is set to zero.
//!
//! [`Strength::correct`]: crate::materials::strength::Strength::correct

use super::state::{store_stress, update_each_cell, CellState};
use super::Solid;
use crate::materials::strength::SymTensor;
use amr::patch::Patch;

/// Corrects the valid cells of `state` after a stage that advanced by `dt`.
pub fn correct(solid: &Solid, state: &mut Patch, dt: f64) {
    let Some(strength) = solid.strength() else {
        return;
    };
    let layout = solid.layout;
    let ncomp = layout.ncomp;
    let t_ref = solid.material.thermal.reference_temperature;
    let valid = state.valid;
    update_each_cell(state, ncomp, &valid, |_, u| {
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
        let out = strength.correct(c.stress, c.plastic_strain, temperature, p, dt);
        if out.molten {
            store_stress(&layout, u, c.rho, &SymTensor::ZERO);
            u[layout.elastic_energy] = 0.0;
        } else if out.plastic_strain_increment > 0.0 {
            store_stress(&layout, u, c.rho, &out.stress);
            let work = out.yield_stress.unwrap_or(0.0) * out.plastic_strain_increment;
            u[layout.plastic_strain] += c.rho * out.plastic_strain_increment;
            u[layout.elastic_energy] -= work;
            u[layout.plastic_energy] += (1.0 - strength.taylor_quinney) * work;
        }
        u[layout.strain_rate] = out.plastic_strain_rate;
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::eos::Eos;
    use crate::materials::load_material;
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
}
