//! Heat conduction in the solid module (issue #15): a hot slab in a periodic 1-D bar
//! against the exact solution of the heat equation (images of the erf solution,
//! [`verification::heat::PeriodicSlab`]), cell averages against cell averages.
//!
//! The bar is a test material made so that conduction is all that happens: a
//! Birch-Murnaghan solid with a Grüneisen parameter of 1e-9 (the thermal pressure of
//! the 100 K step, `Gamma rho Cv dT`, is then 0.1 Pa: it moves the bar at 1e-6 m/s,
//! and the compression changes the temperature by 1e-14 K), no strength, constant
//! `Cv = 1000 J/(kg K)` and conductivity `2e4 W/(m K)` at `rho0 = 1000 kg/m^3`:
//! diffusivity `D = chi / (rho Cv) = 0.02 m^2/s`. Its bulk modulus (1 MPa, sound at
//! 31.6 m/s) sets the hyperbolic step at CFL 0.5 to 2 to 16 times the conduction's
//! explicit limit on 32 to 256 cells, so RKL2 super-steps it. Second-order
//! convergence in space and time (fixed CFL), and on two levels (subcycled) the
//! total energy conserved to round-off with the conduction fluxes refluxed.
//!
//! Measured (t = 50 us, L1 of T): 32 cells 0.252 K, 64 3.67e-2, 128 9.04e-3, 256
//! 2.25e-3 K (orders 2.78, 2.02, 2.00); two levels (64 + ratio 2) 9.2e-2 K, energy
//! drift 9e-16.

use verification::harness::{composite_field_1d, plot_field, run_text, worst};
use verification::heat::PeriodicSlab;

const LENGTH: f64 = 1.0e-2;
const FINAL_TIME: f64 = 5.0e-5;

fn deck(cells: usize, max_level: usize) -> String {
    format!(
        r#"(
    title: "conduction: a hot slab in a periodic bar",
    geometry: (cells: [{cells}], prob_lo: [0.0], prob_hi: [{LENGTH:e}]),
    boundaries: (x: (lo: Periodic, hi: Periodic)),
    amr: (max_grid_size: 32, blocking_factor: 4, max_level: {max_level}, n_error_buf: 2,
          criteria: [(name: "front", criterion: Gradient(field: "temperature", threshold: 4.0))]),
    time: (final_time: {FINAL_TIME:e}, cfl: 0.5),
    physics: Solid(
        material: (
            name: "conductor",
            eos: BirchMurnaghan((rho0: 1000.0, k0: 1.0e6, k0_prime: 4.0, gruneisen: Constant(1.0e-9), e0: 0.0)),
            thermal: (reference_temperature: 300.0, specific_heat: Constant(1000.0)),
            conductivity: Constant(2.0e4),
        ),
        conduction: true,
    ),
    initial: Regions(
        background: (material: "conductor", density: 1000.0, velocity: [0.0], temperature: 300.0),
        regions: [(shape: Box(lo: [2.5e-3], hi: [7.5e-3]),
                   state: (material: "conductor", density: 1000.0, velocity: [0.0], temperature: 400.0))],
    ),
    output: (plot_initial: false),
)"#
    )
}

fn exact() -> PeriodicSlab {
    PeriodicSlab {
        lo: 2.5e-3,
        hi: 7.5e-3,
        length: LENGTH,
        inside: 400.0,
        outside: 300.0,
        diffusivity: 2.0e4 / (1000.0 * 1000.0),
    }
}

/// L1 error (per length) of the temperature of a composite 1-D profile.
fn l1_error(profile: &[(f64, f64, f64)]) -> f64 {
    let slab = exact();
    profile
        .iter()
        .map(|&(a, b, t)| (t - slab.cell_average(a, b, FINAL_TIME)).abs() * (b - a))
        .sum::<f64>()
        / LENGTH
}

#[test]
fn a_hot_slab_conducts_at_second_order() {
    let mut errors = Vec::new();
    for cells in [32, 64, 128, 256] {
        let ran = run_text(&format!("conduction_{cells}"), &deck(cells, 0));
        let t = plot_field(&ran, 0, "temperature");
        let dx = LENGTH / cells as f64;
        let profile: Vec<(f64, f64, f64)> = t
            .iter()
            .enumerate()
            .map(|(i, &v)| (i as f64 * dx, (i + 1) as f64 * dx, v))
            .collect();
        let speed = plot_field(&ran, 0, "x_velocity")
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        errors.push(l1_error(&profile));
        eprintln!(
            "{cells} cells, {} steps: L1 error {:.3e} K, largest speed {speed:.1e} m/s",
            ran.integrals.len() - 1,
            errors.last().unwrap()
        );
        assert!(speed < 1e-5, "the bar moves: {speed} m/s");
    }
    let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("orders {orders:?}");
    // The error at 256 cells against the step's 100 K.
    assert!(errors[3] < 5e-3, "error {}", errors[3]);
    // From 32 cells the discontinuity's high modes, which RKL2 damps less than the
    // exact solution does, are still in the error (order above 2); from 64 cells on
    // the second order of the scheme shows.
    for &order in &orders[1..] {
        assert!(order > 1.8 && order < 2.3, "order {order}");
    }
}

#[test]
fn conduction_on_two_levels_conserves_energy_and_follows_the_exact_solution() {
    let ran = run_text("conduction_amr", &deck(64, 1));
    assert_eq!(ran.levels.len(), 2, "the fronts are refined");
    let e = ran.physics.solid().unwrap().layout().energy;
    let first = &ran.integrals[0];
    let energy_drift = worst(ran.integrals.iter().map(|v| (v[e] - first[e]).abs() / first[e].abs()));
    let mass_drift = worst(ran.integrals.iter().map(|v| (v[0] - first[0]).abs() / first[0]));
    let error = l1_error(&composite_field_1d(&ran, "temperature"));
    eprintln!(
        "two levels: {} steps, drift of energy {energy_drift:.1e}, of mass {mass_drift:.1e}; L1 error {error:.3e} K",
        ran.integrals.len() - 1
    );
    assert!(mass_drift < 1e-14, "mass drifts by {mass_drift:e}");
    assert!(energy_drift < 1e-14, "energy drifts by {energy_drift:e}");
    // Measured 9.2e-2 K, between the uniform grids of 32 cells (0.25 K) and of the
    // coarse level's 64 (3.7e-2 K): the fine cells beside each coarse-fine face err by
    // 0.4 K. Their ghost cells are prolonged piecewise constant: the solid's components
    // share one limiter group, and the round-off motion of the bar (1e-6 m/s of either
    // sign) makes the momentum's MC slope, hence the group's factor, zero there.
    assert!(error < 0.25, "error {error}");
}
