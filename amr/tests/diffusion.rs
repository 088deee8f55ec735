//! A module's diffusion operator through the hierarchy, integrated by RKL2
//! super-time-stepping at the hyperbolic step (the minimal module of
//! `support/advection.rs`: `heat` diffusing with a constant diffusivity while the level
//! set is advected): second order in time against the exact solution of the
//! semi-discrete problem, stable at steps many times the explicit limit, and
//! conservative to round-off on three levels with refluxing.

mod support;

use amr::hierarchy::Hierarchy;
use amr::integrator::super_step::{stages, stages_for};
use std::f64::consts::PI;
use support::advection::{Advection, HEAT};
use support::{hierarchy_with, run_to};

/// The worst deviation of `heat` on level `l` from `exact(x)`.
fn worst_heat(h: &Hierarchy, l: usize, exact: impl Fn(f64) -> f64) -> f64 {
    let level = &h.levels[l].level;
    level
        .patches
        .iter()
        .flat_map(|p| p.valid.cells().map(move |q| (p, q)))
        .map(|(p, q)| (p.get(HEAT, q) - exact(level.geom.cell_center(q)[0])).abs())
        .fold(0.0, f64::max)
}

/// The problem of the single-level tests: 32 x 32 cells holding `1 + sin(2 pi x) / 2`,
/// an eigenvector of the discrete Laplacian with eigenvalue `lambda = -4 D sin^2(pi dx)
/// / dx^2`, so the semi-discrete solution keeps its shape and each step multiplies the
/// amplitude by the scheme's amplification factor. Returns the module, the explicit
/// limit and lambda.
fn eigenmode_problem() -> (Advection, f64, f64) {
    let mut module = Advection::new(2, [0.0; 3], 0.0, 0.0);
    module.diffusivity = 0.01;
    let dx = 1.0 / 32.0;
    let dt_explicit = dx * dx / (4.0 * module.diffusivity);
    let lambda = -4.0 * module.diffusivity * (PI * dx).sin().powi(2) / (dx * dx);
    (module, dt_explicit, lambda)
}

/// RKL2's amplification factor over `dt` for eigenvalue `lambda`, with the stage count
/// the framework picks: the stage recursion on a scalar.
fn amplification(lambda: f64, dt: f64, dt_explicit: f64) -> f64 {
    let z = lambda * dt;
    let (mut before, mut y) = (1.0, 1.0);
    for st in stages(stages_for(dt, dt_explicit)) {
        let next = st.mu * y + st.nu * before + (1.0 - st.mu - st.nu) + st.mu_tilde * z * y + st.gamma_tilde * z;
        (before, y) = (y, next);
    }
    y
}

/// At steps 10 and 40 times the explicit limit (6 and 13 stages; the last step
/// shortened), every cell holds the exact product of the steps' amplification factors
/// (the unit tests of `super_step` show that factor stable and second order): the
/// framework wires the stages, ghost fills and stage count as the scheme says.
/// Measured 2.4e-15 and 1.2e-15; bound 1e-14. Forward Euler at these steps would grow by
/// |1 + z| = 9 and 39 per step.
#[test]
fn diffusion_takes_the_rkl2_scheme_exactly_at_steps_beyond_the_explicit_limit() {
    let (module, dt_explicit, lambda) = eigenmode_problem();
    let t_end = 0.5;
    for ratio in [10.0, 40.0] {
        let dt = ratio * dt_explicit;
        let mut h = hierarchy_with(&module, true, 0, 1000, 16);
        let mut factor = 1.0;
        while h.time() < t_end {
            let t = (h.time() + dt).min(t_end);
            factor *= amplification(lambda, t - h.time(), dt_explicit);
            h.step_to(t).unwrap();
        }
        let error = worst_heat(&h, 0, |x| 1.0 + 0.5 * (2.0 * PI * x).sin() * factor);
        eprintln!(
            "steps of {ratio} explicit limits ({} stages): amplitude {:.6} (exact {:.6}), off the scheme by {error:e}",
            stages_for(dt, dt_explicit),
            0.5 * factor,
            0.5 * (lambda * t_end).exp()
        );
        assert!(error < 1e-14, "ratio {ratio}: {error:e}");
        assert!(
            (factor / (lambda * t_end).exp() - 1.0).abs() < 0.01,
            "ratio {ratio}: factor {factor}"
        );
    }
}

/// Second order in time through the hierarchy: at steps of 0.8, 0.4 and 0.2 explicit
/// limits (two stages each) to t = 0.5, against the exact decay `exp(lambda t)` of the
/// semi-discrete problem, the error falls as dt^2: measured 7.84e-7, 1.98e-7, 4.94e-8
/// (orders 1.988, 2.001); bounds: orders within 0.1 of 2.
#[test]
fn diffusion_is_second_order_in_time() {
    let (module, dt_explicit, lambda) = eigenmode_problem();
    let t_end = 0.5;
    let exact = |x: f64| 1.0 + 0.5 * (2.0 * PI * x).sin() * (lambda * t_end).exp();
    let errors: Vec<f64> = [0.8, 0.4, 0.2]
        .iter()
        .map(|&ratio| {
            let mut h = hierarchy_with(&module, true, 0, 1000, 16);
            run_to(&mut h, t_end, ratio * dt_explicit).unwrap();
            worst_heat(&h, 0, exact)
        })
        .collect();
    let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    eprintln!("two-stage RKL2 errors {errors:?}, orders {orders:?}");
    for order in &orders {
        assert!((order - 2.0).abs() < 0.1, "orders {orders:?}, errors {errors:?}");
    }
}

/// Three levels (ratio 2, subcycled or not) following the advected circle, with heat
/// diffusing across the coarse-fine faces at a diffusivity whose explicit limit on the
/// finest level is a seventh of its step (6 stages there): the heat integral over the
/// composite grid stays constant to round-off (the diffusion fluxes are refluxed with
/// the hyperbolic ones), and the heat follows the continuous solution `1 + sin(2 pi x)
/// exp(-4 pi^2 D t) / 2` to the second-order error of the coarse grid. Measured: drift
/// 2.9e-15 (subcycled) and 3.9e-15 relative, error 8.7e-4 and 8.8e-4 (of an amplitude
/// of 0.337); bounds: 1e-14 relative and 2e-3.
#[test]
fn diffusion_conserves_heat_on_three_levels_with_refluxing() {
    let mut module = Advection::new(2, [1.0, 0.5, 0.0], 0.0, 0.0);
    module.diffusivity = 0.05;
    for subcycling in [true, false] {
        let mut h = hierarchy_with(&module, subcycling, 2, 2, 16);
        assert_eq!(h.levels.len(), 3);
        let heat0 = h.composite_integrals()[HEAT];
        let dt = 0.5 * h.stable_dt(1.0);
        let t_end = 0.2;
        run_to(&mut h, t_end, dt).unwrap();
        assert!(h.regrids > 0);
        let drift = (h.composite_integrals()[HEAT] - heat0).abs() / heat0;
        let decay = (-4.0 * PI * PI * module.diffusivity * t_end).exp();
        let error = (0..h.levels.len())
            .map(|l| worst_heat(&h, l, |x| 1.0 + 0.5 * (2.0 * PI * x).sin() * decay))
            .fold(0.0, f64::max);
        eprintln!(
            "subcycling {subcycling}: heat drift {drift:e}, error {error:e} (amplitude {:.4})",
            0.5 * decay
        );
        assert!(drift < 1e-14, "subcycling {subcycling}: drift {drift:e}");
        assert!(error < 2e-3, "subcycling {subcycling}: error {error:e}");
    }
}
