//! `amr`: a physics-agnostic block-structured adaptive-mesh-refinement framework.
//!
//! Layers, bottom up: [`geometry`] (index boxes, physical domain), [`patch`] (data on a
//! box with ghost cells), [`comm`] (the one communication layer between ranks), [`boxops`] (box algebra, splitting regions into patches),
//! [`exchange`] (same-level ghost fill), [`boundary`] (physical boundaries), [`level`],
//! [`integrator`] (SSP-RK3), [`tagging`] and [`cluster`] (refinement criteria and
//! Berger-Rigoutsos regridding), [`interpolate`], [`coarse_fine`] and [`flux_register`]
//! (coarse-fine transfer and refluxing), [`hierarchy`] (levels and Berger-Oliger time
//! stepping), [`plotfile`] (AMReX-layout output and its reader). Physics enters only
//! through the [`physics::PhysicsModule`] trait, which [`operators`] lets a module
//! assemble from a base and operators.

pub mod boundary;
pub mod boxops;
pub mod checkpoint;
pub mod cluster;
pub mod coarse_fine;
pub mod comm;
pub mod component;
pub mod exchange;
pub mod flux_register;
pub mod geometry;
pub mod hierarchy;
pub mod integrator;
pub mod interpolate;
pub mod level;
pub mod operators;
pub mod patch;
pub mod physics;
pub mod plotfile;
pub mod rng;
pub mod tagging;
pub mod timers;

pub use geometry::{Geometry, IndexBox, IntVect};
