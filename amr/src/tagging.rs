//! Refinement criteria: which cells of a level ask for a finer level.
//!
//! Criteria are data, so decks and physics modules compose them the same way: built-in
//! ones (gradients of any field, Löhner's estimator, thresholds, regions, time windows,
//! `Any`/`All` combinations) and named ones a physics module supplies (`Physics`). Each
//! named criterion of a deck applies on its own range of levels, and the framework
//! counts the cells each one tags, per level, so that refinement experiments compare.

use crate::geometry::IndexBox;
use crate::physics::PatchGeometry;
use serde::{Deserialize, Serialize};

/// One refinement criterion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Criterion {
    /// max over axes of |f(i+1) - f(i-1)| / 2 above `threshold`.
    Gradient { field: String, threshold: f64 },
    /// The gradient above divided by |f(i)|, above `threshold`.
    RelativeGradient { field: String, threshold: f64 },
    /// Löhner's normalised second-derivative estimator (Löhner, Comput. Methods Appl.
    /// Mech. Eng. 61, 1987, as in FLASH), axis terms only, above `threshold` (0 to 1;
    /// 0.8 is usual); `noise` filters ripples on a nearly constant field (0.01 usual).
    Loehner {
        field: String,
        threshold: f64,
        #[serde(default = "default_noise")]
        noise: f64,
    },
    /// The field above `value`.
    Above { field: String, value: f64 },
    /// The field below `value`.
    Below { field: String, value: f64 },
    /// Cells whose centre lies in the box [lo, hi] (one entry per axis).
    Region { lo: Vec<f64>, hi: Vec<f64> },
    /// Every cell while `start <= t <= end`; combine with `All` to limit another one.
    TimeWindow { start: f64, end: f64 },
    /// Tagged where any of the criteria tags.
    Any(Vec<Criterion>),
    /// Tagged where all of the criteria tag.
    All(Vec<Criterion>),
    /// A criterion the physics module supplies by name (e.g. the Euler module's
    /// `shock`), with its threshold.
    Physics { name: String, threshold: f64 },
}

fn default_noise() -> f64 {
    0.01
}

/// A criterion of a deck: a name for the counts, the levels it tags on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NamedCriterion {
    pub name: String,
    pub criterion: Criterion,
    /// Lowest and highest level this criterion tags on (a tag on level l asks for
    /// level l + 1); all levels when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub levels: Option<(usize, usize)>,
}

impl NamedCriterion {
    pub fn applies_on(&self, level: usize) -> bool {
        self.levels.is_none_or(|(lo, hi)| level >= lo && level <= hi)
    }
}

impl Criterion {
    /// Every field name the criterion reads.
    pub fn fields(&self) -> Vec<&str> {
        match self {
            Criterion::Gradient { field, .. }
            | Criterion::RelativeGradient { field, .. }
            | Criterion::Loehner { field, .. }
            | Criterion::Above { field, .. }
            | Criterion::Below { field, .. } => vec![field.as_str()],
            Criterion::Any(list) | Criterion::All(list) => list.iter().flat_map(|c| c.fields()).collect(),
            Criterion::Region { .. } | Criterion::TimeWindow { .. } | Criterion::Physics { .. } => vec![],
        }
    }

    /// Every physics-module criterion the criterion uses.
    pub fn physics_names(&self) -> Vec<&str> {
        match self {
            Criterion::Physics { name, .. } => vec![name.as_str()],
            Criterion::Any(list) | Criterion::All(list) => list.iter().flat_map(|c| c.physics_names()).collect(),
            _ => vec![],
        }
    }

    /// Why the criterion cannot apply to a `dim`-dimensional problem, if it cannot: a
    /// `Region` needs a bound per axis (checked before a run, so that a deck is refused
    /// with its line, not stopped at the first regrid).
    pub fn check_dimension(&self, dim: usize) -> Result<(), String> {
        match self {
            Criterion::Region { lo, hi } if lo.len() < dim || hi.len() < dim => Err(format!(
                "Region needs a bound per axis ({dim}); it has {} in lo and {} in hi",
                lo.len(),
                hi.len()
            )),
            Criterion::Any(list) | Criterion::All(list) => list.iter().try_for_each(|c| c.check_dimension(dim)),
            _ => Ok(()),
        }
    }
}

/// What a criterion sees of one patch: its fields on the valid box grown by one cell
/// (ghost cells filled), the geometry, the time, and the physics module's criteria.
pub struct PatchFields<'a> {
    /// The valid box of the patch.
    pub valid: IndexBox,
    /// `valid` grown by one cell on the problem's axes: the box the field arrays cover.
    pub region: IndexBox,
    pub names: &'a [String],
    /// Field `n` at cell `p` is `values[n * region.num_cells() + region.offset(p)]`.
    pub values: &'a [f64],
    pub geom: &'a PatchGeometry,
    pub time: f64,
    /// Evaluates a physics-module criterion by name and threshold on the valid cells
    /// (x fastest); `None` if the module has no criterion of that name.
    pub physics: &'a dyn Fn(&str, f64) -> Option<Vec<bool>>,
}

impl PatchFields<'_> {
    fn field(&self, name: &str) -> Result<&[f64], String> {
        let n = self
            .names
            .iter()
            .position(|f| f == name)
            .ok_or_else(|| format!("no field `{name}`"))?;
        let len = self.region.num_cells() as usize;
        Ok(&self.values[n * len..(n + 1) * len])
    }

    /// The offsets in `region` of the valid cells (x fastest), and the offset strides of
    /// the used axes: neighbour `p ± e_d` of the cell at offset `o` is at `o ± stride[d]`.
    fn stencil(&self) -> (Vec<usize>, Vec<usize>) {
        let s = self.region.size();
        let strides = [1, s[0] as usize, (s[0] * s[1]) as usize];
        let v = self.valid;
        let mut offsets = Vec::with_capacity(v.num_cells() as usize);
        for k in v.lo[2]..=v.hi[2] {
            for j in v.lo[1]..=v.hi[1] {
                let row = self.region.offset([v.lo[0], j, k]);
                offsets.extend(row..row + v.size()[0] as usize);
            }
        }
        (offsets, strides[..self.geom.dim].to_vec())
    }
}

/// The tags of `criterion` on the valid cells of a patch (x fastest).
pub fn evaluate(criterion: &Criterion, pf: &PatchFields) -> Result<Vec<bool>, String> {
    let (offsets, strides) = pf.stencil();
    evaluate_on(criterion, pf, &offsets, &strides)
}

fn evaluate_on(
    criterion: &Criterion,
    pf: &PatchFields,
    offsets: &[usize],
    strides: &[usize],
) -> Result<Vec<bool>, String> {
    let per_cell = |test: &dyn Fn(usize) -> bool| offsets.iter().map(|&o| test(o)).collect::<Vec<bool>>();
    Ok(match criterion {
        Criterion::Gradient { field, threshold } => {
            let f = pf.field(field)?;
            per_cell(&|o| max_half_difference(f, o, strides) > *threshold)
        }
        Criterion::RelativeGradient { field, threshold } => {
            let f = pf.field(field)?;
            per_cell(&|o| max_half_difference(f, o, strides) > *threshold * f[o].abs().max(f64::MIN_POSITIVE))
        }
        Criterion::Loehner {
            field,
            threshold,
            noise,
        } => {
            let f = pf.field(field)?;
            per_cell(&|o| {
                let (mut num, mut den) = (0.0, 0.0);
                for &st in strides {
                    let (a, b, c) = (f[o - st], f[o], f[o + st]);
                    num += (c - 2.0 * b + a).powi(2);
                    den += ((c - b).abs() + (b - a).abs() + noise * (c.abs() + 2.0 * b.abs() + a.abs())).powi(2);
                }
                den > 0.0 && (num / den).sqrt() > *threshold
            })
        }
        Criterion::Above { field, value } => {
            let f = pf.field(field)?;
            per_cell(&|o| f[o] > *value)
        }
        Criterion::Below { field, value } => {
            let f = pf.field(field)?;
            per_cell(&|o| f[o] < *value)
        }
        Criterion::Region { lo, hi } => {
            let dim = pf.geom.dim;
            if lo.len() < dim || hi.len() < dim {
                return Err(format!(
                    "Region needs a bound per axis ({dim}); it has {} in lo and {} in hi",
                    lo.len(),
                    hi.len()
                ));
            }
            pf.valid
                .cells()
                .map(|p| {
                    let x = pf.geom.cell_center(p);
                    (0..dim).all(|d| x[d] >= lo[d] && x[d] <= hi[d])
                })
                .collect()
        }
        Criterion::TimeWindow { start, end } => vec![pf.time >= *start && pf.time <= *end; offsets.len()],
        Criterion::Any(list) | Criterion::All(list) => {
            let all = matches!(criterion, Criterion::All(_));
            let mut acc = vec![all; offsets.len()];
            for c in list {
                for (a, t) in acc.iter_mut().zip(evaluate_on(c, pf, offsets, strides)?) {
                    *a = if all { *a && t } else { *a || t };
                }
            }
            acc
        }
        Criterion::Physics { name, threshold } => {
            (pf.physics)(name, *threshold).ok_or_else(|| format!("the physics module has no criterion `{name}`"))?
        }
    })
}

/// max over the used axes of |f(o + stride) - f(o - stride)| / 2.
fn max_half_difference(f: &[f64], o: usize, strides: &[usize]) -> f64 {
    strides
        .iter()
        .map(|&st| 0.5 * (f[o + st] - f[o - st]).abs())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests;
