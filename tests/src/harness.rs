//! Running decks from tests and reading their results.

use amr::level::Level;
use apps::run::{run_file, RunOptions, RunOutcome};
use std::path::{Path, PathBuf};

/// Path of a file under the repository's `inputs/`.
pub fn input(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../inputs").join(rel)
}

/// A fresh scratch directory for one test's output, deleted when the guard is dropped,
/// unless the test is failing (a panic is unwinding): then it is kept for inspection.
pub struct Scratch(PathBuf);

impl Scratch {
    pub fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("amr-verification-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        Scratch(dir)
    }
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("test output kept in {}", self.0.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// [`Scratch::new`].
pub fn scratch(name: &str) -> Scratch {
    Scratch::new(name)
}

/// A finished run and the scratch directory that holds its output, which lives (and
/// stays on disk) as long as this value.
pub struct Ran {
    pub outcome: RunOutcome,
    pub dir: Scratch,
}

impl std::ops::Deref for Ran {
    type Target = RunOutcome;
    fn deref(&self) -> &RunOutcome {
        &self.outcome
    }
}

/// Runs deck `rel` (under `inputs/`) with overrides, quietly, into a scratch directory.
pub fn run(rel: &str, name: &str, overrides: &[String]) -> Ran {
    run_from(rel, name, overrides, None)
}

/// [`run`], continued from `checkpoint` (a restart) instead of the initial conditions.
pub fn run_from(rel: &str, name: &str, overrides: &[String], checkpoint: Option<&Path>) -> Ran {
    let dir = scratch(name);
    let options = RunOptions {
        out: Some(dir.to_path_buf()),
        overrides: overrides.to_vec(),
        quiet: true,
        record_integrals: true,
        restart: checkpoint.map(Path::to_path_buf),
        stop: None,
        comm: Default::default(),
    };
    let outcome = run_file(&input(rel), &options).unwrap_or_else(|e| panic!("{rel} failed: {e}"));
    Ran { outcome, dir }
}

/// Every file of a plotfile that holds data (not `job_info`, which records the thread
/// count): what must be byte-identical between runs that computed the same state.
pub fn plotfile_data_files(plt: &Path) -> Vec<PathBuf> {
    let mut files = vec![plt.join("Header")];
    for l in 0.. {
        let dir = plt.join(format!("Level_{l}"));
        if !dir.is_dir() {
            break;
        }
        files.push(dir.join("Cell_H"));
        files.push(dir.join("Cell_D_00000"));
    }
    files
}

/// Largest relative drift of each composite integral (`integrals[step][component]`,
/// mass first and energy last) over a run. Momentum is measured against
/// `momentum_scale` (e.g. the total mass times the largest speed), since a total
/// momentum may be zero.
pub fn worst_drift(integrals: &[Vec<f64>], momentum_scale: f64) -> Vec<f64> {
    let first = &integrals[0];
    (0..first.len())
        .map(|c| {
            let scale = if c == 0 || c == first.len() - 1 {
                first[c].abs()
            } else {
                momentum_scale
            };
            worst(integrals.iter().map(|v| (v[c] - first[c]).abs() / scale))
        })
        .collect()
}

/// The largest of `values`, a NaN counting as infinitely large (`f64::max` would drop
/// it, and a run that went NaN would look perfect).
pub fn worst(values: impl Iterator<Item = f64>) -> f64 {
    values.map(nan_as_infinite).fold(0.0, f64::max)
}

/// A deviation, a NaN counting as infinitely large (see [`worst`]).
pub fn nan_as_infinite(d: f64) -> f64 {
    if d.is_nan() {
        f64::INFINITY
    } else {
        d
    }
}

/// Length-weighted mean of a composite 1-D profile (`(x_lo, x_hi, value)` per cell)
/// over its cells inside `[a, b]`, of which there must be more than `min_cells`.
pub fn mean_over(profile: &[(f64, f64, f64)], a: f64, b: f64, min_cells: usize) -> f64 {
    let inside: Vec<_> = profile.iter().filter(|c| c.0 >= a && c.1 <= b).collect();
    assert!(inside.len() > min_cells, "window [{a}, {b}] holds too few cells");
    let length: f64 = inside.iter().map(|c| c.1 - c.0).sum();
    inside.iter().map(|c| c.2 * (c.1 - c.0)).sum::<f64>() / length
}

/// The position in `[a, b]` where a monotone front of a composite 1-D profile first
/// crosses `level` (linear between the cell centres on either side).
pub fn crossing(profile: &[(f64, f64, f64)], level: f64, a: f64, b: f64) -> f64 {
    let centres: Vec<(f64, f64)> = profile
        .iter()
        .map(|c| (0.5 * (c.0 + c.1), c.2))
        .filter(|c| c.0 >= a && c.0 <= b)
        .collect();
    centres
        .windows(2)
        .find(|w| (w[0].1 - level) * (w[1].1 - level) <= 0.0)
        .map(|w| w[0].0 + (level - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0))
        .unwrap_or_else(|| panic!("no crossing of {level:e} in [{a}, {b}]"))
}

/// Component `c` of every cell of a level, ordered by cell index (x fastest, then y, z).
pub fn component(level: &Level, c: usize) -> Vec<f64> {
    let domain = level.geom.domain;
    let mut out = vec![f64::NAN; domain.num_cells() as usize];
    for p in &level.patches {
        for q in p.valid.cells() {
            out[domain.offset(q)] = p.get(c, q);
        }
    }
    out
}

/// L1 norm of the difference, times the cell size `dx` (a grid L1 norm).
pub fn l1(a: &[f64], b: &[f64], dx: f64) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>() * dx
}

/// Runs deck text (written to a scratch file) quietly into a scratch directory.
pub fn run_text(name: &str, text: &str) -> Ran {
    let dir = scratch(name);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("deck.ron");
    std::fs::write(&path, text).unwrap();
    let options = RunOptions {
        out: Some(dir.join("out")),
        overrides: vec![],
        quiet: true,
        record_integrals: true,
        restart: None,
        stop: None,
        comm: Default::default(),
    };
    let outcome = run_file(&path, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
    Ran { outcome, dir }
}

/// The composite grid of a 1-D hierarchy: every cell no finer level covers, as
/// `(x_lo, x_hi, component c)`, in increasing x.
pub fn composite_1d(levels: &[Level], c: usize) -> Vec<(f64, f64, f64)> {
    let mut out: Vec<(f64, f64, f64)> = uncovered_1d(levels)
        .into_iter()
        .map(|(l, q, x0, x1)| {
            let p = levels[l]
                .patches
                .iter()
                .find(|p| p.valid.contains(q))
                .expect("a valid cell");
            (x0, x1, p.get(c, q))
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Every cell of a 1-D hierarchy that no finer level covers: level, cell, x_lo, x_hi.
fn uncovered_1d(levels: &[Level]) -> Vec<(usize, amr::IntVect, f64, f64)> {
    let mut out = Vec::new();
    for (l, level) in levels.iter().enumerate() {
        let dx = level.geom.dx()[0];
        let lo = level.geom.prob_lo[0];
        let finer: Vec<amr::IndexBox> = levels.get(l + 1).map_or(Vec::new(), |f| {
            let ratio = f.geom.domain.size()[0] / level.geom.domain.size()[0];
            f.boxes().iter().map(|b| b.coarsen(ratio, 1)).collect()
        });
        for q in level.boxes().iter().flat_map(|b| b.cells()) {
            if !finer.iter().any(|b| b.contains(q)) {
                let x0 = lo + q[0] as f64 * dx;
                out.push((l, q, x0, x0 + dx));
            }
        }
    }
    out
}

/// Plot field `name` of every cell of a level, ordered by cell index (x fastest).
pub fn plot_field(outcome: &RunOutcome, level: usize, name: &str) -> Vec<f64> {
    let physics = outcome.physics.module();
    let names = physics.plot_fields();
    let index = names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no plot field `{name}`; there are {names:?}"));
    let level = &outcome.levels[level];
    let domain = level.geom.domain;
    let mut out = vec![f64::NAN; domain.num_cells() as usize];
    for p in &level.patches {
        let s = p.valid.size();
        let mut fields = ndarray::Array4::zeros((names.len(), s[2] as usize, s[1] as usize, s[0] as usize));
        physics.derive_plot_fields(p, &p.valid, &mut fields);
        for q in p.valid.cells() {
            let (i, j, k) = (q[0] - p.valid.lo[0], q[1] - p.valid.lo[1], q[2] - p.valid.lo[2]);
            out[domain.offset(q)] = fields[[index, k as usize, j as usize, i as usize]];
        }
    }
    out
}

/// Plot field `name` on the composite grid of a 1-D hierarchy, as
/// `(x_lo, x_hi, value)` in increasing x (see [`composite_1d`]).
pub fn composite_field_1d(outcome: &RunOutcome, name: &str) -> Vec<(f64, f64, f64)> {
    let values: Vec<Vec<f64>> = (0..outcome.levels.len())
        .map(|l| plot_field(outcome, l, name))
        .collect();
    let mut out: Vec<(f64, f64, f64)> = uncovered_1d(&outcome.levels)
        .into_iter()
        .map(|(l, q, x0, x1)| (x0, x1, values[l][outcome.levels[l].geom.domain.offset(q)]))
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// The conserved state `[rho, rho u, (rho v, rho w,) E]` of an ideal gas of ratio of
/// specific heats `gamma` with density `rho`, velocity `velocity` (one entry per
/// dimension) and pressure `p`.
pub fn ideal_gas_conserved(rho: f64, velocity: &[f64], p: f64, gamma: f64) -> Vec<f64> {
    let kinetic = 0.5 * rho * velocity.iter().map(|v| v * v).sum::<f64>();
    let mut out = vec![rho];
    out.extend(velocity.iter().map(|v| rho * v));
    out.push(p / (gamma - 1.0) + kinetic);
    out
}

/// Largest deviation of each conserved component of every valid cell of every level from
/// the uniform state `want`, relative to `scale[c]` (a NaN counts as infinite).
pub fn worst_deviation_from(levels: &[Level], want: &[f64], scale: &[f64]) -> Vec<f64> {
    (0..want.len())
        .map(|c| {
            worst(
                levels
                    .iter()
                    .flat_map(|level| level.patches.iter())
                    .flat_map(|p| p.valid.cells().map(move |q| (p.get(c, q) - want[c]).abs() / scale[c])),
            )
        })
        .collect()
}

/// Every valid cell of a hierarchy (any dimension) that no finer level covers, as
/// `(level, cell)`: the composite grid.
pub fn composite_cells(levels: &[Level]) -> Vec<(usize, amr::IntVect)> {
    let mut out = Vec::new();
    for (l, level) in levels.iter().enumerate() {
        let dim = level.geom.dim;
        let finer: Vec<amr::IndexBox> = levels.get(l + 1).map_or(Vec::new(), |f| {
            let ratio = f.geom.domain.size()[0] / level.geom.domain.size()[0];
            f.boxes().iter().map(|b| b.coarsen(ratio, dim)).collect()
        });
        for q in level.boxes().iter().flat_map(|b| b.cells()) {
            if !finer.iter().any(|b| b.contains(q)) {
                out.push((l, q));
            }
        }
    }
    out
}

/// Runs `deck` with `overrides` (which must write checkpoint `checkpoint` and, at the
/// end, plotfile `plotfile`), then again continued from that checkpoint, and asserts
/// that the continued run writes the same plotfile bytes. Returns the run straight
/// through.
pub fn assert_restart_identity(deck: &str, name: &str, overrides: &[String], checkpoint: &str, plotfile: &str) -> Ran {
    let full = run(deck, &format!("{name}-full"), overrides);
    let continued = run_from(
        deck,
        &format!("{name}-cont"),
        overrides,
        Some(&full.dir.join(checkpoint)),
    );
    assert_eq!(continued.summary.steps, full.summary.steps);
    for (a, b) in plotfile_data_files(&full.dir.join(plotfile))
        .iter()
        .zip(plotfile_data_files(&continued.dir.join(plotfile)))
    {
        assert!(
            std::fs::read(a).unwrap() == std::fs::read(&b).unwrap(),
            "{} differs after a restart",
            b.display()
        );
    }
    full
}

/// Runs `deck` with `overrides` on one thread and asserts that every patch of every
/// level holds what it holds in `reference` (the same run on the default pool).
pub fn assert_thread_identity(deck: &str, name: &str, overrides: &[String], reference: &Ran) {
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| run(deck, name, overrides));
    for (l, (a, b)) in one.levels.iter().zip(&reference.levels).enumerate() {
        for (p, q) in a.patches.iter().zip(&b.patches) {
            assert!(
                p.valid == q.valid && p.data == q.data,
                "level {l} patch {} differs with one thread",
                p.valid
            );
        }
    }
}
