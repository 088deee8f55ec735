//! Test support: a minimal physics module ([`advection`]) and a driver for it.

pub mod advection;

use advection::{CLOCK, DECAY, HEAT, PHI};
use amr::boundary::Boundaries;
use amr::cluster::RegridParams;
use amr::comm::Comm;
use amr::hierarchy::{Hierarchy, HierarchyError, RefinementParams};
use amr::level::Level;
use amr::physics::PhysicsModule;
use amr::tagging::{Criterion, NamedCriterion};
use amr::Geometry;

/// A 2-D periodic unit square of 32 x 32 cells, refined up to `max_level` times (ratio
/// 2) around the level set's circle of radius 0.2 about the centre, regridded every
/// `regrid_int` steps, in patches of at most `max_grid_size` cells a side; `heat`
/// starts as `1 + sin(2 pi x) / 2` at the cell centres.
pub fn hierarchy_with(
    module: &dyn PhysicsModule,
    subcycling: bool,
    max_level: usize,
    regrid_int: u64,
    max_grid_size: i64,
) -> Hierarchy<'_> {
    let geom = Geometry::new(2, [32, 32, 1], [0.0; 3], [1.0, 1.0, 1.0], [true, true, false]);
    let params = RefinementParams {
        max_level,
        ref_ratios: vec![2, 2],
        regrid_int,
        regrid: RegridParams {
            max_grid_size,
            blocking_factor: 4,
            ..RegridParams::default()
        },
        max_grid_size,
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
                p.set(HEAT, q, 1.0 + 0.5 * (2.0 * std::f64::consts::PI * x[0]).sin());
            }
        }
    };
    Hierarchy::new(geom, params, module, Boundaries::periodic(), Comm::single(), &init).unwrap()
}

/// Steps `h` to `t_end` with level-0 steps of at most `dt`, the last one shortened.
pub fn run_to(h: &mut Hierarchy, t_end: f64, dt: f64) -> Result<(), HierarchyError> {
    while h.time() < t_end {
        let t = (h.time() + dt).min(t_end);
        h.step_to(t)?;
    }
    Ok(())
}
