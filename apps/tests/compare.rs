//! `amr compare` against answers known without it: a plotfile with itself is zero; a
//! copy changed in known cells gives the hand-computed norms and location, whatever the
//! reference's hierarchy; tolerances set the exit status; plotfiles that cannot be
//! compared are refused by name; the uniform 256-cell Sod run against the two-level AMR
//! run gives the norms computed here from the plotfiles directly, and `--diff` writes
//! exactly A - B.

mod support;

use amr::comm::Comm;
use amr::geometry::{Geometry, IndexBox};
use amr::plotfile::{read_plotfile, write_plotfile, PlotLevel, PlotMeta, Plotfile};
use ndarray::Array4;
use std::path::{Path, PathBuf};
use support::{amr, scratch, stderr};

/// `amr compare` with `--json`: its exit code and the parsed comparison.
fn compare_json(a: &Path, b: &Path, extra: &[&str]) -> (Option<i32>, serde_json::Value) {
    let mut args: Vec<&Path> = vec![Path::new("compare"), a, b, Path::new("--json")];
    args.extend(extra.iter().map(Path::new));
    let out = amr(&args);
    assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
    let json = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", stderr(&out)));
    (out.status.code(), json)
}

fn field<'a>(json: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    json["fields"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["name"] == name)
        .unwrap_or_else(|| panic!("no field {name} in {json}"))
}

/// Runs a deck of inputs/verification into `dir/name`; returns its last plotfile.
fn run_verification(dir: &Path, deck: &str, name: &str, overrides: &[&str]) -> PathBuf {
    let deck = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../inputs/verification")
        .join(deck);
    let out = dir.join(name);
    let mut args: Vec<&Path> = vec![Path::new("run"), &deck, Path::new("--out"), &out, Path::new("--quiet")];
    args.extend(overrides.iter().map(Path::new));
    let run = amr(&args);
    assert!(run.status.success(), "{}", stderr(&run));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run_summary.json")).unwrap()).unwrap();
    PathBuf::from(
        summary["plotfiles"]
            .as_array()
            .unwrap()
            .last()
            .unwrap()
            .as_str()
            .unwrap(),
    )
}

/// The 2-level Sod AMR run (64 cells, ratios 2 and 2) and the uniform 256-cell run.
fn sod_runs(dir: &Path) -> (PathBuf, PathBuf) {
    let amr_plot = run_verification(dir, "sod_amr.ron", "amr", &[]);
    let uniform = run_verification(dir, "sod.ron", "uniform", &["geometry.cells.0=256"]);
    (amr_plot, uniform)
}

#[test]
fn a_plotfile_compared_with_itself_is_exactly_zero() {
    let dir = scratch("self");
    let (plot, _) = sod_runs(&dir);
    let (code, json) = compare_json(&plot, &plot, &["--tolerance", "0", "--relative-tolerance", "0"]);
    assert_eq!(code, Some(0));
    assert_eq!(json["a"]["levels"], 3, "a hierarchy of three levels");
    assert_eq!(json["cells"][0], 256, "on the finest grid");
    let fields = json["fields"].as_array().unwrap();
    assert_eq!(fields.len(), read_plotfile(&plot).unwrap().names.len(), "every field");
    for f in fields {
        for kind in ["absolute", "relative"] {
            for norm in ["l1", "l2", "linf"] {
                assert_eq!(f[kind][norm], 0.0, "{} {kind} {norm}", f["name"]);
            }
        }
        assert!(f["worst"].is_null(), "no largest difference: {f}");
    }
    assert!(json["warnings"].as_array().unwrap().is_empty());
}

/// Names of the fields of the hand-made plotfiles.
const NAMES: [&str; 2] = ["density", "pressure"];

/// A 2-D plotfile on [0, 2] x [0, 1]: level 0 of 8 x 4 cells in two boxes, and unless
/// `coarse_only` level 1 (ratio 2) on the box (4..11, 2..5); density 2 and pressure
/// i + 10 j of the level-0 cell (i, j) everywhere, so that the fine level holds what
/// the coarse one does under it. `change` alters values: (level, cell, field, added).
fn hand_made(dir: &Path, time: f64, coarse_only: bool, change: &[(usize, [usize; 2], usize, f64)]) {
    let geom0 = Geometry::new(2, [8, 4, 1], [0.0; 3], [2.0, 1.0, 1.0], [false; 3]);
    let geom1 = geom0.refine(2);
    let mut levels = vec![(
        &geom0,
        1,
        vec![IndexBox::new([0, 0, 0], [3, 3, 0]), IndexBox::new([4, 0, 0], [7, 3, 0])],
    )];
    if !coarse_only {
        levels.push((&geom1, 2, vec![IndexBox::new([4, 2, 0], [11, 5, 0])]));
    }
    let plot_levels: Vec<PlotLevel> = levels
        .iter()
        .enumerate()
        .map(|(l, (geom, r, boxes))| {
            let data = boxes
                .iter()
                .map(|b| {
                    let s = b.size();
                    let mut a = Array4::from_shape_fn((2, 1, s[1] as usize, s[0] as usize), |(c, _, j, i)| {
                        let (i, j) = ((b.lo[0] + i as i64) / r, (b.lo[1] + j as i64) / r);
                        if c == 0 {
                            2.0
                        } else {
                            (i + 10 * j) as f64
                        }
                    });
                    for &(lc, [i, j], c, add) in change {
                        let (i, j) = (i as i64, j as i64);
                        if lc == l && b.contains([i, j, 0]) {
                            a[[c, 0, (j - b.lo[1]) as usize, (i - b.lo[0]) as usize]] += add;
                        }
                    }
                    Some(a)
                })
                .collect();
            PlotLevel {
                geom,
                boxes: boxes.clone(),
                data,
                owners: vec![0; boxes.len()],
                step: 0,
            }
        })
        .collect();
    let names: Vec<String> = NAMES.iter().map(|n| n.to_string()).collect();
    let meta = PlotMeta {
        names: &names,
        time,
        ref_ratios: &[2],
        extra_files: vec![],
    };
    write_plotfile(dir, &meta, &plot_levels, &Comm::single()).unwrap();
}

/// The changes of A: +0.5 on the level-0 cell (1, 1) (no fine cell over it: 4 cells of
/// the 16 x 8 grid), +100 on the level-0 cell (3, 1) (under the fine level: not seen),
/// -2 on the fine cell (6, 3).
const CHANGES: [(usize, [usize; 2], usize, f64); 3] =
    [(0, [1, 1], 0, 0.5), (0, [3, 1], 0, 100.0), (1, [6, 3], 0, -2.0)];

#[test]
fn known_changes_give_the_known_norms_and_location() {
    let dir = scratch("known");
    let (a, b, b_coarse) = (dir.join("a"), dir.join("b"), dir.join("b_coarse"));
    hand_made(&a, 0.5, false, &CHANGES);
    hand_made(&b, 0.5, false, &[]);
    hand_made(&b_coarse, 0.5, true, &[]);
    // Over the 128 cells: |d| = 0.5 on 4 cells and 2 on one; B's density is 2 everywhere.
    let (l1, l2, linf) = ((4.0 * 0.5 + 2.0) / 128.0, ((4.0 * 0.25 + 4.0) / 128.0f64).sqrt(), 2.0);
    // The same against B's two levels and against B's level 0 alone (injected onto the
    // finer grid of A).
    for reference in [&b, &b_coarse] {
        let (code, json) = compare_json(&a, reference, &[]);
        assert_eq!(code, Some(0));
        assert_eq!(json["cells"], serde_json::json!([16, 8]));
        let d = field(&json, "density");
        let got = |kind: &str, norm: &str| d[kind][norm].as_f64().unwrap();
        for (norm, want) in [("l1", l1), ("l2", l2), ("linf", linf)] {
            assert!((got("absolute", norm) - want).abs() <= 1e-15 * want, "{norm}: {d}");
            assert!(
                (got("relative", norm) - want / 2.0).abs() <= 1e-15 * want,
                "relative {norm}: {d}"
            );
        }
        let worst = &d["worst"];
        assert_eq!(worst["cell"], serde_json::json!([6, 3]), "{d}");
        assert_eq!(worst["position"], serde_json::json!([0.8125, 0.4375]), "{d}");
        assert_eq!((worst["a"].as_f64(), worst["b"].as_f64()), (Some(0.0), Some(2.0)));
        let p = field(&json, "pressure");
        assert_eq!(p["absolute"]["linf"], 0.0, "pressure unchanged: {p}");
        assert!(p["worst"].is_null());
        eprintln!(
            "density: L1 {l1:e} L2 {l2:e} max {linf:e} at (6, 3), against {}",
            reference.display()
        );
    }

    // Tolerances: exit 6 above, 0 at or below, on the norm chosen.
    let tolerance = |extra: &[&str]| compare_json(&a, &b, extra).0;
    assert_eq!(tolerance(&["--tolerance", "0.03"]), Some(6), "L1 0.03125 > 0.03");
    assert_eq!(tolerance(&["--tolerance", "0.04"]), Some(0));
    assert_eq!(tolerance(&["--norm", "linf", "--tolerance", "1.5"]), Some(6));
    assert_eq!(tolerance(&["--norm", "linf", "--relative-tolerance", "1"]), Some(0));
    assert_eq!(
        tolerance(&["--norm", "l2", "--relative-tolerance", "0.09"]),
        Some(6),
        "0.0988 > 0.09"
    );
    assert_eq!(tolerance(&["--field", "pressure", "--tolerance", "0"]), Some(0));
    let out = amr(&[
        Path::new("compare"),
        &a,
        &b,
        Path::new("--tolerance"),
        Path::new("0.03"),
    ]);
    let table = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(table.contains("cell (6, 3)"), "{table}");
    let err = stderr(&out);
    assert!(
        err.contains("`density`") && err.contains("exceeds the tolerance 3e-2"),
        "{err}"
    );
    assert!(!err.contains("`pressure`"), "{err}");

    // --diff: A - B as a plotfile that `amr plot` draws.
    let diff = dir.join("diff");
    let out = amr(&[Path::new("compare"), &a, &b, Path::new("--diff"), &diff]);
    assert!(out.status.success(), "{}", stderr(&out));
    let d = read_plotfile(&diff).unwrap();
    assert_eq!(
        (d.levels.len(), d.time, d.names.clone()),
        (1, 0.5, vec!["density".to_string(), "pressure".to_string()])
    );
    let values = &d.levels[0].data[0];
    for ((c, _, j, i), v) in values.indexed_iter() {
        let want = match (c, i, j) {
            (0, 2..=3, 2..=3) => 0.5,
            (0, 6, 3) => -2.0,
            _ => 0.0,
        };
        assert_eq!(*v, want, "field {c} cell ({i}, {j})");
    }
    let png = dir.join("diff.png");
    let plot = amr(&[
        Path::new("plot"),
        &diff,
        Path::new("--field"),
        Path::new("density"),
        Path::new("-o"),
        &png,
    ]);
    assert!(plot.status.success() && png.exists(), "{}", stderr(&plot));
}

#[test]
fn plotfiles_that_cannot_be_compared_are_refused_by_name() {
    let dir = scratch("refused");
    let a = dir.join("a");
    hand_made(&a, 0.5, false, &[]);
    let refused = |b: &Path, extra: &[&str], needles: &[&str]| {
        let mut args: Vec<&Path> = vec![Path::new("compare"), &a, b];
        args.extend(extra.iter().map(Path::new));
        let out = amr(&args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(!err.contains("panicked"), "{err}");
        for needle in needles {
            assert!(err.contains(needle), "`{needle}` missing from: {err}");
        }
    };
    let (an, bn) = (a.display().to_string(), dir.join("b").display().to_string());

    let b = dir.join("b");
    let write_1d = |cells: i64, hi: f64| {
        let geom = Geometry::new(1, [cells, 1, 1], [0.0; 3], [hi, 1.0, 1.0], [false; 3]);
        let names: Vec<String> = NAMES.iter().map(|n| n.to_string()).collect();
        let meta = PlotMeta {
            names: &names,
            time: 0.5,
            ref_ratios: &[],
            extra_files: vec![],
        };
        let level = PlotLevel {
            geom: &geom,
            boxes: vec![geom.domain],
            data: vec![Some(Array4::zeros((2, 1, 1, cells as usize)))],
            owners: vec![0],
            step: 0,
        };
        write_plotfile(&b, &meta, &[level], &Comm::single()).unwrap();
    };
    write_1d(8, 2.0);
    refused(&b, &[], &[&an, &bn, "is 2-D but", "is 1-D"]);

    // The same 2-D grids on [0, 2] x [0, 1.5].
    let tall = dir.join("tall");
    hand_made(&tall, 0.5, false, &[]);
    let header = std::fs::read_to_string(tall.join("Header")).unwrap();
    std::fs::write(
        tall.join("Header"),
        header.replacen("1.00000000000000000e0\n", "1.50000000000000000e0\n", 1),
    )
    .unwrap();
    assert_eq!(read_plotfile(&tall).unwrap().prob_hi[1], 1.5);
    refused(&tall, &[], &["the domains differ", &an, &tall.display().to_string()]);

    // 12 x 4 cells against the 16 x 8 finest grid of A: no whole ratio along x.
    let odd = dir.join("odd");
    let pf: Plotfile = read_plotfile(&a).unwrap();
    let geom = Geometry::new(2, [12, 4, 1], [0.0; 3], [2.0, 1.0, 1.0], [false; 3]);
    let names = pf.names.clone();
    let meta = PlotMeta {
        names: &names,
        time: 0.5,
        ref_ratios: &[],
        extra_files: vec![],
    };
    let level = PlotLevel {
        geom: &geom,
        boxes: vec![geom.domain],
        data: vec![Some(Array4::zeros((2, 1, 4, 12)))],
        owners: vec![0],
        step: 0,
    };
    write_plotfile(&odd, &meta, &[level], &Comm::single()).unwrap();
    refused(&odd, &[], &[&odd.display().to_string(), "12 cells along x", "16 cells"]);

    refused(
        &a,
        &["--field", "density,nope"],
        &["no field `nope`", &an, "density, pressure"],
    );
    refused(&dir.join("absent"), &[], &["absent"]);
    refused(&a, &["--tolerance", "-1"], &["--tolerance must be a number >= 0"]);

    // Times that differ: compared, with a warning.
    let later = dir.join("later");
    hand_made(&later, 0.75, false, &[]);
    let out = amr(&[Path::new("compare"), &a, &later]);
    assert!(out.status.success());
    assert!(stderr(&out).contains("warning: the times differ"), "{}", stderr(&out));
}

/// Field `c` of the finest level holding the cell of a 1-D plotfile at `x`: looked up
/// cell by cell, not painted level by level as `amr compare` does.
fn finest_value(pf: &Plotfile, c: usize, x: f64) -> f64 {
    for level in pf.levels.iter().rev() {
        let i = (x / level.dx[0]).floor() as i64;
        for (b, a) in level.boxes.iter().zip(&level.data) {
            if b.contains([i, 0, 0]) {
                return a[[c, 0, 0, (i - b.lo[0]) as usize]];
            }
        }
    }
    panic!("no level holds x = {x}")
}

#[test]
fn sod_amr_against_uniform_256_gives_the_norms_computed_here() {
    let dir = scratch("sod");
    let (amr_plot, uniform) = sod_runs(&dir);
    let diff = dir.join("diff");
    let (code, json) = compare_json(&amr_plot, &uniform, &["--diff", diff.to_str().unwrap()]);
    assert_eq!(code, Some(0));
    let (a, b) = (read_plotfile(&amr_plot).unwrap(), read_plotfile(&uniform).unwrap());
    assert_eq!((a.levels.len(), b.levels.len()), (3, 1));
    let fine_cells: u64 = a.levels[2].boxes.iter().map(|b| b.num_cells()).sum();
    assert!(
        fine_cells < 256,
        "the finest level covers part of the domain: {fine_cells}"
    );
    let written = read_plotfile(&diff).unwrap();
    let n = 256;
    for (c, name) in b.names.iter().enumerate() {
        let d: Vec<f64> = (0..n)
            .map(|i| {
                let x = (i as f64 + 0.5) / n as f64;
                finest_value(&a, c, x) - finest_value(&b, c, x)
            })
            .collect();
        let l1 = d.iter().map(|v| v.abs()).sum::<f64>() / n as f64;
        let l2 = (d.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        let linf = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let f = field(&json, name);
        for (norm, want) in [("l1", l1), ("l2", l2), ("linf", linf)] {
            let got = f["absolute"][norm].as_f64().unwrap();
            assert!(want > 0.0, "{name}: the runs differ");
            assert!((got - want).abs() <= 1e-12 * want, "{name} {norm}: {got:e} vs {want:e}");
        }
        eprintln!(
            "Sod AMR vs uniform 256, {name}: L1 {l1:.6e} (amr compare {})",
            f["absolute"]["l1"]
        );
        let cw = written.field_index(name).unwrap();
        let got: Vec<f64> = written.levels[0].data[0]
            .index_axis(ndarray::Axis(0), cw)
            .iter()
            .copied()
            .collect();
        assert_eq!(got, d, "--diff holds A - B of {name}");
    }
}
