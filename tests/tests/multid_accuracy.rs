//! Orders of accuracy on smooth problems that are genuinely multi-dimensional
//! (`verification.md`, smooth problems): Shu's isentropic vortex, nonlinear and 2-D, and
//! the Henrick, Aslam & Powers critical-point profile advected along the diagonal of a
//! 2-D grid. The L1 error of density, the mean over cells of |rho - exact|, is measured
//! against cell averages of the exact solution, integrated here by 5-point
//! Gauss-Legendre quadrature per axis (the runs start from 3-point averages; the test's
//! own rule keeps its reference independent of the setup code and far more accurate
//! than the errors it measures).
//!
//! Numbers quoted below are from `cargo test -p verification --test multid_accuracy --
//! --nocapture`; they repeated exactly from run to run.

use std::f64::consts::PI;
use verification::harness::{component, l1, run};

/// Five-point Gauss-Legendre nodes and weights on [-1/2, 1/2] (exact for polynomials of
/// degree 9).
const GAUSS: [(f64, f64); 5] = [
    (-0.453_089_922_969_332, 0.118_463_442_528_094_5),
    (-0.269_234_655_052_841_6, 0.239_314_335_249_683_2),
    (0.0, 0.284_444_444_444_444_4),
    (0.269_234_655_052_841_6, 0.239_314_335_249_683_2),
    (0.453_089_922_969_332, 0.118_463_442_528_094_5),
];

/// Cell averages of `f(x, y)` on an `n` by `n` grid of the square `[lo, lo + len]^2`,
/// ordered as [`component`] orders cells (x fastest).
fn cell_averages(n: usize, lo: f64, len: f64, f: impl Fn(f64, f64) -> f64) -> Vec<f64> {
    let h = len / n as f64;
    let mut out = Vec::with_capacity(n * n);
    for j in 0..n {
        let yc = lo + (j as f64 + 0.5) * h;
        for i in 0..n {
            let xc = lo + (i as f64 + 0.5) * h;
            let mut sum = 0.0;
            for (sy, wy) in GAUSS {
                for (sx, wx) in GAUSS {
                    sum += wx * wy * f(xc + sx * h, yc + sy * h);
                }
            }
            out.push(sum);
        }
    }
    out
}

/// Errors in scientific notation, for messages.
fn sci(errors: &[f64]) -> String {
    let e: Vec<String> = errors.iter().map(|e| format!("{e:.4e}")).collect();
    format!("[{}]", e.join(", "))
}

/// Base-2 logarithms of the ratios of successive errors (each grid doubles the last).
fn orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

/// Exact density of the deck `isentropic_vortex.ron` at time `t`: Shu's vortex of
/// strength 5 on rho = u = v = p = 1, gamma = 1.4, carried by (1, 1) on the periodic
/// square [0, 10]^2 from (5, 5). rho = T^(1 / (gamma - 1)) with
/// T = 1 - (gamma - 1) eps^2 / (8 gamma pi^2) e^(1 - r^2), r measured to the nearest
/// periodic image of the moved centre.
fn vortex_density(x: f64, y: f64, t: f64) -> f64 {
    let (gamma, eps, len) = (1.4, 5.0, 10.0);
    let wrap = |d: f64| d - len * (d / len).round();
    let (dx, dy) = (wrap(x - 5.0 - t), wrap(y - 5.0 - t));
    let r2 = dx * dx + dy * dy;
    let temperature = 1.0 - (gamma - 1.0) * eps * eps / (8.0 * gamma * PI * PI) * (1.0 - r2).exp();
    temperature.powf(1.0 / (gamma - 1.0))
}

/// The vortex is second order, as the scheme's one flux point per face predicts for a
/// nonlinear multi-dimensional flow (Zhang, Zhang & Shu, J. Comput. Phys. 230, 2011):
/// a sweep reconstructs the state at the centre of each face, and the flux of that state
/// differs from the face average of the flux by O(dx^2) where the flux is nonlinear (so
/// does the primitive state of a cell average from the cell average of the primitive
/// state). Fifth order here would need Gauss points on the faces. The run stops at t = 2
/// (the vortex moved by (2, 2), twice its core radius along each axis) instead of the
/// full period t = 10, which costs five times as much (about 80 s for this test on two
/// busy cores); the orders at t = 10, measured once, are the same (see below).
#[test]
fn isentropic_vortex_converges_at_second_order() {
    let t = 2.0;
    let cells = [32usize, 64, 128];
    let mut errors = Vec::new();
    for &n in &cells {
        let out = run(
            "verification/isentropic_vortex.ron",
            &format!("vortex-{n}"),
            &[format!("geometry.cells=[{n}, {n}]"), format!("time.final_time={t}")],
        );
        let exact = cell_averages(n, 0.0, 10.0, |x, y| vortex_density(x, y, t));
        errors.push(l1(&component(out.level(), 0), &exact, 1.0 / (n * n) as f64));
    }
    let orders = orders(&errors);
    eprintln!(
        "isentropic vortex, t = {t}: L1(rho) at {cells:?}^2 cells {}; orders {orders:.3?}",
        sci(&errors)
    );
    // Tolerance: measured L1 5.3053e-4, 1.3820e-4, 3.4674e-5, orders 1.941 and 1.995
    // (at t = 10, once: 1.0601e-3, 2.2525e-4, 5.8025e-5, orders 2.235 and 1.957). Second
    // order is the scheme's design here; [1.8, 2.2] refuses both a first-order scheme
    // and a sudden fifth order, which would mean the test no longer measures this one.
    for (k, o) in orders.iter().enumerate() {
        assert!(
            (1.8..=2.2).contains(o),
            "order {o:.3} between {} and {} cells",
            cells[k],
            cells[k + 1]
        );
    }
    // 4.5e-5 is 1.3 times the measured 3.4674e-5 at 128^2.
    assert!(errors[2] < 4.5e-5, "L1 error at 128^2 cells {:.4e}", errors[2]);
}

/// Exact density of the deck `henrick_advection.ron` at time `t`: rho = 1 + 0.2 u0(s),
/// u0(s) = sin(pi s - sin(pi s) / pi) (Henrick, Aslam & Powers, J. Comput. Phys. 207,
/// 2005), s = x + y + 1 moving at speed 2 (velocity (1, 1)).
fn henrick_density(x: f64, y: f64, t: f64) -> f64 {
    let s = (x - t) + (y - t) + 1.0;
    1.0 + 0.2 * (PI * s - (PI * s).sin() / PI).sin()
}

/// The Henrick profile along the grid's diagonal keeps fifth order, and both sweeps see
/// its critical points. Density is a contact here, advected at uniform velocity and
/// pressure, so every flux is linear in the reconstructed density (HLLC resolves the
/// contact exactly); for linear fluxes the value a sweep reconstructs at a face from
/// cell averages is the face average itself (averaging across the line commutes with
/// reconstruction along it, but for WENO-Z's nonlinear weights, which stay close
/// enough to the linear ones at the critical points: Borges et al. 2008; Castro, Costa
/// & Don, J. Comput. Phys. 230, 2011, for the exponent p = 2).
///
/// SSP-RK3's error O(dt^3) would mask fifth order at a CFL step, so the runs take
/// dt = 0.5 dx^(5/3), which makes it O(dx^5): CFL 0.5 at 20^2 cells, falling as
/// dx^(2/3) (0.2 at 80^2). Halving that step lowered the error at 80^2 by 4 % (and the
/// orders by less than 0.03), so the time error is a small, constant share and the
/// orders measure space.
#[test]
fn henrick_profile_along_the_diagonal_converges_at_fifth_order() {
    let t = 1.0;
    let cells = [20usize, 40, 80];
    let mut errors = Vec::new();
    for &n in &cells {
        let h = 2.0 / n as f64;
        let dt = 0.5 * h.powf(5.0 / 3.0);
        let out = run(
            "verification/henrick_advection.ron",
            &format!("henrick-{n}"),
            &[format!("geometry.cells=[{n}, {n}]"), format!("time.fixed_dt={dt:e}")],
        );
        let exact = cell_averages(n, -1.0, 2.0, |x, y| henrick_density(x, y, t));
        errors.push(l1(&component(out.level(), 0), &exact, 1.0 / (n * n) as f64));
    }
    let orders = orders(&errors);
    eprintln!(
        "Henrick diagonal, t = {t}: L1(rho) at {cells:?}^2 cells {}; orders {orders:.3?}",
        sci(&errors)
    );
    // Tolerance: measured L1 3.0422e-4, 1.3505e-5, 4.6676e-7, orders 4.494 and 4.855,
    // rising towards 5 (a 160^2 grid would cost about 15 times the 80^2 one). The
    // bounds hold each order to within about 0.2 of its measured value.
    let bounds = [(4.3, 4.8), (4.65, 5.15)];
    for (k, (o, (lo, hi))) in orders.iter().zip(bounds).enumerate() {
        assert!(
            (lo..=hi).contains(o),
            "order {o:.3} between {} and {} cells, outside [{lo}, {hi}]",
            cells[k],
            cells[k + 1]
        );
    }
    // 6e-7 is 1.29 times the measured 4.6676e-7 at 80^2.
    assert!(errors[2] < 6e-7, "L1 error at 80^2 cells {:.4e}", errors[2]);
}
