//! A study's measurements: each finished variant's errors against the reference (by
//! [`crate::compare`], in this process), orders between successive variants, and the
//! table they make, printed and as CSV.

use super::chart::{error_against_cost, Point};
use super::runs::{Cost, Outcome};
use super::{Reference, Study};
use crate::compare::{compare, Grid};
use crate::deck::Deck;
use crate::image::Image;
use amr::plotfile::read_plotfile;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// One variant's line of the table.
pub(crate) struct Row {
    name: String,
    dir: PathBuf,
    outcome: Outcome,
    /// Why a finished run could not be measured.
    unmeasured: Option<String>,
    /// Per time, per field: the error against the reference.
    errors: Vec<Vec<Option<f64>>>,
    /// Per time: the finest cell size along x (the h of an order of accuracy).
    h: Vec<Option<f64>>,
}

impl Row {
    pub fn new(name: &str, dir: PathBuf, outcome: Outcome) -> Row {
        Row {
            name: name.to_string(),
            dir,
            outcome,
            unmeasured: None,
            errors: Vec::new(),
            h: Vec::new(),
        }
    }

    fn cost(&self) -> Option<&Cost> {
        match &self.outcome {
            Outcome::Ran(cost) | Outcome::Reused(cost) => Some(cost),
            Outcome::Failed(_) | Outcome::Refused(_) => None,
        }
    }

    fn status(&self) -> &'static str {
        match (&self.outcome, &self.unmeasured) {
            (Outcome::Failed(_), _) => "failed",
            (Outcome::Refused(_), _) => "refused",
            (_, Some(_)) => "not measured",
            (Outcome::Ran(_), None) => "done",
            (Outcome::Reused(_), None) => "reused",
        }
    }

    fn message(&self) -> Option<&str> {
        match &self.outcome {
            Outcome::Failed(why) | Outcome::Refused(why) => Some(why),
            _ => self.unmeasured.as_deref(),
        }
    }
}

/// The measured study: rows, what the reference was, and what the user should know.
pub(crate) struct Measured<'a> {
    study: &'a Study,
    times: Vec<f64>,
    rows: Vec<Row>,
    reference: String,
    notes: Vec<String>,
}

/// Where the reference's plotfiles are.
enum Source {
    /// A run's folder: its plotfile at each time.
    Folder(PathBuf),
    /// One plotfile for every time.
    File(PathBuf),
}

/// Measures every finished row against the study's reference at `times`; `decks` are
/// the variants' decks (for `MostRefined`).
pub(crate) fn measure<'a>(
    study: &'a Study,
    times: &[f64],
    mut rows: Vec<Row>,
    decks: &[Option<&Deck>],
) -> Measured<'a> {
    let mut notes = Vec::new();
    let finished = |r: &Row| r.cost().is_some();
    let (source, reference) = match &study.reference {
        Reference::MostRefined => {
            // Reversed: of equal maxima, `max_by` keeps the last, the first listed.
            let best = (0..rows.len()).rev().filter(|&n| finished(&rows[n])).max_by(|&a, &b| {
                let key = |n: usize| {
                    (
                        finest_cells(decks[n].expect("a finished run has a deck")),
                        rows[n].cost().map(|c| c.cell_updates),
                    )
                };
                key(a).partial_cmp(&key(b)).expect("cell counts are numbers")
            });
            match best {
                Some(n) => (
                    Some(Source::Folder(rows[n].dir.clone())),
                    format!("variant `{}` (the most refined)", rows[n].name),
                ),
                None => (None, "none: no variant finished".to_string()),
            }
        }
        Reference::Variant(name) => {
            let row = rows.iter().find(|r| &r.name == name).expect("checked on loading");
            let source = finished(row).then(|| Source::Folder(row.dir.clone()));
            let state = if source.is_some() { "" } else { ", which did not finish" };
            (source, format!("variant `{name}`{state}"))
        }
        Reference::Run(dir) => (
            Some(Source::Folder(dir.clone())),
            format!("the plotfiles of {}", dir.display()),
        ),
        Reference::Plotfile(path) => (Some(Source::File(path.clone())), path.display().to_string()),
    };
    for row in rows.iter_mut() {
        row.errors = vec![vec![None; study.fields.len()]; times.len()];
        row.h = vec![None; times.len()];
    }
    for (ti, &t) in times.iter().enumerate() {
        let Some(source) = &source else { break };
        let ref_path = match source {
            Source::Folder(dir) => plotfile_at(dir, t),
            Source::File(path) => Ok(path.clone()),
        };
        let reference = ref_path.and_then(|p| read_plotfile(&p).map(|pf| (p, pf)).map_err(|e| e.to_string()));
        let (ref_path, ref_pf) = match reference {
            Ok(r) => r,
            Err(e) => {
                notes.push(format!("the reference at t = {t:e}: {e}"));
                continue;
            }
        };
        for row in rows.iter_mut().filter(|r| finished(r) && r.unmeasured.is_none()) {
            let measured = plotfile_at(&row.dir, t).and_then(|path| {
                let pf = read_plotfile(&path).map_err(|e| e.to_string())?;
                let c = compare(&pf, &path, &ref_pf, &ref_path, &study.fields, study.grid)?;
                Ok((pf.levels.last().expect("a plotfile has a level").dx[0], c))
            });
            match measured {
                Ok((h, comparison)) => {
                    row.h[ti] = Some(h);
                    for (fi, f) in comparison.fields.iter().enumerate() {
                        row.errors[ti][fi] = Some(f.absolute.get(study.norm));
                    }
                    for w in comparison.warnings {
                        if !notes.contains(&w) {
                            notes.push(w);
                        }
                    }
                }
                Err(e) => row.unmeasured = Some(e),
            }
        }
    }
    Measured {
        study,
        times: times.to_vec(),
        rows,
        reference,
        notes,
    }
}

/// The most cells the deck's grid can have: base cells times the ratios up to
/// `max_level` along each axis.
fn finest_cells(deck: &Deck) -> f64 {
    let a = &deck.amr;
    let ratio: f64 = (0..a.max_level).map(|l| a.ratio(l) as f64).product();
    deck.geometry.cells.iter().map(|&n| n as f64 * ratio).product()
}

/// The plotfile (`plt*`) in `dir` at time `t` (within 1e-10 relative: a run lands on
/// its output times up to rounding).
fn plotfile_at(dir: &Path, t: f64) -> Result<PathBuf, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut found: Vec<(f64, PathBuf)> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("plt"))
        })
        .filter_map(|p| header_time(&p).map(|time| (time, p)))
        .collect();
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let Some((_, p)) = found
        .iter()
        .find(|(time, _)| (time - t).abs() <= 1e-10 * t.abs().max(time.abs()))
    {
        return Ok(p.clone());
    }
    let have: Vec<String> = found.iter().map(|(time, _)| format!("{time:e}")).collect();
    Err(format!(
        "no plotfile at t = {t:e} in {} (it has t = {}); the deck's output times must include it",
        dir.display(),
        if have.is_empty() {
            "none".to_string()
        } else {
            have.join(", ")
        }
    ))
}

/// The time in a plotfile's `Header`: after the version, the field count, the names
/// and the dimension.
fn header_time(dir: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(dir.join("Header")).ok()?;
    let mut lines = text.lines();
    let nfields: usize = lines.nth(1)?.trim().parse().ok()?;
    lines.nth(nfields + 1)?.trim().parse().ok()
}

/// A value of the printed table, or `-`.
fn or_dash<T>(v: Option<T>, show: impl Fn(T) -> String) -> String {
    v.map_or("-".to_string(), show)
}

impl Measured<'_> {
    /// How many variants did not give a measured result.
    pub fn failed(&self) -> usize {
        self.rows
            .iter()
            .filter(|r| !matches!(r.status(), "done" | "reused"))
            .count()
    }

    /// Column headings and each row's cells: rounded for the printed table, with every
    /// digit (`precise`) for the CSV.
    fn columns(&self, precise: bool) -> (Vec<String>, Vec<Vec<String>>) {
        let error = |v: f64| if precise { format!("{v:e}") } else { format!("{v:.4e}") };
        let order = |v: f64| if precise { v.to_string() } else { format!("{v:.2}") };
        let s = self.study;
        let names = if precise {
            [
                "variant",
                "status",
                "cell_updates",
                "peak_cells",
                "wall_seconds",
                "max_rss_bytes",
            ]
        } else {
            ["variant", "status", "cell-updates", "peak cells", "wall s", "memory MB"]
        };
        let mut head: Vec<String> = names.map(String::from).to_vec();
        let at = |t: f64| format!("t={t}");
        for &t in &self.times {
            for f in &s.fields {
                head.push(format!("{f} {} {}", s.norm.label(), at(t)));
            }
        }
        for &t in &self.times {
            for f in &s.order {
                head.push(format!("order {f} {}", at(t)));
            }
        }
        let mut cells = Vec::new();
        for (n, row) in self.rows.iter().enumerate() {
            let cost = row.cost();
            let mut line = vec![row.name.clone(), row.status().to_string()];
            line.push(or_dash(cost, |c| c.cell_updates.to_string()));
            line.push(or_dash(cost, |c| c.peak_cells.to_string()));
            line.push(or_dash(cost, |c| {
                if precise {
                    c.wall_seconds.to_string()
                } else {
                    format!("{:.2}", c.wall_seconds)
                }
            }));
            line.push(or_dash(cost.and_then(|c| c.max_rss_bytes), |b| {
                if precise {
                    b.to_string()
                } else {
                    format!("{:.1}", b as f64 / 1048576.0)
                }
            }));
            for errors in &row.errors {
                line.extend(errors.iter().map(|e| or_dash(*e, error)));
            }
            for ti in 0..self.times.len() {
                for f in &s.order {
                    let fi = s.fields.iter().position(|x| x == f).expect("checked on loading");
                    line.push(or_dash(self.order(n, ti, fi), order));
                }
            }
            cells.push(line);
        }
        (head, cells)
    }

    /// The order of field `fi` at time `ti` from row `n - 1` to row `n`: where both
    /// have a positive error and their cell sizes differ.
    fn order(&self, n: usize, ti: usize, fi: usize) -> Option<f64> {
        let (prev, row) = (self.rows.get(n.checked_sub(1)?)?, &self.rows[n]);
        let (e0, e1) = (prev.errors[ti][fi]?, row.errors[ti][fi]?);
        let (h0, h1) = (prev.h[ti]?, row.h[ti]?);
        (e0 > 0.0 && e1 > 0.0 && h0 != h1).then(|| (e0 / e1).ln() / (h0 / h1).ln())
    }

    /// The table as printed: a heading, aligned columns, then each variant's message.
    pub fn printed(&self, title: &str, out: &Path) -> String {
        let (head, cells) = self.columns(false);
        let mut widths: Vec<usize> = head.iter().map(|h| h.len()).collect();
        for line in &cells {
            for (w, c) in widths.iter_mut().zip(line) {
                *w = (*w).max(c.len());
            }
        }
        let mut s = String::new();
        if !title.is_empty() {
            writeln!(s, "study: {title}").unwrap();
        }
        let grid = match self.study.grid {
            Grid::Finer => "the finer",
            Grid::Coarser => "the coarser",
        };
        writeln!(s, "folder: {}", out.display()).unwrap();
        writeln!(
            s,
            "errors: {} norm against the reference on {grid} of the two finest grids; reference: {}",
            self.study.norm.label(),
            self.reference
        )
        .unwrap();
        writeln!(
            s,
            "cost: each variant's own run (from the branch point, or t = 0): cell-updates, peak cells, wall time, peak memory"
        )
        .unwrap();
        for line in std::iter::once(&head).chain(&cells) {
            let text: Vec<String> = line
                .iter()
                .zip(&widths)
                .enumerate()
                .map(|(n, (c, w))| if n < 2 { format!("{c:<w$}") } else { format!("{c:>w$}") })
                .collect();
            writeln!(s, "{}", text.join("  ").trim_end()).unwrap();
        }
        for row in &self.rows {
            if let Some(m) = row.message() {
                writeln!(s, "`{}` {}: {m}", row.name, row.status()).unwrap();
            }
        }
        for note in &self.notes {
            writeln!(s, "note: {note}").unwrap();
        }
        s
    }

    /// The table as CSV: the printed columns with every digit (memory in bytes), and a
    /// last column with each variant's message.
    pub fn csv(&self) -> String {
        let (head, cells) = self.columns(true);
        let quote = |c: &str| {
            if c.contains([',', '"', '\n']) {
                format!("\"{}\"", c.replace('"', "\"\""))
            } else {
                c.to_string()
            }
        };
        let mut s = String::new();
        let names: Vec<String> = head.iter().map(|h| h.replace(' ', "_")).collect();
        writeln!(s, "{},message", names.join(",")).unwrap();
        for (row, line) in self.rows.iter().zip(&cells) {
            let line: Vec<String> = line
                .iter()
                .map(|c| if c == "-" { String::new() } else { quote(c) })
                .collect();
            writeln!(s, "{},{}", line.join(","), quote(row.message().unwrap_or(""))).unwrap();
        }
        s
    }

    /// The plot: the first field's error at the last time against cell-updates, one
    /// point per measured variant (the reference, of zero error, has none).
    pub fn chart(&self) -> Image {
        let (ti, t) = (self.times.len() - 1, self.times[self.times.len() - 1]);
        let points: Vec<Point> = self
            .rows
            .iter()
            .filter_map(|r| {
                Some(Point {
                    label: r.name.clone(),
                    x: r.cost()?.cell_updates as f64,
                    y: r.errors[ti][0]?,
                })
            })
            .collect();
        let y_label = format!("{} {} at t = {t}", self.study.fields[0], self.study.norm.label());
        error_against_cost(&points, "cell-updates", &y_label)
    }
}
