//! The initial conditions a deck can ask for (set up by [`crate::problems`]).

use super::StateDeck;
use crate::shapes::ShapeDeck;
use serde::{Deserialize, Serialize};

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
    /// A Gaussian hot spot: the `base` state (which gives its `temperature`) with the
    /// temperature raised by `amplitude` e^(-r^2 / width^2) at distance r from `center`
    /// (the nearest periodic image on periodic axes), at the base density and velocity.
    /// Smooth, and the heat equation's exact solution from it is a Gaussian that
    /// widens (`width^2 + 4 D t`), so it measures conduction's order of accuracy; a
    /// hot spot with a smooth edge for ignition studies.
    GaussianHotSpot {
        base: StateDeck,
        center: Vec<f64>,
        width: f64,
        amplitude: f64,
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

impl InitialDeck {
    /// The region shapes, in order (those of the initial condition a perturbation wraps
    /// too).
    pub fn shapes_mut(&mut self) -> Vec<&mut ShapeDeck> {
        match self {
            InitialDeck::Regions { regions, .. } => regions.iter_mut().map(|r| &mut r.shape).collect(),
            InitialDeck::Perturbed { initial, .. } => initial.shapes_mut(),
            _ => Vec::new(),
        }
    }
}
