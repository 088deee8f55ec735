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
//! A Gaussian hot spot (`GaussianHotSpot`, exact solution
//! [`verification::heat::PeriodicGaussian`]) checks the order on one and two levels in
//! 1-D and on two levels in 2-D.
//!
//! Measured (t = 50 us, L1 of T):
//! - slab, one level: 32 cells 0.252 K, 64 3.67e-2, 128 9.04e-3, 256 2.25e-3 K (orders
//!   2.78, 2.02, 2.00); two levels (64 + ratio 2) 1.17e-2 K, energy drift 1.6e-15;
//! - Gaussian (width 1 mm, 100 K), one level: 32 cells 7.77e-2 K, 64 1.87e-2, 128
//!   4.55e-3, 256 1.13e-3 (orders 2.05, 2.04, 2.01); two levels (the core above 310 K
//!   refined): 2.52e-2, 6.77e-3, 1.72e-3, 4.32e-4 (orders 1.90, 1.98, 1.99), energy
//!   drift at most 5.4e-15; 2-D on two levels, 32^2 6.92e-3 K and 64^2 1.87e-3 K (order
//!   1.89), energy drift 4.5e-15.
//!
//! Before the solid's components carried a limiter noise (`ComponentInfo::
//! limiter_noise`), two levels converged at order 0.7 (Gaussian, 128 to 256 cells:
//! 4.35e-3 to 2.34e-3 K) and the slab on two levels erred by 9.2e-2 K.

use apps::run::RunOutcome;
use verification::harness::{composite_cells, composite_field_1d, plot_field, run_text, worst};
use verification::heat::{PeriodicGaussian, PeriodicSlab};

const LENGTH: f64 = 1.0e-2;
const FINAL_TIME: f64 = 5.0e-5;

/// The conducting bar (or square) of side `LENGTH` on `cells` cells per axis (one entry
/// per axis), periodic, with `max_level` refined levels over the
/// cells that `criterion` tags (its RON text), from the initial condition `initial`.
fn deck(cells: &[usize], max_level: usize, criterion: &str, initial: &str) -> String {
    let dim = cells.len();
    let list = |v: &str| vec![v; dim].join(", ");
    let cells = cells.iter().map(|c| c.to_string()).collect::<Vec<_>>().join(", ");
    let boundaries = ["x", "y", "z"][..dim]
        .iter()
        .map(|a| format!("{a}: (lo: Periodic, hi: Periodic)"))
        .collect::<Vec<_>>()
        .join(", ");
    format!(
        r#"(
    title: "conduction in a periodic bar",
    geometry: (cells: [{cells}], prob_lo: [{zero}], prob_hi: [{length}]),
    boundaries: ({boundaries}),
    amr: (max_grid_size: 32, blocking_factor: 4, max_level: {max_level}, n_error_buf: 2,
          criteria: [(name: "hot", criterion: {criterion})]),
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
    initial: {initial},
    output: (plot_initial: false),
)"#,
        zero = list("0.0"),
        length = list(&format!("{LENGTH:e}")),
    )
}

/// The hot slab `[LENGTH / 4, 3 LENGTH / 4]` at 400 K in the 300 K bar (1-D), its
/// fronts refined.
fn slab_deck(cells: usize, max_level: usize) -> String {
    deck(
        &[cells],
        max_level,
        r#"Gradient(field: "temperature", threshold: 4.0)"#,
        r#"Regions(
        background: (material: "conductor", density: 1000.0, velocity: [0.0], temperature: 300.0),
        regions: [(shape: Box(lo: [2.5e-3], hi: [7.5e-3]),
                   state: (material: "conductor", density: 1000.0, velocity: [0.0], temperature: 400.0))],
    )"#,
    )
}

/// Width of the Gaussian hot spot: `s^2 = w^2 + 4 D t` grows five-fold by `FINAL_TIME`.
const WIDTH: f64 = 1.0e-3;

/// A Gaussian hot spot of 100 K over 300 K, width [`WIDTH`], at the centre of the bar
/// or square of `cells.len()` axes, refined where it is above 310 K (at the end the
/// core of about half the domain's width).
fn gaussian_deck(cells: &[usize], max_level: usize) -> String {
    let dim = cells.len();
    let zeros = vec!["0.0"; dim].join(", ");
    let centre = vec![format!("{:e}", 0.5 * LENGTH); dim].join(", ");
    deck(
        cells,
        max_level,
        r#"Above(field: "temperature", value: 310.0)"#,
        &format!(
            r#"GaussianHotSpot(
        base: (material: "conductor", density: 1000.0, velocity: [{zeros}], temperature: 300.0),
        center: [{centre}], width: {WIDTH:e}, amplitude: 100.0,
    )"#
        ),
    )
}

fn exact_gaussian(dim: usize) -> PeriodicGaussian {
    PeriodicGaussian {
        center: vec![0.5 * LENGTH; dim],
        width: WIDTH,
        amplitude: 100.0,
        base: 300.0,
        lengths: vec![LENGTH; dim],
        diffusivity: 2.0e4 / (1000.0 * 1000.0),
    }
}

/// L1 error (per volume) of the temperature of the composite data (the finest cell
/// covering each point) against the exact Gaussian, and the run's worst relative
/// energy drift.
fn gaussian_errors(ran: &RunOutcome) -> (f64, f64) {
    let dim = ran.levels[0].geom.dim;
    let exact = exact_gaussian(dim);
    let values: Vec<Vec<f64>> = (0..ran.levels.len())
        .map(|l| plot_field(ran, l, "temperature"))
        .collect();
    let mut error = 0.0;
    for (l, q) in composite_cells(&ran.levels) {
        let geom = &ran.levels[l].geom;
        let dx = geom.dx();
        let lo: Vec<f64> = (0..dim).map(|d| q[d] as f64 * dx[d]).collect();
        let hi: Vec<f64> = (0..dim).map(|d| lo[d] + dx[d]).collect();
        let volume: f64 = dx[..dim].iter().product();
        let t = values[l][geom.domain.offset(q)];
        error += (t - exact.cell_average(&lo, &hi, FINAL_TIME)).abs() * volume;
    }
    let e = ran.physics.solid().unwrap().layout().energy;
    let first = &ran.integrals[0];
    let drift = worst(ran.integrals.iter().map(|v| (v[e] - first[e]).abs() / first[e].abs()));
    (error / LENGTH.powi(dim as i32), drift)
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
        let ran = run_text(&format!("conduction_{cells}"), &slab_deck(cells, 0));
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
    let ran = run_text("conduction_amr", &slab_deck(64, 1));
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
    // Measured 1.17e-2 K, between the uniform grids of the coarse level's 64 cells
    // (3.7e-2 K) and of the fine level's 128 (9.0e-3 K). Before the solid's components
    // had a limiter noise it was 9.2e-2 K: the round-off motion of the bar (1e-6 m/s of
    // either sign) zeroed the momentum's MC slope, hence the group's, and the fine
    // ghost cells were prolonged piecewise constant.
    assert!(error < 1.5e-2, "error {error}");
}

/// The Gaussian hot spot in 1-D on one level, and on two (the hot core refined, ratio
/// 2): the error falls at second order in both, and with two levels the total energy
/// stays to round-off.
#[test]
fn a_gaussian_hot_spot_conducts_at_second_order_on_one_and_two_levels() {
    for max_level in [0, 1] {
        let mut errors = Vec::new();
        for cells in [32, 64, 128, 256] {
            let ran = run_text(
                &format!("gaussian_{cells}_{max_level}"),
                &gaussian_deck(&[cells], max_level),
            );
            assert_eq!(ran.levels.len(), max_level + 1);
            let (error, drift) = gaussian_errors(&ran);
            eprintln!(
                "1-D, {cells} cells, {} levels, {} steps: L1 error {error:.3e} K, energy drift {drift:.1e}",
                max_level + 1,
                ran.integrals.len() - 1
            );
            assert!(drift < 1e-14, "energy drifts by {drift:e}");
            errors.push(error);
        }
        let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        eprintln!("{} levels: orders {orders:?}", max_level + 1);
        for &order in &orders[1..] {
            assert!(order > 1.8 && order < 2.3, "order {order}");
        }
    }
}

/// The Gaussian hot spot in 2-D on two levels: the error against the exact (product)
/// solution falls at second order and the energy stays to round-off.
#[test]
fn a_gaussian_hot_spot_conducts_at_second_order_in_2d_on_two_levels() {
    let mut errors = Vec::new();
    for cells in [32, 64] {
        let ran = run_text(&format!("gaussian_2d_{cells}"), &gaussian_deck(&[cells, cells], 1));
        assert_eq!(ran.levels.len(), 2);
        let (error, drift) = gaussian_errors(&ran);
        eprintln!(
            "2-D, {cells}^2 cells and a level, {} steps: L1 error {error:.3e} K, energy drift {drift:.1e}",
            ran.integrals.len() - 1
        );
        assert!(drift < 1e-14, "energy drifts by {drift:e}");
        errors.push(error);
    }
    let order = (errors[0] / errors[1]).log2();
    eprintln!("2-D order {order}");
    assert!(order > 1.8, "order {order}");
}

/// Two conducting materials side by side in the multi-material module, 1-D, walls at
/// both ends: `a` on [0, L/2] with a hot slab [0, L/8] at 400 K over 300 K, `b` on
/// [L/2, L] at 300 K, both the test conductor. The interface is adiabatic: `a` follows
/// the exact solution with insulated ends at 0 and L/2 (the slab [-L/8, L/8] of period
/// L), its last cell warming by 0.8 K, while `b` stays at 300 K (had the interface
/// conducted, b's first cell would have warmed by about as much) and each material's
/// energy stays; on one level and on two (the slab's fronts refined).
///
/// Both start at 300 K, the same pressure, so that the test sees conduction alone: b
/// at 350 K would push on a with its thermal pressure (0.05 Pa at the test material's
/// Grueneisen parameter of 1e-9) and move the interface by 1e-10 m, which changes the
/// materials' energies on their cells by 1e-8 relative.
#[test]
fn heat_conducts_within_each_material_not_across_their_interface() {
    let conductor = r#"(
            name: "conductor",
            eos: BirchMurnaghan((rho0: 1000.0, k0: 1.0e6, k0_prime: 4.0, gruneisen: Constant(1.0e-9), e0: 0.0)),
            thermal: (reference_temperature: 300.0, specific_heat: Constant(1000.0)),
            conductivity: Constant(2.0e4),
        )"#;
    let state = |m: &str, t: f64| format!(r#"(material: "{m}", density: 1000.0, velocity: [0.0], temperature: {t:?})"#);
    let exact = PeriodicSlab {
        lo: -0.125 * LENGTH,
        hi: 0.125 * LENGTH,
        ..exact()
    };
    for max_level in [0, 1] {
        let text = format!(
            r#"(
    title: "conduction in two materials",
    geometry: (cells: [128], prob_lo: [0.0], prob_hi: [{LENGTH:e}]),
    boundaries: (x: (lo: Reflecting, hi: Reflecting)),
    // A buffer of 6 cells: super-stepped, this conductor's fronts spread sqrt(D dt) =
    // 1.5e-4 m, two coarse cells, per coarse step; with a buffer of 2 they leave the
    // fine level between regrids and the two-level error grows to 1.8e-2 K, above one
    // level's (at CFL 0.125 a buffer of 2 is enough: 2.8e-3 K).
    amr: (max_grid_size: 32, blocking_factor: 4, max_level: {max_level}, n_error_buf: 6,
          criteria: [(name: "front", criterion: Gradient(field: "temperature", threshold: 1.0))]),
    time: (final_time: {FINAL_TIME:e}, cfl: 0.5),
    physics: MultiMaterial(materials: [
        (name: "a", model: Solid(material: {conductor}, conduction: true)),
        (name: "b", model: Solid(material: {conductor}, conduction: true)),
    ]),
    initial: Regions(
        background: {b},
        regions: [(shape: Box(lo: [-1.0], hi: [{half:e}]), state: {a}),
                  (shape: Box(lo: [-1.0], hi: [{eighth:e}]), state: {hot})],
    ),
    output: (plot_initial: false),
)"#,
            b = state("b", 300.0),
            a = state("a", 300.0),
            hot = state("a", 400.0),
            half = 0.5 * LENGTH,
            eighth = 0.125 * LENGTH,
        );
        let ran = run_text(&format!("conduction_two_materials_{max_level}"), &text);
        // The initial state: the same deck with no step.
        let start = run_text(
            &format!("conduction_two_materials_start_{max_level}"),
            &text.replace("cfl: 0.5)", "cfl: 0.5, max_steps: 0)"),
        );
        assert_eq!(start.summary.steps, 0);
        let profile = composite_field_1d(&ran, "temperature");
        let (mut error, mut b_off, mut a_last) = (0.0, 0.0f64, 0.0);
        for &(x0, x1, t) in &profile {
            if x1 <= 0.5 * LENGTH + 1e-12 {
                error += (t - exact.cell_average(x0, x1, FINAL_TIME)).abs() * (x1 - x0);
                a_last = t;
            } else {
                b_off = b_off.max((t - 300.0).abs());
            }
        }
        let error = error / (0.5 * LENGTH);
        // Each material's energy on its own cells, against the initial state's: a's
        // relative, b's absolute (it holds almost none at 300 K, the reference state).
        let change = |m: &str| material_energy(&ran, m) - material_energy(&start, m);
        let (drift_a, change_b) = ((change("a") / material_energy(&start, "a")).abs(), change("b").abs());
        let totals = ran.summary.totals.as_ref().expect("totals");
        let energy = totals.names.iter().position(|n| n == "total_energy").unwrap();
        eprintln!(
            "two materials, {} levels: L1 error of a {error:.3e} K, its last cell {a_last:.4} K, b off 300 K by at \
             most {b_off:.1e} K; energy drift of a {drift_a:.1e}, change of b {change_b:.1e} J/m^2, drift of the \
             fraction-weighted total {:.1e}",
            max_level + 1,
            totals.relative_drift[energy]
        );
        assert_eq!(ran.levels.len(), max_level + 1);
        assert!(
            a_last > 300.5,
            "a's last cell at {a_last} K: the test would not see heat cross"
        );
        assert!(b_off < 1e-6, "b changed by {b_off} K");
        // Measured 9.6e-3 K on one level of 128 cells, 3.8e-3 K with the fine level.
        let bound = if max_level == 0 { 1.2e-2 } else { 5e-3 };
        assert!(error < bound, "error {error}");
        // Measured 5.9e-13: a's last cell, 0.8 K warmer, pushes on b with 8e-4 Pa more
        // and the interface moves at about 2.5e-8 m/s, carrying some 1e-7 J/m^2 of a's
        // energy E u across (the one-material tests show conduction alone conserving
        // energy to round-off).
        assert!(drift_a < 1e-11, "a's energy drifts by {drift_a:e}");
        // Heat a's last cell's 0.8 K across would have put about 30 J/m^2 into b.
        assert!(change_b < 1e-6, "b's energy changed by {change_b:e} J/m^2");
    }
}

/// The energy of material `name` on the composite cells it occupies (its level set
/// negative), per area.
fn material_energy(ran: &RunOutcome, name: &str) -> f64 {
    let names: Vec<String> = ran
        .physics
        .module()
        .components()
        .iter()
        .map(|c| c.name.clone())
        .collect();
    let index = |n: &str| {
        names
            .iter()
            .position(|c| c == n)
            .unwrap_or_else(|| panic!("no {n} in {names:?}"))
    };
    let (energy, levelset) = (
        index(&format!("{name}.total_energy")),
        index(&format!("levelset_{name}")),
    );
    let mut sum = 0.0;
    for (l, q) in composite_cells(&ran.levels) {
        let level = &ran.levels[l];
        let patch = level
            .patches
            .iter()
            .find(|p| p.valid.contains(q))
            .expect("a valid cell");
        if patch.get(levelset, q) < 0.0 {
            sum += patch.get(energy, q) * level.geom.dx()[0];
        }
    }
    sum
}
