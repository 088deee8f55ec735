//! The hooks the framework calls on a physics module, through a whole hierarchy (three
//! levels, subcycled or not, regridding) and the minimal module of
//! `support/advection.rs`, whose answers are exact: conservation of an advected level
//! set with refluxing, the stage time passed to `rhs`, the split source step once per
//! level step over its dt, and a split step's failure stopping the step cleanly.

mod support;

use amr::boundary::Boundaries;
use amr::cluster::RegridParams;
use amr::comm::Comm;
use amr::hierarchy::{Hierarchy, HierarchyError, RefinementParams};
use amr::level::Level;
use amr::tagging::{Criterion, NamedCriterion};
use amr::Geometry;
use support::advection::{Advection, CLOCK, DECAY, PHI};

/// A 2-D periodic unit square of 32 x 32 cells, refined twice (ratio 2) around the level
/// set's circle of radius 0.2, regridded every 2 steps.
fn hierarchy(module: &Advection, subcycling: bool) -> Hierarchy<'_> {
    let geom = Geometry::new(2, [32, 32, 1], [0.0; 3], [1.0, 1.0, 1.0], [true, true, false]);
    let params = RefinementParams {
        max_level: 2,
        ref_ratios: vec![2, 2],
        regrid_int: 2,
        regrid: RegridParams {
            max_grid_size: 16,
            blocking_factor: 4,
            ..RegridParams::default()
        },
        max_grid_size: 16,
        subcycling,
        // The band |phi| < 0.05 around the zero level set.
        criteria: vec![NamedCriterion {
            name: "interface".into(),
            criterion: Criterion::All(vec![
                Criterion::Above {
                    field: "phi".into(),
                    value: -0.05,
                },
                Criterion::Below {
                    field: "phi".into(),
                    value: 0.05,
                },
            ]),
            levels: None,
        }],
        interpolation: None,
    };
    let init = |level: &mut Level| {
        let geom = level.geom.clone();
        for p in &mut level.patches {
            for q in p.valid.cells() {
                let x = geom.cell_center(q);
                let r = ((x[0] - 0.5).powi(2) + (x[1] - 0.5).powi(2)).sqrt();
                p.set(PHI, q, r - 0.2);
                p.set(CLOCK, q, 0.0);
                p.set(DECAY, q, 1.0);
            }
        }
    };
    Hierarchy::new(geom, params, module, Boundaries::periodic(), Comm::single(), &init).unwrap()
}

/// Steps `h` to `t_end` with level-0 steps of at most `dt`, the last one shortened.
fn run_to(h: &mut Hierarchy, t_end: f64, dt: f64) -> Result<(), HierarchyError> {
    while h.time() < t_end {
        let t = (h.time() + dt).min(t_end);
        h.step_to(t)?;
    }
    Ok(())
}

/// The largest deviation of component `c` from `want` over every valid cell of every
/// level (a NaN counting as infinite).
fn worst(h: &Hierarchy, c: usize, want: f64) -> f64 {
    h.levels
        .iter()
        .flat_map(|l| l.level.patches.iter())
        .flat_map(|p| p.valid.cells().map(move |q| (p.get(c, q) - want).abs()))
        .map(|d| if d.is_nan() { f64::INFINITY } else { d })
        .fold(0.0, f64::max)
}

fn module() -> Advection {
    Advection::new(2, [1.0, 0.5, 0.0], 7.0, 3.0)
}

/// With and without subcycling: the level set's integral is conserved to round-off
/// (refluxing), every cell of every level decays as exp(-k t) to round-off (the split
/// step runs once per step of each level with that step's dt: once per RK stage, or
/// with the coarse dt on fine levels, would be off by a factor of order one), and the
/// hierarchy refined twice and regridded as the circle moved across the periodic x
/// face (where a one-cell stencil once met a nesting error: fine ghost cells beyond a
/// periodic face read coarse ghost cells two cells out).
#[test]
fn the_split_step_runs_once_per_level_step_and_fluxes_are_refluxed() {
    let module = module();
    for subcycling in [true, false] {
        let mut h = hierarchy(&module, subcycling);
        assert_eq!(h.levels.len(), 3, "the circle is refined twice");
        let phi0 = h.composite_integrals()[PHI];
        let dt = 0.5 * h.stable_dt(1.0);
        let t_end = 0.25;
        run_to(&mut h, t_end, dt).unwrap();
        assert!(h.regrids > 0);
        let drift = (h.composite_integrals()[PHI] - phi0).abs();
        let decay = worst(&h, DECAY, (-module.decay_rate * t_end).exp());
        eprintln!("subcycling {subcycling}: phi0 {phi0:e}, drift {drift:e}, decay off by {decay:e}");
        // Measured: 3.1e-16 with subcycling, 1.0e-15 without (phi0 = 0.183); tolerance
        // 3e-15.
        assert!(
            drift < 3e-15,
            "subcycling {subcycling}: phi integral drifts by {drift:e}"
        );
        // Measured: 3.3e-15 and 2.9e-15; tolerance 1e-14, the round-off of the product of
        // the factors.
        assert!(decay < 1e-14, "subcycling {subcycling}: decay off by {decay:e}");
    }
}

/// The clock's source cos(omega t) seen at each stage's time, on every level (fine
/// levels' stages at their own times): for a source of t alone, SSP-RK3's stages at t,
/// t + dt and t + dt/2 with weights 1/6, 1/6, 2/3 are Simpson's rule, fourth order.
/// Were the source evaluated at the step's start for every stage, the error would be
/// first order and thousands of times larger.
#[test]
fn rhs_sees_each_stage_time() {
    let module = module();
    let t_end = 0.5;
    let exact = (module.omega * t_end).sin() / module.omega;
    let errors: Vec<f64> = [0.016, 0.008]
        .iter()
        .map(|&dt| {
            let mut h = hierarchy(&module, true);
            run_to(&mut h, t_end, dt).unwrap();
            worst(&h, CLOCK, exact)
        })
        .collect();
    let order = (errors[0] / errors[1]).log2();
    eprintln!("clock errors {errors:?}, order {order:.3}");
    // Measured: 1.03e-8 and 6.44e-10, order 3.999; bounds: the order within 0.1 of 4,
    // the error 1.3 times the measured one.
    assert!((order - 4.0).abs() < 0.1, "order {order}, errors {errors:?}");
    assert!(errors[1] < 8.5e-10, "error {:e}", errors[1]);
}

/// A split step that cannot advance a cell fails the step: `step_to` reports the level,
/// patch, cell and variable, and the hierarchy is back at its state before the step.
#[test]
fn a_failing_split_step_stops_the_step_and_keeps_the_last_good_state() {
    let mut module = module();
    module.fail_after = 0.1;
    let mut h = hierarchy(&module, true);
    let dt = 0.02;
    let err = run_to(&mut h, 0.2, dt).unwrap_err();
    let HierarchyError::Step(failure) = err else {
        panic!("a step failure, not {err}");
    };
    let bad = failure.bad.expect("the cell is named");
    assert_eq!(bad.variable, "decay");
    let t_good = h.time();
    assert!((t_good - 0.1).abs() < 1e-12, "the last good time {t_good}");
    let decay = worst(&h, DECAY, (-module.decay_rate * t_good).exp());
    assert!(
        decay < 1e-14,
        "the state is the one before the failed step: off by {decay:e}"
    );
}
