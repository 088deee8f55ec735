//! The physics modules the program runs, one file each: what the deck's `physics`
//! section of a module means to the program. The rest of `apps` (validation, problem
//! setups, the driver) asks these traits and never which module a deck names.
//!
//! A module comes in two stages. [`ModuleDeck`] is its deck section as parsed, before
//! anything is built: the files it names are loaded, its parameters and the states of
//! the deck are checked against it, and only then is it built. [`Module`] is the built
//! module a run steps: the framework's [`PhysicsModule`] and the conversions a problem
//! setup needs (primitive states of a material to conserved states, inflow boundaries).
//!
//! Adding a module: write `modules/NAME.rs` with a `ModuleDeck` (usually a borrow of the
//! deck section) and a `Module` (the physics crate's type, or it with the deck's
//! parameters), add the deck variant to [`PhysicsDeck`] (serde needs the enum), and
//! here its `mod` line and one arm of [`of`]. Validation, setups and the driver need no
//! change.

use crate::deck::{PhysicsDeck, StateDeck, TimedState};
use crate::problems::InitialState;
use crate::shapes::Shape;
use crate::validate::Refusal;
use amr::boundary::BoundaryCondition;
use amr::physics::PhysicsModule;
use physics::euler::eos::StiffenedGas;
use physics::euler::Primitive;
use std::any::Any;
use std::collections::BTreeMap;
use std::sync::Arc;

mod euler;
mod multi;
mod solid;

pub use solid::MaterialDeck;

/// The material name of void in states (a region of nothing), for modules that have it.
pub const VOID: &str = "void";

/// The module the deck's `physics` section names: the one place that lists the modules.
pub fn of(physics: &PhysicsDeck) -> Box<dyn ModuleDeck + '_> {
    match physics {
        PhysicsDeck::Euler { materials } => Box::new(euler::EulerDeck(materials)),
        PhysicsDeck::Solid {
            material,
            reaction,
            specific_heat,
            conduction,
        } => Box::new(solid::SolidDeck {
            material,
            reaction,
            specific_heat,
            conduction: *conduction,
        }),
        PhysicsDeck::MultiMaterial {
            materials,
            void_pressure,
        } => Box::new(multi::MultiDeck {
            materials,
            void_pressure: *void_pressure,
        }),
    }
}

/// A module's deck section, before the module is built.
pub trait ModuleDeck {
    /// The section with the files it names replaced by their contents, so that the
    /// resolved deck (and a checkpoint) records the parameters the run used; `None` when
    /// it names no file. The refusal names the field and the file's problem.
    fn loaded(&self) -> Result<Option<PhysicsDeck>, Refusal> {
        Ok(None)
    }

    /// Refuses parameters the module cannot run with, by their path from `physics`.
    fn validate(&self) -> Result<(), Refusal>;

    /// Refuses a state of the deck (`field` is its path) that the module cannot start
    /// from: its material and pressure. Density and velocity are checked by the caller,
    /// the same for every module.
    fn validate_state(&self, state: &StateDeck, field: &str) -> Result<(), Refusal>;

    /// The stiffened gases of a module whose materials are gases, by name (a problem set
    /// up for a gas, the isentropic vortex, needs their gamma); `None` for other modules.
    fn gases(&self) -> Option<&BTreeMap<String, StiffenedGas>> {
        None
    }

    /// The materials the `material` plot field numbers, in its order, for a module that
    /// has that field (default: none).
    fn material_names(&self) -> Option<Vec<String>> {
        None
    }

    /// Whether states may name [`VOID`], the absence of any material (default: no).
    fn has_void(&self) -> bool {
        false
    }

    /// Whether the module has `Pulse` faces, moving walls (default: yes; the module's
    /// [`Module::moving_wall`] gives them).
    fn has_moving_walls(&self) -> bool {
        true
    }

    /// Whether the module has `Inflow` faces (default: yes).
    fn has_inflow(&self) -> bool {
        true
    }

    /// The module of a validated section in `dim` dimensions. Cheap (no data): validation
    /// builds one to read its plot fields and criteria, the run another.
    fn build(&self, dim: usize) -> Box<dyn Module>;
}

/// A built module, as problem setups and the run use it. `Any`, so that a module's file
/// can offer its own type back (`solid()`) to tests that read its parameters.
pub trait Module: Any + Send + Sync {
    /// The module as the framework steps it.
    fn module(&self) -> &dyn PhysicsModule;

    /// The map from primitive states of material `material` (a validated name) to
    /// conserved states.
    fn converter(&self, material: &str) -> Converter;

    /// The boundary condition of an `Inflow` face: the listed states (validated),
    /// interpolated in time as the module's variables require.
    fn inflow(&self, points: &[TimedState]) -> BoundaryCondition;

    /// The condition of a `Pulse` face: a wall whose velocity along the axis at time t
    /// is `wall(t)` until it returns `None` (then zero gradient); `None` for a module
    /// without moving walls, whose validation refuses the face.
    fn moving_wall(&self, wall: WallVelocity) -> Option<BoundaryCondition> {
        let _ = wall;
        None
    }

    /// The initial state of a `Regions` initial condition, for a module that places
    /// its materials its own way (level sets); `None`, the default, paints each point
    /// with the converted state of the topmost region holding it.
    fn paint_regions(&self, background: &StateDeck, regions: &[(Shape, StateDeck)]) -> Option<InitialState> {
        let _ = (background, regions);
        None
    }

    /// The pressure of material `material` at density `rho` and temperature
    /// `temperature`, for states that give a temperature; `None` (the default) for a
    /// module without a caloric EOS, whose validation refuses such states.
    fn pressure_at_temperature(&self, material: &str, rho: f64, temperature: f64) -> Option<f64> {
        let _ = (material, rho, temperature);
        None
    }
}

/// A wall's velocity along its axis at a time; `None` once it has gone.
pub type WallVelocity = Arc<dyn Fn(f64) -> Option<f64> + Send + Sync>;

/// The moving wall of a module whose state holds density (component 0), the momenta
/// (1..=dim) and the total energy (dim + 1), the Euler and solid modules: the mirrored
/// ghost state's normal velocity -u becomes 2 U - u, so the face moves at U, its
/// kinetic energy changed with it (Toro's moving reflecting boundary, sec. 6.3.3 of
/// "Riemann Solvers and Numerical Methods for Fluid Dynamics").
pub fn piston(dim: usize, wall: WallVelocity) -> BoundaryCondition {
    piston_of_blocks(dim, wall, vec![0])
}

/// [`piston`] for a state made of several such blocks, each starting at one of
/// `firsts` (the materials of the multi-material module); a block without positive
/// density (no state to move) is left as mirrored.
pub fn piston_of_blocks(dim: usize, wall: WallVelocity, firsts: Vec<usize>) -> BoundaryCondition {
    BoundaryCondition::Moving(Arc::new(move |t, d, state| {
        let Some(velocity) = wall(t) else {
            return false;
        };
        for &first in &firsts {
            let block = &mut state[first..];
            let rho = block[0];
            if !(rho > 0.0 && rho.is_finite()) {
                continue;
            }
            let momentum = block[1 + d];
            let moved = momentum + 2.0 * velocity * rho;
            block[1 + d] = moved;
            block[dim + 1] += 0.5 * (moved * moved - momentum * momentum) / rho;
        }
        true
    }))
}

/// Primitive to conserved state of one material.
pub type Converter = Arc<dyn Fn(&Primitive) -> Vec<f64> + Send + Sync>;

/// The primitive variables of a deck's (validated) state, the input of every
/// [`Converter`]: a state given by its temperature takes the pressure of that
/// temperature from the module.
pub fn primitive(physics: &dyn Module, s: &StateDeck) -> Primitive {
    let mut velocity = [0.0; 3];
    velocity[..s.velocity.len()].copy_from_slice(&s.velocity);
    let p = match (s.pressure, s.temperature) {
        (Some(p), _) => p,
        (None, Some(t)) => physics
            .pressure_at_temperature(&s.material, s.density, t)
            .expect("validated: a state gives a temperature only to a module with a caloric EOS"),
        (None, None) => panic!("validated: a state gives its pressure or its temperature"),
    };
    Primitive {
        rho: s.density,
        velocity,
        p,
    }
}
