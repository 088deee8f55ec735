//! A material of the multi-material module as the interface treatment sees it: its
//! single-material solver, which advances the material's own state everywhere its
//! level set reaches, and the conversions the ghost-fluid method needs between that
//! state and the primitive state a Riemann problem takes.

use super::riemann::GasSide;
use crate::euler::eos::{sound_speed_sq, StiffenedGas};
use crate::euler::{Euler, Primitive};
use amr::physics::PhysicsModule;

/// One material: its name, its solver and the state conversions at its interfaces.
pub trait Phase: Send + Sync {
    fn name(&self) -> &str;

    /// The single-material module that advances this material's components.
    fn solver(&self) -> &dyn PhysicsModule;

    /// The primitive state of the conserved components `u`.
    fn primitive(&self, u: &[f64]) -> Primitive;

    /// The total energy per volume (internal and kinetic) of the conserved components
    /// `u`.
    fn total_energy(&self, u: &[f64]) -> f64;

    /// The conserved components of primitive state `w`, into `u`.
    fn conserved(&self, w: &Primitive, u: &mut [f64]);

    /// The side of an interface Riemann problem the material's state `w` is.
    fn side(&self, w: &Primitive) -> GasSide;

    /// The speed of sound of `w` (of its fastest wave family, for a solid).
    fn sound_speed(&self, w: &Primitive) -> f64;

    /// Whether `w` is a state the material can hold (positive density, sound speed
    /// real), so that the extension of ghost values can refuse to average into one that
    /// is not.
    fn admissible(&self, w: &Primitive) -> bool;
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

    fn primitive(&self, u: &[f64]) -> Primitive {
        self.euler.primitive(u)
    }

    fn total_energy(&self, u: &[f64]) -> f64 {
        u[u.len() - 1]
    }

    fn conserved(&self, w: &Primitive, u: &mut [f64]) {
        u.copy_from_slice(&self.euler.conserved(w, &self.gas));
    }

    fn side(&self, w: &Primitive) -> GasSide {
        GasSide {
            rho: w.rho,
            p: w.p,
            gas: self.gas,
        }
    }

    fn sound_speed(&self, w: &Primitive) -> f64 {
        sound_speed_sq(w.rho, w.p, self.gas.alpha(), self.gas.beta()).sqrt()
    }

    fn admissible(&self, w: &Primitive) -> bool {
        w.rho > 0.0 && w.p + self.gas.p_inf > 0.0 && w.rho.is_finite() && w.p.is_finite()
    }
}
