//! Test support: a minimal physics module ([`advection`]) and a driver for it.

pub mod advection;
