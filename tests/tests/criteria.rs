//! Refinement criteria in whole runs: the per-criterion tag counts of
//! `run_summary.json` against counts made independently from the deck (cells whose
//! centre lies in a box, times the number of times the level was tagged), and the
//! `levels: (lo, hi)` restriction of a named criterion.
//!
//! When a level is tagged (amr/src/hierarchy.rs): once when the hierarchy is built
//! (`Hierarchy::new` tags levels 0 to max_level - 1 at t = 0, as long as each new level
//! exists), then by every regrid. A regrid based at level 0 happens before level-0
//! step n + 1 when n > 0 steps were taken and n is a multiple of `regrid_int`; it tags
//! levels 0 to min(finest, max_level - 1). With subcycling, a regrid based at level 1
//! happens before each level-1 substep when level 1 has taken a positive multiple of
//! `regrid_int` steps, unless one based at level 0 happened at that same time; it
//! tags level 1 (and up) only. So with `max_steps: 5`, `regrid_int: 2` and ratio 2:
//! level-0 regrids before steps 3 and 5 (n = 2, 4), and level-1 regrids at the first
//! substep of steps 2 and 4 (level 1 has taken 2 n = 2, 6 steps; at n = 2, 4 the
//! level-0 regrid came first, and the second substep follows an odd count). Level 0 is
//! tagged 1 + 2 = 3 times, level 1 (while it exists) 1 + 2 + 2 = 5 times.
//!
//! The state is a gas at rest in pressure equilibrium, so the runs are short (16 x 16
//! cells, five steps, three levels at most: well under a second each).

use std::collections::BTreeMap;

/// Level-0 tag passes of a run of five steps regridding every two (see above).
const LEVEL0_PASSES: u64 = 3;
/// Level-1 tag passes of the same run with subcycling, level 1 existing throughout.
const LEVEL1_PASSES: u64 = 5;

/// A 2-D deck on the unit square, 16 x 16 cells in patches of 8 x 8, at rest, five
/// steps regridding every two, with the given `amr` settings and criteria.
fn deck(amr: &str, criteria: &str) -> String {
    format!(
        r#"(
    title: "criteria",
    geometry: (cells: [16, 16], prob_lo: [0.0, 0.0], prob_hi: [1.0, 1.0]),
    boundaries: (x: (lo: Outflow, hi: Outflow), y: (lo: Outflow, hi: Outflow)),
    amr: (max_grid_size: 8, blocking_factor: 4, regrid_int: 2, {amr}
          criteria: [{criteria}]),
    time: (final_time: 100.0, max_steps: 5),
    physics: Euler(materials: {{"gas": (gamma: 1.4)}}),
    initial: Regions(
        background: (material: "gas", density: 1.0, velocity: [0.0, 0.0], pressure: 1.0),
        regions: [
            (shape: Box(lo: [0.125, 0.5], hi: [0.375, 0.875]),
             state: (material: "gas", density: 2.0, velocity: [0.0, 0.0], pressure: 1.0)),
        ],
    ),
    output: (plot_initial: false),
)"#
    )
}

/// Cells of an n x n grid on the unit square whose centre ((i + 1/2) / n, (j + 1/2) / n)
/// lies in [lo, hi] (bounds included), counted cell by cell.
fn centres_in(n: i64, lo: [f64; 2], hi: [f64; 2]) -> u64 {
    let inside = |c: f64, d: usize| c >= lo[d] && c <= hi[d];
    let mut count = 0;
    for j in 0..n {
        for i in 0..n {
            let (x, y) = ((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
            if inside(x, 0) && inside(y, 1) {
                count += 1;
            }
        }
    }
    count
}

fn counts<'a>(tagged: &'a BTreeMap<String, Vec<u64>>, name: &str) -> &'a [u64] {
    tagged
        .get(name)
        .unwrap_or_else(|| panic!("no count for `{name}`: {tagged:?}"))
}

/// A box whose faces are coarse cell faces: coarse cells 4..=7 x 6..=9 (16), fine cells
/// 8..=15 x 12..=19 (64), none with its centre on a face.
const BOX: &str = "Region(lo: [0.25, 0.375], hi: [0.5, 0.625])";

/// A criterion restricted to level 0 (`levels: (0, 0)`) tags nothing on level 1, so the
/// hierarchy stops at level 1; the same criterion unrestricted tags level 1 too and
/// makes level 2. Both count exactly the cells of the box on each level they tag, once
/// per tag pass: 16 x 3 on level 0, and unrestricted 64 x 5 on level 1 (the regrids
/// based at level 1 included, see the module comment).
#[test]
fn a_criterion_restricted_to_level_0_stops_refinement_at_level_1() {
    let (c0, c1) = (
        centres_in(16, [0.25, 0.375], [0.5, 0.625]),
        centres_in(32, [0.25, 0.375], [0.5, 0.625]),
    );
    assert_eq!((c0, c1), (16, 64));
    let amr = "max_level: 2,";
    let restricted = verification::harness::run_text(
        "criteria-restricted",
        &deck(amr, &format!(r#"(name: "box", criterion: {BOX}, levels: (0, 0))"#)),
    );
    let free = verification::harness::run_text(
        "criteria-unrestricted",
        &deck(amr, &format!(r#"(name: "box", criterion: {BOX})"#)),
    );
    let (r, f) = (&restricted.summary, &free.summary);
    eprintln!(
        "restricted: tags {:?}, cells per level {:?}; unrestricted: tags {:?}, cells per level {:?}",
        r.tagged_cells, r.cells_per_level, f.tagged_cells, f.cells_per_level
    );
    assert_eq!(counts(&r.tagged_cells, "box"), [c0 * LEVEL0_PASSES, 0, 0], "restricted");
    assert_eq!(restricted.levels.len(), 2, "restricted: refinement stops at level 1");
    assert_eq!(
        counts(&f.tagged_cells, "box"),
        [c0 * LEVEL0_PASSES, c1 * LEVEL1_PASSES, 0],
        "unrestricted"
    );
    assert_eq!(free.levels.len(), 3, "unrestricted: level 1 is refined");
    // Regrids: two based at level 0 and, unrestricted, two based at level 1 (the
    // restricted run also regrids from level 1, finding nothing to refine).
    assert_eq!((r.regrids, f.regrids), (4, 4));
}

/// Two criteria with disjoint level ranges in one run: "coarse" (levels 0 to 0) the
/// box above, "inner" (levels 1 to 1) a smaller box inside its refined region, fine
/// cells 10..=13 x 14..=17 (16). Each is counted only on its own level: coarse 16 x 3
/// on level 0 (none on level 1, where it covers 64 fine cells), inner 16 x 5 on level
/// 1 (none on level 0, where it covers 4 coarse centres).
#[test]
fn criteria_with_disjoint_level_ranges_are_counted_on_their_own_levels() {
    let inner = ([0.3125, 0.4375], [0.4375, 0.5625]);
    let c1 = centres_in(32, inner.0, inner.1);
    assert_eq!(c1, 16);
    // It holds coarse centres too (5.5/16, 6.5/16 on x; 7.5/16, 8.5/16 on y): tagging
    // it on level 0 would count 4 x 3 there.
    assert_eq!(centres_in(16, inner.0, inner.1), 4);
    let criteria = format!(
        r#"(name: "coarse", criterion: {BOX}, levels: (0, 0)),
           (name: "inner", criterion: Region(lo: {:?}, hi: {:?}), levels: (1, 1))"#,
        inner.0, inner.1
    );
    let out = verification::harness::run_text("criteria-disjoint-levels", &deck("max_level: 2,", &criteria));
    let tagged = &out.summary.tagged_cells;
    eprintln!("tags {tagged:?}, cells per level {:?}", out.summary.cells_per_level);
    assert_eq!(counts(tagged, "coarse"), [16 * LEVEL0_PASSES, 0, 0]);
    assert_eq!(counts(tagged, "inner"), [0, c1 * LEVEL1_PASSES, 0]);
    assert_eq!(out.levels.len(), 3);
}

/// Per-criterion counts on one level (max_level 1: only level 0 is tagged, 3 times),
/// over four patches. Region "a" x in [0.25, 0.5], y in [0.125, 0.625], all four bounds
/// on cell faces (4/16, 8/16; 2/16, 10/16): i = 4..=7, j = 2..=9, 32 cells. Region "b" has its low y bound and its high x
/// bound on cell centres (9.5/16 and 14.5/16, included): i = 10..=14, j = 9..=12, 20
/// cells. Above/Below density 1.5 on the initial density box (2 inside, 1 outside,
/// faces on cell faces, so every cell is wholly in or out): 4 x 6 = 24 cells above,
/// 256 - 24 below, the gas at rest keeping the contact exactly (checked on the final
/// state).
#[test]
fn per_criterion_counts_match_independent_counts() {
    let a = ([0.25, 0.125], [0.5, 0.625]);
    let b = ([0.6, 0.59375], [0.90625, 0.8]);
    let (ca, cb) = (centres_in(16, a.0, a.1), centres_in(16, b.0, b.1));
    assert_eq!((ca, cb), (32, 20));
    let dense = centres_in(16, [0.125, 0.5], [0.375, 0.875]);
    assert_eq!(dense, 24);
    let criteria = format!(
        r#"(name: "a", criterion: Region(lo: {:?}, hi: {:?})),
           (name: "b", criterion: Region(lo: {:?}, hi: {:?})),
           (name: "dense", criterion: Above(field: "density", value: 1.5)),
           (name: "light", criterion: Below(field: "density", value: 1.5)),
           (name: "still", criterion: Below(field: "pressure", value: 1.5))"#,
        a.0, a.1, b.0, b.1
    );
    let out = verification::harness::run_text("criteria-counts", &deck("max_level: 1,", &criteria));
    let tagged = &out.summary.tagged_cells;
    eprintln!("tags {tagged:?}, regrids {}", out.summary.regrids);
    assert_eq!(out.summary.regrids, LEVEL0_PASSES - 1);
    assert_eq!(counts(tagged, "a"), [ca * LEVEL0_PASSES, 0]);
    assert_eq!(counts(tagged, "b"), [cb * LEVEL0_PASSES, 0]);
    // The density is still exactly 1 or 2 at the end, so it was at every tag pass.
    let rho = verification::harness::component(out.level(), 0);
    assert!(rho.iter().all(|&r| r == 1.0 || r == 2.0), "the contact moved");
    assert_eq!(rho.iter().filter(|&&r| r == 2.0).count() as u64, dense);
    assert_eq!(counts(tagged, "dense"), [dense * LEVEL0_PASSES, 0]);
    assert_eq!(counts(tagged, "light"), [(256 - dense) * LEVEL0_PASSES, 0]);
    // A derived field (pressure, 1 everywhere): every cell, every pass.
    assert_eq!(counts(tagged, "still"), [256 * LEVEL0_PASSES, 0]);
}

/// A `Region` with fewer bounds than the problem has axes (inside a combination) is
/// refused before the run, with the deck's file, line and criterion named.
#[test]
fn a_region_without_a_bound_per_axis_is_refused_with_its_line() {
    let text = deck(
        "max_level: 1,",
        r#"(name: "ok", criterion: Region(lo: [0.0, 0.0], hi: [0.5, 0.5])),
                     (name: "short", criterion: Any([Region(lo: [0.0], hi: [0.5])]))"#,
    );
    let dir = verification::harness::scratch("criteria-short-region");
    std::fs::create_dir_all(&*dir).unwrap();
    let path = dir.join("short.ron");
    std::fs::write(&path, &text).unwrap();
    let options = apps::run::RunOptions {
        out: Some(dir.join("out")),
        quiet: true,
        ..Default::default()
    };
    let err = match apps::run::run_file(&path, &options) {
        Ok(_) => panic!("the deck was accepted"),
        Err(e) => e.to_string(),
    };
    let line = text.lines().position(|l| l.contains(r#"name: "short""#)).unwrap() + 1;
    assert!(
        err.contains(&format!("short.ron:{line}:"))
            && err.contains("amr.criteria.1.criterion")
            && err.contains("Region needs a bound per axis (2); it has 1 in lo and 1 in hi"),
        "{err}"
    );
}
