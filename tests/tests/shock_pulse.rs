//! The shock-pulse boundary (issue #16, the paper's sec. 3.1 setup B) in 1-D: a wall
//! pushing into Estane at Up = 500 m/s for 5 ns, then still for 2 ns, then letting go
//! (`inputs/verification/shock_pulse_1d.ron`). The binder behind the shock moves at Up,
//! and a point near the wall sees the pulse for its duration: the shock arrives at
//! x / Us, the release from the stopped wall at 5 ns + x / (c + u) (c the compressed
//! binder's sound speed), so 1 um from the wall the pulse lasts within 2 % of 5 ns.

use amr::plotfile::read_plotfile;
use verification::harness::{composite_field_1d, input, mean_over, plot_field, run};

const UP: f64 = 500.0;
const DURATION: f64 = 5e-9;

/// At the end of the push the binder between the wall and the shock moves at Up.
#[test]
fn the_pulse_drives_the_particle_velocity() {
    let out = run(
        "verification/shock_pulse_1d.ron",
        "pulse-plateau",
        &["time.final_time=5e-9".into()],
    );
    let u = composite_field_1d(&out, "x_velocity");
    let dx = 50e-6 / 500.0;
    // The shock: where the velocity passes Up / 2.
    let front = u
        .iter()
        .find(|c| c.2 < 0.5 * UP)
        .map(|c| c.0)
        .expect("a shock in the domain");
    let plateau = mean_over(&u, 3.0 * dx, front - 4.0 * dx, 20);
    let worst = u
        .iter()
        .filter(|c| c.0 > 3.0 * dx && c.1 < front - 4.0 * dx)
        .map(|c| (c.2 - UP).abs() / UP)
        .fold(0.0, f64::max);
    eprintln!("pulse: plateau {plateau:.3} m/s (worst cell {worst:.2e}), shock at {front:.3e} m");
    assert!(
        (plateau - UP).abs() < 1e-3 * UP && worst < 1e-2,
        "plateau {plateau}, worst {worst:e}"
    );
}

/// A probe 1 um from the wall sees the particle velocity above Up / 2 for the pulse's
/// duration (plotfiles every 0.05 ns), and after the wall has let go the binder near it
/// is nearly at rest.
#[test]
fn the_pulse_lasts_its_duration() {
    let out = run(
        "verification/shock_pulse_1d.ron",
        "pulse-duration",
        &["time.final_time=9e-9".into(), "output.plot_every_time=5e-11".into()],
    );
    let probe = 1e-6;
    let mut series: Vec<(f64, f64)> = Vec::new();
    for plt in &out.summary.plotfiles {
        let p = read_plotfile(std::path::Path::new(plt)).unwrap();
        let field = p.field_index("x_velocity").unwrap();
        let level = &p.levels[0];
        let cell = (probe / level.dx[0]) as i64;
        for (b, data) in level.boxes.iter().zip(&level.data) {
            if b.contains([cell, 0, 0]) {
                series.push((p.time, data[[field, 0, 0, (cell - b.lo[0]) as usize]]));
            }
        }
    }
    let crossing = |rising: bool| {
        series
            .windows(2)
            .find(|w| (w[0].1 < 0.5 * UP) == rising && (w[1].1 < 0.5 * UP) != rising)
            .map(|w| w[0].0 + (0.5 * UP - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0))
            .expect("the probe sees the pulse come and go")
    };
    let (arrival, departure) = (crossing(true), crossing(false));
    let duration = departure - arrival;
    let after = series.last().unwrap().1;
    eprintln!("pulse at 1 um: arrives {arrival:.3e} s, leaves {departure:.3e} s, lasts {duration:.4e} s; u at 9 ns {after:.2} m/s");
    assert!(
        (duration - DURATION).abs() < 0.02 * DURATION,
        "the pulse lasts {duration:e} s"
    );
    assert!(after.abs() < 0.05 * UP, "u = {after} m/s after the pulse");
}

/// The pulse face on a block of the multi-material module (Estane as its one material,
/// the setup B of the paper without the crystal) drives what it drives in the solid
/// module: the velocity profile at 12 ns within 1e-6 of the pulse velocity.
#[test]
fn the_pulse_drives_a_multi_material_block_as_it_drives_a_solid() {
    let solid = run("verification/shock_pulse_1d.ron", "pulse-solid", &[]);
    let text = std::fs::read_to_string(input("verification/shock_pulse_1d.ron"))
        .unwrap()
        .replace(
            r#"physics: Solid(material: "estane"),"#,
            r#"physics: MultiMaterial(materials: [(name: "estane", model: Solid(material: "estane"))]),"#,
        );
    let multi = verification::harness::run_text("pulse-multi", &text);
    assert_eq!(multi.summary.final_time, solid.summary.final_time);
    let (a, b) = (plot_field(&solid, 0, "x_velocity"), plot_field(&multi, 0, "x_velocity"));
    let worst = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    eprintln!("pulse into a multi-material block: largest velocity difference from the solid module {worst:.2e} m/s");
    assert!(worst < 1e-6 * 500.0);
}

/// The paper's pulse, 2118 m/s into Estane at rest, at CFL 0.5 (the step counts the
/// wall's speed: the mirrored ghost state moves at 2 U): the binder behind the shock
/// moves at Up within 0.1 % after 2 ns.
#[test]
fn the_paper_pulse_at_2118_m_per_s_drives_its_particle_velocity() {
    let text = std::fs::read_to_string(input("verification/shock_pulse_1d.ron"))
        .unwrap()
        .replace(
            "Pulse(velocity: 500.0, duration: 5e-9, hold: 2e-9)",
            "Pulse(velocity: 2118.0, duration: 5.5e-9, hold: 0.5e-9)",
        )
        .replace("final_time: 12e-9", "final_time: 2e-9");
    let out = verification::harness::run_text("pulse-2118", &text);
    let u = composite_field_1d(&out, "x_velocity");
    // The shock is 12.8 um in at 2 ns: the plateau between 1 and 10 um.
    let plateau = mean_over(&u, 1e-6, 10e-6, 50);
    eprintln!("2118 m/s pulse: plateau {plateau:.2} m/s");
    assert!((plateau - 2118.0).abs() < 1e-3 * 2118.0);
}
