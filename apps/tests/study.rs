//! `amr study` as a user meets it: the example refinement study (three thresholds, two
//! depths, branched from a checkpoint) at small size writes its table and plot, and its
//! numbers are those `amr compare` gives by hand; the entropy-wave resolution study
//! reports fifth order; a failing variant is a row with its status while the others
//! finish, and a rerun reuses the finished ones; a variant of other geometry cannot
//! branch from the checkpoint; bad study files are refused with file, line and field.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A test's scratch folder: removed when the test passes, kept when it fails.
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

fn scratch(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("amr-study-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

fn inputs(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../inputs").join(path)
}

fn amr<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_amr"))
        .args(args)
        .output()
        .expect("amr runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).to_string()
}

/// `amr study STUDY --out OUT --quiet EXTRA...`.
fn study(file: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "study".to_string(),
        file.display().to_string(),
        "--out".into(),
        out.display().to_string(),
        "--quiet".into(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    let run = amr(&args);
    assert!(!text(&run.stderr).contains("panicked"), "{}", text(&run.stderr));
    run
}

/// The rows of `study.csv` as maps from column name to value.
fn csv(out: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let table = std::fs::read_to_string(out.join("study.csv")).unwrap();
    let mut lines = table.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|line| {
            // The message is the last column and may hold quoted commas.
            let cells: Vec<String> = line.splitn(head.len(), ',').map(String::from).collect();
            head.iter().cloned().zip(cells).collect()
        })
        .collect()
}

fn row<'a>(
    rows: &'a [std::collections::BTreeMap<String, String>],
    name: &str,
) -> &'a std::collections::BTreeMap<String, String> {
    rows.iter()
        .find(|r| r["variant"] == name)
        .unwrap_or_else(|| panic!("no row {name}"))
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("run_summary.json")).unwrap()).unwrap()
}

/// The last plotfile a run wrote.
fn last_plotfile(dir: &Path) -> PathBuf {
    PathBuf::from(
        summary(dir)["plotfiles"]
            .as_array()
            .unwrap()
            .last()
            .unwrap()
            .as_str()
            .unwrap(),
    )
}

/// `amr compare A B --field F --json` run by hand: the absolute `norm` of field `f`.
fn compare_by_hand(a: &Path, b: &Path, f: &str, extra: &[&str]) -> f64 {
    let mut args = vec!["compare".to_string(), a.display().to_string(), b.display().to_string()];
    args.extend(["--field".to_string(), f.to_string(), "--json".to_string()]);
    args.extend(extra.iter().map(|s| s.to_string()));
    let out = amr(&args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    json["fields"][0]["absolute"]["l1"].as_f64().unwrap()
}

/// The built-in example's study (inputs/studies/example.ron) on 32 x 16 base cells from
/// t = 0.1 to 0.15: six variants branched from the checkpoint the study writes at 0.1.
/// Every number of the table is checked against its source: the errors against
/// `amr compare` of the same plotfiles, the costs against each run's summary.
#[test]
fn the_example_study_writes_its_table_and_plot_and_matches_amr_compare() {
    let dir = scratch("example");
    let out = dir.join("study");
    let small = r#"overrides=["geometry.cells=[32, 16]", "time.final_time=0.15"]"#;
    let run = study(&inputs("studies/example.ron"), &out, &[small, "branch=At(0.1)"]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let printed = text(&run.stdout);
    assert!(
        printed.contains("reference: variant `edge0.05_l3` (the most refined)"),
        "{printed}"
    );

    let rows = csv(&out);
    let names = [
        "edge0.05_l2",
        "edge0.1_l2",
        "edge0.2_l2",
        "edge0.05_l3",
        "edge0.1_l3",
        "edge0.2_l3",
    ];
    assert_eq!(rows.iter().map(|r| r["variant"].as_str()).collect::<Vec<_>>(), names);
    let checkpoint = newest_checkpoint(&out.join("branch"));
    let reference = last_plotfile(&out.join("variants/edge0.05_l3"));
    for name in names {
        let r = row(&rows, name);
        assert_eq!(r["status"], "done", "{r:?}");
        assert!(
            printed.lines().any(|l| l.starts_with(name) && l.contains("done")),
            "{printed}"
        );
        let vdir = out.join("variants").join(name);
        let s = summary(&vdir);
        // Branched: restarted from the study's checkpoint at t = 0.1, plotted after it.
        assert_eq!(s["restarted_from"]["checkpoint"], checkpoint.display().to_string());
        assert_eq!(s["restarted_from"]["time"].as_f64(), Some(0.1));
        let before = s["restarted_from"]["cell_updates"].as_u64().unwrap();
        assert_eq!(
            r["cell_updates"],
            (s["cell_updates"]["total"].as_u64().unwrap() - before).to_string()
        );
        assert_eq!(r["peak_cells"], s["peak_cells"].to_string());
        assert_eq!(r["max_rss_bytes"], s["max_rss_bytes"].to_string());
        assert!(s["max_rss_bytes"].as_u64().unwrap() > 1 << 20, "{s}");
        let plotfile = last_plotfile(&vdir);
        // One plotfile, at 0.15: none at 0.1, where the restart from a checkpoint at the
        // final time of its run once took a zero-length step.
        assert_eq!(s["plotfiles"].as_array().unwrap().len(), 1, "{s}");
        for field in ["density", "pressure"] {
            let table: f64 = r[&format!("{field}_L1_t=0.15")].parse().unwrap();
            assert_eq!(
                table,
                compare_by_hand(&plotfile, &reference, field, &[]),
                "{name} {field}"
            );
        }
        let deck = std::fs::read_to_string(vdir.join("inputs.ron")).unwrap();
        let level = if name.ends_with("l3") { 3 } else { 2 };
        assert!(deck.contains(&format!("max_level: {level},")), "{deck}");
        let threshold = &name["edge".len()..name.len() - 3];
        assert!(deck.contains(&format!("threshold: {threshold},")), "{deck}");
    }
    // At this size the thresholds give the same grids (errors equal), but not the
    // same tags.
    let tags = |name: &str| summary(&out.join("variants").join(name))["tagged_cells"]["interface"].clone();
    assert_ne!(tags("edge0.05_l3"), tags("edge0.2_l3"));
    assert_eq!(
        row(&rows, "edge0.05_l3")["density_L1_t=0.15"],
        "0e0",
        "the reference itself"
    );
    // Deeper runs cost more.
    let updates = |name: &str| row(&rows, name)["cell_updates"].parse::<u64>().unwrap();
    assert!(updates("edge0.1_l3") > 2 * updates("edge0.1_l2"), "{rows:?}");

    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(out.join("study.png")).unwrap(),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    let frame = reader.next_frame(&mut pixels).unwrap();
    assert_eq!((frame.width, frame.height), (640, 480));
    // Points are 7 x 7 blue (31, 119, 180) squares: those of the level-2 variants (the
    // level-3 ones have the reference's zero error, off a log axis).
    let blue = pixels.chunks(3).filter(|p| p == &[31, 119, 180]).count();
    assert!(blue >= 49, "a point: {blue} blue pixels");
}

/// The newest checkpoint in `dir`.
fn newest_checkpoint(dir: &Path) -> PathBuf {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "h5"))
        .collect();
    found.sort();
    found.pop().expect("the branch run wrote a checkpoint")
}

/// inputs/studies/entropy_wave_order.ron: 16, 32, 64 and 128 cells against the
/// 128-cell run on the coarser grid of each pair. Measured: L1 errors 1.2327e-4,
/// 3.8808e-6, 1.1844e-7 and orders 4.989 (16 to 32) and 5.034 (32 to 64); bound: within
/// 0.3 of 5.
#[test]
fn the_entropy_wave_resolution_study_reports_fifth_order() {
    let dir = scratch("entropy");
    let out = dir.join("study");
    let run = study(&inputs("studies/entropy_wave_order.ron"), &out, &[]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let rows = csv(&out);
    for name in ["n32", "n64"] {
        let order: f64 = row(&rows, name)["order_density_t=1"].parse().unwrap();
        assert!(
            (order - 5.0).abs() < 0.3,
            "order {order} at {name}: {}",
            text(&run.stdout)
        );
    }
    assert_eq!(
        row(&rows, "n16")["order_density_t=1"],
        "",
        "no variant before the first"
    );
    assert_eq!(
        row(&rows, "n128")["order_density_t=1"],
        "",
        "the reference has no error"
    );
    // The error is that of `amr compare --grid coarser` by hand.
    let (n32, n128) = (
        last_plotfile(&out.join("variants/n32")),
        last_plotfile(&out.join("variants/n128")),
    );
    let table: f64 = row(&rows, "n32")["density_L1_t=1"].parse().unwrap();
    assert_eq!(table, compare_by_hand(&n32, &n128, "density", &["--grid", "coarser"]));
}

/// A small study of Sod's tube (64 cells, branched at t = 0.1) with the variants given.
fn sod_study(dir: &Path, variants: &str) -> PathBuf {
    let file = dir.join("sod_study.ron");
    let deck = inputs("verification/sod.ron");
    let text = format!(
        "(\n    deck: {:?},\n    overrides: [\"geometry.cells=[64]\"],\n    branch: At(0.1),\n    fields: [\"density\"],\n    variants: [\n{variants}\n    ],\n)\n",
        deck.display().to_string()
    );
    std::fs::write(&file, text).unwrap();
    file
}

/// A run that fails (a fixed step above the stable one) and a deck refused before
/// running (CFL 2) are rows with their status and message; the others finish, among
/// them one of other geometry from t = 0 (`from_start`). Run again, the study reuses
/// the finished variants and the branch run (their files untouched) and retries the
/// failed one.
#[test]
fn failed_variants_are_reported_and_a_rerun_reuses_the_finished_ones() {
    let dir = scratch("failures");
    let file = sod_study(
        &dir,
        r#"        (name: "cfl0.4", overrides: ["time.cfl=0.4"]),
        (name: "unstable", overrides: ["time.fixed_dt=1.0"]),
        (name: "invalid", overrides: ["time.cfl=2.0"]),
        (name: "cfl0.5"),
        (name: "fine", overrides: ["geometry.cells=[128]"], from_start: true),"#,
    );
    let out = dir.join("study");
    let first = study(&file, &out, &[]);
    assert_eq!(first.status.code(), Some(7), "{}", text(&first.stderr));
    assert!(
        text(&first.stderr).contains("2 of the variants"),
        "{}",
        text(&first.stderr)
    );
    let rows = csv(&out);
    let status: Vec<&str> = rows.iter().map(|r| r["status"].as_str()).collect();
    assert_eq!(status, ["done", "failed", "refused", "done", "done"]);
    let unstable = &row(&rows, "unstable")["message"];
    assert!(
        unstable.contains("fixed_dt") && unstable.contains("exit 1") && unstable.contains("run.log"),
        "{unstable}"
    );
    assert!(row(&rows, "invalid")["message"].contains("time.cfl"), "{rows:?}");
    assert!(text(&first.stdout).contains("reference: variant `fine` (the most refined)"));
    assert!(
        !row(&rows, "cfl0.4")["density_L1_t=0.2"].is_empty(),
        "measured against `fine`"
    );
    assert!(
        summary(&out.join("variants/fine"))["restarted_from"].is_null(),
        "from t = 0"
    );

    let mtime = |p: PathBuf| std::fs::metadata(p).unwrap().modified().unwrap();
    let finished = ["cfl0.4", "cfl0.5", "fine"];
    let before: Vec<_> = finished
        .iter()
        .map(|n| mtime(out.join("variants").join(n).join("run_summary.json")))
        .collect();
    let branch = mtime(out.join("branch/run_summary.json"));
    let failed_log = mtime(out.join("variants/unstable/run.log"));
    let second = study(&file, &out, &[]);
    assert_eq!(second.status.code(), Some(7));
    let rows = csv(&out);
    let status: Vec<&str> = rows.iter().map(|r| r["status"].as_str()).collect();
    assert_eq!(status, ["reused", "failed", "refused", "reused", "reused"]);
    let after: Vec<_> = finished
        .iter()
        .map(|n| mtime(out.join("variants").join(n).join("run_summary.json")))
        .collect();
    assert_eq!(before, after, "finished variants not run again");
    assert_eq!(
        branch,
        mtime(out.join("branch/run_summary.json")),
        "the branch run reused"
    );
    assert!(
        mtime(out.join("variants/unstable/run.log")) > failed_log,
        "the failed one retried"
    );
}

/// A variant of other geometry cannot continue the branch's checkpoint: the study
/// names it, the field and the fix, and runs nothing.
#[test]
fn a_variant_of_other_geometry_cannot_branch() {
    let dir = scratch("geometry");
    let file = sod_study(
        &dir,
        r#"        (name: "same"),
        (name: "fine", overrides: ["geometry.cells.0=128"]),"#,
    );
    let out = dir.join("study");
    let run = study(&file, &out, &[]);
    assert_eq!(run.status.code(), Some(1));
    let err = text(&run.stderr);
    for part in [
        "sod_study.ron:8: variant `fine` cannot branch from",
        "its `geometry.cells.0` is 128, the checkpoint's 64",
        "from_start: true",
    ] {
        assert!(err.contains(part), "`{part}` in {err}");
    }
    assert!(!out.exists(), "nothing run");
}

/// Bad study files get a deck's errors: file, line and column for syntax and unknown
/// fields, file, line and field for values the study cannot use.
#[test]
fn bad_study_files_are_refused_with_file_line_and_field() {
    let dir = scratch("bad");
    let deck = format!("{:?}", inputs("verification/sod.ron").display().to_string());
    let cases = [
        (
            format!("(\n    deck: {deck},\n    fields: [\"density\"],\n    variantz: [],\n)"),
            "bad.ron:4:5: Unexpected field named `variantz`",
        ),
        (
            format!("(\n    deck: {deck},\n    fields: [\"density\"],\n    variants: [\n        (name: \"a\"),\n        (name: \"a\"),\n    ],\n)"),
            "bad.ron:6: `variants.1.name` names an earlier variant too",
        ),
        (
            format!("(\n    deck: {deck},\n    fields: [\"density\"],\n    reference: Variant(\"b\"),\n    variants: [(name: \"a\")],\n)"),
            "bad.ron:4: `reference` names no variant of the study",
        ),
        (
            format!("(\n    deck: {deck},\n    fields: [\"density\"],\n    order: [\"pressure\"],\n    variants: [(name: \"a/b\")],\n)"),
            "bad.ron:4: `order.0` is not one of `fields`",
        ),
        (
            format!("(\n    deck: {deck},\n    fields: [\"density\"],\n    variants: [(name: \"a/b\")],\n)"),
            "bad.ron:4: `variants.0.name` must be letters",
        ),
        (
            format!("(\n    deck: {deck},\n    fields: [\"density\", \"densty\"],\n    variants: [(name: \"a\")],\n)"),
            "bad.ron:3: `fields.1` is not a field of the base deck's plotfiles; they have density, ",
        ),
        (
            format!("(\n    deck: {deck},\n    overrides: [\"time.cfl=x\"],\n    fields: [\"density\"],\n    variants: [(name: \"a\")],\n)"),
            "bad.ron:3: the base deck with `overrides`: ",
        ),
    ];
    for (content, want) in cases {
        let file = dir.join("bad.ron");
        std::fs::write(&file, &content).unwrap();
        let run = study(&file, &dir.join("out"), &[]);
        assert_eq!(run.status.code(), Some(1), "{content}");
        let err = text(&run.stderr);
        assert!(err.contains(want), "`{want}` in {err}");
    }
    // An override of the study's own fields is checked the same way.
    let run = study(&dir.join("bad.ron"), &dir.join("out"), &["norm=L3"]);
    assert_eq!(run.status.code(), Some(1));
    assert!(text(&run.stderr).contains("override `norm`"), "{}", text(&run.stderr));
    assert!(!dir.join("out").exists(), "nothing run");
}
