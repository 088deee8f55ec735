//! Physics modules for the `amr` framework. Each module implements
//! [`amr::physics::PhysicsModule`]; the material library is shared by the solvers.

pub mod euler;
pub mod line_sweep;
pub mod materials;
pub mod multi;
pub mod solid;
