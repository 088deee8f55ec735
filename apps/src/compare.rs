//! `amr compare A B`: the difference of two plotfiles of the same domain, whatever their
//! hierarchies.
//!
//! Both are sampled onto the finer of their finest grids ([`Composite`]: each cell takes
//! the finest data covering it; a coarser cell's average is copied into the grid cells
//! inside it, which keeps integrals). The grid's N cells all have the volume V / N of a
//! domain of volume V, so the norms of the difference d = a - b are
//!
//! - L1 = sum |d| vol / V = sum |d| / N,
//! - L2 = sqrt(sum d^2 vol / V) = sqrt(sum d^2 / N),
//! - max = max |d|,
//!
//! and each relative norm is that norm of d divided by the same norm of B, the
//! reference (0 where both are zero, infinite where only B is). The largest difference
//! is located by its cell on the grid (the first in x-fastest order) and that cell's
//! centre.
//!
//! On request ([`Grid::Coarser`]) both are then averaged onto the coarser of the two
//! finest grids. An order of accuracy needs it: a coarse run copied into the cells of
//! a finer grid differs from fine data by its slope times its cell size, a first-order
//! error of representation that would hide a fifth-order one; averaged down, the fine
//! reference holds the cell averages of the coarse grid.

use crate::composite::Composite;
use amr::comm::Comm;
use amr::geometry::Geometry;
use amr::plotfile::{write_plotfile, PlotLevel, PlotMeta, Plotfile};
use ndarray::Array4;
use serde::{Deserialize, Serialize};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The norm a tolerance applies to (or a study reports).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, Deserialize)]
pub enum Norm {
    #[default]
    L1,
    L2,
    Linf,
}

/// The grid two plotfiles are compared on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, Deserialize)]
pub enum Grid {
    /// The finer of their finest grids, coarser data copied into the cells they hold.
    #[default]
    Finer,
    /// The coarser of their finest grids: the finer data averaged onto it.
    Coarser,
}

impl Norm {
    /// The name the table gives it.
    pub fn label(self) -> &'static str {
        match self {
            Norm::L1 => "L1",
            Norm::L2 => "L2",
            Norm::Linf => "max",
        }
    }
}

/// The three norms of one field's values over the grid.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Norms {
    pub l1: f64,
    pub l2: f64,
    pub linf: f64,
}

impl Norms {
    /// The norms of `values`, each cell weighted by 1 / N. A NaN anywhere makes every
    /// norm NaN (`f64::max` alone would skip it).
    fn of(values: &[f64]) -> Norms {
        let n = values.len() as f64;
        let (mut l1, mut l2, mut linf) = (0.0, 0.0, 0.0f64);
        for v in values {
            l1 += v.abs();
            l2 += v * v;
            linf = if v.is_nan() { f64::NAN } else { linf.max(v.abs()) };
        }
        Norms {
            l1: l1 / n,
            l2: (l2 / n).sqrt(),
            linf,
        }
    }

    /// The norm the tolerance check reads.
    pub fn get(&self, norm: Norm) -> f64 {
        match norm {
            Norm::L1 => self.l1,
            Norm::L2 => self.l2,
            Norm::Linf => self.linf,
        }
    }

    /// Each norm of `self` over the same norm of `reference`.
    fn relative_to(&self, reference: &Norms) -> Norms {
        let ratio = |d: f64, r: f64| if d == 0.0 { 0.0 } else { d / r };
        Norms {
            l1: ratio(self.l1, reference.l1),
            l2: ratio(self.l2, reference.l2),
            linf: ratio(self.linf, reference.linf),
        }
    }
}

/// Where a field's largest difference is.
#[derive(Clone, Debug, Serialize)]
pub struct Worst {
    /// Index of the cell on the grid, one entry per axis.
    pub cell: Vec<i64>,
    /// The cell's centre.
    pub position: Vec<f64>,
    /// The values of A and B there.
    pub a: f64,
    pub b: f64,
}

/// One field's difference.
#[derive(Clone, Debug, Serialize)]
pub struct FieldDifference {
    pub name: String,
    pub absolute: Norms,
    /// Relative to B's norms.
    pub relative: Norms,
    /// `None` where A and B are equal everywhere.
    pub worst: Option<Worst>,
    /// A - B on the grid, x fastest.
    #[serde(skip)]
    pub difference: Vec<f64>,
}

/// One of the two plotfiles.
#[derive(Clone, Debug, Serialize)]
pub struct Source {
    pub path: PathBuf,
    pub time: f64,
    pub levels: usize,
}

/// The comparison of A with the reference B.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    pub a: Source,
    pub b: Source,
    pub dim: usize,
    /// The grid compared on: cells per axis.
    pub cells: Vec<i64>,
    pub prob_lo: Vec<f64>,
    pub prob_hi: Vec<f64>,
    /// Which of the two finest grids it is.
    #[serde(skip)]
    pub grid_kind: Grid,
    /// The same grid, for the difference's plotfile.
    #[serde(skip)]
    pub grid: Geometry,
    pub fields: Vec<FieldDifference>,
    /// What the user should know but that does not stop the comparison: times that
    /// differ, fields only one of the plotfiles has.
    pub warnings: Vec<String>,
}

/// Times closer than this, relative to the larger, count as equal: a run's time is a
/// sum of steps and may end an ulp off the time asked for.
const SAME_TIME: f64 = 1e-12;

/// Compares `fields` (all fields both have, in A's order, when empty) of plotfile `a`,
/// read from `a_path`, with those of the reference `b`, read from `b_path`, on `grid`.
/// Plotfiles of different dimensions or domains, grids that do not refine one another
/// by whole ratios, and a field one of them lacks are refused.
pub fn compare(
    a: &Plotfile,
    a_path: &Path,
    b: &Plotfile,
    b_path: &Path,
    fields: &[String],
    grid: Grid,
) -> Result<Comparison, String> {
    let (an, bn) = (a_path.display(), b_path.display());
    if a.dim != b.dim {
        return Err(format!("{an} is {}-D but {bn} is {}-D", a.dim, b.dim));
    }
    let dim = a.dim;
    if a.prob_lo[..dim] != b.prob_lo[..dim] || a.prob_hi[..dim] != b.prob_hi[..dim] {
        return Err(format!(
            "the domains differ: {an} spans {:?} to {:?}, {bn} {:?} to {:?}",
            &a.prob_lo[..dim],
            &a.prob_hi[..dim],
            &b.prob_lo[..dim],
            &b.prob_hi[..dim]
        ));
    }
    let mut warnings = Vec::new();
    if (a.time - b.time).abs() > SAME_TIME * a.time.abs().max(b.time.abs()) {
        warnings.push(format!(
            "the times differ: {an} is at t = {:e}, {bn} at t = {:e}",
            a.time, b.time
        ));
    }
    let names = field_names(a, &an.to_string(), b, &bn.to_string(), fields, &mut warnings)?;

    let (fa, fb) = (Composite::finest_cells(a), Composite::finest_cells(b));
    let fine = [fa[0].max(fb[0]), fa[1].max(fb[1]), fa[2].max(fb[2])];
    let (ca, cb) = (Composite::new(a, a_path, fine)?, Composite::new(b, b_path, fine)?);
    let cells = match grid {
        Grid::Finer => fine,
        Grid::Coarser => {
            let coarse = [fa[0].min(fb[0]), fa[1].min(fb[1]), fa[2].min(fb[2])];
            if let Some(d) = (0..dim).find(|&d| fine[d] % coarse[d] != 0) {
                return Err(format!(
                    "the finest grids of {an} and {bn} have {} and {} cells along {}: the finer does not refine the coarser by a whole ratio",
                    fa[d], fb[d], ["x", "y", "z"][d]
                ));
            }
            coarse
        }
    };
    let geom = Geometry::new(dim, cells, a.prob_lo, a.prob_hi, [false; 3]);
    let fields = names
        .into_iter()
        .map(|name| {
            let va = ca.field(a.field_index(&name).expect("checked by field_names"));
            let vb = cb.field(b.field_index(&name).expect("checked by field_names"));
            let (va, vb) = (average_onto(&va, fine, cells), average_onto(&vb, fine, cells));
            let difference: Vec<f64> = va.iter().zip(&vb).map(|(x, y)| x - y).collect();
            let absolute = Norms::of(&difference);
            let relative = absolute.relative_to(&Norms::of(&vb));
            let worst = largest(&difference).map(|n| {
                let cell = [
                    n as i64 % cells[0],
                    n as i64 / cells[0] % cells[1],
                    n as i64 / (cells[0] * cells[1]),
                ];
                Worst {
                    cell: cell[..dim].to_vec(),
                    position: geom.cell_center(cell)[..dim].to_vec(),
                    a: va[n],
                    b: vb[n],
                }
            });
            FieldDifference {
                name,
                absolute,
                relative,
                worst,
                difference,
            }
        })
        .collect();
    Ok(Comparison {
        a: source(a, a_path),
        b: source(b, b_path),
        dim,
        cells: cells[..dim].to_vec(),
        prob_lo: a.prob_lo[..dim].to_vec(),
        prob_hi: a.prob_hi[..dim].to_vec(),
        grid_kind: grid,
        grid: geom,
        fields,
        warnings,
    })
}

/// `values` on a grid of `fine` cells per axis (x fastest) averaged onto the grid of
/// `cells`, which each axis of `fine` divides; the values themselves when the grids are
/// the same.
fn average_onto(values: &[f64], fine: [i64; 3], cells: [i64; 3]) -> Vec<f64> {
    if fine == cells {
        return values.to_vec();
    }
    let r = [fine[0] / cells[0], fine[1] / cells[1], fine[2] / cells[2]];
    let mut out = vec![0.0; (cells[0] * cells[1] * cells[2]) as usize];
    for k in 0..fine[2] {
        for j in 0..fine[1] {
            for i in 0..fine[0] {
                let coarse = ((k / r[2] * cells[1] + j / r[1]) * cells[0] + i / r[0]) as usize;
                out[coarse] += values[((k * fine[1] + j) * fine[0] + i) as usize];
            }
        }
    }
    let n = (r[0] * r[1] * r[2]) as f64;
    out.iter_mut().for_each(|v| *v /= n);
    out
}

fn source(pf: &Plotfile, path: &Path) -> Source {
    Source {
        path: path.to_path_buf(),
        time: pf.time,
        levels: pf.levels.len(),
    }
}

/// The fields to compare: those asked for, each of which both plotfiles must have, or
/// else all that both have (a warning names the ones only one has).
fn field_names(
    a: &Plotfile,
    an: &str,
    b: &Plotfile,
    bn: &str,
    asked: &[String],
    warnings: &mut Vec<String>,
) -> Result<Vec<String>, String> {
    if !asked.is_empty() {
        for name in asked {
            for (pf, path) in [(a, an), (b, bn)] {
                if pf.field_index(name).is_none() {
                    return Err(format!("no field `{name}` in {path}; it has: {}", pf.names.join(", ")));
                }
            }
        }
        return Ok(asked.to_vec());
    }
    let only = |pf: &Plotfile, other: &Plotfile| -> Vec<String> {
        pf.names
            .iter()
            .filter(|n| other.field_index(n).is_none())
            .cloned()
            .collect()
    };
    for (pf, path, other) in [(a, an, b), (b, bn, a)] {
        let alone = only(pf, other);
        if !alone.is_empty() {
            warnings.push(format!("fields only in {path}, not compared: {}", alone.join(", ")));
        }
    }
    let common: Vec<String> = a.names.iter().filter(|n| b.field_index(n).is_some()).cloned().collect();
    if common.is_empty() {
        return Err(format!("{an} and {bn} have no field in common"));
    }
    Ok(common)
}

/// Index of the first largest |d| (a NaN counts as larger than any number), or `None`
/// where every d is zero.
fn largest(difference: &[f64]) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (n, d) in difference.iter().enumerate() {
        let d = d.abs();
        let better = match best {
            None => d != 0.0,
            Some((_, b)) => !b.is_nan() && (d.is_nan() || d > b),
        };
        if better {
            best = Some((n, d));
        }
    }
    best.map(|(n, _)| n)
}

impl Comparison {
    /// The printed table: the two plotfiles, the grid, and per field the absolute and
    /// relative norms and where the largest difference is.
    pub fn table(&self) -> String {
        let mut s = String::new();
        for (tag, src, note) in [
            ("A", &self.a, ""),
            ("B", &self.b, "  (reference of the relative norms)"),
        ] {
            let levels = if src.levels == 1 { "level" } else { "levels" };
            writeln!(
                s,
                "{tag}  {}  t = {:.10e}  {} {levels}{note}",
                src.path.display(),
                src.time,
                src.levels
            )
            .unwrap();
        }
        let cells: Vec<String> = self.cells.iter().map(|n| n.to_string()).collect();
        let which = match self.grid_kind {
            Grid::Finer => "the finer of the finest grids",
            Grid::Coarser => "the coarser of the finest grids, finer data averaged onto it",
        };
        writeln!(s, "grid  {} cells ({which})", cells.join(" x ")).unwrap();
        writeln!(
            s,
            "{:<20} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}  largest difference at",
            "field", "L1", "L2", "max", "L1 rel", "L2 rel", "max rel"
        )
        .unwrap();
        for f in &self.fields {
            let (ab, rel) = (&f.absolute, &f.relative);
            write!(
                s,
                "{:<20} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e}  ",
                f.name, ab.l1, ab.l2, ab.linf, rel.l1, rel.l2, rel.linf
            )
            .unwrap();
            match &f.worst {
                Some(w) => {
                    let cell: Vec<String> = w.cell.iter().map(|i| i.to_string()).collect();
                    let x: Vec<String> = w.position.iter().map(|x| format!("{x:.6e}")).collect();
                    writeln!(
                        s,
                        "cell ({}) x ({}): A {:.6e}, B {:.6e}",
                        cell.join(", "),
                        x.join(", "),
                        w.a,
                        w.b
                    )
                    .unwrap();
                }
                None => writeln!(s, "-").unwrap(),
            }
        }
        s
    }

    /// Messages for the fields whose chosen norm exceeds an absolute or a relative
    /// tolerance (a NaN norm exceeds any); empty when all are within.
    pub fn exceeded(&self, norm: Norm, absolute: Option<f64>, relative: Option<f64>) -> Vec<String> {
        let mut out = Vec::new();
        for f in &self.fields {
            for (kind, norms, tolerance) in [("", &f.absolute, absolute), ("relative ", &f.relative, relative)] {
                let value = norms.get(norm);
                if let Some(tol) = tolerance.filter(|tol| value.is_nan() || value > *tol) {
                    out.push(format!(
                        "`{}`: {kind}{} difference {value:e} exceeds the tolerance {tol:e}",
                        f.name,
                        norm.label()
                    ));
                }
            }
        }
        out
    }

    /// Writes A - B of every compared field as a plotfile of one level, one box, on the
    /// grid compared on, at A's time (`compare_info` beside its `Header` names A and B).
    pub fn write_difference(&self, dir: &Path) -> std::io::Result<()> {
        let names: Vec<String> = self.fields.iter().map(|f| f.name.clone()).collect();
        let values: Vec<f64> = self.fields.iter().flat_map(|f| f.difference.iter().copied()).collect();
        let cells = self.grid.domain.size();
        let shape = (names.len(), cells[2] as usize, cells[1] as usize, cells[0] as usize);
        let data = Array4::from_shape_vec(shape, values).expect("one value per cell and field");
        let info = format!(
            "difference A - B written by amr compare {}\nA = {}\nB = {}\n",
            env!("CARGO_PKG_VERSION"),
            self.a.path.display(),
            self.b.path.display()
        );
        let meta = PlotMeta {
            names: &names,
            time: self.a.time,
            ref_ratios: &[],
            extra_files: vec![("compare_info".into(), info)],
        };
        let level = PlotLevel {
            geom: &self.grid,
            boxes: vec![self.grid.domain],
            data: vec![Some(data)],
            owners: vec![0],
            step: 0,
        };
        write_plotfile(dir, &meta, &[level], &Comm::single())
    }
}
