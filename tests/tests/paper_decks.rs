//! The paper's case decks (`inputs/paper/`, issue #16) run in CI at their reduced size
//! for a few steps, so that none of them rots: every deck there loads, builds its
//! materials and image geometry, and steps with every cell physical. The sec. 3.1
//! setups drive the binder at the impedance match, and in 1-D the crystal is shocked
//! to the flyer-binder-crystal impedance chain.

use verification::harness::{input, run};

#[test]
fn every_paper_deck_runs_its_first_steps() {
    let mut decks: Vec<String> = std::fs::read_dir(input("paper"))
        .unwrap()
        .filter_map(|e| {
            let name = e.ok()?.file_name().to_string_lossy().into_owned();
            name.ends_with(".ron").then_some(name)
        })
        .collect();
    decks.sort();
    assert!(decks.len() >= 2, "the paper's decks are missing: {decks:?}");
    for deck in &decks {
        let out = run(
            &format!("paper/{deck}"),
            &format!("paper-{deck}"),
            &["time.max_steps=3".into()],
        );
        eprintln!("{deck}: {} steps to {:e} s", out.summary.steps, out.summary.final_time);
        assert_eq!(out.summary.steps, 3, "{deck}");
    }
}

/// The centreline (x = 40 um) of a 2-D run's finest data: `(y, value)` per cell.
fn centreline(out: &verification::harness::Ran, field: &str) -> Vec<(f64, f64, f64)> {
    let finest = out.levels.len() - 1;
    let values = verification::harness::plot_field(out, finest, field);
    let level = &out.levels[finest];
    let (domain, dx) = (level.geom.domain, level.geom.dx());
    let i = (40e-6 / dx[0]) as i64;
    let mut line: Vec<(f64, f64, f64)> = domain
        .cells()
        .filter(|q| q[0] == i)
        .map(|q| ((q[1] as f64 + 0.5) * dx[1], values[domain.offset(q)], 0.0))
        .filter(|c| !c.1.is_nan())
        .collect();
    line.sort_by(|a, b| a.0.total_cmp(&b.0));
    line
}

/// Sec. 3.1 as the paper sets it up: after 1 ns the explicit flyer (setup A) drives the
/// binder surface at the impedance match of aluminium at 3 km/s on Estane (2117 m/s,
/// `amr impact`; the paper reports 2118) within 1 %, and after 2 ns the pulse face
/// (setup B) drives the binder below it into the domain at its 2118 m/s within 3 %:
/// measured 2154 m/s on the deck's 1-2 um cells, where the plateau behind the wall
/// oscillates by 2 % as a 1-D column's does at those cells (2074-2133 m/s at 1 um,
/// 2049-2138 at 2 um; clean, 2117.9, at 0.1 um: tests/tests/shock_pulse.rs).
#[test]
fn sec3_1_setups_drive_the_binder_at_the_impedance_match() {
    let a = run("paper/sec3_1_flyer.ron", "sec31-a", &["time.final_time=1e-9".into()]);
    let (material, velocity) = (centreline(&a, "material"), centreline(&a, "y_velocity"));
    let k = (0..material.len() - 1)
        .find(|&k| material[k].1 == 1.0 && material[k + 1].1 == 0.0)
        .expect("binder below the flyer");
    let surface = -0.5 * (velocity[k].1 + velocity[k + 1].1);
    // At 2 ns, between 2 and 10 um below the face (the shock is 13 um in).
    let b = run("paper/sec3_1_pulse.ron", "sec31-b", &["time.final_time=2e-9".into()]);
    let top: Vec<f64> = centreline(&b, "y_velocity")
        .iter()
        .filter(|c| c.0 > 110e-6 && c.0 < 118e-6)
        .map(|c| c.1)
        .collect();
    let pushed = -top.iter().sum::<f64>() / top.len() as f64;
    eprintln!("binder surface under the flyer at 1 ns {surface:.1} m/s; below the pulse face at 2 ns {pushed:.1} m/s");
    assert!((surface - 2117.3).abs() < 0.01 * 2117.3);
    assert!((pushed - 2118.0).abs() < 0.03 * 2118.0);
}

/// The crystal's shocked state from the 1-D impedance chain, flyer -> binder -> crystal
/// (hydrodynamic Hugoniots, no strength): the binder shocked from ambient by the flyer
/// (`impedance_match`), then the Riemann problem of that state, moving, against the
/// crystal at rest (the multi-material module's own Rankine-Hugoniot wave curves, two
/// shocks: the binder re-shocked, the crystal shocked). `(pressure, particle velocity)`.
fn impedance_chain(velocity: f64) -> (f64, f64) {
    use physics::materials::eos::Eos;
    use physics::materials::{impedance_match, load_material};
    use physics::multi::solid_side::SolidSide;
    let material = |name: &str| load_material(&input(&format!("materials/{name}.ron"))).unwrap();
    let (al, estane, hmx) = (material("aluminum"), material("estane"), material("hmx_epp"));
    let binder = impedance_match(&al, &estane, velocity).unwrap();
    let b = &binder.target;
    let shocked = SolidSide::new(&estane.eos, b.density, b.energy, b.pressure, 0.0);
    let rho0 = hmx.eos.reference_density();
    let e0 = hmx.eos.reference_energy();
    let at_rest = SolidSide::new(&hmx.eos, rho0, e0, hmx.eos.pressure(rho0, e0), 0.0);
    let star = physics::multi::riemann::solve(&shocked, binder.interface_velocity, &at_rest, 0.0, 0.0)
        .expect("the binder and the crystal stay in contact");
    (star.p, star.u)
}

/// The crystal's pressure behind its shock in 1-D, an aluminium flyer 25 um thick
/// striking 10 um of binder on the crystal (the order of the paper's setups, sec. 3.2
/// and 3.3), against the impedance chain and the paper: at 3.3 km/s the paper reports
/// about 25 GPa in HMX, at 1 km/s about 4 GPa and 550 m/s. The run's normal stress
/// -sigma_xx and velocity are averaged over the crystal's first microns after the
/// transmitted shock has left them, before the flyer's release arrives (at 4 ns and
/// 6 ns); the strength of the binder and of the EPP crystal (260 MPa) is in the run,
/// not in the chain.
///
/// Measured: 3.3 km/s 25.31 GPa and 2020.1 m/s against the chain's 24.96 GPa and 2002.5
/// m/s; 1 km/s 4.72 GPa and 608.5 m/s against 4.67 GPa and 609.3 m/s. The paper's
/// 25 GPa is the chain's; its 4 GPa and 550 m/s at 1 km/s lie below the chain, as do
/// the 2-D sec. 3.2 decks' 4.2-4.4 GPa and 580-587 m/s (issue #16 note).
#[test]
fn the_crystal_is_shocked_to_the_impedance_chain_at_3_3_and_1_km_per_s() {
    for (velocity, time, paper) in [
        (3300.0, 4.0e-9, "about 25 GPa"),
        (1000.0, 6.0e-9, "about 4 GPa, 550 m/s"),
    ] {
        let text = format!(
            r#"(
    title: "flyer, binder, crystal in 1-D at {velocity} m/s",
    geometry: (cells: [400], prob_lo: [0.0], prob_hi: [100e-6]),
    boundaries: (x: (lo: Outflow, hi: Outflow)),
    time: (final_time: {time:e}, cfl: 0.5),
    physics: MultiMaterial(materials: [
        (name: "flyer", model: Solid(material: "aluminum")),
        (name: "binder", model: Solid(material: "estane")),
        (name: "crystal", model: Solid(material: "hmx_epp")),
    ]),
    initial: Regions(
        background: (material: "void", density: 0.0, velocity: [0.0], pressure: 0.0),
        regions: [
            (shape: Box(lo: [2e-6], hi: [27e-6]), state: (material: "flyer", density: 2785.0, velocity: [{velocity:?}], pressure: 0.0)),
            (shape: Box(lo: [27e-6], hi: [37e-6]), state: (material: "binder", density: 1190.0, velocity: [0.0], pressure: 0.0)),
            (shape: Box(lo: [37e-6], hi: [100e-6]), state: (material: "crystal", density: 1900.0, velocity: [0.0], pressure: 0.0)),
        ],
    ),
    output: (plot_initial: false),
)"#
        );
        let ran = verification::harness::run_text(&format!("chain-{velocity}"), &text);
        let stress = verification::harness::composite_field_1d(&ran, "stress_xx");
        let speed = verification::harness::composite_field_1d(&ran, "x_velocity");
        // The crystal's shocked cells: from 1.5 um past its face to 3 um short of where
        // its stress falls to half the peak (the shock front).
        let peak = stress.iter().filter(|c| c.0 > 38e-6).map(|c| -c.2).fold(0.0, f64::max);
        let front = stress
            .iter()
            .filter(|c| c.0 > 38e-6 && -c.2 > 0.5 * peak)
            .map(|c| c.1)
            .fold(0.0, f64::max);
        let (a, b) = (38.5e-6, front - 3e-6);
        let p = -verification::harness::mean_over(&stress, a, b, 8);
        let u = verification::harness::mean_over(&speed, a, b, 8);
        let (p_chain, u_chain) = impedance_chain(velocity);
        eprintln!(
            "{velocity} m/s at {time:e} s: crystal -sigma_xx {:.2} GPa and u {u:.1} m/s over [{a:.2e}, {b:.2e}] \
             (front at {front:.2e}); chain {:.2} GPa, {u_chain:.1} m/s; paper {paper}",
            p / 1e9,
            p_chain / 1e9,
        );
        assert!(b - a > 5e-6, "the shocked crystal is too thin to average: [{a}, {b}]");
        assert!(
            (p - p_chain).abs() < 0.03 * p_chain,
            "{p} Pa against the chain's {p_chain}"
        );
        assert!(
            (u - u_chain).abs() < 0.02 * u_chain,
            "{u} m/s against the chain's {u_chain}"
        );
    }
}
