//! One SSP-RK3 step of one 64 x 64 patch of 2-D compressible flow (WENO-Z, HLLC), ghost
//! exchange (periodic) included. Reports throughput in cells per second.

use amr::boundary::Boundaries;
use amr::integrator::advance_level;
use amr::level::Level;
use amr::patch::Patch;
use amr::physics::PhysicsModule;
use amr::timers::PhaseTimers;
use amr::{Geometry, IndexBox};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use physics::euler::eos::StiffenedGas;
use physics::euler::{Euler, Primitive};

fn shear_layer(n: i64) -> (Level, Euler) {
    let gas = StiffenedGas { gamma: 1.4, p_inf: 0.0 };
    let physics = Euler::new(2, &[gas]);
    let geom = Geometry::new(2, [n, n, 1], [0.0; 3], [1.0; 3], [true, true, false]);
    let boxes = [IndexBox::new([0, 0, 0], [n - 1, n - 1, 0])];
    let ghost = geom.ghost_vect(physics.ghost_width());
    let mut level = Level::new(geom.clone(), &boxes, ghost, physics.components().len());
    for patch in &mut level.patches {
        for p in patch.valid.cells() {
            let x = geom.cell_center(p);
            let inside = (x[1] - 0.5).abs() < 0.25;
            let w = Primitive {
                rho: if inside { 2.0 } else { 1.0 },
                velocity: [
                    if inside { 0.5 } else { -0.5 },
                    0.01 * (std::f64::consts::TAU * x[0]).sin(),
                    0.0,
                ],
                p: 2.5,
            };
            for (c, v) in physics.conserved(&w, &gas).into_iter().enumerate() {
                patch.set(c, p, v);
            }
        }
    }
    (level, physics)
}

fn bench(c: &mut Criterion) {
    let n = 64;
    let (level, physics) = shear_layer(n);
    let bcs = Boundaries::periodic();
    let mut group = c.benchmark_group("euler_2d");
    group.throughput(Throughput::Elements((n * n) as u64));
    group.bench_function("ssp_rk3_step_64x64", |b| {
        b.iter_batched_ref(
            || level.clone(),
            |lev| {
                let mut timers = PhaseTimers::default();
                let comps = physics.components();
                let geom = lev.geom.clone();
                let mut fill = |_: usize, p: &mut Patch, t: f64| bcs.fill(p, &geom, comps, t);
                let mut start = Vec::new();
                let mut work = amr::integrator::StepWork::default();
                advance_level(
                    lev,
                    0,
                    &physics,
                    &mut fill,
                    0.0,
                    1e-3,
                    &mut start,
                    &mut timers,
                    &mut work,
                    None,
                )
                .unwrap();
            },
            criterion::BatchSize::LargeInput,
        )
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
