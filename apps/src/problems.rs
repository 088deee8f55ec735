//! Problem setups: turn a deck into the geometry, physics module, boundary conditions
//! and initial data of a run. The module comes from [`modules::of`] and supplies the
//! conversions (a material's primitive states to conserved ones, inflow faces); this
//! file decides what goes where, the same for every module.

use crate::deck::{BoundaryDeck, Deck, InitialDeck, StateDeck};
use crate::modules::{self, primitive, Module};
use crate::shapes::Shape;
use amr::boundary::{Boundaries, BoundaryCondition};
use amr::level::Level;
use amr::physics::PhysicsModule;
use amr::Geometry;
use physics::euler::Primitive;
use rayon::prelude::*;
use std::path::Path;
use std::sync::Arc;

/// The conserved state at a point.
pub type InitialState = Arc<dyn Fn([f64; 3]) -> Vec<f64> + Send + Sync>;

/// Everything a run needs from the deck besides numerical parameters.
pub struct Setup {
    pub geometry: Geometry,
    /// The module the deck's `physics` section names ([`modules::of`]).
    pub physics: Box<dyn Module>,
    pub boundaries: Boundaries,
    pub initial: InitialState,
}

/// Builds the setup of a validated deck (whose solid material has been loaded).
pub fn setup(deck: &Deck) -> Setup {
    let dim = deck.dim();
    let physics = modules::of(&deck.physics).build(dim);
    let mut cells = [1; 3];
    let mut lo = [0.0; 3];
    let mut hi = [1.0; 3];
    let mut periodic = [false; 3];
    for d in 0..dim {
        cells[d] = deck.geometry.cells[d];
        lo[d] = deck.geometry.prob_lo[d];
        hi[d] = deck.geometry.prob_hi[d];
        periodic[d] = matches!(deck.axis_boundaries(d).map(|b| &b.lo), Some(BoundaryDeck::Periodic));
    }
    let geometry = Geometry::new(dim, cells, lo, hi, periodic);
    let mut boundaries = Boundaries::periodic();
    for d in 0..dim {
        let axis = deck.axis_boundaries(d).expect("validated: every axis has boundaries");
        boundaries.lo[d] = boundary(physics.as_ref(), &axis.lo, 1.0);
        boundaries.hi[d] = boundary(physics.as_ref(), &axis.hi, -1.0);
    }
    let initial = initial_state(deck, physics.as_ref(), &geometry);
    Setup {
        geometry,
        physics,
        boundaries,
        initial,
    }
}

fn conserved(physics: &dyn Module, s: &StateDeck) -> Vec<f64> {
    physics.converter(&s.material)(&primitive(physics, s))
}

/// The condition of a face; `into` is the direction into the domain along the axis
/// (+1 on a low face, -1 on a high one).
fn boundary(physics: &dyn Module, bc: &BoundaryDeck, into: f64) -> BoundaryCondition {
    match bc {
        BoundaryDeck::Outflow => BoundaryCondition::Outflow,
        BoundaryDeck::Reflecting => BoundaryCondition::Reflecting,
        BoundaryDeck::Periodic => BoundaryCondition::Periodic,
        BoundaryDeck::Inflow(points) => physics.inflow(points),
        &BoundaryDeck::Pulse {
            velocity,
            duration,
            hold,
        } => {
            let wall = move |t: f64| match t {
                t if t < duration => Some(into * velocity),
                t if t < duration + hold => Some(0.0),
                _ => None,
            };
            physics
                .moving_wall(Arc::new(wall))
                .expect("validated: the module has moving walls")
        }
    }
}

fn initial_state(deck: &Deck, physics: &dyn Module, geom: &Geometry) -> InitialState {
    problem_state(deck, &deck.initial, physics, geom)
}

/// The initial state `initial` describes (the deck's, or the one a perturbation wraps).
fn problem_state(deck: &Deck, initial: &InitialDeck, physics: &dyn Module, geom: &Geometry) -> InitialState {
    let dim = deck.dim();
    match initial.clone() {
        InitialDeck::Regions { background, regions } => {
            // Each shape built once (an image's distance map computed once), then
            // sampled at every point. The deck was validated, which read the images.
            let shaped: Vec<(Shape, StateDeck)> = regions
                .iter()
                .enumerate()
                .map(|(n, r)| {
                    let shape = Shape::build(&r.shape, dim, Path::new(""))
                        .unwrap_or_else(|e| panic!("initial.regions.{n}.shape: `{}` {}", e.field, e.reason));
                    (shape, r.state.clone())
                })
                .collect();
            if let Some(painted) = physics.paint_regions(&background, &shaped) {
                return painted;
            }
            let bg = conserved(physics, &background);
            let painted: Vec<(Shape, Vec<f64>)> = shaped
                .into_iter()
                .map(|(shape, state)| (shape, conserved(physics, &state)))
                .collect();
            Arc::new(move |x| {
                painted
                    .iter()
                    .rev()
                    .find(|(shape, _)| shape.inside(x))
                    .map_or_else(|| bg.clone(), |(_, u)| u.clone())
            })
        }
        InitialDeck::EntropyWave {
            base,
            amplitude,
            axis,
            wave_numbers,
            profile,
        } => {
            let to_conserved = physics.converter(&base.material);
            let w0 = primitive(physics, &base);
            // Along an axis the phase is computed as it always was, so that decks written
            // before `wave_numbers` existed give the same numbers bit for bit.
            let phase: Box<dyn Fn([f64; 3]) -> f64 + Send + Sync> = match (axis, wave_numbers) {
                (_, Some(k)) => {
                    let plane = PlanePhase::new(geom, &k);
                    Box::new(move |x| plane.at(x))
                }
                (Some(axis), None) => {
                    let (lo, len) = (geom.prob_lo[axis], geom.prob_hi[axis] - geom.prob_lo[axis]);
                    Box::new(move |x| 2.0 * std::f64::consts::PI * (x[axis] - lo) / len)
                }
                (None, None) => unreachable!("validated: an entropy wave has an axis or wave numbers"),
            };
            Arc::new(move |x| {
                let rho = w0.rho + amplitude * profile.at(phase(x));
                to_conserved(&Primitive { rho, ..w0 })
            })
        }
        InitialDeck::IsentropicVortex { base, center, strength } => {
            let to_conserved = physics.converter(&base.material);
            let section = modules::of(&deck.physics);
            let gases = section.gases().expect("validated: a vortex is a problem of gases");
            let gamma = gases[&base.material].gamma;
            let vortex = Vortex::new(geom, &center, strength, gamma, primitive(physics, &base));
            Arc::new(move |x| to_conserved(&vortex.at(x)))
        }
        InitialDeck::GaussianHotSpot {
            base,
            center,
            width,
            amplitude,
        } => {
            let period: Vec<Option<f64>> = (0..dim)
                .map(|d| geom.periodic[d].then(|| geom.prob_hi[d] - geom.prob_lo[d]))
                .collect();
            let base_temperature = base
                .temperature
                .expect("validated: a hot spot's base gives its temperature");
            // Every point converts its own temperature, so the closure owns a module
            // of its own (the deck's materials are resolved: building reads no file).
            let physics = modules::of(&deck.physics).build(dim);
            Arc::new(move |x| {
                let r2: f64 = (0..dim)
                    .map(|d| {
                        let r = x[d] - center[d];
                        let r = period[d].map_or(r, |l| r - l * (r / l).round());
                        r * r
                    })
                    .sum();
                let state = StateDeck {
                    temperature: Some(base_temperature + amplitude * (-r2 / (width * width)).exp()),
                    ..base.clone()
                };
                conserved(physics.as_ref(), &state)
            })
        }
        InitialDeck::ShearLayer {
            inner,
            outer,
            speed,
            width,
            thickness,
            perturbation,
        } => {
            let to_conserved = physics.converter(&inner.material);
            let (wi, wo) = (primitive(physics, &inner), primitive(physics, &outer));
            let (ylo, ly) = (geom.prob_lo[1], geom.prob_hi[1] - geom.prob_lo[1]);
            let (xlo, lx) = (geom.prob_lo[0], geom.prob_hi[0] - geom.prob_lo[0]);
            Arc::new(move |x| {
                let y = x[1] - ylo - 0.5 * ly;
                // s = 1 inside the layer, 0 outside, smooth over `thickness`.
                let s = 0.5 * (((0.5 * width - y.abs()) / thickness).tanh() + 1.0);
                let mix = |a: f64, b: f64| b + s * (a - b);
                let kx = 2.0 * std::f64::consts::PI * (x[0] - xlo) / lx;
                let w = Primitive {
                    rho: mix(wi.rho, wo.rho),
                    velocity: [speed * (2.0 * s - 1.0), perturbation * kx.sin(), 0.0],
                    p: mix(wi.p, wo.p),
                };
                to_conserved(&w)
            })
        }
        InitialDeck::PlaneWave {
            base,
            wave_numbers,
            velocity,
        } => {
            let to_conserved = physics.converter(&base.material);
            let w0 = primitive(physics, &base);
            let phase = PlanePhase::new(geom, &wave_numbers);
            Arc::new(move |x| {
                let s = phase.at(x).sin();
                let mut w = w0;
                for (d, v) in velocity.iter().enumerate() {
                    w.velocity[d] += v * s;
                }
                to_conserved(&w)
            })
        }
        InitialDeck::Perturbed {
            initial,
            amplitude,
            seed,
            modes,
            max_wave_number,
        } => {
            let unperturbed = problem_state(deck, &initial, physics, geom);
            let noise = VelocityNoise::new(geom, amplitude, seed, modes, max_wave_number);
            check_leading_layout(physics.module(), dim);
            Arc::new(move |x| {
                let mut u = unperturbed(x);
                add_velocity(&mut u, dim, noise.at(x));
                u
            })
        }
    }
}

/// The phase `2 pi sum_d k_d (x_d - lo_d) / L_d` of a plane wave with integer wave
/// numbers `k_d` over the domain, which makes it periodic on every axis.
#[derive(Clone)]
struct PlanePhase {
    lo: [f64; 3],
    /// `2 pi k_d / L_d`.
    k: [f64; 3],
}

impl PlanePhase {
    fn new(geom: &Geometry, wave_numbers: &[i64]) -> Self {
        let mut k = [0.0; 3];
        for (d, &n) in wave_numbers.iter().enumerate() {
            k[d] = 2.0 * std::f64::consts::PI * n as f64 / (geom.prob_hi[d] - geom.prob_lo[d]);
        }
        PlanePhase { lo: geom.prob_lo, k }
    }

    fn at(&self, x: [f64; 3]) -> f64 {
        (0..3).map(|d| self.k[d] * (x[d] - self.lo[d])).sum()
    }
}

/// Shu's isentropic vortex on a uniform ideal-gas state (see
/// [`InitialDeck::IsentropicVortex`]).
struct Vortex {
    center: [f64; 2],
    /// Domain length of each axis that is periodic (distances wrap to the nearest image
    /// there, so a vortex near a periodic edge is whole), `None` on the others.
    period: [Option<f64>; 2],
    /// Velocity amplitude `strength / (2 pi)`.
    swirl: f64,
    /// Temperature drop at the centre over e: `(gamma - 1) strength^2 / (8 gamma pi^2)`.
    cooling: f64,
    gamma: f64,
    base: Primitive,
}

impl Vortex {
    fn new(geom: &Geometry, center: &[f64], strength: f64, gamma: f64, base: Primitive) -> Self {
        let pi = std::f64::consts::PI;
        let period = [0, 1].map(|d| geom.periodic[d].then(|| geom.prob_hi[d] - geom.prob_lo[d]));
        Vortex {
            center: [center[0], center[1]],
            period,
            swirl: strength / (2.0 * pi),
            cooling: (gamma - 1.0) * strength * strength / (8.0 * gamma * pi * pi),
            gamma,
            base,
        }
    }

    fn at(&self, x: [f64; 3]) -> Primitive {
        let offset = [0, 1].map(|d| {
            let r = x[d] - self.center[d];
            self.period[d].map_or(r, |l| r - l * (r / l).round())
        });
        let r2 = offset[0] * offset[0] + offset[1] * offset[1];
        let du = self.swirl * (0.5 * (1.0 - r2)).exp();
        let t0 = self.base.p / self.base.rho;
        // T / T0 along the base isentrope: rho ~ T^(1 / (gamma - 1)), p ~ T^(gamma / (gamma - 1)).
        let ratio = 1.0 - self.cooling * (1.0 - r2).exp() / t0;
        let rho = self.base.rho * ratio.powf(1.0 / (self.gamma - 1.0));
        let mut velocity = self.base.velocity;
        velocity[0] -= du * offset[1];
        velocity[1] += du * offset[0];
        Primitive {
            rho,
            velocity,
            p: self.base.p * ratio.powf(self.gamma / (self.gamma - 1.0)),
        }
    }
}

/// A smooth random velocity field: a sum of Fourier modes, each with random integer
/// wave numbers, phase and unit direction, drawn from a seeded generator.
struct VelocityNoise {
    modes: Vec<(PlanePhase, f64, [f64; 3])>,
    /// Amplitude of each mode: `sqrt(2 / n)` times the root-mean-square speed, since
    /// each mode's mean square is half its amplitude squared.
    amplitude: f64,
}

impl VelocityNoise {
    fn new(geom: &Geometry, rms: f64, seed: u64, modes: usize, max_wave_number: i64) -> Self {
        let mut rng = amr::rng::SplitMix64(seed);
        let dim = geom.dim;
        let modes = (0..modes)
            .map(|_| {
                let mut k = vec![0i64; dim];
                while k.iter().all(|&n| n == 0) {
                    for n in k.iter_mut() {
                        *n = (rng.uniform() * (2 * max_wave_number + 1) as f64).floor() as i64 - max_wave_number;
                    }
                }
                let phase = 2.0 * std::f64::consts::PI * rng.uniform();
                let mut dir = [0.0; 3];
                for v in dir.iter_mut().take(dim) {
                    *v = 2.0 * rng.uniform() - 1.0;
                }
                let norm = dir.iter().map(|v| v * v).sum::<f64>().sqrt().max(f64::MIN_POSITIVE);
                (PlanePhase::new(geom, &k), phase, dir.map(|v| v / norm))
            })
            .collect::<Vec<_>>();
        let amplitude = rms * (2.0 / modes.len() as f64).sqrt();
        VelocityNoise { modes, amplitude }
    }

    fn at(&self, x: [f64; 3]) -> [f64; 3] {
        let mut v = [0.0; 3];
        for (phase, offset, dir) in &self.modes {
            let s = self.amplitude * (phase.at(x) + offset).sin();
            for d in 0..3 {
                v[d] += s * dir[d];
            }
        }
        v
    }
}

/// Both modules store density, the momenta and total energy first, which is all that
/// [`add_velocity`] relies on; this says so where it is relied on.
fn check_leading_layout(module: &dyn PhysicsModule, dim: usize) {
    let names: Vec<&str> = module.components().iter().map(|c| c.name.as_str()).collect();
    let mut want = vec!["density"];
    want.extend(["x_momentum", "y_momentum", "z_momentum"].iter().take(dim));
    want.push("total_energy");
    assert_eq!(
        names[..want.len()],
        want[..],
        "conserved layout the perturbation relies on"
    );
}

/// Adds velocity `dv` to a conserved state at the same density and internal energy
/// (and, in a solid, the same stress): the momenta gain `rho dv` and the total energy
/// the change of kinetic energy.
fn add_velocity(u: &mut [f64], dim: usize, dv: [f64; 3]) {
    let rho = u[0];
    let mut work = 0.0;
    for d in 0..dim {
        work += u[1 + d] * dv[d] + 0.5 * rho * dv[d] * dv[d];
        u[1 + d] += rho * dv[d];
    }
    u[dim + 1] += work;
}

/// Three-point Gauss-Legendre nodes and weights on [-1/2, 1/2]: cell averages of smooth
/// data to sixth order, and a sub-cell average of discontinuous data.
const GAUSS_NODE: f64 = 0.387_298_334_620_741_7;
const GAUSS_OUTER_WEIGHT: f64 = 5.0 / 18.0;

/// The cell average of `initial` over the cell centred at `x`, axis by axis from `axis`
/// on. Each axis is integrated as f(0) + sum w_k (f(x_k) - f(0)) (the centre node's
/// term vanishes), so data that do not vary along an axis come out bit for bit as
/// their value: a problem set up along y in 2-D gets the same numbers as in 1-D.
fn cell_average(initial: &InitialState, x: [f64; 3], dx: &[f64; 3], axis: usize, dim: usize) -> Vec<f64> {
    if axis == dim {
        return initial(x);
    }
    let at = |offset: f64| {
        let mut y = x;
        y[axis] += offset * dx[axis];
        cell_average(initial, y, dx, axis + 1, dim)
    };
    let (centre, below, above) = (at(0.0), at(-GAUSS_NODE), at(GAUSS_NODE));
    centre
        .iter()
        .zip(below.iter().zip(&above))
        .map(|(c, (b, a))| c + GAUSS_OUTER_WEIGHT * ((b - c) + (a - c)))
        .collect()
}

/// Fills the valid cells of this rank's patches of `level` with cell averages of `initial`.
pub fn initialize(level: &mut Level, initial: &InitialState) {
    let geom = level.geom.clone();
    let dx = geom.dx();
    level.local_patches_mut().for_each(|(_, patch)| {
        for p in patch.valid.cells() {
            let avg = cell_average(initial, geom.cell_center(p), &dx, 0, geom.dim);
            for (comp, v) in avg.into_iter().enumerate() {
                patch.set(comp, p, v);
            }
        }
    });
}
