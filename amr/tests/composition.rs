//! A module composed from a base and operators (`amr::operators`) behaves as the same
//! physics written as one module: the example module of `support/advection.rs` with
//! its decay and heat diffusion switched off, plus a decay operator (a split step) and a
//! diffusion operator, steps three levels bit for bit as the example module with its
//! own decay and diffusion; and an operator's explicit source enters every RK stage.

mod support;

use amr::hierarchy::Hierarchy;
use amr::operators::{Composed, Operator};
use amr::patch::Patch;
use amr::physics::{BadCell, FaceFluxes, PatchGeometry};
use ndarray::{Array4, Axis};
use support::advection::{flux_divergence, Advection, DECAY, HEAT};
use support::{hierarchy_with, run_to};

/// `d decay/dt = -rate decay`, split, exactly.
struct Decay {
    rate: f64,
}

impl Operator for Decay {
    fn split_step(&self, state: &mut Patch, _geom: &PatchGeometry, _t: f64, dt: f64) -> Result<(), BadCell> {
        let factor = (-self.rate * dt).exp();
        state
            .valid_view_mut()
            .index_axis_mut(Axis(0), DECAY)
            .mapv_inplace(|v| v * factor);
        Ok(())
    }
}

/// `d heat/dt = D lap heat`: the 3-point Laplacian per axis, by face fluxes.
struct HeatDiffusion {
    diffusivity: f64,
}

impl Operator for HeatDiffusion {
    fn ghost_width(&self) -> i64 {
        1
    }

    fn add_diffusion(
        &self,
        state: &Patch,
        geom: &PatchGeometry,
        _t: f64,
        rhs: &mut Array4<f64>,
        fluxes: &mut FaceFluxes,
    ) {
        flux_divergence(state.valid.lo, geom, HEAT, fluxes, rhs, |d, below, above| {
            -self.diffusivity * (state.get(HEAT, above) - state.get(HEAT, below)) / geom.dx[d]
        });
    }

    fn diffusion_max_dt(&self, _state: &Patch, geom: &PatchGeometry) -> f64 {
        let stiffness: f64 = (0..geom.dim).map(|d| 1.0 / (geom.dx[d] * geom.dx[d])).sum();
        1.0 / (2.0 * self.diffusivity * stiffness)
    }
}

/// A uniform heat source `d heat/dt = power`.
struct Heating {
    power: f64,
}

impl Operator for Heating {
    fn add_source(&self, _state: &Patch, _geom: &PatchGeometry, _t: f64, rhs: &mut Array4<f64>) {
        rhs.index_axis_mut(Axis(0), HEAT).mapv_inplace(|r| r + self.power);
    }
}

const VELOCITY: [f64; 3] = [1.0, 0.5, 0.0];
const OMEGA: f64 = 7.0;
const DECAY_RATE: f64 = 3.0;
const DIFFUSIVITY: f64 = 0.05;

/// The base: the example module with no decay and no diffusion of its own.
fn base() -> Advection {
    Advection::new(2, VELOCITY, OMEGA, 0.0)
}

/// Every valid value of every level, with the boxes.
fn snapshot(h: &Hierarchy) -> Vec<(amr::IndexBox, Vec<f64>)> {
    h.levels
        .iter()
        .flat_map(|l| l.level.patches.iter())
        .map(|p| (p.valid, p.valid_view().iter().copied().collect()))
        .collect()
}

/// Three subcycled levels regridded every 2 steps to t = 0.2: the composed module's
/// hierarchy equals the example module's (decay rate 3, diffusivity 0.05) in every
/// box and every value, exactly.
#[test]
fn a_composed_module_steps_as_the_same_physics_in_one_module() {
    let mut whole = Advection::new(2, VELOCITY, OMEGA, DECAY_RATE);
    whole.diffusivity = DIFFUSIVITY;
    let composed = Composed::new(base())
        .with(Decay { rate: DECAY_RATE })
        .with(HeatDiffusion {
            diffusivity: DIFFUSIVITY,
        });
    let mut a = hierarchy_with(&whole, true, 2, 2, 16);
    let mut b = hierarchy_with(&composed, true, 2, 2, 16);
    let dt = 0.5 * a.stable_dt(1.0);
    assert_eq!(dt, 0.5 * b.stable_dt(1.0));
    run_to(&mut a, 0.2, dt).unwrap();
    run_to(&mut b, 0.2, dt).unwrap();
    assert!(a.regrids > 0);
    let (sa, sb) = (snapshot(&a), snapshot(&b));
    assert_eq!(sa.len(), sb.len(), "patch counts");
    for ((box_a, va), (box_b, vb)) in sa.iter().zip(&sb) {
        assert_eq!(box_a, box_b);
        assert!(va == vb, "patch {box_a}: values differ");
    }
}

/// A heating operator's source `power` enters every RK stage: with refluxing, the heat
/// integral over the periodic composite grid grows by exactly `power t` (SSP-RK3
/// integrates a constant source exactly). Measured: off by 4.2e-15 relative; bound 1e-14.
#[test]
fn an_operator_source_enters_every_stage() {
    let power = 0.5;
    let composed = Composed::new(base())
        .with(HeatDiffusion {
            diffusivity: DIFFUSIVITY,
        })
        .with(Heating { power });
    let mut h = hierarchy_with(&composed, true, 2, 2, 16);
    let heat0 = h.composite_integrals()[HEAT];
    let dt = 0.5 * h.stable_dt(1.0);
    let t_end = 0.2;
    run_to(&mut h, t_end, dt).unwrap();
    let want = heat0 + power * t_end;
    let off = (h.composite_integrals()[HEAT] - want).abs() / want;
    eprintln!("heat integral off the source's by {off:e}");
    assert!(off < 1e-14, "{off:e}");
}
