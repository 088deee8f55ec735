//! The paper's case decks (`inputs/paper/`, issue #16) run in CI at their reduced size
//! for a few steps, so that none of them rots: every deck there loads, builds its
//! materials and image geometry, and steps with every cell physical.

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
