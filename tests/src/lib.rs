pub mod elastoplastic;
pub mod exact_riemann;
pub mod harness;
