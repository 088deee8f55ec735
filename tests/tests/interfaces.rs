//! Sharp material interfaces (`physics::multi`: level sets and the Riemann ghost-fluid
//! method) on two-material shock tubes against the exact solution, whose star states
//! are listed in ../shared/references/multimaterial.md: the plateaus between the waves,
//! the fronts, and the interface, which the level set must place where the exact
//! contact is.

use verification::exact_riemann::{ExactRiemann, GasState, Wave};
use verification::harness::{composite_field_1d, crossing, mean_over, plot_field, run, worst};

/// A tube: its deck and exact initial states.
struct Tube {
    deck: &'static str,
    left: GasState,
    right: GasState,
    x0: f64,
    t: f64,
}

/// What a run measured against the exact solution.
#[derive(Debug)]
struct Measured {
    /// Largest relative error of the mean density, velocity and pressure over each of
    /// the two star regions (three cells kept clear of every wave) that is wider than
    /// that.
    plateau: f64,
    /// The interface (where the `material` field changes) from the exact contact, in
    /// cells.
    interface_cells: f64,
    /// The largest distance of a shock front (its half-jump crossing in density) from
    /// the exact shock, in cells.
    front_cells: f64,
    /// L1 density error.
    l1_density: f64,
    /// The relative error of each material's mass and of the total energy at the end
    /// (`run_summary.json`'s totals) against the exact solution's (which counts what
    /// entered through the boundaries): the ghost-fluid method is not conservative.
    totals: Vec<f64>,
}

/// The exact solution's mass of the left and the right material and its total energy
/// on [0, 1] at time t (midpoint rule on 10^5 points).
fn exact_totals(exact: &ExactRiemann, x0: f64, t: f64) -> Vec<f64> {
    let n = 100_000;
    let h = 1.0 / n as f64;
    let mut totals = vec![0.0; 3];
    for i in 0..n {
        let x = (i as f64 + 0.5) * h;
        let xi = (x - x0) / t;
        let u = exact.conserved_at(xi);
        totals[if exact.is_left_material(xi) { 0 } else { 1 }] += u[0] * h;
        totals[2] += u[2] * h;
    }
    totals
}

fn gas(rho: f64, u: f64, p: f64, gamma: f64, p_inf: f64) -> GasState {
    GasState {
        rho,
        u,
        p,
        gamma,
        p_inf,
    }
}

/// The L1 density error of a composite 1-D profile (uniform or refined) against the
/// exact solution started at `x0`, at time `t`: each cell against the exact average
/// over itself.
fn l1_density(rho: &[(f64, f64, f64)], exact: &ExactRiemann, x0: f64, t: f64) -> f64 {
    rho.iter()
        .map(|c| (c.2 - exact.cell_averages(x0, t, c.0, c.1, 1)[0].rho).abs() * (c.1 - c.0))
        .sum()
}

fn measure(tube: &Tube, name: &str, overrides: &[&str]) -> Measured {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let out = run(tube.deck, name, &overrides);
    assert_eq!(out.summary.final_time, tube.t, "the run must end exactly at t");
    let exact = ExactRiemann::new(tube.left, tube.right);
    let rho = composite_field_1d(&out, "density");
    let u = composite_field_1d(&out, "x_velocity");
    let p = composite_field_1d(&out, "pressure");
    let material = composite_field_1d(&out, "material");
    // The finest cells (the interface and the shocks are on the finest level).
    let dx = rho.iter().map(|c| c.1 - c.0).fold(f64::INFINITY, f64::min);
    let at = |speed: f64| tube.x0 + speed * tube.t;
    let edges = exact.wave_edges();
    let (left_tail, contact, right_tail) = (at(edges[1]), at(edges[2]), at(edges[3]));
    let margin = 3.0 * dx;
    let rel = |value: f64, want: f64| ((value - want) / want).abs();
    let mut plateau: f64 = 0.0;
    // A star region narrower than its margins and a few cells (the shocked air of the
    // water-air tube spans five cells at 200) has no plateau to measure.
    for (a, b, rho_star) in [
        (left_tail + margin, contact - margin, exact.rho_star_left()),
        (contact + margin, right_tail - margin, exact.rho_star_right()),
    ]
    .into_iter()
    .filter(|(a, b, _)| b - a > 2.0 * dx)
    {
        plateau = plateau
            .max(rel(mean_over(&rho, a, b, 1), rho_star))
            .max(rel(mean_over(&u, a, b, 1), exact.u_star()))
            .max(rel(mean_over(&p, a, b, 1), exact.p_star()));
    }
    let interface = crossing(&material, 0.5, 0.0, 1.0);
    let mut front_cells: f64 = 0.0;
    // Each shock is searched for on its side of the interface, clear of the jump there.
    for (wave, from, to, ahead, behind) in [
        (
            exact.left_wave(),
            0.0,
            contact - 2.0 * dx,
            tube.left.rho,
            exact.rho_star_left(),
        ),
        (
            exact.right_wave(),
            contact + 2.0 * dx,
            1.0,
            tube.right.rho,
            exact.rho_star_right(),
        ),
    ] {
        if let Wave::Shock { speed } = wave {
            if (behind - ahead).abs() < 1e-3 * ahead {
                continue; // no shock: the helium tube's helium is already at p*
            }
            let x = crossing(&rho, 0.5 * (ahead + behind), from, to);
            front_cells = front_cells.max((x - at(speed)).abs() / dx);
        }
    }
    let l1_density = l1_density(&rho, &exact, tube.x0, tube.t);
    let m = Measured {
        plateau,
        interface_cells: (interface - contact).abs() / dx,
        front_cells,
        l1_density,
        totals: {
            let last = out
                .summary
                .totals
                .as_ref()
                .expect("a multi-material run reports totals")
                .values
                .last()
                .cloned()
                .expect("rows");
            let want = exact_totals(&exact, tube.x0, tube.t);
            last.iter().zip(&want).map(|(v, w)| ((v - w) / w).abs()).collect()
        },
    };
    eprintln!("{}: {m:?}", tube.deck);
    m
}

/// Runs `tube` and checks its plateaus against `plateau`, its shocks (two cells), its
/// interface (one cell), and its materials' masses and total energy against `totals`.
fn check(tube: Tube, plateau: f64, totals: f64, name: &str) -> Measured {
    check_with(tube, plateau, totals, name, &[])
}

fn check_with(tube: Tube, plateau: f64, totals: f64, name: &str, overrides: &[&str]) -> Measured {
    let m = measure(&tube, name, overrides);
    let worst_total = m.totals.iter().copied().fold(0.0, f64::max);
    assert!(
        worst_total < totals,
        "{}: a total is off by {worst_total:.3e} (bound {totals})",
        tube.deck
    );
    assert!(
        m.plateau < plateau,
        "{}: plateau error {:.3e} above {plateau}",
        tube.deck,
        m.plateau
    );
    assert!(
        m.front_cells < 2.0,
        "{}: a shock is {:.2} cells off",
        tube.deck,
        m.front_cells
    );
    assert!(
        m.interface_cells < 1.0,
        "{}: the interface is {:.2} cells off",
        tube.deck,
        m.interface_cells
    );
    m
}

#[test]
fn gas_gas_tube() {
    let tube = Tube {
        deck: "verification/interface_gas_gas.ron",
        left: gas(1.0, 0.0, 1e5, 1.4, 0.0),
        right: gas(0.125, 0.0, 1e4, 1.2, 0.0),
        x0: 0.5,
        t: 7e-4,
    };
    check(tube, 1e-2, 1.5e-2, "interface-gas-gas");
}

#[test]
fn air_helium_tube() {
    let tube = Tube {
        deck: "verification/interface_air_helium.ron",
        left: gas(1.0, 0.0, 1.0, 1.4, 0.0),
        right: gas(0.125, 0.0, 0.1, 1.667, 0.0),
        x0: 0.5,
        t: 0.25,
    };
    check(tube, 1e-2, 1e-2, "interface-air-helium");
}

/// The transmitted shock leaves the interface with the start-up error of a shock
/// formed at a discontinuity (an entropy layer like wall heating, Menikoff, SIAM J.
/// Sci. Comput. 15, 1994): its density is 3.5 % low over about eight cells beside the
/// interface, at any resolution. At 200 cells the shocked gas is ten cells wide; at
/// 800 it has a plateau beyond that layer.
#[test]
fn helium_into_gas_tube() {
    let tube = Tube {
        deck: "verification/interface_helium_gas.ron",
        left: gas(3.175962, 9.434992, 100.0, 1.667, 0.0),
        right: gas(1.0, 0.0, 1.0, 1.2, 0.0),
        x0: 0.2,
        t: 0.045,
    };
    check_with(tube, 1e-2, 2e-2, "interface-helium-gas", &["geometry.cells.0=800"]);
}

/// The strong air shock on water that breaks the original ghost-fluid method.
#[test]
fn strong_air_shock_on_water() {
    let tube = Tube {
        deck: "verification/interface_air_water_shock.ron",
        left: gas(0.00596521, 911.8821, 1000.0, 1.4, 0.0),
        right: gas(1.0, 0.0, 1.0, 7.15, 3309.0),
        x0: 0.5,
        t: 7e-4,
    };
    check(tube, 1e-2, 1e-2, "interface-air-water-shock");
}

/// Water-air: the sharp interface must beat the diffuse-interface run of the Euler
/// module (`water_air.ron`, the materials mixed) at the same resolution in L1 density,
/// and keep the interface within a cell. The pressure of water is (gamma - 1) rho e -
/// gamma p_inf with gamma p_inf = 2.6e9 Pa: a 0.1 % error in its energy is 20 % of the
/// star pressure, so the plateau is held to 5 %.
#[test]
fn water_air_tube_beats_the_diffuse_interface() {
    let left = gas(1000.0, 0.0, 1e9, 4.4, 6e8);
    let right = gas(50.0, 0.0, 1e5, 1.4, 0.0);
    let sharp = check(
        Tube {
            deck: "verification/interface_water_air.ron",
            left,
            right,
            x0: 0.7,
            t: 240e-6,
        },
        5e-2,
        // The shocked air is five cells wide at 200 cells: its mass is 6.4 % off.
        1e-1,
        "interface-water-air",
    );
    let diffuse = run("verification/water_air.ron", "interface-water-air-diffuse", &[]);
    let exact = ExactRiemann::new(left, right);
    let diffuse_l1 = l1_density(&composite_field_1d(&diffuse, "density"), &exact, 0.7, 240e-6);
    eprintln!(
        "water-air L1(rho): sharp {:.4e}, diffuse {diffuse_l1:.4e}",
        sharp.l1_density
    );
    assert!(
        sharp.l1_density < diffuse_l1,
        "sharp {} vs diffuse {diffuse_l1}",
        sharp.l1_density
    );
}

/// The largest deviation of pressure from `p0` (relative) and of the velocity from
/// `u0` (relative to `speed`) over every valid cell of every level of `out`.
fn worst_departure(out: &apps::run::RunOutcome, p0: f64, u0: &[f64], speed: f64) -> (f64, f64) {
    let (mut pressure, mut velocity) = (0.0f64, 0.0f64);
    for l in 0..out.levels.len() {
        let valid: Vec<usize> = out.levels[l]
            .patches
            .iter()
            .flat_map(|p| p.valid.cells())
            .map(|q| out.levels[l].geom.domain.offset(q))
            .collect();
        let p = plot_field(out, l, "pressure");
        pressure = pressure.max(worst(valid.iter().map(|&o| (p[o] - p0).abs() / p0)));
        for (d, axis) in ["x_velocity", "y_velocity", "z_velocity"]
            .iter()
            .enumerate()
            .take(u0.len())
        {
            let u = plot_field(out, l, axis);
            velocity = velocity.max(worst(valid.iter().map(|&o| (u[o] - u0[d]).abs() / speed)));
        }
    }
    (pressure, velocity)
}

/// An air bubble at rest in water stays at rest to round-off (1-D, 2000 steps; 2-D,
/// 400 steps, the interface at every angle): the Riemann problem of an interface in
/// equilibrium is solved exactly, so its ghost values are the materials' own states.
/// (The water's sound speed crosses the domain 20 times in the 1-D run.)
#[test]
fn bubble_at_rest_stays_at_rest() {
    for (deck, dim, steps) in [
        ("verification/interface_bubble_1d.ron", 1, 2000),
        ("verification/interface_bubble_2d.ron", 2, 400),
    ] {
        let out = run(deck, &format!("bubble-{dim}d"), &[]);
        assert_eq!(out.summary.steps, steps);
        // The water's sound speed, sqrt(7 (1 + 3000) / 1), measures the velocity.
        let (pressure, velocity) = worst_departure(&out, 1.0, &vec![0.0; dim], (7.0f64 * 3001.0).sqrt());
        eprintln!("{deck}: {steps} steps, |p - 1| <= {pressure:.2e}, |u| / c <= {velocity:.2e}");
        // Water's pressure is 6 rho e - 21000: its round-off is that of p + p_inf = 3001.
        assert!(
            pressure < 1e-13 * 3001.0 && velocity < 1e-12,
            "{deck}: p {pressure:e}, u {velocity:e}"
        );
    }
}

/// A disc of water moving with the air at (300, 200) m/s through a periodic box, on two
/// refined levels that follow its interface: pressure and velocity stay uniform, and
/// the disc keeps its area (the level set moves it without losing water).
#[test]
fn interface_in_uniform_flow_keeps_pressure_and_velocity() {
    // To 4e-4: the disc has crossed the high x face (at t = 1.7e-4).
    let out = run(
        "verification/interface_disc_sharp_2d.ron",
        "disc-sharp-2d",
        &["time.final_time=4e-4".into()],
    );
    assert_eq!(out.summary.final_time, 4e-4);
    assert!(out.levels.len() == 3, "two refined levels follow the interface");
    let (pressure, velocity) = worst_departure(&out, 1e5, &[300.0, 200.0], 300.0f64.hypot(200.0));
    // The water's area: the cells of the finest level (which holds the whole
    // interface) inside it, plus the coarser cells inside it that no finer one covers.
    let water_area = water_cells_area(&out);
    let exact = std::f64::consts::PI * 0.2 * 0.2;
    let area_error = (water_area - exact).abs() / exact;
    eprintln!("disc: |p - p0| / p0 <= {pressure:.2e}, |u - u0| / |u0| <= {velocity:.2e}, area error {area_error:.2e}");
    // Round-off in the water's pressure is that of p + p_inf = 6001 p0.
    assert!(
        pressure < 1e-13 * 6001.0 && velocity < 1e-12,
        "p {pressure:e}, u {velocity:e}"
    );
    assert!(area_error < 1e-2, "the disc's area is off by {area_error:e}");
    // In a periodic box every total is constant but for the ghost-fluid method's drift.
    let drift = &out.summary.totals.as_ref().expect("totals").relative_drift;
    eprintln!("disc: drift of the water's mass, the air's and the energy {drift:?}");
    // (A cell counts whole for the material present: the totals move by cells.)
    assert!(drift.iter().all(|&d| d < 1e-2), "{drift:?}");
}

/// The area of the cells whose `material` is 0 (the first material), on the composite
/// grid (each level's cells that no finer level covers).
fn water_cells_area(out: &apps::run::RunOutcome) -> f64 {
    let mut area = 0.0;
    for l in 0..out.levels.len() {
        let level = &out.levels[l];
        let material = plot_field(out, l, "material");
        let dx = level.geom.dx();
        let finer = out.levels.get(l + 1);
        for q in level.patches.iter().flat_map(|p| p.valid.cells()) {
            let covered = finer.is_some_and(|f| {
                let r = f.geom.domain.size()[0] / level.geom.domain.size()[0];
                f.patches.iter().any(|p| p.valid.contains([q[0] * r, q[1] * r, q[2]]))
            });
            if !covered && material[level.geom.domain.offset(q)] == 0.0 {
                area += dx[0] * dx[1];
            }
        }
    }
    area
}

/// A level set between two copies of one gas changes nothing: Sod's tube gives the
/// single-material run's L1 density error against the exact solution (within 10 %) and
/// its plateaus, with the interface on the exact contact.
#[test]
fn the_same_gas_on_both_sides_reproduces_sod() {
    let left = gas(1.0, 0.0, 1.0, 1.4, 0.0);
    let right = gas(0.125, 0.0, 0.1, 1.4, 0.0);
    let tube = |deck| Tube {
        deck,
        left,
        right,
        x0: 0.5,
        t: 0.2,
    };
    let sharp = check(
        tube("verification/interface_same_gas_sod.ron"),
        1e-2,
        1.5e-2,
        "interface-same-gas",
    );
    let single = run("verification/sod.ron", "interface-same-gas-single", &[]);
    let exact = ExactRiemann::new(left, right);
    let single_l1 = l1_density(&composite_field_1d(&single, "density"), &exact, 0.5, 0.2);
    eprintln!(
        "Sod L1(rho): level set {:.4e}, one material {single_l1:.4e}",
        sharp.l1_density
    );
    assert!(
        sharp.l1_density < 1.1 * single_l1,
        "level set {} vs one material {single_l1}",
        sharp.l1_density
    );
}

/// A run continued from a checkpoint of the refined sharp-interface deck writes the
/// same bytes as the run that went through, and so do one and two threads.
#[test]
fn sharp_interfaces_restart_and_thread_counts_give_the_same_bytes() {
    let deck = "verification/interface_disc_sharp_2d.ron";
    let steps = |n: u64| {
        vec![
            format!("time.max_steps={n}"),
            "output.checkpoint_every_steps=4".into(),
            "output.plot_every_steps=4".into(),
        ]
    };
    let full =
        verification::harness::assert_restart_identity(deck, "sharp-restart", &steps(8), "chk00004.h5", "plt00008");
    verification::harness::assert_thread_identity(deck, "sharp-threads-1", &steps(8), &full);
}

/// 3-D: a shock about to strike a helium sphere, on two levels, runs its steps with
/// every cell physical and the sphere in place.
#[test]
fn shock_on_a_sphere_in_3d_runs() {
    let out = run(
        "verification/interface_shock_bubble_3d.ron",
        "shock-sphere-3d",
        &["time.max_steps=6".into()],
    );
    assert_eq!(out.summary.steps, 6);
    assert_eq!(out.levels.len(), 2);
    let material = plot_field(&out, 0, "material");
    let helium = material.iter().filter(|&&m| m == 1.0).count() as f64;
    // The sphere's volume in coarse cells (16^3 of the unit box): 4/3 pi 0.2^3 16^3.
    let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.2f64.powi(3) * 4096.0;
    assert!(
        (helium - exact).abs() < 0.1 * exact,
        "{helium} helium cells, {exact} expected"
    );
}

/// The gas-gas tube on three subcycled levels, the interface and the shocks on the
/// finest: the plateaus, fronts and interface of the uniform run at the finest
/// resolution (400 cells), at a fifth of its cell-updates.
#[test]
fn gas_gas_tube_on_three_levels_matches_the_uniform_finest_run() {
    let tube = |deck| Tube {
        deck,
        left: gas(1.0, 0.0, 1e5, 1.4, 0.0),
        right: gas(0.125, 0.0, 1e4, 1.2, 0.0),
        x0: 0.5,
        t: 7e-4,
    };
    let refined = check(
        tube("verification/interface_gas_gas_amr.ron"),
        1e-2,
        1.5e-2,
        "interface-gas-gas-amr",
    );
    let uniform = check_with(
        tube("verification/interface_gas_gas.ron"),
        1e-2,
        1.5e-2,
        "interface-gas-gas-400",
        &["geometry.cells.0=400"],
    );
    let updates = |name: &str, o: &[&str]| {
        run(
            name,
            &format!("updates-{}", o.len()),
            &o.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
        )
        .summary
        .cell_updates
        .total
    };
    let (a, b) = (
        updates("verification/interface_gas_gas_amr.ron", &[]),
        updates("verification/interface_gas_gas.ron", &["geometry.cells.0=400"]),
    );
    eprintln!("three levels: {refined:?}, {a} cell-updates; uniform 400: {uniform:?}, {b}");
    assert!(
        refined.l1_density < 1.5 * uniform.l1_density,
        "L1 {} vs {}",
        refined.l1_density,
        uniform.l1_density
    );
    assert!((a as f64) < 0.3 * b as f64, "{a} cell-updates against {b}");
}

/// The gas-gas tube deck along `axis` of a `dim`-dimensional box four cells wide and
/// periodic across.
fn tube_along(axis: usize, dim: usize) -> String {
    let (mut cells, mut lo, mut hi, mut velocity) = (vec![4; dim], vec![0.0; dim], vec![0.25; dim], vec!["0.0"; dim]);
    cells[axis] = 200;
    lo[axis] = 0.0;
    hi[axis] = 1.0;
    velocity[axis] = "0.0";
    let names = ["x", "y", "z"];
    let boundaries: Vec<String> = (0..dim)
        .map(|d| {
            let bc = if d == axis { "Outflow" } else { "Periodic" };
            format!("{}: (lo: {bc}, hi: {bc})", names[d])
        })
        .collect();
    let v = velocity.join(", ");
    format!(
        r#"(
    geometry: (cells: {cells:?}, prob_lo: {lo:?}, prob_hi: {hi:?}),
    boundaries: ({}),
    amr: (max_grid_size: 32, blocking_factor: 4),
    time: (final_time: 7e-4, cfl: 0.5, fixed_dt: 3.5e-6),
    physics: MultiMaterial(materials: [(name: "left", model: Gas(gamma: 1.4)), (name: "right", model: Gas(gamma: 1.2))]),
    initial: Regions(
        background: (material: "left", density: 1.0, velocity: [{v}], pressure: 1e5),
        regions: [(shape: HalfSpace(axis: {axis}, above: 0.5), state: (material: "right", density: 0.125, velocity: [{v}], pressure: 1e4))],
    ),
    output: (plot_initial: false),
)"#,
        boundaries.join(", ")
    )
}

/// The tube along y in 2-D and along z in 3-D gives the 1-D run's density on every
/// line along the axis: normals, ghost values and level sets treat the axes alike. Not
/// bit for bit: the pseudo-time step of reinitialisation counts every axis's cell size,
/// which moves the level sets' values off the interface by round-off and the density by
/// 1e-9; with the 1-D run's pseudo-step the three runs were measured bit-identical.
#[test]
fn the_tube_along_y_and_z_equals_the_one_along_x() {
    // One fixed step for all (the stable step of a 2-D box counts its transverse axis).
    let one = run(
        "verification/interface_gas_gas.ron",
        "tube-axis-x",
        &["time.fixed_dt=3.5e-6".into()],
    );
    let reference = plot_field(&one, 0, "density");
    for (axis, dim) in [(1, 2), (2, 3)] {
        let out = verification::harness::run_text(&format!("tube-axis-{axis}"), &tube_along(axis, dim));
        let rho = plot_field(&out, 0, "density");
        let domain = out.levels[0].geom.domain;
        let mut worst: f64 = 0.0;
        for q in domain.cells() {
            worst = worst.max((rho[domain.offset(q)] - reference[q[axis] as usize]).abs());
        }
        eprintln!("tube along axis {axis} in {dim}-D: largest density difference from 1-D {worst:.2e}");
        assert!(worst < 1e-8, "axis {axis}: {worst:e}");
    }
}

/// Water released into void through its free surface: the ghost-fluid surface holds
/// the void's pressure (0), and the water behind it reaches the exact state of the
/// rarefaction to p = 0 (Toro's fan with p shifted by p_inf): u* = 492.21 m/s,
/// rho* = 800.20; the surface moves at u*; no water is lost.
#[test]
fn water_released_into_void() {
    let out = run("verification/interface_water_void.ron", "water-void", &[]);
    let (gamma, p_inf, rho0, p0, t) = (4.4f64, 6e8, 1000.0, 1e9, 100e-6);
    let big_p0 = p0 + p_inf;
    let c0 = (gamma * big_p0 / rho0).sqrt();
    let ratio: f64 = p_inf / big_p0;
    let u_star = 2.0 * c0 / (gamma - 1.0) * (1.0 - ratio.powf((gamma - 1.0) / (2.0 * gamma)));
    let rho_star = rho0 * ratio.powf(1.0 / gamma);
    let c_star = (gamma * p_inf / rho_star).sqrt();
    let (tail, surface) = (0.5 + (u_star - c_star) * t, 0.5 + u_star * t);
    let rho = composite_field_1d(&out, "density");
    let u = composite_field_1d(&out, "x_velocity");
    let p = composite_field_1d(&out, "pressure");
    let material = composite_field_1d(&out, "material");
    let dx = 1.0 / 200.0;
    let (a, b) = (tail + 4.0 * dx, surface - 4.0 * dx);
    let u_error = (mean_over(&u, a, b, 3) - u_star).abs() / u_star;
    let rho_error = (mean_over(&rho, a, b, 3) - rho_star).abs() / rho_star;
    let p_error = mean_over(&p, a, b, 3).abs() / p0;
    let position = crossing(&material, -0.5, 0.0, 1.0);
    let surface_cells = (position - surface).abs() / dx;
    let drift = out.summary.totals.as_ref().expect("totals").relative_drift[0];
    eprintln!(
        "water into void: u* {u_error:.2e}, rho* {rho_error:.2e}, |p| / p0 {p_error:.2e}, surface {surface_cells:.2} cells off, mass drift {drift:.2e}"
    );
    assert!(u_error < 1e-2 && rho_error < 5e-3, "u* {u_error:e}, rho* {rho_error:e}");
    assert!(p_error < 1e-3, "the released water's pressure is {p_error:e} p0");
    assert!(surface_cells < 1.0, "the surface is {surface_cells} cells off");
    assert!(drift < 1e-2, "the water's mass drifted by {drift:e}");
}

/// Three materials and void in 2-D: the benchmark deck (an air shock, a water column
/// with a helium bubble inside) with the right quarter of the box void, so the water
/// faces air, helium and void. It runs its steps with every material present and its
/// mass within 1 % (the shocked air enters through the left face: its drift is not
/// bounded), on a coarser grid than the benchmark's.
#[test]
fn three_materials_and_void_in_2d() {
    let text = std::fs::read_to_string(verification::harness::input("bench/three_materials_2d.ron"))
        .unwrap()
        .replace("cells: [128, 128]", "cells: [64, 64]")
        .replace("max_steps: 40", "max_steps: 30")
        .replace(
            "            (shape: Sphere(center: [0.55, 0.5], radius: 0.12),",
            "            (shape: Box(lo: [0.8, -1.0], hi: [2.0, 2.0]),\n             state: (material: \"void\", density: 0.0, velocity: [0.0, 0.0], pressure: 0.0)),\n            (shape: Sphere(center: [0.55, 0.5], radius: 0.12),",
        )
        .replace("Sphere(center: [0.55, 0.5], radius: 0.3)", "Box(lo: [0.3, 0.2], hi: [0.9, 0.8])");
    let out = verification::harness::run_text("three-materials-void", &text);
    assert_eq!(out.summary.steps, 30);
    let material = plot_field(&out, 0, "material");
    for m in [-1.0, 0.0, 1.0, 2.0] {
        assert!(material.contains(&m), "material {m} is missing");
    }
    let totals = out.summary.totals.as_ref().expect("totals");
    eprintln!(
        "three materials and void: drift {:?} ({:?})",
        totals.relative_drift, totals.names
    );
    assert!(
        totals.relative_drift[1] < 1e-2 && totals.relative_drift[2] < 1e-2,
        "{:?}",
        totals.relative_drift
    );
}
