//! `amr lineout` over several plotfiles: one column per plotfile, sampled at the cell
//! centres of the finest grid among them, and a chart of the curves (one per time) drawn
//! by hand on [`Image`] with the bitmap font of `amr plot`.

use crate::image::{draw_text, Image};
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

/// Image size of [`chart`], pixels.
pub const WIDTH: usize = 640;
pub const HEIGHT: usize = 480;

/// Curve colours, in turn (matplotlib's tab10).
pub const COLOURS: [[u8; 3]; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
];

/// One curve per plotfile of `s` (`field` against the `axis_name` coordinate), linear
/// axes with five numbered grid lines each, a legend with the times at the top right.
pub fn chart(s: &Series, field: &str, axis_name: &str) -> Image {
    let (left, right, top, bottom) = (100usize, 610usize, 40usize, 420usize);
    let (mut x0, mut x1) = (
        s.positions.first().copied().unwrap_or(0.0),
        s.positions.last().copied().unwrap_or(1.0),
    );
    if x1 <= x0 {
        (x0, x1) = (x0 - 0.5, x1 + 0.5);
    }
    let (mut y0, mut y1) = s
        .columns
        .iter()
        .flatten()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    if !y0.is_finite() {
        (y0, y1) = (0.0, 1.0);
    }
    let pad = if y1 > y0 {
        0.05 * (y1 - y0)
    } else {
        0.5 * y0.abs().max(1.0)
    };
    (y0, y1) = (y0 - pad, y1 + pad);
    let px = |x: f64| left as f64 + (x - x0) / (x1 - x0) * (right - left) as f64;
    let py = |v: f64| bottom as f64 - (v - y0) / (y1 - y0) * (bottom - top) as f64;
    let mut img = Image::new(WIDTH, HEIGHT, [255, 255, 255]);
    linear_axes(&mut img, (left, right, top, bottom), (x0, x1), (y0, y1), &|v| {
        format!("{v:.2e}")
    });
    for (n, column) in s.columns.iter().enumerate() {
        let colour = COLOURS[n % COLOURS.len()];
        let points: Vec<(f64, f64)> = s
            .positions
            .iter()
            .zip(column)
            .filter(|(_, v)| v.is_finite())
            .map(|(&x, &v)| (px(x), py(v)))
            .collect();
        polyline(&mut img, &points, colour, 2);
        // Legend: a colour swatch and the time, one line each, top right.
        let label = format!("T={:.3e}", s.times[n]);
        let (lx, ly) = (right - 20 - label.len() * 8, top + 8 + 14 * n);
        for dx in 0..10 {
            for dy in 0..4 {
                img.set(lx - 16 + dx, ly + 3 + dy, colour);
            }
        }
        draw_text(&mut img, lx, ly, &label);
    }
    let title = format!("{field} along {axis_name}").to_uppercase();
    draw_text(&mut img, left, 12, &title);
    let axis_label = axis_name.to_uppercase();
    draw_text(
        &mut img,
        (left + right) / 2 - axis_label.len() * 4,
        bottom + 30,
        &axis_label,
    );
    img
}

/// Grey grid lines at five evenly spaced values of each axis, numbered (x below in
/// `{:.2e}`, y at the left by `y_label`), and the black frame of the plot area
/// `(left, right, top, bottom)` spanning `xs` and `ys`. Shared with the pyrometry chart.
pub(crate) fn linear_axes(
    img: &mut Image,
    (left, right, top, bottom): (usize, usize, usize, usize),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    y_label: &dyn Fn(f64) -> String,
) {
    const BLACK: [u8; 3] = [0, 0, 0];
    const GREY: [u8; 3] = [215, 215, 215];
    let px = |x: f64| left as f64 + (x - x0) / (x1 - x0) * (right - left) as f64;
    let py = |v: f64| bottom as f64 - (v - y0) / (y1 - y0) * (bottom - top) as f64;
    let width = img.width;
    for i in 0..=4 {
        let (x, v) = (x0 + (x1 - x0) * i as f64 / 4.0, y0 + (y1 - y0) * i as f64 / 4.0);
        let (cx, cy) = (px(x).round() as usize, py(v).round() as usize);
        for yy in top..bottom {
            img.set(cx, yy, GREY);
        }
        for xx in left..right {
            img.set(xx, cy, GREY);
        }
        let label = format!("{x:.2e}");
        let lx = cx.saturating_sub(label.len() * 4).min(width - label.len() * 8);
        draw_text(img, lx, bottom + 8, &label);
        let label = y_label(v);
        draw_text(
            img,
            left.saturating_sub(8 + label.len() * 8),
            cy.saturating_sub(5),
            &label,
        );
    }
    for x in left..=right {
        img.set(x, top, BLACK);
        img.set(x, bottom, BLACK);
    }
    for y in top..=bottom {
        img.set(left, y, BLACK);
        img.set(right, y, BLACK);
    }
}

/// Straight lines of `colour` between successive pixel `points`, `thickness` pixels.
pub(crate) fn polyline(img: &mut Image, points: &[(f64, f64)], colour: [u8; 3], thickness: usize) {
    for w in points.windows(2) {
        let steps = ((w[1].0 - w[0].0).abs().max((w[1].1 - w[0].1).abs()).ceil() as usize).max(1);
        for k in 0..=steps {
            let f = k as f64 / steps as f64;
            let (x, y) = (w[0].0 + f * (w[1].0 - w[0].0), w[0].1 + f * (w[1].1 - w[0].1));
            for dy in 0..thickness {
                for dx in 0..thickness {
                    img.set(x.round() as usize + dx, y.round() as usize + dy, colour);
                }
            }
        }
    }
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
