//! Where each quantity lives: the stored components of a solid state, and the slots of
//! the rotated states the sweep kernel works on.
//!
//! Stored deviatoric stress: only the independent components the dimension needs. In
//! 1-D (uniaxial strain) `S_xx`, with `S_yy = S_zz = -S_xx / 2`; in 2-D (plane strain)
//! `S_xx`, `S_yy`, `S_xy`, with `S_zz = -(S_xx + S_yy)` (tracelessness) and no
//! out-of-plane shear; in 3-D all six components.

/// Index pairs `(i, j)` (`i <= j`) of the stored stress components, in storage order.
pub fn stress_pairs(dim: usize) -> &'static [(usize, usize)] {
    match dim {
        1 => &[(0, 0)],
        2 => &[(0, 0), (1, 1), (0, 1)],
        _ => &[(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2)],
    }
}

/// Component indices of a solid state of dimension `dim`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    pub dim: usize,
    /// `total_energy` (the momenta are `1..=dim`, density is 0).
    pub energy: usize,
    /// First of the stored `rho S_ij` components ([`stress_pairs`] order).
    pub stress: usize,
    pub nstress: usize,
    /// `rho eps_p`, the equivalent plastic strain times density (advected).
    pub plastic_strain: usize,
    /// `rho e_c,pl` (eq. S1.9).
    pub plastic_energy: usize,
    /// `rho e_c,el` (eq. S1.10).
    pub elastic_energy: usize,
    /// The plastic strain rate of the last correction (not transported).
    pub strain_rate: usize,
    /// The M-JC localization latch (not transported): 0 until the cell meets the
    /// localization criterion, then 1 for good (see [`super::plasticity`]).
    pub localized: usize,
    /// First of the species partial densities `rho Y_i` (Tarver's four, in the order
    /// of [`SPECIES`]), stored after every other component when the module reacts.
    pub species: usize,
    /// 0 (inert) or 4.
    pub nspecies: usize,
    pub ncomp: usize,
}

/// Names of Tarver's four species (the paper's Y1-Y4): HMX, fragments, intermediate
/// gases, final gases.
pub const SPECIES: [&str; 4] = ["hmx", "fragments", "intermediate", "final"];

impl Layout {
    /// The layout of an inert solid.
    pub fn new(dim: usize) -> Self {
        Self::with_species(dim, 0)
    }

    /// The layout with `nspecies` (0 or 4) species partial densities at the end, so
    /// that every other component keeps its index.
    pub fn with_species(dim: usize, nspecies: usize) -> Self {
        assert!(nspecies == 0 || nspecies == SPECIES.len());
        let energy = dim + 1;
        let stress = dim + 2;
        let nstress = stress_pairs(dim).len();
        let plastic_strain = stress + nstress;
        Layout {
            dim,
            energy,
            stress,
            nstress,
            plastic_strain,
            plastic_energy: plastic_strain + 1,
            elastic_energy: plastic_strain + 2,
            strain_rate: plastic_strain + 3,
            localized: plastic_strain + 4,
            species: plastic_strain + 5,
            nspecies,
            ncomp: plastic_strain + 5 + nspecies,
        }
    }

    /// Storage component of stress `S_ij` (either order), if it is stored.
    pub fn stress_component(&self, i: usize, j: usize) -> Option<usize> {
        let key = (i.min(j), i.max(j));
        stress_pairs(self.dim)
            .iter()
            .position(|&p| p == key)
            .map(|n| self.stress + n)
    }
}

/// Largest number of stored components (3-D with species), for fixed-size cell buffers.
pub const MAX_COMP: usize = 20;

/// Slots of a rotated state (the face normal is axis `n`, the transverse axes `t1`,
/// `t2`): primitive in reconstruction, conserved or flux in the Riemann solver.
pub const NSLOT: usize = 14;
pub const RHO: usize = 0;
/// Normal velocity, or normal momentum in a conserved state or flux.
pub const UN: usize = 1;
/// First transverse velocity (the second is `UT1 + 1`).
pub const UT1: usize = 2;
/// Pressure in a primitive state; total energy in a conserved state or flux.
pub const P: usize = 4;
pub const ENERGY: usize = 4;
/// Deviatoric stress in the rotated frame: `S_nn`, `S_t1t1`, `S_t2t2`, `S_nt1`,
/// `S_nt2`, `S_t1t2` (times density in a conserved state).
pub const SNN: usize = 5;
pub const ST1: usize = 6;
pub const ST2: usize = 7;
pub const SNT1: usize = 8;
pub const SNT2: usize = 9;
pub const ST12: usize = 10;
/// Equivalent plastic strain, plastic and elastic athermal energies (specific).
pub const PLASTIC_STRAIN: usize = 11;
pub const EPL: usize = 12;
pub const EEL: usize = 13;

/// Every slot a line with `NT` transverse axes uses (`P` doubles as `ENERGY`).
#[inline(always)]
pub fn line_slots<const NT: usize>() -> &'static [usize] {
    match NT {
        0 => &[RHO, UN, P, SNN, PLASTIC_STRAIN, EPL, EEL],
        1 => &[RHO, UN, P, SNN, PLASTIC_STRAIN, EPL, EEL, UT1, ST1, SNT1],
        _ => &[
            RHO,
            UN,
            P,
            SNN,
            PLASTIC_STRAIN,
            EPL,
            EEL,
            UT1,
            ST1,
            SNT1,
            UT1 + 1,
            ST1 + 1,
            SNT1 + 1,
            ST12,
        ],
    }
}

/// The stress slots a line with `nt` transverse axes carries, with the rotated index
/// pair of each: exactly the components stored in dimension `nt + 1`.
pub fn stress_slots(nt: usize) -> &'static [(usize, (usize, usize))] {
    match nt {
        0 => &[(SNN, (0, 0))],
        1 => &[(SNN, (0, 0)), (ST1, (1, 1)), (SNT1, (0, 1))],
        _ => &[
            (SNN, (0, 0)),
            (ST1, (1, 1)),
            (ST2, (2, 2)),
            (SNT1, (0, 1)),
            (SNT2, (0, 2)),
            (ST12, (1, 2)),
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_rotated_stress_slot_is_stored() {
        for dim in 1..=3 {
            let layout = Layout::new(dim);
            assert_eq!(layout.ncomp, 2 + dim + stress_pairs(dim).len() + 5);
            let reacting = Layout::with_species(dim, 4);
            assert_eq!(reacting.ncomp, layout.ncomp + 4);
            assert_eq!(reacting.species, layout.ncomp);
            assert!(reacting.ncomp <= MAX_COMP);
            for d in 0..dim {
                // Axes in the rotated frame of a sweep along d: normal first.
                let perm: Vec<usize> = std::iter::once(d).chain((0..dim).filter(|&a| a != d)).collect();
                for &(_, (a, b)) in stress_slots(dim - 1) {
                    assert!(
                        layout.stress_component(perm[a], perm[b]).is_some(),
                        "dim {dim} axis {d}"
                    );
                }
            }
        }
    }
}
