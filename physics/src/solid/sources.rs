//! The non-conservative terms of the stress and elastic-energy equations: the Jaumann
//! rotation and the elastic stress rate `rho (Omega S - S Omega + 2 G D^d)` (eq. S1.4
//! with `D^pl = 0`, the predictor of the paper's split), less the part
//! `2 rho0 G0 D^d` the sweeps carry as fluxes, and the deviatoric work `S : D^d` (eq.
//! S1.10a before the corrector moves the plastic part out).
//!
//! The velocity gradient of a cell is the difference of the Riemann solutions' face
//! velocities over the cell, axis by axis: at a shock it is the gradient consistent
//! with the fluxes, and in smooth flow it inherits the reconstruction's accuracy.

use super::state::{for_each_cell, tensor_entry, CellState};
use super::Solid;
use crate::materials::strength::{deviatoric_strain_rate, deviatoric_work_rate, elastic_stress_rate, VelocityGradient};
use crate::solid::layout::stress_pairs;
use amr::patch::Patch;

/// Velocity gradients `L[i][j] = du_i/dx_j` of the valid cells of a patch (x fastest).
pub struct VelocityGradients {
    cells: Vec<VelocityGradient>,
}

impl VelocityGradients {
    pub fn new(ncells: usize) -> Self {
        VelocityGradients {
            cells: vec![[[0.0; 3]; 3]; ncells],
        }
    }

    /// Sets `du_i/dx_j` of valid cell `cell`.
    #[inline(always)]
    pub fn set(&mut self, cell: usize, i: usize, j: usize, value: f64) {
        self.cells[cell][i][j] = value;
    }
}

/// Adds the stress and elastic-energy sources of every valid cell of `state` to `rhs`
/// (storage of the valid box, `vcomp` values per component).
pub fn add_sources(solid: &Solid, state: &Patch, gradients: &VelocityGradients, rhs: &mut [f64], vcomp: usize) {
    let layout = solid.layout;
    let pairs = stress_pairs(layout.dim);
    let k0 = solid.reference_stiffness;
    let mut o = 0;
    for_each_cell(state, layout.ncomp, &state.valid, |_, u| {
        let c = CellState::new(&layout, u);
        let l = &gradients.cells[o];
        let g = solid.shear_modulus(solid.pressure(c.rho, c.e));
        let rate = elastic_stress_rate(&c.stress, l, g);
        let in_fluxes = deviatoric_strain_rate(l);
        for (n, &(i, j)) in pairs.iter().enumerate() {
            let source = c.rho * tensor_entry(&rate, i, j) - 2.0 * k0 * tensor_entry(&in_fluxes, i, j);
            rhs[(layout.stress + n) * vcomp + o] += source;
        }
        rhs[layout.elastic_energy * vcomp + o] += deviatoric_work_rate(&c.stress, l);
        o += 1;
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::load_material;
    use crate::materials::strength::SymTensor;
    use crate::solid::state::store_stress;
    use amr::IndexBox;

    /// Simple shear `u = gamma_dot y` without plasticity: the Jaumann rate gives
    /// `S_xy = G sin(gamma)`, `S_xx = -S_yy = G (1 - cos(gamma))` (verification.md), and
    /// the deviatoric work is `S_xy gamma_dot`. The sources (with the flux-form part
    /// `2 rho0 G0 D^d` added back, as a uniform gradient's fluxes would) integrated by
    /// RK4 to gamma = 1 reproduce it to 1e-10.
    #[test]
    fn simple_shear_follows_the_jaumann_rate() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../inputs/materials/copper.ron");
        let solid = Solid::new(2, load_material(&path).expect("copper loads"));
        let layout = solid.layout;
        let (g, rho) = (45e9, 8930.0);
        let mut l: VelocityGradient = [[0.0; 3]; 3];
        l[0][1] = 1.0;
        let mut gradients = VelocityGradients::new(1);
        gradients.set(0, 0, 1, 1.0);
        let d = deviatoric_strain_rate(&l);
        let rate = |s: &SymTensor| -> (SymTensor, f64) {
            let mut patch = Patch::new(IndexBox::new([0; 3], [0; 3]), [0; 3], layout.ncomp);
            let mut u = vec![0.0; layout.ncomp];
            u[0] = rho;
            store_stress(&layout, &mut u, rho, s);
            for (c, v) in u.into_iter().enumerate() {
                patch.set(c, [0; 3], v);
            }
            let mut rhs = vec![0.0; layout.ncomp];
            add_sources(&solid, &patch, &gradients, &mut rhs, 1);
            let k0 = solid.reference_stiffness;
            let at = |i: usize, j: usize| {
                let c = layout.stress_component(i, j).expect("stored");
                (rhs[c] + 2.0 * k0 * tensor_entry(&d, i, j)) / rho
            };
            let (xx, yy, xy) = (at(0, 0), at(1, 1), at(0, 1));
            let ds = SymTensor {
                xx,
                yy,
                zz: -(xx + yy),
                xy,
                ..SymTensor::ZERO
            };
            (ds, rhs[layout.elastic_energy])
        };
        let (n, h) = (1000, 1e-3);
        let (mut s, mut work) = (SymTensor::ZERO, 0.0);
        for _ in 0..n {
            let (k1, w1) = rate(&s);
            let (k2, w2) = rate(&(s + (0.5 * h) * k1));
            let (k3, w3) = rate(&(s + (0.5 * h) * k2));
            let (k4, w4) = rate(&(s + h * k3));
            s = s + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            work += h / 6.0 * (w1 + 2.0 * w2 + 2.0 * w3 + w4);
        }
        let gamma = 1.0f64;
        for (what, got, want) in [
            ("S_xy", s.xy, g * gamma.sin()),
            ("S_xx", s.xx, g * (1.0 - gamma.cos())),
            ("S_yy", s.yy, -g * (1.0 - gamma.cos())),
            ("elastic energy", work, g * (1.0 - gamma.cos())),
        ] {
            assert!((got - want).abs() < 1e-10 * g, "{what}: {got:e} vs {want:e}");
        }
        assert!(s.zz.abs() < 1e-10 * g);
    }
}
