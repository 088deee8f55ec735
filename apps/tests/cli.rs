//! The `amr` program as a user meets it: bad decks and overrides give clear errors with
//! a non-zero exit code and no panic; good runs write plotfiles, the resolved deck and
//! the summary; `info` and `lineout` read the plotfiles back.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const GOOD: &str = r#"(
    title: "cli test",
    geometry: (cells: [64], prob_lo: [0.0], prob_hi: [1.0]),
    boundaries: (x: (lo: Outflow, hi: Outflow)),
    time: (final_time: 0.1),
    physics: Euler(materials: {"gas": (gamma: 1.4)}),
    initial: Regions(
        background: (material: "gas", density: 1.0, velocity: [0.0], pressure: 1.0),
        regions: [(shape: HalfSpace(axis: 0, above: 0.5),
                   state: (material: "gas", density: 0.125, velocity: [0.0], pressure: 0.1))],
    ),
    output: (plot_every_time: 0.025),
)"#;

/// A test's scratch folder: removed when the test passes, kept when it fails (the guard
/// is dropped while unwinding then) so that its files can be looked at.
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
    let dir = std::env::temp_dir().join(format!("amr-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

fn amr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_amr"))
        .args(args)
        .output()
        .expect("amr runs")
}

/// Runs `amr run` on deck text with extra arguments; returns the output, the deck, the
/// out dir and the scratch folder holding both (removed when the test passes).
fn run_deck(name: &str, text: &str, extra: &[&str]) -> (Output, PathBuf, PathBuf, Scratch) {
    let dir = scratch(name);
    let deck = dir.join("deck.ron");
    std::fs::write(&deck, text).unwrap();
    let out = dir.join("out");
    let mut args = vec!["run", deck.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(extra);
    (amr(&args), deck, out, dir)
}

/// A refused deck: exit code 1, the message on stderr, and no panic.
fn refused(name: &str, text: &str, extra: &[&str]) -> String {
    let (output, deck, _, _dir) = run_deck(name, text, extra);
    let stderr = String::from_utf8_lossy(&output.stderr).to_string();
    assert_eq!(output.status.code(), Some(1), "{name}: {stderr}");
    assert!(!stderr.contains("panicked"), "{name} panicked: {stderr}");
    assert!(
        stderr.contains(deck.to_str().unwrap()),
        "{name}: the message must name the file: {stderr}"
    );
    stderr
}

#[test]
fn syntax_errors_name_file_line_and_column() {
    let text = GOOD.replace("time: (final_time: 0.1),", "time: (final_time: 0.1)");
    let err = refused("syntax", &text, &[]);
    // The parser notices the missing comma where the next field starts.
    assert!(err.contains("deck.ron:6:5: Expected comma"), "{err}");
}

#[test]
fn unknown_fields_list_the_expected_ones() {
    let text = GOOD.replace("final_time: 0.1", "final_tme: 0.1");
    let err = refused("unknown-field", &text, &[]);
    assert!(err.contains("deck.ron:5:"), "{err}");
    assert!(
        err.contains("final_tme") && err.contains("final_time") && err.contains("cfl"),
        "{err}"
    );
}

#[test]
fn physically_invalid_values_say_which_and_why() {
    let cases = [
        (
            "density: 0.125",
            "density: -0.125",
            "initial.regions.0.state.density",
            "positive",
        ),
        (
            "pressure: 1.0)",
            "pressure: -1.0)",
            "initial.background.pressure",
            "positive",
        ),
        ("final_time: 0.1", "final_time: 0.1, cfl: 1.5", "time.cfl", "(0, 1]"),
        ("cells: [64]", "cells: [0]", "geometry.cells.0", "empty"),
        ("prob_hi: [1.0]", "prob_hi: [0.0]", "geometry.prob_hi.0", "empty"),
        (
            "(gamma: 1.4)",
            "(gamma: 0.9)",
            "physics.materials.gas.gamma",
            "greater than 1",
        ),
    ];
    for (n, (from, to, field, why)) in cases.iter().enumerate() {
        let err = refused(&format!("invalid-{n}"), &GOOD.replace(from, to), &[]);
        assert!(err.contains(field) && err.contains(why), "case {n}: {err}");
    }
}

#[test]
fn overrides_are_typed_and_name_the_key() {
    let err = refused("override-unknown", GOOD, &["time.final_tme=0.2"]);
    assert!(err.contains("time.final_tme") && err.contains("final_time"), "{err}");
    let err = refused("override-type", GOOD, &["time.cfl=fast"]);
    assert!(err.contains("time.cfl"), "{err}");
    let err = refused("override-path", GOOD, &["tme.cfl=0.3"]);
    assert!(
        err.contains("tme.cfl") && err.contains("tme") && err.contains("expected one of"),
        "{err}"
    );
    let err = refused("override-form", GOOD, &["time.cfl"]);
    assert!(err.contains("KEY=VALUE"), "{err}");
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("run_summary.json")).unwrap()).unwrap()
}

#[test]
fn a_run_writes_plotfiles_summary_and_the_resolved_deck() {
    // The last of two overrides wins; a string field takes a bare word.
    let (output, _, out, _dir) = run_deck(
        "good",
        GOOD,
        &[
            "time.final_time=0.2",
            "time.final_time=0.05",
            "title=overridden",
            "amr.max_grid_size=16",
        ],
    );
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let s = summary(&out);
    assert_eq!(s["final_time"].as_f64(), Some(0.05));
    assert_eq!(s["patches_per_level"][0].as_u64(), Some(4));
    let steps = s["steps"].as_u64().unwrap();
    assert_eq!(s["cell_updates"]["total"].as_u64(), Some(64 * steps));
    // The phases add up to the total (`other` is the rest), the stepping took time, and
    // the rate is the cell-updates over the stepping loop's time, which is within the
    // total.
    let wall = &s["wall_seconds"];
    let part = |key: &str| wall[key].as_f64().unwrap();
    let total = part("total");
    let sum: f64 = ["physics", "ghost_exchange", "regrid", "reflux", "io", "other"]
        .iter()
        .map(|k| part(k))
        .sum();
    assert!((sum - total).abs() <= 1e-9 * total, "phases {sum} vs total {total}");
    assert!(part("physics") > 0.0 && part("io") > 0.0, "{wall}");
    let rate = s["cell_updates_per_second"].as_f64().unwrap();
    assert!(rate * total >= (64 * steps) as f64, "rate {rate} over {total} s");
    let threads = s["threads"].as_f64().unwrap();
    // Tolerance: serde_json's default float parsing may be one unit in the last place
    // off the written value, so the two parsed numbers need not divide exactly.
    let per_thread = s["cell_updates_per_second_per_thread"].as_f64().unwrap();
    assert!(
        (per_thread - rate / threads).abs() <= 1e-14 * per_thread,
        "{per_thread} per thread, {rate} over {threads} threads"
    );
    // Plotfiles at t = 0, 0.025 and 0.05 (the final time, hit exactly).
    let plots: Vec<String> = s["plotfiles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_str().unwrap().to_string())
        .collect();
    assert_eq!(plots.len(), 3, "{plots:?}");
    let resolved = std::fs::read_to_string(out.join("inputs.ron")).unwrap();
    assert!(
        resolved.contains("overridden") && resolved.contains("max_grid_size: 16"),
        "{resolved}"
    );
    for p in &plots {
        let copy = std::fs::read_to_string(Path::new(p).join("inputs.ron")).unwrap();
        assert_eq!(copy, resolved);
    }
    // The resolved deck is itself a valid deck that reproduces the run's settings.
    let (again, _, out2, _dir2) = run_deck("resolved", &resolved, &[]);
    assert!(again.status.success(), "{}", String::from_utf8_lossy(&again.stderr));
    assert_eq!(summary(&out2)["steps"].as_u64(), Some(steps));

    let last = plots.last().unwrap();
    let info = amr(&["info", last]);
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(info.status.success());
    for needle in [
        "time 5.0000000000e-2",
        "level 0",
        "4 boxes",
        "density",
        "pressure",
        "sound_speed",
        "x_velocity",
    ] {
        assert!(text.contains(needle), "`{needle}` missing from info:\n{text}");
    }
    let line = amr(&["lineout", last, "--field", "density"]);
    let csv = String::from_utf8_lossy(&line.stdout);
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows[0], "x,density");
    assert_eq!(rows.len(), 65);
    let first: Vec<f64> = rows[1].split(',').map(|v| v.parse().unwrap()).collect();
    assert!(
        (first[0] - 0.5 / 64.0).abs() < 1e-15 && (first[1] - 1.0).abs() < 1e-12,
        "{:?}",
        first
    );

    let bad = amr(&["lineout", last, "--field", "nonsense"]);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(1));
    assert!(err.contains("no field `nonsense`") && err.contains("density"), "{err}");
    let missing = amr(&["info", out.join("plt99999").to_str().unwrap()]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("plt99999/Header"));
}

#[test]
fn an_unstable_fixed_step_is_refused_with_the_stable_one() {
    let (output, _, _, _dir) = run_deck("fixed-dt", GOOD, &["time.fixed_dt=0.5"]);
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1));
    assert!(err.contains("fixed_dt") && err.contains("stable step"), "{err}");
}

/// The calculators print the impedance-matching numbers of verification.md (Al onto
/// Estane at 3.3 km/s: up = 2302 m/s, p = 18.67 GPa).
#[test]
fn impact_and_shock_calculators_print_their_tables() {
    let out = amr(&["impact", "aluminum", "estane", "--velocity", "3300"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("interface particle velocity 2302.46 m/s"), "{text}");
    assert!(text.contains("interface pressure 18.67"), "{text}");
    let out = amr(&["shock", "estane", "--up", "792"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // The Hugoniot of Estane at 792 m/s: Us = c0 + s up = 1750 + 2.2 * 792 m/s, and
    // p = rho0 Us up = 1190 * 3492.4 * 792 Pa = 3.2915 GPa.
    let row = |name: &str| -> f64 {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(name))
            .unwrap_or_else(|| panic!("no `{name}`: {text}"));
        line.split_whitespace().rev().nth(1).unwrap().parse().unwrap()
    };
    assert_eq!(row("shock velocity Us"), 3492.4, "{text}");
    assert_eq!(row("pressure"), 3.2915, "{text}");
    let out = amr(&["shock", "unobtainium", "--up", "1"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no material `unobtainium`"));
}

/// A multi-level run: `info` lists every level, `lineout` returns the composite (finest)
/// cells in increasing x tiling the domain, and the tag fields are in the plotfile.
#[test]
fn info_and_lineout_understand_levels() {
    let deck = r#"(
    geometry: (cells: [64], prob_lo: [0.0], prob_hi: [1.0]),
    boundaries: (x: (lo: Outflow, hi: Outflow)),
    amr: (max_grid_size: 32, blocking_factor: 4, max_level: 2, ref_ratio: [2, 4], plot_tags: true,
          criteria: [(name: "jump", criterion: RelativeGradient(field: "density", threshold: 0.05))]),
    time: (final_time: 0.05),
    physics: Euler(materials: {"gas": (gamma: 1.4)}),
    initial: Regions(
        background: (material: "gas", density: 1.0, velocity: [0.0], pressure: 1.0),
        regions: [(shape: HalfSpace(axis: 0, above: 0.5),
                   state: (material: "gas", density: 0.125, velocity: [0.0], pressure: 0.1))],
    ),
    output: (plot_initial: false),
)"#;
    let (output, _, out, _dir) = run_deck("levels", deck, &[]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let s = summary(&out);
    let plot = s["plotfiles"][0].as_str().unwrap().to_string();
    let info = String::from_utf8_lossy(&amr(&["info", &plot]).stdout).to_string();
    for needle in ["levels 3", "level 0:", "level 1:", "level 2:", "tag_jump"] {
        assert!(info.contains(needle), "`{needle}` missing from info:\n{info}");
    }
    let csv = String::from_utf8_lossy(&amr(&["lineout", &plot, "--field", "density"]).stdout).to_string();
    let xs: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(xs.windows(2).all(|w| w[1] > w[0]), "x must increase");
    // The cells tile [0, 1]: from the left edge at 0, each centre puts the cell's right
    // edge as far beyond it as the left edge is before it; every width is one of the
    // three levels' (1/64, 1/128, 1/512), and the last edge is 1.
    let mut edge = 0.0;
    for &x in &xs {
        let width = 2.0 * (x - edge);
        assert!(
            [64.0, 128.0, 512.0].iter().any(|n| (width * n - 1.0).abs() < 1e-9),
            "a cell of width {width} at {x}"
        );
        edge += width;
    }
    assert!((edge - 1.0).abs() < 1e-12, "the cells end at {edge}");
    let fine_cells = xs.iter().filter(|x| (**x - 0.5).abs() < 0.02).count();
    assert!(fine_cells > 10, "the finest level is in the line-out near the jump");
    assert!(xs.len() > 64, "more cells than the base level: {}", xs.len());
    let tags = String::from_utf8_lossy(&amr(&["lineout", &plot, "--field", "tag_jump"]).stdout).to_string();
    let tagged = tags
        .lines()
        .skip(1)
        .filter(|l| l.ends_with("1.00000000000000000e0"))
        .count();
    assert!(tagged > 0, "some cells are tagged:\n{tags}");
    assert!(s["tagged_cells"]["jump"][0].as_u64().unwrap() > 0);
}

/// Refinement settings are checked like the rest of the deck: a criterion on a field the
/// physics module does not have, an unknown physics criterion, a bad ratio, and
/// refinement without any criterion are refused with the field named.
#[test]
fn bad_refinement_settings_are_refused_clearly() {
    let refine = |criteria: &str, extra: &str| {
        GOOD.replace(
            "time: (final_time: 0.1),",
            &format!("amr: (max_level: 1, blocking_factor: 4, max_grid_size: 16, criteria: [{criteria}]{extra}),\n    time: (final_time: 0.1),"),
        )
    };
    let err = refused(
        "criterion-field",
        &refine(
            r#"(name: "c", criterion: Gradient(field: "densty", threshold: 0.1))"#,
            "",
        ),
        &[],
    );
    assert!(
        err.contains("amr.criteria.0") && err.contains("densty") && err.contains("density"),
        "{err}"
    );
    let err = refused(
        "criterion-physics",
        &refine(r#"(name: "c", criterion: Physics(name: "vortex", threshold: 1.0))"#, ""),
        &[],
    );
    assert!(err.contains("vortex") && err.contains("shock"), "{err}");
    let err = refused("criterion-none", &refine("", ""), &[]);
    assert!(
        err.contains("amr.criteria") && err.contains("needs a refinement criterion"),
        "{err}"
    );
    let err = refused(
        "criterion-ratio",
        &refine(
            r#"(name: "c", criterion: Above(field: "density", value: 0.5))"#,
            ", ref_ratio: [3]",
        ),
        &[],
    );
    assert!(err.contains("amr.ref_ratio.0") && err.contains("2 or 4"), "{err}");
}

/// The plotfile and checkpoint a failed run names as its last good state: `... the last
/// good state is in PLOTFILE and CHECKPOINT`.
fn last_good_state(err: &str) -> (PathBuf, PathBuf) {
    let named = err
        .split("the last good state is in ")
        .nth(1)
        .unwrap_or_else(|| panic!("no last good state named: {err}"))
        .trim();
    let (plotfile, checkpoint) = named.split_once(" and ").expect("a plotfile and a checkpoint");
    let (plotfile, checkpoint) = (PathBuf::from(plotfile), PathBuf::from(checkpoint));
    assert!(plotfile.join("Header").is_file(), "{}", plotfile.display());
    assert!(checkpoint.is_file(), "{}", checkpoint.display());
    (plotfile, checkpoint)
}

/// A run that breaks down (two streams leaving at Mach 1000 empty the tube) stops with a
/// message naming level, patch, cell and variable, exit code 3, and leaves the last good
/// state as a plotfile and a checkpoint.
#[test]
fn a_failing_run_says_where_and_keeps_the_last_good_state() {
    let text = GOOD
        .replace("velocity: [0.0], pressure: 1.0)", "velocity: [-50.0], pressure: 0.001)")
        .replace(
            "density: 0.125, velocity: [0.0], pressure: 0.1",
            "density: 1.0, velocity: [50.0], pressure: 0.001",
        )
        .replace("time: (final_time: 0.1),", "time: (final_time: 0.1, cfl: 0.9),");
    let (output, _, out, _dir) = run_deck("failing", &text, &[]);
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains("failed: level 0, patch ") && err.contains(", cell ("),
        "{err}"
    );
    assert!(
        ["density", "pressure", "momentum", "energy"]
            .iter()
            .any(|v| err.contains(v)),
        "{err}"
    );
    let (plotfile, checkpoint) = last_good_state(&err);
    assert!(plotfile.starts_with(&out) && checkpoint.starts_with(&out));
}

/// The bytes of every level's cell data of a plotfile.
fn plotfile_data(plotfile: &Path) -> Vec<u8> {
    let mut bytes = Vec::new();
    for level in 0.. {
        let dir = plotfile.join(format!("Level_{level}"));
        if !dir.is_dir() {
            break;
        }
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.file_name().unwrap().to_str().unwrap().starts_with("Cell_D"))
            .collect();
        files.sort();
        for f in files {
            bytes.extend(std::fs::read(f).unwrap());
        }
    }
    assert!(!bytes.is_empty(), "no cell data in {}", plotfile.display());
    bytes
}

/// A failure inside a step that no physics reports (a panic on a worker thread in the
/// middle of an RK pass on a fine level, injected with the test hook
/// `AMR_TEST_PANIC_AT_STEP`) on the three-level moving hierarchy of restart_2d.ron: the run stops with exit code 4 and a
/// message naming the step, the level and what failed, writes the state before the
/// step as a plotfile and a checkpoint, and a run restarted from that checkpoint ends
/// byte for byte where the uninterrupted run does.
#[test]
fn a_panic_inside_a_step_keeps_the_last_good_state() {
    let deck = Path::new(env!("CARGO_MANIFEST_DIR")).join("../inputs/verification/restart_2d.ron");
    let dir = scratch("panic");
    let run = |out: &Path, extra: &[&str], panic_at: Option<&str>| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_amr"));
        cmd.args(["run", deck.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
            .args(extra)
            .env_remove("RUST_BACKTRACE");
        if let Some(step) = panic_at {
            cmd.env("AMR_TEST_PANIC_AT_STEP", step);
        }
        cmd.output().expect("amr runs")
    };
    // The 40th patch update of step 8: level 0 (4 patches, 3 stages) is through, a
    // finer level is halfway.
    let failed = run(&dir.join("failed"), &[], Some("8:40"));
    let err = String::from_utf8_lossy(&failed.stderr).to_string();
    assert_eq!(failed.status.code(), Some(4), "{err}");
    assert!(
        err.contains("step 8 (t = ")
            && err.contains("failed inside the program, level ")
            && err.contains("injected failure"),
        "{err}"
    );
    assert!(!err.contains("stack backtrace"), "{err}");
    let (plotfile, checkpoint) = last_good_state(&err);
    assert!(
        plotfile.ends_with("plt00007") && checkpoint.ends_with("chk00007.h5"),
        "{err}"
    );

    let whole = run(&dir.join("whole"), &["output.plot_every_steps=1"], None);
    assert!(whole.status.success(), "{}", String::from_utf8_lossy(&whole.stderr));
    let restarted = run(
        &dir.join("restarted"),
        &["--restart", checkpoint.to_str().unwrap()],
        None,
    );
    assert!(
        restarted.status.success(),
        "{}",
        String::from_utf8_lossy(&restarted.stderr)
    );
    assert_eq!(
        plotfile_data(&dir.join("restarted/plt00012")),
        plotfile_data(&dir.join("whole/plt00012")),
        "the restarted run must end byte for byte as the uninterrupted one"
    );
    // The last good plotfile is the uninterrupted run's state after step 7.
    assert_eq!(plotfile_data(&plotfile), plotfile_data(&dir.join("whole/plt00007")));
}

/// A plotfile that cannot be written (its folder's name is taken by a file) stops the
/// run with exit code 5, the error named, and the state of that step checkpointed.
#[test]
fn an_unwritable_plotfile_stops_the_run_with_a_checkpoint() {
    let dir = scratch("unwritable");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let (output, _, _) = {
        let deck = dir.join("deck.ron");
        std::fs::write(&deck, GOOD).unwrap();
        // plt at t = 0.025: the GOOD deck's 64 cells reach it in a few steps; a file of
        // every plausible step number blocks it.
        for step in 1..200 {
            std::fs::write(out.join(format!("plt{step:05}")), "in the way").unwrap();
        }
        let args = ["run", deck.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
        (amr(&args), deck, out.clone())
    };
    let err = String::from_utf8_lossy(&output.stderr).to_string();
    assert_eq!(output.status.code(), Some(5), "{err}");
    assert!(err.contains("after step ") && err.contains("plt0"), "{err}");
    let checkpoint = err
        .split("the state of that step is in ")
        .nth(1)
        .expect("a checkpoint")
        .trim();
    assert!(Path::new(checkpoint).is_file(), "{checkpoint}");
}

/// A running `amr run`: killed if the test ends, or fails, before waiting for it.
struct Running(Option<std::process::Child>);

impl Running {
    fn signal(&self, name: &str) {
        let pid = self.0.as_ref().expect("running").id().to_string();
        assert!(Command::new("kill").args([name, &pid]).status().unwrap().success());
    }

    fn wait(mut self) -> Output {
        self.0.take().expect("running").wait_with_output().unwrap()
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if let Some(child) = &mut self.0 {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// Starts `amr run` on deck text in `dir` (output in `dir/out`) and returns once the file `ready` (relative to the output) exists: the run, the deck and
/// the output. A run that ends before that fails the test with its stderr.
fn spawn_run(dir: &Path, text: &str, ready: &str) -> (Running, PathBuf, PathBuf) {
    let deck = dir.join("deck.ron");
    std::fs::write(&deck, text).unwrap();
    let out = dir.join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_amr"))
        .args(["run", deck.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut running = Running(Some(child));
    let started = std::time::Instant::now();
    while !out.join(ready).exists() {
        if let Some(status) = running.0.as_mut().unwrap().try_wait().unwrap() {
            let output = running.wait();
            panic!(
                "the run ended ({status}) before writing {ready}: {}",
                String::from_utf8_lossy(&output.stderr)
            );
        }
        assert!(started.elapsed().as_secs() < 60, "the run did not start");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    (running, deck, out)
}

/// SIGINT or SIGTERM during a run: a checkpoint at the end of the current step, a
/// message saying how to continue, exit code 130; the run continued from the checkpoint
/// ends byte for byte as the uninterrupted run.
#[test]
fn sigint_and_sigterm_checkpoint_and_the_restart_is_byte_identical() {
    let text = GOOD
        .replace("cells: [64]", "cells: [4096]")
        .replace("time: (final_time: 0.1),", "time: (final_time: 0.15),")
        .replace("output: (plot_every_time: 0.025),", "output: (plot_every_steps: 5),");
    let dir = scratch("sigint");
    let (whole, _, whole_out, _whole_dir) = run_deck("sigint-whole", &text, &[]);
    assert!(whole.status.success(), "{}", String::from_utf8_lossy(&whole.stderr));
    let last = summary(&whole_out)["plotfiles"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .as_str()
        .unwrap()
        .to_string();
    for signal in ["-INT", "-TERM"] {
        let run_dir = dir.join(&signal[1..]);
        std::fs::create_dir_all(&run_dir).unwrap();
        // Wait until the run is stepping (its first periodic plotfile), then signal it.
        let (running, deck, _) = spawn_run(&run_dir, &text, "plt00005");
        running.signal(signal);
        let output = running.wait();
        let err = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(130), "{signal}: {err}");
        assert!(
            err.contains("interrupted at step") && err.contains("--restart"),
            "{signal}: {err}"
        );
        let checkpoint = err.split("--restart ").nth(1).unwrap().trim().to_string();
        assert!(Path::new(&checkpoint).is_file(), "{checkpoint}");
        let more = run_dir.join("more");
        let resumed = amr(&[
            "run",
            deck.to_str().unwrap(),
            "--restart",
            &checkpoint,
            "--out",
            more.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(resumed.status.success(), "{}", String::from_utf8_lossy(&resumed.stderr));
        let name = Path::new(&last).file_name().unwrap();
        assert_eq!(
            plotfile_data(&more.join(name)),
            plotfile_data(Path::new(&last)),
            "{signal}: the continued run must end as the uninterrupted one"
        );
    }
}

/// Width, height and RGB bytes of a PNG file.
fn read_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    (info.width, info.height, buf)
}

/// `amr plot`: the image has the finest resolution plus the colour bar, a background
/// pixel has the colour of its value on the colour map, numerical schlieren is white
/// where the field is flat, and bad requests are refused.
#[test]
fn plot_draws_the_composite_data() {
    let dir = scratch("plot");
    let out = dir.join("out");
    let deck = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../inputs/verification/amr_conservation_2d.ron");
    let run = amr(&[
        "run",
        deck.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "time.max_steps=2",
        "amr.plot_tags=true",
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let plt = out.join("plt00002");
    let png_path = dir.join("density.png");
    let plot = amr(&[
        "plot",
        plt.to_str().unwrap(),
        "--field",
        "density",
        "--grids",
        "-o",
        png_path.to_str().unwrap(),
    ]);
    assert!(plot.status.success(), "{}", String::from_utf8_lossy(&plot.stderr));
    let (width, height, buf) = read_png(&png_path);
    // 64 base cells refined by 2 and 4: 512 pixels, plus the colour bar.
    assert_eq!((width, height), (512 + 90, 512));
    let text = String::from_utf8_lossy(&amr(&["info", plt.to_str().unwrap()]).stdout).to_string();
    let line = text.lines().find(|l| l.starts_with("density ")).unwrap();
    let v: Vec<f64> = line.split_whitespace().skip(1).map(|x| x.parse().unwrap()).collect();
    // The top-left corner lies in the unperturbed gas (density 1).
    let want = apps::image::colour((1.0 - v[0]) / (v[1] - v[0]), false);
    assert_eq!(&buf[0..3], &want, "corner pixel");
    // `--grids` outlines the refined boxes and changes nothing else: against the same
    // plot without it, the pixels that differ are all outline colours (level 1 red,
    // level 2 orange), and the lower-left corner of level 1's first box is one of them.
    let plain_path = dir.join("plain.png");
    let plain = amr(&[
        "plot",
        plt.to_str().unwrap(),
        "--field",
        "density",
        "-o",
        plain_path.to_str().unwrap(),
    ]);
    assert!(plain.status.success());
    let (_, _, plain) = read_png(&plain_path);
    let outline = [[255u8, 60, 60], [255, 160, 0]];
    let pixel = |img: &[u8], x: usize, y: usize| -> [u8; 3] {
        let o = 3 * (y * width as usize + x);
        [img[o], img[o + 1], img[o + 2]]
    };
    let mut changed = 0;
    for y in 0..512 {
        for x in 0..512 {
            if pixel(&buf, x, y) != pixel(&plain, x, y) {
                assert!(
                    outline.contains(&pixel(&buf, x, y)),
                    "pixel ({x}, {y}) changed to {:?}",
                    pixel(&buf, x, y)
                );
                changed += 1;
            }
        }
    }
    let first_box = text
        .lines()
        .skip_while(|l| !l.starts_with("level 1:"))
        .nth(1)
        .expect("a level-1 box");
    let lo: Vec<usize> = first_box
        .trim()
        .trim_start_matches('(')
        .split(')')
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    // Level 1 cells are 4 finest cells (pixels) wide; image rows run top down.
    let (x, y) = (4 * lo[0], 511 - 4 * lo[1]);
    assert!(
        outline.contains(&pixel(&buf, x, y)),
        "box corner ({x}, {y}) is {:?}",
        pixel(&buf, x, y)
    );
    assert!(changed > 4 * 32, "only {changed} outline pixels");

    let sch = dir.join("schlieren.png");
    let plot = amr(&[
        "plot",
        plt.to_str().unwrap(),
        "--field",
        "density",
        "--schlieren",
        "-o",
        sch.to_str().unwrap(),
    ]);
    assert!(plot.status.success());
    let (_, _, buf) = read_png(&sch);
    assert_eq!(&buf[0..3], &[255, 255, 255], "flat gas is white in schlieren");

    let bad = amr(&[
        "plot",
        plt.to_str().unwrap(),
        "--field",
        "tag_density",
        "--log",
        "-o",
        sch.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--log needs positive values"));
    let bad = amr(&[
        "plot",
        plt.to_str().unwrap(),
        "--field",
        "nope",
        "-o",
        sch.to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no field `nope`"));
}

/// A restart from a file that is not a checkpoint of this program: exit code 1 and the
/// file and the problem named, no panic.
#[test]
fn restart_from_a_bad_file_is_refused() {
    let dir = scratch("bad-restart");
    let fake = dir.join("chk00001.h5");
    std::fs::write(&fake, b"not an HDF5 file at all").unwrap();
    let (output, _, _, _dir) = run_deck("bad-restart-run", GOOD, &["--restart", fake.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains("chk00001.h5") && err.contains("not a readable HDF5 file"),
        "{err}"
    );
}

/// A second signal while the first waits for the step to end exits at once: no
/// checkpoint, exit code 130. The two are SIGINT and SIGTERM, which the run treats alike:
/// two signals of one kind sent close together may merge into one on a loaded machine,
/// two different ones never do. Each step of this 1024 x 1024 deck takes far longer than
/// the gap between them.
#[test]
fn a_second_signal_exits_at_once() {
    let deck_text = r#"(
    geometry: (cells: [1024, 1024], prob_lo: [0.0, 0.0], prob_hi: [1.0, 1.0]),
    boundaries: (x: (lo: Periodic, hi: Periodic), y: (lo: Periodic, hi: Periodic)),
    time: (final_time: 10.0, max_steps: 1000),
    physics: Euler(materials: {"gas": (gamma: 1.4)}),
    initial: Regions(background: (material: "gas", density: 1.0, velocity: [0.5, 0.0], pressure: 1.0), regions: []),
    output: (plot_initial: true, checkpoint_every_steps: 1000),
)"#;
    let dir = scratch("sigint-twice");
    let (running, _, out) = spawn_run(&dir, deck_text, "plt00000/Header");
    running.signal("-INT");
    running.signal("-TERM");
    let output = running.wait();
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{err}");
    assert!(
        !err.contains("interrupted at step"),
        "the second signal must not wait for the step: {err}"
    );
    let checkpoints = std::fs::read_dir(&out)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with("chk"));
    assert_eq!(checkpoints.count(), 0);
}

/// A solid material of a multi-material deck that names no material file, or a state
/// of it in tension beyond what its EOS sustains, is refused with the entry's field.
#[test]
fn bad_solid_materials_of_a_multi_material_deck_are_refused_clearly() {
    let deck = |model: &str, pressure: f64| {
        format!(
            r#"(
    geometry: (cells: [16], prob_lo: [0.0], prob_hi: [1e-4]),
    boundaries: (x: (lo: Outflow, hi: Outflow)),
    time: (final_time: 1e-9),
    physics: MultiMaterial(materials: [(name: "plate", model: {model})]),
    initial: Regions(
        background: (material: "void", density: 0.0, velocity: [0.0], pressure: 0.0),
        regions: [(shape: Box(lo: [2e-5], hi: [8e-5]), state: (material: "plate", density: 1190.0, velocity: [0.0], pressure: {pressure:?}))],
    ),
)"#
        )
    };
    let err = refused("multi-solid-file", &deck(r#"Solid(material: "unobtainium")"#, 0.0), &[]);
    assert!(
        err.contains("physics.materials.0.model.material") && err.contains("unobtainium"),
        "{err}"
    );
    let err = refused("multi-solid-tension", &deck(r#"Solid(material: "estane")"#, -5e9), &[]);
    assert!(
        err.contains("initial.regions.0.state.pressure") && err.contains("tension"),
        "{err}"
    );
}

#[test]
fn bad_gaussian_hot_spots_are_refused_clearly() {
    let deck = |base: &str, rest: &str| {
        format!(
            r#"(
    geometry: (cells: [16], prob_lo: [0.0], prob_hi: [1e-4]),
    boundaries: (x: (lo: Periodic, hi: Periodic)),
    time: (final_time: 1e-9),
    physics: Solid(material: "estane", conduction: true),
    initial: GaussianHotSpot(base: (material: "estane", density: 1190.0, velocity: [0.0], {base}), {rest}),
)"#
        )
    };
    let good = "center: [5e-5], width: 1e-5, amplitude: 500.0";
    for (name, base, rest, field) in [
        ("hot-spot-pressure", "pressure: 0.0", good, "initial.base.temperature"),
        (
            "hot-spot-width",
            "temperature: 300.0",
            "center: [5e-5], width: -1e-5, amplitude: 500.0",
            "initial.width",
        ),
        (
            "hot-spot-center",
            "temperature: 300.0",
            "center: [5e-5, 0.0], width: 1e-5, amplitude: 500.0",
            "initial.center",
        ),
        (
            "hot-spot-cold",
            "temperature: 300.0",
            "center: [5e-5], width: 1e-5, amplitude: -400.0",
            "initial.amplitude",
        ),
    ] {
        let err = refused(name, &deck(base, rest), &[]);
        assert!(err.contains(field), "{name}: {err}");
    }
    // The good one runs. The centre is a cell face, so the hottest initial cells hold
    // the mean of 300 + 500 e^(-x^2 / w^2) over [0, 0.625 w]: 300 + 500 (sqrt(pi) / 2)
    // erf(0.625) / 0.625 = 741.87 K (erf(0.625) = 0.6232409), which
    // the three-point Gauss average of each cell gives within 0.05 K.
    let (output, _, out, _dir) = run_deck("hot-spot-good", &deck("temperature: 300.0", good), &[]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let info = amr(&["info", out.join("plt00000").to_str().unwrap()]);
    let text = String::from_utf8_lossy(&info.stdout);
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("temperature"))
        .unwrap();
    let values: Vec<f64> = line.split_whitespace().skip(1).map(|v| v.parse().unwrap()).collect();
    let want = 300.0 + 500.0 * 0.5 * std::f64::consts::PI.sqrt() * 0.6232409 / 0.625;
    assert!((values[1] - want).abs() < 0.05, "{line}: hottest {want}");
    assert!((values[0] - 300.0).abs() < 1e-3, "{line}");
}

#[test]
fn zero_steps_write_the_initial_state_and_stop() {
    for plot_initial in ["true", "false"] {
        let (output, _, out, _dir) = run_deck(
            &format!("zero-steps-{plot_initial}"),
            GOOD,
            &["time.max_steps=0", &format!("output.plot_initial={plot_initial}")],
        );
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        let plots: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .filter_map(|e| Some(e.ok()?.file_name().to_string_lossy().into_owned()))
            .filter(|n| n.starts_with("plt"))
            .collect();
        assert_eq!(plots, ["plt00000"], "plot_initial {plot_initial}");
        let summary = std::fs::read_to_string(out.join("run_summary.json")).unwrap();
        assert!(
            summary.contains("\"steps\": 0,") && summary.contains("\"final_time\": 0.0"),
            "{summary}"
        );
    }
}
