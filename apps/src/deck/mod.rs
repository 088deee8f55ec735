//! Input decks: the RON schema, loading with overrides, and physical validation.
//!
//! Every struct denies unknown fields, so a typo is an error rather than a silently
//! ignored setting. Loading reports file, line and column; validation reports the dotted
//! path of the offending field and why its value is refused.
//!
//! One file per job: the schema of the sections (here), the initial conditions
//! (`initial`), and reading a deck: overrides, parsing, the material file, validation
//! (`load`).

use amr::tagging::NamedCriterion;
use physics::euler::eos::StiffenedGas;
use physics::materials::thermal::SpecificHeat;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

mod initial;
mod load;
#[cfg(test)]
mod tests;

pub use crate::modules::MaterialDeck;
pub use crate::shapes::{Pixels, ShapeDeck};
pub use initial::{InitialDeck, RegionDeck, WaveProfile};
pub(crate) use load::{apply_overrides, ron_options, syntax_error};
pub use load::{load_deck, parse_deck, DeckError};

/// A whole input deck.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Deck {
    /// A short description, copied into the outputs (default: empty).
    #[serde(default)]
    pub title: String,
    pub geometry: GeometryDeck,
    pub boundaries: BoundariesDeck,
    /// Patch layout and refinement (default: every field's default, one level).
    #[serde(default)]
    pub amr: AmrDeck,
    pub time: TimeDeck,
    pub physics: PhysicsDeck,
    pub initial: InitialDeck,
    /// Where and how often output is written (default: every field's default).
    #[serde(default)]
    pub output: OutputDeck,
}

/// The domain: cells and physical extent per axis (1 to 3 axes).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryDeck {
    pub cells: Vec<i64>,
    pub prob_lo: Vec<f64>,
    pub prob_hi: Vec<f64>,
}

/// Boundary conditions per axis; `y` and `z` only where the problem has those axes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundariesDeck {
    pub x: AxisBoundaries,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<AxisBoundaries>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<AxisBoundaries>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisBoundaries {
    pub lo: BoundaryDeck,
    pub hi: BoundaryDeck,
}

/// One face of the domain.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum BoundaryDeck {
    Outflow,
    Reflecting,
    Periodic,
    /// A prescribed inflow state, piecewise linear in time between the listed points
    /// (primitive variables are interpolated) and constant outside them.
    Inflow(Vec<TimedState>),
    /// The shock-pulse boundary of the paper's sec. 3.1: a wall that pushes into the
    /// domain at the particle velocity `velocity` (m/s, positive into the domain) for
    /// `duration`, then stands still for `hold` (default 0), then lets go (zero gradient).
    Pulse {
        velocity: f64,
        duration: f64,
        #[serde(default)]
        hold: f64,
    },
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimedState {
    pub time: f64,
    pub state: StateDeck,
}

/// Patch layout and refinement, by AMReX's `amr.*` names. `blocking_factor`,
/// `ref_ratio`, `n_error_buf`, `grid_eff` and `n_proper` default to AMReX's values;
/// `regrid_int` does not (AMReX regrids only when asked), and AMReX's `max_grid_size`
/// has varied with its version and the dimension (32 to 128).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AmrDeck {
    /// Largest patch extent along any axis, in cells of the patch's level (default: 64).
    #[serde(default = "default_max_grid_size")]
    pub max_grid_size: i64,
    /// Patch corners and sizes are multiples of this many cells where possible
    /// (default: 8).
    #[serde(default = "default_blocking_factor")]
    pub blocking_factor: i64,
    /// Finest level allowed; 0 runs on one level (default: 0).
    #[serde(default)]
    pub max_level: usize,
    /// Refinement ratio (2 or 4) from each level to the next; the last entry repeats
    /// (default: `[2]`).
    #[serde(default = "default_ref_ratio")]
    pub ref_ratio: Vec<i64>,
    /// Regrid the levels above each level every this many steps of that level
    /// (default: 2); without subcycling only level 0's steps count.
    #[serde(default = "default_regrid_int")]
    pub regrid_int: u64,
    /// Cells of buffer around every tagged cell (default: 1).
    #[serde(default = "default_n_error_buf")]
    pub n_error_buf: i64,
    /// Smallest fraction of tagged cells in a new patch (Berger-Rigoutsos; default:
    /// 0.7).
    #[serde(default = "default_grid_eff")]
    pub grid_eff: f64,
    /// Coarse cells between a fine level's edge and the coarser level's edge
    /// (default: 1).
    #[serde(default = "default_n_proper")]
    pub n_proper: i64,
    /// Berger-Oliger subcycling in time; `false` takes one dt for all levels
    /// (default: `true`).
    #[serde(default = "default_true")]
    pub subcycling: bool,
    /// Refinement criteria: any tags a cell of level l for level l + 1 (default: none).
    #[serde(default)]
    pub criteria: Vec<NamedCriterion>,
    /// Write each criterion's tags into plotfiles as fields `tag_<name>` (default:
    /// `false`).
    #[serde(default)]
    pub plot_tags: bool,
    /// Coarse-to-fine interpolation of every component, `ConservativeLinear` or
    /// `PiecewiseConstant` (default: absent, the physics module's choice per component).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interpolation: Option<Interpolation>,
}

/// Coarse-to-fine interpolation, as a deck names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Interpolation {
    /// Conservative linear with MC slopes, one limiter for all components of a cell
    /// (whatever groups the module limits its components in).
    ConservativeLinear,
    /// Every fine cell takes its coarse cell's value.
    PiecewiseConstant,
}

fn default_max_grid_size() -> i64 {
    64
}

fn default_blocking_factor() -> i64 {
    8
}

fn default_ref_ratio() -> Vec<i64> {
    vec![2]
}

fn default_regrid_int() -> u64 {
    2
}

fn default_n_error_buf() -> i64 {
    1
}

fn default_grid_eff() -> f64 {
    0.7
}

fn default_n_proper() -> i64 {
    1
}

impl Default for AmrDeck {
    fn default() -> Self {
        AmrDeck {
            max_grid_size: default_max_grid_size(),
            blocking_factor: default_blocking_factor(),
            max_level: 0,
            ref_ratio: default_ref_ratio(),
            regrid_int: default_regrid_int(),
            n_error_buf: default_n_error_buf(),
            grid_eff: default_grid_eff(),
            n_proper: default_n_proper(),
            subcycling: true,
            criteria: Vec::new(),
            plot_tags: false,
            interpolation: None,
        }
    }
}

impl AmrDeck {
    /// The ratio from level `l` to `l + 1`.
    pub fn ratio(&self, l: usize) -> i64 {
        self.ref_ratio.get(l).or(self.ref_ratio.last()).copied().unwrap_or(2)
    }
}

/// Time stepping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeDeck {
    pub final_time: f64,
    /// The step's fraction of the stable one (default: 0.5).
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// Stop after this many level-0 steps even if `final_time` is not reached (default:
    /// 1000000); 0 writes the initial state (plotfile, summary) and takes no step.
    #[serde(default = "default_max_steps")]
    pub max_steps: u64,
    /// A fixed step instead of the CFL one (convergence studies); the run checks it
    /// against the CFL limit and refuses one that is unstable (default: absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fixed_dt: Option<f64>,
}

fn default_cfl() -> f64 {
    0.5
}

fn default_max_steps() -> u64 {
    1_000_000
}

/// The physics module and its parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum PhysicsDeck {
    /// Compressible flow of one or more stiffened-gas materials, by name.
    Euler { materials: BTreeMap<String, StiffenedGas> },
    /// Elastoplastic solid dynamics of one material (`physics::solid`). States name
    /// the material by its `name`.
    Solid {
        material: MaterialDeck,
        /// Tarver's chemistry, for a material with `reaction` kinetics: written
        /// `reaction: ()` or with its parameters (default: absent, inert, as the
        /// paper's sec. 3.1 runs). The state then carries the four species.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        reaction: Option<ReactionDeck>,
        /// The isochoric specific heat instead of the material's: `Constant(2359.0)`
        /// (the paper's MD-consistent value) or `Debye(...)` (eqs. S2.12-S2.13, the
        /// parameters of `hmx.ron`) (default: absent, the material file's model).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        specific_heat: Option<SpecificHeat>,
        /// Heat conduction `chi lap T` (eq. S1.3) with the material's conductivity,
        /// mixed by mass fraction when reacting (default: `false`).
        #[serde(default, skip_serializing_if = "is_false")]
        conduction: bool,
    },
    /// Several materials with sharp interfaces (`physics::multi`): level sets and the
    /// Riemann ghost-fluid method. `void_pressure` (default 0) is the pressure of void
    /// and the least pressure two materials in contact keep before they separate.
    MultiMaterial {
        materials: Vec<MaterialEntry>,
        #[serde(default)]
        void_pressure: f64,
    },
}

/// One material of a `MultiMaterial` deck: its name (states name it) and its model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialEntry {
    pub name: String,
    pub model: PhaseDeck,
}

/// The model of a material of a `MultiMaterial` deck.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum PhaseDeck {
    /// A stiffened gas (ideal when `p_inf` is 0, the default).
    Gas {
        gamma: f64,
        #[serde(default)]
        p_inf: f64,
    },
    /// An elastoplastic solid of the material library, by file or inline (as in the
    /// `Solid` module's `material`), with the `Solid` module's `reaction`,
    /// `specific_heat` and `conduction` switches (default: inert, the material file's
    /// specific heat, no conduction). Heat conducts within the material only: its
    /// interfaces are adiabatic (`physics::multi`).
    Solid {
        material: MaterialDeck,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        reaction: Option<ReactionDeck>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        specific_heat: Option<SpecificHeat>,
        #[serde(default, skip_serializing_if = "is_false")]
        conduction: bool,
    },
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// The chemistry of a reacting solid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReactionDeck {
    /// Cells colder than this skip the chemistry, K (default: 400, where Tarver's
    /// fastest step has a rate of 2.3e-8 /s; see `physics::solid::reaction`).
    #[serde(default = "default_threshold_temperature")]
    pub threshold_temperature: f64,
}

fn default_threshold_temperature() -> f64 {
    physics::solid::reaction::DEFAULT_THRESHOLD_TEMPERATURE
}

/// A primitive state of one material.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateDeck {
    pub material: String,
    pub density: f64,
    /// One component per axis of the problem.
    pub velocity: Vec<f64>,
    /// Pa; give this or `temperature`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure: Option<f64>,
    /// K, instead of `pressure`, for a module whose materials have a caloric EOS (the
    /// solid: the energy of that temperature at this density, with no athermal
    /// elastic or plastic energy).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temperature: Option<f64>,
}

/// Where and how often output is written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputDeck {
    /// The output directory, unless `amr run --out` names one (default: `"out"`).
    #[serde(default = "default_out_dir")]
    pub dir: PathBuf,
    /// A plotfile every this many level-0 steps (default: absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plot_every_steps: Option<u64>,
    /// A plotfile every this much simulated time (the run steps exactly onto it)
    /// (default: absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plot_every_time: Option<f64>,
    /// Write the initial state as a plotfile (default: `true`).
    #[serde(default = "default_true")]
    pub plot_initial: bool,
    /// A checkpoint (`chkNNNNN.h5`) every this many level-0 steps (default: absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint_every_steps: Option<u64>,
    /// A checkpoint at the first step that passes each multiple of this simulated time
    /// (default: absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint_every_time: Option<f64>,
    /// A checkpoint at the first step after this much wall-clock time since the last
    /// (default: absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint_every_seconds: Option<f64>,
    /// How many of the newest checkpoints to keep (older ones are deleted) (default: 3).
    #[serde(default = "default_checkpoint_keep")]
    pub checkpoint_keep: usize,
}

fn default_checkpoint_keep() -> usize {
    3
}

impl OutputDeck {
    /// Whether the deck asks for checkpoints at all.
    pub fn checkpoints(&self) -> bool {
        self.checkpoint_every_steps.is_some()
            || self.checkpoint_every_time.is_some()
            || self.checkpoint_every_seconds.is_some()
    }
}

fn default_out_dir() -> PathBuf {
    PathBuf::from("out")
}

fn default_true() -> bool {
    true
}

impl Default for OutputDeck {
    fn default() -> Self {
        OutputDeck {
            dir: default_out_dir(),
            plot_every_steps: None,
            plot_every_time: None,
            plot_initial: true,
            checkpoint_every_steps: None,
            checkpoint_every_time: None,
            checkpoint_every_seconds: None,
            checkpoint_keep: default_checkpoint_keep(),
        }
    }
}

impl Deck {
    /// Number of axes of the problem.
    pub fn dim(&self) -> usize {
        self.geometry.cells.len()
    }

    /// The boundaries of axis `d`, if the deck gives them.
    pub fn axis_boundaries(&self, d: usize) -> Option<&AxisBoundaries> {
        match d {
            0 => Some(&self.boundaries.x),
            1 => self.boundaries.y.as_ref(),
            _ => self.boundaries.z.as_ref(),
        }
    }
}
