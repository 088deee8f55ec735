//! A solid cell in primitive form, and the direct-storage loops over the cells of a
//! patch that every per-cell pass uses.

use super::layout::{stress_pairs, Layout, MAX_COMP};
use crate::materials::strength::SymTensor;
use amr::patch::Patch;
use amr::{IndexBox, IntVect};

/// The primitive state of one cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellState {
    pub rho: f64,
    pub velocity: [f64; 3],
    /// Specific internal energy (elastic energy included), J/kg.
    pub e: f64,
    /// Full deviatoric stress tensor (the components the dimension does not store
    /// follow from tracelessness and symmetry), Pa.
    pub stress: SymTensor,
    /// Equivalent plastic strain.
    pub plastic_strain: f64,
    /// Specific plastic and elastic athermal energies `e_c,pl`, `e_c,el` (eqs. S1.9-S1.10).
    pub plastic_energy: f64,
    pub elastic_energy: f64,
}

impl CellState {
    /// The primitive state of the conserved components `u`.
    pub fn new(layout: &Layout, u: &[f64]) -> Self {
        let rho = u[0];
        let inv_rho = 1.0 / rho;
        let mut velocity = [0.0; 3];
        let mut ke = 0.0;
        for d in 0..layout.dim {
            velocity[d] = u[1 + d] * inv_rho;
            ke += 0.5 * velocity[d] * velocity[d];
        }
        CellState {
            rho,
            velocity,
            e: u[layout.energy] * inv_rho - ke,
            stress: stress(layout, u, inv_rho),
            plastic_strain: u[layout.plastic_strain] * inv_rho,
            plastic_energy: u[layout.plastic_energy] * inv_rho,
            elastic_energy: u[layout.elastic_energy] * inv_rho,
        }
    }
}

/// The full deviatoric stress of stored components `u` (`inv_rho` = 1 / density).
pub fn stress(layout: &Layout, u: &[f64], inv_rho: f64) -> SymTensor {
    let s = |n: usize| u[layout.stress + n] * inv_rho;
    match layout.dim {
        1 => {
            let xx = s(0);
            SymTensor {
                xx,
                yy: -0.5 * xx,
                zz: -0.5 * xx,
                ..SymTensor::ZERO
            }
        }
        2 => {
            let (xx, yy) = (s(0), s(1));
            SymTensor {
                xx,
                yy,
                zz: -(xx + yy),
                xy: s(2),
                ..SymTensor::ZERO
            }
        }
        _ => SymTensor {
            xx: s(0),
            yy: s(1),
            zz: s(2),
            xy: s(3),
            yz: s(4),
            xz: s(5),
        },
    }
}

/// Component `(i, j)` of a symmetric tensor.
pub fn tensor_entry(t: &SymTensor, i: usize, j: usize) -> f64 {
    match (i.min(j), i.max(j)) {
        (0, 0) => t.xx,
        (1, 1) => t.yy,
        (2, 2) => t.zz,
        (0, 1) => t.xy,
        (1, 2) => t.yz,
        _ => t.xz,
    }
}

/// Writes `rho * s` into the stored stress components of `u`.
pub fn store_stress(layout: &Layout, u: &mut [f64], rho: f64, s: &SymTensor) {
    for (n, &(i, j)) in stress_pairs(layout.dim).iter().enumerate() {
        u[layout.stress + n] = rho * tensor_entry(s, i, j);
    }
}

/// Offsets into a patch's storage: the stride between components and the storage
/// offset of each cell.
struct Storage {
    grown: IndexBox,
    size: [usize; 3],
    comp_stride: usize,
}

impl Storage {
    fn of(state: &Patch) -> Self {
        let grown = state.grown();
        let size = grown.size().map(|v| v as usize);
        Storage {
            grown,
            size,
            comp_stride: size[0] * size[1] * size[2],
        }
    }

    /// Calls `f` with the storage offset of every cell of `region`, x fastest.
    fn for_each(&self, region: &IndexBox, mut f: impl FnMut(IntVect, usize)) {
        let g = &self.grown;
        for k in region.lo[2]..=region.hi[2] {
            for j in region.lo[1]..=region.hi[1] {
                let row = ((k - g.lo[2]) as usize * self.size[1] + (j - g.lo[1]) as usize) * self.size[0];
                for i in region.lo[0]..=region.hi[0] {
                    f([i, j, k], row + (i - g.lo[0]) as usize);
                }
            }
        }
    }
}

/// Calls `f` with every cell of `region` (inside the grown box) and its `ncomp`
/// components, x fastest, reading the storage directly.
pub fn for_each_cell(state: &Patch, ncomp: usize, region: &IndexBox, mut f: impl FnMut(IntVect, &[f64; MAX_COMP])) {
    let data = state.data.as_slice().expect("patch data is contiguous");
    let storage = Storage::of(state);
    let mut u = [0.0; MAX_COMP];
    storage.for_each(region, |p, o| {
        for (c, v) in u.iter_mut().enumerate().take(ncomp) {
            *v = data[c * storage.comp_stride + o];
        }
        f(p, &u);
    });
}

/// Like [`for_each_cell`], writing back what `f` leaves in the components.
pub fn update_each_cell(
    state: &mut Patch,
    ncomp: usize,
    region: &IndexBox,
    mut f: impl FnMut(IntVect, &mut [f64; MAX_COMP]),
) {
    let storage = Storage::of(state);
    let data = state.data.as_slice_mut().expect("patch data is contiguous");
    let mut u = [0.0; MAX_COMP];
    storage.for_each(region, |p, o| {
        for (c, v) in u.iter_mut().enumerate().take(ncomp) {
            *v = data[c * storage.comp_stride + o];
        }
        f(p, &mut u);
        for (c, v) in u.iter().enumerate().take(ncomp) {
            data[c * storage.comp_stride + o] = *v;
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stored_stress_round_trips_and_is_traceless() {
        for dim in 1..=3 {
            let layout = Layout::new(dim);
            let full = match dim {
                1 => SymTensor {
                    xx: -4.0,
                    yy: 2.0,
                    zz: 2.0,
                    ..SymTensor::ZERO
                },
                2 => SymTensor {
                    xx: -4.0,
                    yy: 1.0,
                    zz: 3.0,
                    xy: 0.5,
                    ..SymTensor::ZERO
                },
                _ => SymTensor {
                    xx: -4.0,
                    yy: 1.0,
                    zz: 3.0,
                    xy: 0.5,
                    yz: -0.25,
                    xz: 2.0,
                },
            };
            let mut u = vec![0.0; layout.ncomp];
            store_stress(&layout, &mut u, 2.0, &full);
            let back = stress(&layout, &u, 0.5);
            assert_eq!(back, full, "dim {dim}");
            assert_eq!(back.trace(), 0.0);
        }
    }
}
