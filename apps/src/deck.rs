//! Input decks: the RON schema, loading with overrides, and physical validation.
//!
//! Every struct denies unknown fields, so a typo is an error rather than a silently
//! ignored setting. Loading reports file, line and column; validation reports the dotted
//! path of the offending field and why its value is refused.

use crate::overrides::apply_override;
use crate::ron_text::field_line;
use amr::tagging::NamedCriterion;
use physics::euler::eos::StiffenedGas;
use physics::materials::Material;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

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
    /// Conservative linear with MC slopes, one limiter for all components of a cell.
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
    /// 1000000).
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
    Solid { material: MaterialDeck },
}

/// The material of a solid: `"copper"` or `"path/to/file.ron"` (a material file, or
/// the name of one in `inputs/materials/` or `$AMR_MATERIALS`), or the parameters
/// themselves, `(name: "cu", eos: MieGruneisen((rho0: 8930.0, ...)), ...)` (the
/// material-file schema, with newtype variants in double parentheses). Loading a deck
/// replaces a file by its contents, so the resolved deck (and a checkpoint) records
/// the parameters the run used.
#[derive(Clone, Debug, PartialEq)]
pub enum MaterialDeck {
    File(String),
    Inline(Box<Material>),
}

impl Serialize for MaterialDeck {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            MaterialDeck::File(name) => serializer.serialize_str(name),
            MaterialDeck::Inline(material) => material.serialize(serializer),
        }
    }
}

impl<'de> Deserialize<'de> for MaterialDeck {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Either;
        impl<'de> serde::de::Visitor<'de> for Either {
            type Value = MaterialDeck;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a material file name in quotes, or a material's parameters `(name: ..., eos: ...)`")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<MaterialDeck, E> {
                Ok(MaterialDeck::File(v.to_string()))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<MaterialDeck, A::Error> {
                let material = Material::deserialize(serde::de::value::MapAccessDeserializer::new(map))?;
                Ok(MaterialDeck::Inline(Box::new(material)))
            }
        }
        deserializer.deserialize_any(Either)
    }
}

/// A primitive state of one material.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateDeck {
    pub material: String,
    pub density: f64,
    /// One component per axis of the problem.
    pub velocity: Vec<f64>,
    pub pressure: f64,
}

/// Initial conditions (the problem setups of [`crate::problems`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum InitialDeck {
    /// A background state with regions painted over it, later regions on top.
    Regions {
        background: StateDeck,
        regions: Vec<RegionDeck>,
    },
    /// density = base + amplitude g(theta) in uniform velocity and pressure: an exact
    /// solution that only translates, for orders of accuracy. The phase theta runs from 0
    /// to 2 pi once over the domain along `axis`, or, with `wave_numbers` instead, is
    /// `2 pi sum_d k_d (x_d - lo_d) / L_d` (periodic on the domain at an angle to the
    /// grid, as in `PlaneWave`, so that every sweep sees the wave); give one of the two.
    EntropyWave {
        base: StateDeck,
        amplitude: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        axis: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        wave_numbers: Option<Vec<i64>>,
        /// The shape g (default: `Sine`, the original wave).
        #[serde(default)]
        profile: WaveProfile,
    },
    /// Shu's isentropic vortex (2-D, one ideal gas; Shu, "Essentially non-oscillatory
    /// and weighted essentially non-oscillatory schemes for hyperbolic conservation
    /// laws", NASA CR-97-206253, 1997): on the uniform `base` state, at (x', y') from
    /// `center` (the nearest periodic image on periodic axes), r^2 = x'^2 + y'^2, the
    /// velocity gains strength / (2 pi) e^((1 - r^2) / 2) (-y', x') and the temperature
    /// T = p / rho falls by (gamma - 1) strength^2 / (8 gamma pi^2) e^(1 - r^2) at the base
    /// entropy (rho and p follow T isentropically). The pressure gradient balances the
    /// swirl, so the exact solution is the vortex carried along by the base velocity: a
    /// smooth, genuinely 2-D nonlinear test. The core radius is 1 length unit.
    IsentropicVortex {
        base: StateDeck,
        center: Vec<f64>,
        strength: f64,
    },
    /// A periodic shear layer (2-D): `inner` state for |y - centre| < width / 2 moving
    /// at +speed along x, `outer` at -speed, with tanh profiles of thickness `thickness`
    /// and a transverse velocity perturbation of amplitude `perturbation`.
    ShearLayer {
        inner: StateDeck,
        outer: StateDeck,
        speed: f64,
        width: f64,
        thickness: f64,
        perturbation: f64,
    },
    /// A sinusoidal plane wave in velocity on a uniform state, periodic on the domain:
    /// velocity = base + `velocity` sin(2 pi sum_d k_d (x_d - lo_d) / L_d) with integer
    /// wave numbers `k_d` per axis, so the wave may run at any angle a periodic box
    /// admits (normal along (k_x / L_x, k_y / L_y, ...)); `velocity` along that normal
    /// makes a longitudinal wave, across it a shear wave.
    PlaneWave {
        base: StateDeck,
        wave_numbers: Vec<i64>,
        velocity: Vec<f64>,
    },
    /// Another initial condition with a smooth random velocity perturbation added (at
    /// the same density and specific internal energy): `modes` Fourier modes with
    /// random integer wave numbers up to `max_wave_number` per axis, phases and
    /// directions, of root-mean-square speed `amplitude`. Periodic on the domain and a
    /// function of position only, so every level and every run with the same `seed`
    /// sees the same field.
    Perturbed {
        initial: Box<InitialDeck>,
        amplitude: f64,
        seed: u64,
        /// How many Fourier modes (default: 16).
        #[serde(default = "default_noise_modes")]
        modes: usize,
        /// Largest wave number per axis (default: 8).
        #[serde(default = "default_noise_wave_number")]
        max_wave_number: i64,
    },
}

/// The shape g(theta) of an [`InitialDeck::EntropyWave`] over one period of its phase,
/// 0 <= theta < 2 pi.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum WaveProfile {
    /// sin(theta).
    #[default]
    Sine,
    /// The test of Henrick, Aslam & Powers (J. Comput. Phys. 207, 2005) for WENO at
    /// critical points: sin(pi s - sin(pi s) / pi) with s = theta / pi - 1, which is their
    /// u0(s) on [-1, 1] when the domain is [-1, 1]. Its critical points have g' = 0 and
    /// g'' != 0, where WENO-JS weights stray from the linear ones and the order drops;
    /// WENO-Z keeps fifth order there (Borges, Carmona, Costa & Don, J. Comput. Phys. 227,
    /// 2008).
    Henrick,
}

impl WaveProfile {
    /// g(theta), for any real theta (g has period 2 pi).
    pub fn at(self, theta: f64) -> f64 {
        match self {
            WaveProfile::Sine => theta.sin(),
            WaveProfile::Henrick => {
                let s = theta - std::f64::consts::PI;
                (s - s.sin() / std::f64::consts::PI).sin()
            }
        }
    }
}

fn default_noise_modes() -> usize {
    16
}

fn default_noise_wave_number() -> i64 {
    8
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionDeck {
    pub shape: ShapeDeck,
    pub state: StateDeck,
}

/// Where a region lies.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ShapeDeck {
    /// Every point with coordinate `axis` above `above`.
    HalfSpace { axis: usize, above: f64 },
    /// A ball (a disc in 2-D, an interval in 1-D).
    Sphere { center: Vec<f64>, radius: f64 },
    /// An axis-aligned box.
    Box { lo: Vec<f64>, hi: Vec<f64> },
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

/// Why a deck was refused.
#[derive(Debug, thiserror::Error)]
pub enum DeckError {
    #[error("{}: cannot read the deck: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{}:{line}:{column}: {message}", path.display())]
    Syntax {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{}: override `{key}`: {reason}", path.display())]
    Override { path: PathBuf, key: String, reason: String },
    /// `line` is where the deck writes the field, when it can be told.
    #[error("{}{}: `{field}` {reason}", path.display(), line.map_or(String::new(), |l| format!(":{l}")))]
    Invalid {
        path: PathBuf,
        line: Option<usize>,
        field: String,
        reason: String,
    },
}

/// Reads `path`, applies `KEY=VALUE` overrides in order, parses and validates.
/// Returns the deck and the resolved deck text (after overrides, with defaults filled).
pub fn load_deck(path: &Path, overrides: &[String]) -> Result<(Deck, String), DeckError> {
    let text = std::fs::read_to_string(path).map_err(|source| DeckError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_deck(&text, path, overrides)
}

/// Like [`load_deck`] on text already in memory (`path` names it in messages).
pub fn parse_deck(text: &str, path: &Path, overrides: &[String]) -> Result<(Deck, String), DeckError> {
    let mut text = text.to_string();
    parse_text(&text).map_err(|e| syntax_error(path, &e))?;
    for item in overrides {
        let (key, value) = item.split_once('=').ok_or_else(|| DeckError::Override {
            path: path.to_path_buf(),
            key: item.clone(),
            reason: "expected KEY=VALUE".into(),
        })?;
        let override_error = |reason: String| DeckError::Override {
            path: path.to_path_buf(),
            key: key.to_string(),
            reason,
        };
        let replaced = apply_override(&text, key, value).map_err(override_error)?;
        text = match parse_text(&replaced) {
            Ok(_) => replaced,
            Err(first) => {
                // A bare word for a string field: retry quoted, keep the first error.
                let quoted = apply_override(&text, key, &format!("{value:?}")).map_err(override_error)?;
                match parse_text(&quoted) {
                    Ok(_) if !value.starts_with('"') => quoted,
                    _ => return Err(override_error(first.code.to_string())),
                }
            }
        };
    }
    let mut deck = parse_text(&text).map_err(|e| syntax_error(path, &e))?;
    let invalid = |field: String, reason: String| DeckError::Invalid {
        path: path.to_path_buf(),
        line: field_line(&text, &field),
        field,
        reason,
    };
    resolve_material(&mut deck).map_err(|reason| invalid("physics.material".into(), reason))?;
    crate::validate::validate(&deck).map_err(|r| invalid(r.field, r.reason))?;
    let resolved = ron_options()
        .to_string_pretty(&deck, ron::ser::PrettyConfig::default())
        .expect("a parsed deck serialises");
    Ok((deck, resolved))
}

/// Replaces a solid's material file by the material it holds (see [`MaterialDeck`]);
/// the error names the material file, line and field.
fn resolve_material(deck: &mut Deck) -> Result<(), String> {
    if let PhysicsDeck::Solid { material } = &mut deck.physics {
        if let MaterialDeck::File(name) = material {
            let loaded = crate::materials_cli::find_material(name)?;
            *material = MaterialDeck::Inline(Box::new(loaded));
        }
    }
    Ok(())
}

/// Decks may write an optional value bare (`fixed_dt: 1e-3`) or as `Some(1e-3)`.
fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

fn parse_text(text: &str) -> Result<Deck, ron::error::SpannedError> {
    ron_options().from_str(text)
}

fn syntax_error(path: &Path, e: &ron::error::SpannedError) -> DeckError {
    DeckError::Syntax {
        path: path.to_path_buf(),
        line: e.span.start.line,
        column: e.span.start.col,
        message: e.code.to_string(),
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

#[cfg(test)]
mod tests {
    use super::{load_deck, parse_deck, DeckError, InitialDeck, WaveProfile};
    use std::path::{Path, PathBuf};

    fn verification_deck(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../inputs/verification")
            .join(name)
    }

    /// The smooth-problem decks load, their resolved text (what outputs and checkpoints
    /// record) loads back to the same deck, and a deck written before `profile` and
    /// `wave_numbers` existed still means the sine wave along its axis.
    #[test]
    fn smooth_problem_decks_load_and_round_trip() {
        for name in ["entropy_wave.ron", "henrick_advection.ron", "isentropic_vortex.ron"] {
            let path = verification_deck(name);
            let (deck, resolved) = load_deck(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
            let (again, _) = parse_deck(&resolved, &path, &[]).unwrap_or_else(|e| panic!("{e}\n{resolved}"));
            assert_eq!(again, deck, "{name}");
        }
        let (deck, _) = load_deck(&verification_deck("entropy_wave.ron"), &[]).unwrap();
        assert!(matches!(
            deck.initial,
            InitialDeck::EntropyWave {
                axis: Some(0),
                wave_numbers: None,
                profile: WaveProfile::Sine,
                ..
            }
        ));
    }

    /// Each smooth problem refuses, by field, the settings it cannot set up.
    #[test]
    fn smooth_problems_refuse_what_they_cannot_set_up() {
        let cases = [
            (
                "isentropic_vortex.ron",
                "strength: 5.0",
                "strength: 20.0",
                "initial.strength",
            ),
            (
                "isentropic_vortex.ron",
                "center: [5.0, 5.0]",
                "center: [5.0]",
                "initial.center",
            ),
            (
                "isentropic_vortex.ron",
                "(gamma: 1.4)",
                "(gamma: 1.4, p_inf: 0.5)",
                "initial.base.material",
            ),
            (
                "henrick_advection.ron",
                "wave_numbers: [1, 1]",
                "wave_numbers: [0, 0]",
                "initial.wave_numbers",
            ),
            (
                "henrick_advection.ron",
                "wave_numbers: [1, 1]",
                "wave_numbers: [1, 1], axis: 0",
                "initial",
            ),
            ("henrick_advection.ron", "wave_numbers: [1, 1],", "", "initial"),
            ("entropy_wave.ron", "axis: 0", "axis: 1", "initial.axis"),
        ];
        for (name, from, to, want) in cases {
            let path = verification_deck(name);
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(text.contains(from), "{name} has no `{from}`");
            match parse_deck(&text.replace(from, to), &path, &[]) {
                Err(DeckError::Invalid { field, .. }) => assert_eq!(field, want, "{name}: `{to}`"),
                other => panic!("{name} with `{to}`: expected a refusal of {want}, got {other:?}"),
            }
        }
    }
}
