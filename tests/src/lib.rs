pub mod elastoplastic;
pub mod exact_riemann;
pub mod harness;
pub mod heat;
pub mod hot_spot;
pub mod thermal_explosion;
