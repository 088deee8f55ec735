//! The elastoplastic solid module against exact solutions: the copper piston (Jackson &
//! Nikiforakis, arXiv 1806.00706, sec. 6.1) and Wilkins's aluminium plate impact
//! (Wilkins, "Computer Simulation of Dynamic Phenomena", 1999), each an elastic
//! precursor at the Hugoniot elastic limit followed by a plastic shock. The exact
//! states come from the jump conditions (`verification::elastoplastic`) for the very
//! material the run used, and are checked against the published figures of the
//! project's verification.md; the runs are checked against the exact states: plateaus,
//! front positions, 2-D along y against 1-D, and two AMR levels.

use apps::run::RunOutcome;
use verification::elastoplastic::{PistonSolution, UniaxialState};
use verification::harness::{component, composite_field_1d, crossing, mean_over, plot_field, run};

/// A composite 1-D profile: `(x_lo, x_hi, value)` per cell, in increasing x.
type Profile = Vec<(f64, f64, f64)>;

/// A verification deck: the piston frame's wall speed and the final time.
struct Problem {
    deck: &'static str,
    piston: f64,
    time: f64,
}

const COPPER: Problem = Problem {
    deck: "verification/copper_piston.ron",
    piston: 20.0,
    time: 150e-6,
};

const WILKINS: Problem = Problem {
    deck: "verification/wilkins_plate.ron",
    piston: 400.0,
    time: 5e-6,
};

fn exact(out: &RunOutcome, problem: &Problem) -> PistonSolution {
    let solid = out.physics.solid().expect("a solid deck");
    PistonSolution::new(solid.material(), problem.piston)
}

/// Where a front is: the equivalent sharp front (the position that holds the same
/// mass between `a`, in the plateau behind, and `b`, in the one ahead, given their
/// densities; insensitive to how the front is smeared) and the middle of the normal
/// stress's jump (which is not).
struct Front {
    name: &'static str,
    sharp: f64,
    middle: f64,
    exact: f64,
}

/// What a run gives and what it should give.
struct Comparison {
    /// (quantity, measured, exact, relative error) on both plateaus.
    plateaus: Vec<(String, f64, f64, f64)>,
    fronts: Vec<Front>,
}

/// Plateau means over the middle half of each plateau (away from the fronts and from
/// the wall-heating error next to the wall) and the fronts' positions, against the
/// exact solution shifted to the piston frame (velocities - piston speed, fronts at
/// (U - piston) t from the wall).
fn compare(out: &RunOutcome, problem: &Problem, exact: &PistonSolution) -> Comparison {
    let t = problem.time;
    let x_pre = (exact.precursor.speed - problem.piston) * t;
    let x_pl = (exact.plastic.speed - problem.piston) * t;
    let fields: Vec<(&str, Profile)> = ["density", "x_velocity", "pressure", "stress_xx"]
        .into_iter()
        .map(|f| (f, composite_field_1d(out, f)))
        .collect();
    let value = |s: &UniaxialState, f: &str| match f {
        "density" => s.rho,
        "x_velocity" => s.u,
        "pressure" => s.p,
        _ => s.sigma_xx,
    };
    let pre_window = (x_pl + 0.25 * (x_pre - x_pl), x_pl + 0.75 * (x_pre - x_pl));
    let pl_window = (0.25 * x_pl, 0.75 * x_pl);
    let mut plateaus = Vec::new();
    for (wave, state, (a, b)) in [
        ("precursor", &exact.precursor.behind, pre_window),
        ("plastic", &exact.plastic.behind, pl_window),
    ] {
        for (f, profile) in &fields {
            let shift = if *f == "x_velocity" { problem.piston } else { 0.0 };
            let measured = mean_over(profile, a, b, 4) + shift;
            let want = value(state, f);
            plateaus.push((
                format!("{wave} {f}"),
                measured,
                want,
                (measured - want).abs() / want.abs(),
            ));
        }
    }
    let (density, stress) = (&fields[0].1, &fields[3].1);
    let end = density.last().expect("cells").1;
    let (mid_pre, mid_pl) = (0.5 * (pre_window.0 + pre_window.1), 0.5 * (pl_window.0 + pl_window.1));
    let ahead = (x_pre + 0.5 * (end - x_pre), end);
    let (rho_pl, rho_pre) = (
        mean_over(density, pl_window.0, pl_window.1, 4),
        mean_over(density, pre_window.0, pre_window.1, 4),
    );
    let rho_ambient = mean_over(density, ahead.0, ahead.1, 4);
    let (s0, s1, s2) = (
        exact.ambient.sigma_xx,
        exact.precursor.behind.sigma_xx,
        exact.plastic.behind.sigma_xx,
    );
    let fronts = vec![
        Front {
            name: "precursor",
            sharp: sharp_front(density, mid_pre, ahead.0, rho_pre, rho_ambient),
            middle: crossing(stress, 0.5 * (s0 + s1), mid_pre, ahead.0),
            exact: x_pre,
        },
        Front {
            name: "plastic",
            sharp: sharp_front(density, mid_pl, mid_pre, rho_pl, rho_pre),
            middle: crossing(stress, 0.5 * (s1 + s2), mid_pl, mid_pre),
            exact: x_pl,
        },
    ];
    Comparison { plateaus, fronts }
}

/// The position in `[a, b]` of a sharp jump from density `behind` to `ahead` that
/// holds the mass the profile has there.
fn sharp_front(profile: &[(f64, f64, f64)], a: f64, b: f64, behind: f64, ahead: f64) -> f64 {
    let mass: f64 = profile
        .iter()
        .map(|&(lo, hi, rho)| rho * (hi.min(b) - lo.max(a)).max(0.0))
        .sum();
    (mass - ahead * b + behind * a) / (behind - ahead)
}

/// Plateaus within `plateau_tol` (relative), equivalent sharp fronts within
/// `sharp_cells` and the middles of the fronts within `middle_cells` cells of size
/// `dx`; prints every figure.
fn assert_close(label: &str, c: &Comparison, plateau_tol: f64, sharp_cells: f64, middle_cells: f64, dx: f64) {
    for (q, measured, want, err) in &c.plateaus {
        eprintln!("{label}: {q}: {measured:.6e} (exact {want:.6e}, rel. error {err:.2e})");
    }
    for f in &c.fronts {
        eprintln!(
            "{label}: {} front at {:.6e} m (exact {:.6e} m): sharp-equivalent {:+.2} cells, middle {:+.2} cells",
            f.name,
            f.sharp,
            f.exact,
            (f.sharp - f.exact) / dx,
            (f.middle - f.exact) / dx
        );
    }
    for (q, measured, want, err) in &c.plateaus {
        assert!(*err < plateau_tol, "{label}: {q} = {measured:e}, exact {want:e}");
    }
    for f in &c.fronts {
        assert!(
            (f.sharp - f.exact).abs() < sharp_cells * dx,
            "{label}: {} front",
            f.name
        );
        assert!(
            (f.middle - f.exact).abs() < middle_cells * dx,
            "{label}: {} front's middle",
            f.name
        );
    }
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The jump-condition solution reproduces verification.md's copper figures: precursor
/// 4722 m/s, rho 8938.9, u 4.72 m/s, -sigma_xx 199.03 MPa; plastic wave 3977 m/s,
/// rho 8973.5, u 20 m/s, -sigma_xx 741.59 MPa (to their rounding). Computed: 4722.18,
/// 8938.934, 4.7198, 199.030; 3976.96, 8973.453, 741.592.
///
/// The run (1000 cells, CFL 0.5) keeps both plateaus to 2e-6 relative (measured: at
/// most 1.65e-6, the plastic sigma_xx, so 1.2x; the precursor density to 1.7e-10, far
/// inside the 9.99e-4 relative rise it checks), the equivalent sharp fronts within 2 cells and the
/// middles of the fronts within 3 (measured: precursor +0.54 and +0.55 cells, plastic
/// -0.13 and -0.11). The precursor's lead is a start-up offset, not a speed error: it
/// is +0.54 cells at 50, 100 and 150 us (the first steps at the wall send part of the
/// compression at the elastic speed before the return splits it).
#[test]
fn copper_piston_matches_the_exact_two_wave_solution() {
    let out = run(COPPER.deck, "copper-piston", &[]);
    let exact = exact(&out, &COPPER);
    let (pre, pl) = (&exact.precursor, &exact.plastic);
    for (what, got, published, tol) in [
        ("precursor speed", pre.speed, 4722.0, 0.5),
        ("precursor density", pre.behind.rho, 8938.9, 0.05),
        ("precursor velocity", pre.behind.u, 4.72, 0.005),
        ("precursor -sigma_xx", -pre.behind.sigma_xx, 199.03e6, 0.005e6),
        ("plastic speed", pl.speed, 3977.0, 0.5),
        ("plastic density", pl.behind.rho, 8973.5, 0.05),
        ("plastic velocity", pl.behind.u, 20.0, 1e-9),
        ("plastic -sigma_xx", -pl.behind.sigma_xx, 741.59e6, 0.005e6),
    ] {
        eprintln!("copper exact {what}: {got:.6e} (published {published:e})");
        assert!((got - published).abs() <= tol, "{what}: {got} vs published {published}");
    }
    let dx = 1.0 / 1000.0;
    // Plateau tolerance 2e-6: 1.2 times the measured worst (1.65e-6, plastic sigma_xx).
    assert_close("copper", &compare(&out, &COPPER, &exact), 2e-6, 2.0, 3.0, dx);

    // The module's criteria: von Mises at the yield stress (90 MPa) everywhere behind
    // the precursor beyond the wall's start-up cells (measured: [3.5 mm, 696.5 mm]
    // but for the cell at 4.5 mm; the front's middle is at 705.9 mm),
    // and plastic flow (above 100 /s; the peak is 2.5e3 /s) only at the plastic front
    // (measured: 9 cells, all within 6 cells of it).
    let x_pre = (pre.speed - COPPER.piston) * COPPER.time;
    let x_pl = (pl.speed - COPPER.piston) * COPPER.time;
    let tagged = |name: &str, threshold: f64| -> Vec<f64> {
        let level = out.level();
        let pg = amr::integrator::patch_geometry(level);
        let mut xs = Vec::new();
        for p in &level.patches {
            let flags = out
                .physics
                .module()
                .tag(name, threshold, p, &pg)
                .expect("a module criterion");
            xs.extend(
                p.valid
                    .cells()
                    .zip(flags)
                    .filter(|c| c.1)
                    .map(|(q, _)| (q[0] as f64 + 0.5) * dx),
            );
        }
        xs
    };
    let yielded = tagged("von_mises", 0.999 * 90e6);
    let (lo, hi) = (
        yielded.iter().cloned().fold(1.0, f64::min),
        yielded.iter().cloned().fold(0.0, f64::max),
    );
    eprintln!(
        "copper: von Mises >= 0.999 Y on [{lo}, {hi}] m, {} cells",
        yielded.len()
    );
    // Not yielded: the wall's start-up cells and the precursor's smeared rise.
    assert!(
        lo < 5.0 * dx && x_pre - hi < 10.0 * dx && hi < x_pre,
        "yielded on [{lo}, {hi}]"
    );
    let beyond_wall = yielded.iter().filter(|&&x| x > 10.0 * dx).count();
    assert_eq!(
        beyond_wall,
        ((hi - 10.5 * dx) / dx).round() as usize + 1,
        "no gaps beyond 10 cells"
    );
    let flowing = tagged("plastic_strain_rate", 100.0);
    eprintln!(
        "copper: plastic strain rate > 100/s at {} cells around {x_pl} m",
        flowing.len()
    );
    assert!(!flowing.is_empty() && flowing.iter().all(|x| (x - x_pl).abs() < 10.0 * dx));
}

/// The jump-condition solution reproduces verification.md's Wilkins figures to 2e-4
/// (relative): precursor 6490 m/s, u 35.2 m/s, sigma_xx -0.636 GPa; plastic shock
/// 5908.5 m/s, u 400 m/s, rho 2985.6, p 6.436 GPa, sigma_xx -6.636 GPa. Computed:
/// 6490.46, 35.18, -0.63588; 5909.27 (1.3e-4 above the published speed), 2985.604,
/// 6.43665 (1.0e-4), -6.63665.
///
/// The run (800 cells over 4 cm, CFL 0.5) keeps both plateaus to 0.1 % (measured: at
/// most 1.6e-4, the plastic pressure and sigma_xx: the deviatoric stress sits 1 %
/// inside the yield surface where the small post-shock oscillations unloaded it
/// elastically), the equivalent sharp fronts within 2 cells and the middles within 3
/// (measured: precursor +1.16 and +1.15 cells, the start-up offset of the copper
/// test; plastic -0.10 and -0.12).
#[test]
fn wilkins_plate_matches_the_exact_two_wave_solution() {
    let out = run(WILKINS.deck, "wilkins-plate", &[]);
    let exact = exact(&out, &WILKINS);
    let (pre, pl) = (&exact.precursor, &exact.plastic);
    for (what, got, published) in [
        ("precursor speed", pre.speed, 6490.0),
        ("precursor velocity", pre.behind.u, 35.2),
        ("precursor sigma_xx", pre.behind.sigma_xx, -0.636e9),
        ("plastic speed", pl.speed, 5908.5),
        ("plastic velocity", pl.behind.u, 400.0),
        ("plastic density", pl.behind.rho, 2985.6),
        ("plastic pressure", pl.behind.p, 6.436e9),
        ("plastic sigma_xx", pl.behind.sigma_xx, -6.636e9),
    ] {
        eprintln!("Wilkins exact {what}: {got:.6e} (published {published:e})");
        // The precursor velocity is published to 3 digits.
        let tol = if what == "precursor velocity" { 2e-3 } else { 2e-4 };
        assert!(relative(got, published) < tol, "{what}: {got} vs published {published}");
    }
    let dx = 0.04 / 800.0;
    // Plateaus: measured at most 1.59e-4 (the plastic pressure; the precursor's within
    // 6.1e-7, against its density rise of 5.4e-3); bound 1.26 times that.
    assert_close("Wilkins", &compare(&out, &WILKINS, &exact), 2e-4, 2.0, 3.0, dx);
}

/// The copper piston along y in 2-D (4 periodic columns) reproduces the 1-D run at
/// 400 cells and the same fixed step, column by column. The normal-axis arithmetic is
/// the same, but the radial return's von Mises stress sums the transverse stress
/// components in another order (in 1-D they follow from S_xx, in 2-D S_xx is
/// transported), so the runs differ by round-off, which the shock-capturing amplifies
/// at the plastic front: the 1-D run itself moves by 1e-7 of these scales when its
/// initial density changes by one ulp (2e-16). Tolerance: 1e-6 of each quantity's
/// scale (density rho0, momentum rho0 * 20 m/s, energy and stresses the plastic
/// wave's 741.6 MPa, deviatoric stress 2 Y / 3, plastic strain 2.6e-3); measured: at
/// most 3.9e-8 (deviatoric stress), 3.3e-8 (plastic strain), 2.6e-8 (momentum),
/// 1.3e-10 (density). S_xx = -S_yy / 2 holds to 3e-15.
#[test]
fn copper_piston_along_y_matches_1d() {
    let common = ["geometry.cells.0=400".to_string(), "time.fixed_dt=2.5e-7".to_string()];
    let one = run(COPPER.deck, "copper-1d-400", &common);
    let two_d = [
        "geometry.cells=[4, 400]",
        "geometry.prob_lo=[0.0, 0.0]",
        "geometry.prob_hi=[0.01, 1.0]",
        "boundaries.x=(lo: Periodic, hi: Periodic)",
        "boundaries.y=(lo: Reflecting, hi: Outflow)",
        "initial.background.velocity=[0.0, -20.0]",
        // The deck's impact region, along y (unused on one level, but checked).
        "amr.criteria.1.criterion=All([TimeWindow(start: 0.0, end: 10e-6), Region(lo: [0.0, 0.0], hi: [0.01, 0.05])])",
        &common[1],
    ]
    .map(String::from);
    let two = run(COPPER.deck, "copper-2d-along-y", &two_d);
    assert_eq!(one.summary.steps, two.summary.steps);
    // (1-D field, 2-D field, scale)
    let pairs = [
        ("density", "density", 8930.0),
        ("x_momentum", "y_momentum", 8930.0 * 20.0),
        ("total_energy", "total_energy", 741.6e6),
        ("stress_xx", "stress_yy", 741.6e6),
        ("dev_stress_xx", "dev_stress_yy", 60e6),
        ("plastic_strain", "plastic_strain", 2.6e-3),
    ];
    for (f1, f2, scale) in pairs {
        let a = plot_field(&one, 0, f1);
        let b = plot_field(&two, 0, f2);
        assert_eq!(b.len(), 4 * a.len());
        let worst = b
            .iter()
            .enumerate()
            .map(|(n, v)| (v - a[n / 4]).abs() / scale)
            .fold(0.0, f64::max);
        eprintln!("copper along y vs 1-D: {f2} differs by {worst:.2e} of its scale");
        assert!(worst < 1e-6, "{f2} differs from the 1-D {f1} by {worst:e} of {scale:e}");
    }
    // The transverse stress follows from tracelessness in 1-D and is transported in 2-D.
    let (sxx, syy) = (
        plot_field(&two, 0, "dev_stress_xx"),
        plot_field(&two, 0, "dev_stress_yy"),
    );
    let worst = sxx
        .iter()
        .zip(&syy)
        .map(|(x, y)| (x + 0.5 * y).abs() / 60e6)
        .fold(0.0, f64::max);
    eprintln!("copper along y: S_xx + S_yy / 2 = {worst:.2e} of 2 Y / 3");
    assert!(worst < 1e-6);
    assert!(
        component(two.level(), 1).iter().all(|&v| v == 0.0),
        "no motion across the columns"
    );
}

/// The physical extent `[lo, hi]` of every box of level `l`.
fn level_extents(out: &RunOutcome, l: usize) -> Vec<(f64, f64)> {
    let level = &out.levels[l];
    let (lo, dx) = (level.geom.prob_lo[0], level.geom.dx()[0]);
    level
        .boxes()
        .iter()
        .map(|b| (lo + b.lo[0] as f64 * dx, lo + (b.hi[0] + 1) as f64 * dx))
        .collect()
}

/// Both decks on a quarter of the cells with two levels of ratio 2 (the finest as fine
/// as the uniform runs above), refined by the module's `shock` criterion (and at the
/// impact plane for the first steps): the plateaus stay within 0.1 % of the exact
/// states, the equivalent sharp fronts within 2 finest cells and their middles within
/// 3, both fronts lie on the finest level, and the finest level covers under a
/// quarter of the domain. Measured: worst plateau error 1.3e-6 (copper) and 1.6e-4
/// (Wilkins), as on the uniform grids; fronts as on the uniform grids (+0.54 / -0.13
/// and +1.16 / -0.10 finest cells); finest level 6.2 % (copper) and 11 % (Wilkins) of
/// the domain, for 0.21 and 0.18 million cell-updates.
#[test]
fn two_amr_levels_keep_the_plateaus_and_refine_the_fronts() {
    for (problem, coarse, length) in [(&COPPER, 250, 1.0), (&WILKINS, 200, 0.04)] {
        let out = run(
            problem.deck,
            &format!("{}-amr", problem.deck.trim_start_matches("verification/")),
            &["amr.max_level=2".into(), format!("geometry.cells.0={coarse}")],
        );
        let label = format!("{} with 2 AMR levels", problem.deck);
        assert_eq!(out.levels.len(), 3, "{label}: three levels");
        let exact = exact(&out, problem);
        let fine_dx = length / (4 * coarse) as f64;
        let comparison = compare(&out, problem, &exact);
        assert_close(&label, &comparison, 1e-3, 2.0, 3.0, fine_dx);
        let finest = level_extents(&out, 2);
        for f in &comparison.fronts {
            assert!(
                finest.iter().any(|(a, b)| *a < f.sharp && f.sharp < *b),
                "{label}: the {} front at {:e} is not on the finest level {finest:?}",
                f.name,
                f.sharp
            );
        }
        let covered: f64 = finest.iter().map(|(a, b)| b - a).sum::<f64>() / length;
        eprintln!(
            "{label}: finest level covers {:.1} % of the domain in {} boxes, {} cell-updates",
            100.0 * covered,
            finest.len(),
            out.summary.cell_updates.total
        );
        assert!(
            covered < 0.25,
            "{label}: the finest level covers {covered:.2} of the domain"
        );
    }
}

/// A small solid deck around a `physics` and a background `state`.
fn solid_deck(physics: &str, state: &str) -> String {
    format!(
        r#"(
    geometry: (cells: [16], prob_lo: [0.0], prob_hi: [0.01]),
    boundaries: (x: (lo: Reflecting, hi: Outflow)),
    time: (final_time: 1e-7),
    physics: {physics},
    initial: Regions(
        background: {state},
        regions: [],
    ),
)"#
    )
}

fn deck_error(name: &str, text: &str) -> String {
    let path = std::path::PathBuf::from(format!("{name}.ron"));
    match apps::deck::parse_deck(text, &path, &[]) {
        Ok(_) => panic!("{name}: the deck was accepted"),
        Err(e) => e.to_string(),
    }
}

/// Bad solid input is refused with the file, line and field named, never a panic: a
/// material that does not exist, a material file with a bad value (its own file, line
/// and field), an inline material with a bad value, and a state of another material.
/// The resolved deck holds the material's parameters inline and parses back to the
/// same deck.
#[test]
fn solid_decks_name_file_line_and_field_of_bad_input() {
    let copper_state = r#"(material: "copper", density: 8930.0, velocity: [0.0], pressure: 0.0)"#;
    let err = deck_error(
        "missing",
        &solid_deck(r#"Solid(material: "unobtainium_ore")"#, copper_state),
    );
    eprintln!("{err}");
    assert!(err.starts_with("missing.ron:5: `physics.material`") && err.contains("no material `unobtainium_ore`"));

    let dir = verification::harness::scratch("solid-bad-material");
    std::fs::create_dir_all(&dir).unwrap();
    let copper = std::fs::read_to_string(verification::harness::input("materials/copper.ron")).unwrap();
    let bad = copper.replace("c0: 3940.0,", "c0: -3940.0,");
    assert_ne!(bad, copper);
    let bad_file = dir.join("bad_copper.ron");
    std::fs::write(&bad_file, &bad).unwrap();
    let line = bad.lines().position(|l| l.contains("c0: -3940.0")).unwrap() + 1;
    let physics = format!("Solid(material: {:?})", bad_file.display().to_string());
    let err = deck_error("bad-file", &solid_deck(&physics, copper_state));
    eprintln!("{err}");
    assert!(err.contains(&format!("{}:{line}:", bad_file.display())) && err.contains("eos.c0"));

    // Loading replaces the file by an inline material: the resolved deck is a deck
    // with the material written inline, and it parses back to the same deck.
    let from_file = solid_deck(r#"Solid(material: "copper")"#, copper_state);
    let (deck, inline) = apps::deck::parse_deck(&from_file, std::path::Path::new("file.ron"), &[]).unwrap();
    assert!(
        inline.contains("MieGruneisen(") && inline.contains("8930.0"),
        "{inline}"
    );
    let (again, _) = apps::deck::parse_deck(&inline, std::path::Path::new("inline.ron"), &[]).unwrap();
    assert_eq!(again, deck, "the resolved deck parses back");

    let bad = inline.replacen("rho0: 8930.0", "rho0: -8930.0", 1);
    assert_ne!(bad, inline);
    let line = bad.lines().position(|l| l.contains("rho0: -8930.0")).unwrap() + 1;
    let err = deck_error("inline", &bad);
    eprintln!("{err}");
    assert!(
        err.starts_with(&format!("inline.ron:{line}: `physics.material.eos.rho0`")),
        "{err}"
    );

    let err = deck_error(
        "state",
        &solid_deck(
            r#"Solid(material: "copper")"#,
            r#"(material: "steel", density: 8930.0, velocity: [0.0], pressure: 0.0)"#,
        ),
    );
    eprintln!("{err}");
    assert!(err.starts_with("state.ron:7: `initial.background.material`") && err.contains("`copper`"));
}
