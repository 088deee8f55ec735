//! The `amr` program: input decks, problem setups, the run driver and post-processing.

pub mod compare;
pub mod composite;
pub mod curves;
pub mod deck;
pub mod failure;
pub mod image;
pub mod materials_cli;
pub mod modules;
pub mod overrides;
pub mod postprocess;
pub mod problems;
pub mod progress;
pub mod pyrometry;
pub mod ron_text;
pub mod run;
pub mod series;
pub mod shapes;
pub mod study;
pub mod summary;
pub mod totals;
pub mod validate;
