//! `amr lineout` over several plotfiles: one column per plotfile, sampled at the cell
//! centres of the finest grid among them, and a chart of the curves (one per time).

use crate::curves::{draw, Curve};
use crate::image::Image;
use crate::postprocess::lineout_cells;
use amr::plotfile::Plotfile;
use std::fmt::Write;

/// The lineouts of several plotfiles on one set of positions.
pub struct Series {
    /// Cell centres along the line on the finest grid among the plotfiles.
    pub positions: Vec<f64>,
    /// Each plotfile's time, in the order given.
    pub times: Vec<f64>,
    /// `columns[n][i]`: plotfile n's finest data covering `positions[i]`.
    pub columns: Vec<Vec<f64>>,
}

/// The lineouts of `plotfiles` (`(name, plotfile)`, names for messages) of `field`
/// along `axis` through `through` (as [`crate::postprocess::lineout`]). Plotfiles of
/// different dimensions or physical domains are refused, naming both; their grids may
/// differ.
pub fn lineout_series(
    plotfiles: &[(String, Plotfile)],
    field: &str,
    axis: usize,
    through: &[f64],
) -> Result<Series, String> {
    let (name0, pf0) = plotfiles.first().ok_or("no plotfile")?;
    for (name, pf) in &plotfiles[1..] {
        let same = pf.dim == pf0.dim
            && pf.prob_lo[..pf.dim] == pf0.prob_lo[..pf.dim]
            && pf.prob_hi[..pf.dim] == pf0.prob_hi[..pf.dim];
        if !same {
            let describe = |p: &Plotfile| format!("{}-D {:?} to {:?}", p.dim, &p.prob_lo[..p.dim], &p.prob_hi[..p.dim]);
            return Err(format!(
                "plotfiles of different domains: {name0} ({}) and {name} ({})",
                describe(pf0),
                describe(pf)
            ));
        }
    }
    let mut cells = Vec::new();
    for (name, pf) in plotfiles {
        cells.push(lineout_cells(pf, field, axis, through).map_err(|e| format!("{name}: {e}"))?);
    }
    let dx = cells.iter().flatten().map(|c| c.1).fold(f64::INFINITY, f64::min);
    let (lo, hi) = (pf0.prob_lo[axis], pf0.prob_hi[axis]);
    let n = ((hi - lo) / dx).round() as usize;
    let positions: Vec<f64> = (0..n).map(|i| lo + (i as f64 + 0.5) * dx).collect();
    let mut columns = Vec::new();
    for ((name, _), line) in plotfiles.iter().zip(&cells) {
        let column = positions
            .iter()
            .map(|&x| {
                line.iter()
                    .find(|c| (x - c.0).abs() <= 0.5 * c.1)
                    .map(|c| c.2)
                    .ok_or_else(|| format!("{name}: no data at {x:e} on the line"))
            })
            .collect::<Result<Vec<f64>, String>>()?;
        columns.push(column);
    }
    Ok(Series {
        positions,
        times: plotfiles.iter().map(|(_, pf)| pf.time).collect(),
        columns,
    })
}

/// CSV: `position,t=<time 1>,t=<time 2>,...`, then one row per position, every digit.
pub fn csv(s: &Series) -> String {
    let mut out = String::from("position");
    for t in &s.times {
        write!(out, ",t={t}").unwrap();
    }
    out.push('\n');
    for (i, x) in s.positions.iter().enumerate() {
        write!(out, "{x:.17e}").unwrap();
        for c in &s.columns {
            write!(out, ",{:.17e}", c[i]).unwrap();
        }
        out.push('\n');
    }
    out
}

/// One curve per plotfile of `s` (`field` against the `axis_name` coordinate),
/// labelled with its time ([`crate::curves::draw`]).
pub fn chart(s: &Series, field: &str, axis_name: &str) -> Image {
    let curves: Vec<Curve> = s
        .columns
        .iter()
        .zip(&s.times)
        .map(|(column, time)| Curve {
            label: format!("T={time:.3e}"),
            points: s.positions.iter().copied().zip(column.iter().copied()).collect(),
        })
        .collect();
    draw(&curves, &format!("{field} along {axis_name}"), axis_name)
}

/// The files `amr plot` writes for `n` plotfiles: `output` itself for one; for several,
/// `output` with its first `{}` replaced by the frame number 0000, 0001, ... (in the
/// order of the plotfiles), or, when `output` is an existing directory,
/// `output/frame0000.png`, ...; anything else is refused.
pub fn frame_paths(output: &std::path::Path, n: usize) -> Result<Vec<std::path::PathBuf>, String> {
    if n == 1 {
        return Ok(vec![output.to_path_buf()]);
    }
    let text = output.to_string_lossy();
    if text.contains("{}") {
        Ok((0..n)
            .map(|i| text.replacen("{}", &format!("{i:04}"), 1).into())
            .collect())
    } else if output.is_dir() {
        Ok((0..n).map(|i| output.join(format!("frame{i:04}.png"))).collect())
    } else {
        Err(format!(
            "with {n} plotfiles, --output must contain `{{}}` (the frame number, e.g. \
             frames/schlieren_{{}}.png) or be an existing directory, not `{text}`"
        ))
    }
}
