//! A material of the multi-material module as the interface treatment sees it: its
//! single-material solver, which advances the material's own state everywhere its
//! level set reaches, and the conversions the ghost-fluid method needs between that
//! state and the [`PhaseState`] it averages, extends and sets.

use super::riemann::{GasSide, Side};
use super::solid_side::SolidSide;
use crate::euler::eos::{sound_speed_sq, StiffenedGas};
use crate::euler::{Euler, Primitive};
use crate::materials::eos::Eos;
use crate::materials::strength::SymTensor;
use crate::solid::state::CellState;
use crate::solid::Solid;
use amr::physics::PhysicsModule;

/// Further specific quantities a material's state may carry (a solid's plastic strain,
/// athermal energies, strain rate, localization latch and four mass fractions).
pub const EXTRA: usize = 9;

/// A material's state in the variables the ghost-fluid method works in: density,
/// velocity, pressure and deviatoric stress (zero for a gas), and the material's
/// further specific quantities, averaged and carried along as they are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseState {
    pub rho: f64,
    pub velocity: [f64; 3],
    /// The thermodynamic pressure (of the EOS), Pa.
    pub p: f64,
    pub stress: SymTensor,
    pub extra: [f64; EXTRA],
}

impl PhaseState {
    /// The state of density, velocity and pressure `w`, stress-free.
    pub fn of(w: &Primitive) -> Self {
        PhaseState {
            rho: w.rho,
            velocity: w.velocity,
            p: w.p,
            stress: SymTensor::ZERO,
            extra: [0.0; EXTRA],
        }
    }

    /// The weighted mean of states (`None` without positive weight).
    pub fn mean(states: impl Iterator<Item = (f64, PhaseState)>) -> Option<PhaseState> {
        let mut sum = PhaseState {
            extra: [0.0; EXTRA],
            ..PhaseState::of(&Primitive {
                rho: 0.0,
                velocity: [0.0; 3],
                p: 0.0,
            })
        };
        let mut total = 0.0;
        for (w, s) in states {
            total += w;
            sum.rho += w * s.rho;
            sum.p += w * s.p;
            sum.stress = sum.stress + s.stress.scale(w);
            for d in 0..3 {
                sum.velocity[d] += w * s.velocity[d];
            }
            for (a, b) in sum.extra.iter_mut().zip(s.extra) {
                *a += w * b;
            }
        }
        (total > 0.0).then(|| PhaseState {
            rho: sum.rho / total,
            velocity: sum.velocity.map(|v| v / total),
            p: sum.p / total,
            stress: sum.stress.scale(1.0 / total),
            extra: sum.extra.map(|v| v / total),
        })
    }

    /// The normal stress along unit normal `n` as a pressure, `p - n.S.n`: the traction
    /// an interface Riemann problem balances.
    pub fn normal_pressure(&self, n: [f64; 3]) -> f64 {
        self.p - normal_stress(&self.stress, n)
    }
}

/// `n . S . n`.
pub fn normal_stress(s: &SymTensor, n: [f64; 3]) -> f64 {
    let m = s.to_matrix();
    (0..3).map(|i| (0..3).map(|j| n[i] * m[i][j] * n[j]).sum::<f64>()).sum()
}

/// The tangential part of the traction `S . n` on a plane of unit normal `n`.
pub fn tangential_traction(s: &SymTensor, n: [f64; 3]) -> [f64; 3] {
    let m = s.to_matrix();
    let t: [f64; 3] = [0, 1, 2].map(|i| (0..3).map(|j| m[i][j] * n[j]).sum());
    tangential(t, n)
}

/// The part of `v` normal to `n`.
pub fn tangential(v: [f64; 3], n: [f64; 3]) -> [f64; 3] {
    let vn: f64 = (0..3).map(|d| v[d] * n[d]).sum();
    [0, 1, 2].map(|d| v[d] - vn * n[d])
}

/// One material: its name, its solver and the state conversions at its interfaces.
pub trait Phase: Send + Sync {
    fn name(&self) -> &str;

    /// The single-material module that advances this material's components.
    fn solver(&self) -> &dyn PhysicsModule;

    /// The state of the conserved components `u`.
    fn state(&self, u: &[f64]) -> PhaseState;

    /// The velocity of the conserved components `u`, bit for bit that of
    /// [`Phase::state`], without its equation-of-state calls (the level sets need only
    /// the velocity, on every cell of every stage).
    fn velocity(&self, u: &[f64]) -> [f64; 3] {
        self.state(u).velocity
    }

    /// The conserved components of state `w`, into `u`.
    fn conserved(&self, w: &PhaseState, u: &mut [f64]);

    /// The conserved components of a deck's state `w` (stress-free, with no history,
    /// unreacted), into `u`.
    fn initial(&self, w: &Primitive, u: &mut [f64]);

    /// The total energy per volume (internal and kinetic) of the conserved components
    /// `u`.
    fn total_energy(&self, u: &[f64]) -> f64;

    /// The side of an interface Riemann problem along unit normal `n` that the
    /// material's state `w` is.
    fn side(&self, w: &PhaseState, n: [f64; 3]) -> Side<'_>;

    /// The speed of the fastest wave family of `w` (longitudinal, for a solid).
    fn sound_speed(&self, w: &PhaseState) -> f64;

    /// The shear impedance `rho c_s = sqrt(rho G)` of `w` (zero for a fluid): how the
    /// material resists a jump of tangential velocity at an interface.
    fn shear_impedance(&self, w: &PhaseState) -> f64;

    /// Whether `w` is a state the material can hold (positive density, sound speed
    /// real), so that the extension of ghost values can refuse to average into one that
    /// is not.
    fn admissible(&self, w: &PhaseState) -> bool;

    /// A state at rest the material can hold (its ambient state), for a ghost cell
    /// that no star state or extension reached and whose old value is not admissible.
    fn quiet(&self) -> PhaseState;

    /// Whether heat conducts in the material (its solver has a diffusion operator).
    fn conducts(&self) -> bool {
        false
    }
}

/// A stiffened gas (ideal gas when p_inf = 0) with the Euler module as its solver.
pub struct GasPhase {
    name: String,
    gas: StiffenedGas,
    euler: Euler,
}

impl GasPhase {
    pub fn new(name: &str, gas: StiffenedGas, dim: usize) -> Self {
        GasPhase {
            name: name.to_string(),
            gas,
            euler: Euler::new(dim, &[gas]),
        }
    }
}

impl Phase for GasPhase {
    fn name(&self) -> &str {
        &self.name
    }

    fn solver(&self) -> &dyn PhysicsModule {
        &self.euler
    }

    fn state(&self, u: &[f64]) -> PhaseState {
        PhaseState::of(&self.euler.primitive(u))
    }

    fn conserved(&self, w: &PhaseState, u: &mut [f64]) {
        self.initial(
            &Primitive {
                rho: w.rho,
                velocity: w.velocity,
                p: w.p,
            },
            u,
        );
    }

    fn initial(&self, w: &Primitive, u: &mut [f64]) {
        u.copy_from_slice(&self.euler.conserved(w, &self.gas));
    }

    fn total_energy(&self, u: &[f64]) -> f64 {
        u[u.len() - 1]
    }

    fn side(&self, w: &PhaseState, _n: [f64; 3]) -> Side<'_> {
        Side::Gas(GasSide {
            rho: w.rho,
            p: w.p,
            gas: self.gas,
        })
    }

    fn sound_speed(&self, w: &PhaseState) -> f64 {
        sound_speed_sq(w.rho, w.p, self.gas.alpha(), self.gas.beta()).sqrt()
    }

    fn shear_impedance(&self, _w: &PhaseState) -> f64 {
        0.0
    }

    fn admissible(&self, w: &PhaseState) -> bool {
        w.rho > 0.0 && w.p + self.gas.p_inf > 0.0 && w.rho.is_finite() && w.p.is_finite()
    }

    /// Unit density at atmospheric pressure.
    fn quiet(&self) -> PhaseState {
        PhaseState::of(&Primitive {
            rho: 1.0,
            velocity: [0.0; 3],
            p: 1e5,
        })
    }
}

/// An elastoplastic solid of the material library with the solid module as its
/// solver. Its extra quantities: plastic strain, plastic and elastic athermal
/// energies, strain rate, localization latch, then the mass fractions when it reacts.
pub struct SolidPhase {
    name: String,
    solid: Solid,
}

impl SolidPhase {
    pub fn new(name: &str, solid: Solid) -> Self {
        SolidPhase {
            name: name.to_string(),
            solid,
        }
    }

    pub fn solid(&self) -> &Solid {
        &self.solid
    }
}

impl Phase for SolidPhase {
    fn name(&self) -> &str {
        &self.name
    }

    fn conducts(&self) -> bool {
        self.solid.conducts()
    }

    fn solver(&self) -> &dyn PhysicsModule {
        &self.solid
    }

    fn velocity(&self, u: &[f64]) -> [f64; 3] {
        // As `CellState::new` divides.
        let inv_rho = 1.0 / u[0];
        let mut velocity = [0.0; 3];
        for (d, v) in velocity.iter_mut().enumerate().take(self.solid.dim()) {
            *v = u[1 + d] * inv_rho;
        }
        velocity
    }

    fn state(&self, u: &[f64]) -> PhaseState {
        let l = self.solid.layout();
        let c = CellState::new(l, u);
        let mut extra = [0.0; EXTRA];
        extra[..5].copy_from_slice(&[
            c.plastic_strain,
            c.plastic_energy,
            c.elastic_energy,
            u[l.strain_rate],
            u[l.localized],
        ]);
        for i in 0..l.nspecies {
            extra[5 + i] = u[l.species + i] / c.rho;
        }
        PhaseState {
            rho: c.rho,
            velocity: c.velocity,
            p: self.solid.pressure(c.rho, c.e),
            stress: c.stress,
            extra,
        }
    }

    fn conserved(&self, w: &PhaseState, u: &mut [f64]) {
        let l = self.solid.layout();
        let rho = w.rho;
        let e = self.solid.material().eos.energy(rho, w.p);
        u[0] = rho;
        let mut ke = 0.0;
        for d in 0..l.dim {
            u[1 + d] = rho * w.velocity[d];
            ke += 0.5 * rho * w.velocity[d] * w.velocity[d];
        }
        u[l.energy] = rho * e + ke;
        let s = w.stress.to_matrix();
        for (n, &(i, j)) in crate::solid::layout::stress_pairs(l.dim).iter().enumerate() {
            u[l.stress + n] = rho * s[i][j];
        }
        u[l.plastic_strain] = rho * w.extra[0];
        u[l.plastic_energy] = rho * w.extra[1];
        u[l.elastic_energy] = rho * w.extra[2];
        u[l.strain_rate] = w.extra[3];
        u[l.localized] = w.extra[4];
        for i in 0..l.nspecies {
            u[l.species + i] = rho * w.extra[5 + i];
        }
    }

    fn initial(&self, w: &Primitive, u: &mut [f64]) {
        u.copy_from_slice(&self.solid.conserved(w.rho, w.velocity, w.p));
    }

    fn total_energy(&self, u: &[f64]) -> f64 {
        u[self.solid.layout().energy]
    }

    fn side(&self, w: &PhaseState, n: [f64; 3]) -> Side<'_> {
        let eos = &self.solid.material().eos;
        let e = eos.energy(w.rho, w.p);
        Side::Solid(SolidSide::new(eos, w.rho, e, w.p, normal_stress(&w.stress, n)))
    }

    fn sound_speed(&self, w: &PhaseState) -> f64 {
        let e = self.solid.material().eos.energy(w.rho, w.p);
        self.solid.longitudinal_sound_speed_sq(w.rho, e, w.p).0.max(0.0).sqrt()
    }

    fn shear_impedance(&self, w: &PhaseState) -> f64 {
        (w.rho * self.solid.shear_modulus(w.p)).max(0.0).sqrt()
    }

    fn admissible(&self, w: &PhaseState) -> bool {
        if !(w.rho > 0.0 && w.rho.is_finite() && w.p.is_finite()) {
            return false;
        }
        let e = self.solid.material().eos.energy(w.rho, w.p);
        e.is_finite() && self.solid.longitudinal_sound_speed_sq(w.rho, e, w.p).0 > 0.0
    }

    /// The EOS's reference state, stress-free, unreacted.
    fn quiet(&self) -> PhaseState {
        let eos = &self.solid.material().eos;
        let mut w = PhaseState::of(&Primitive {
            rho: eos.reference_density(),
            velocity: [0.0; 3],
            p: eos.reference_pressure(),
        });
        if self.solid.layout().nspecies > 0 {
            w.extra[5] = 1.0;
        }
        w
    }
}
