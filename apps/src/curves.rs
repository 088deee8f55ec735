//! Line charts of labelled curves, drawn by hand on [`Image`] with the bitmap font of
//! `amr plot`: the chart of `amr lineout` over several plotfiles and `amr chart`, which
//! overlays columns of CSV files (the lineouts of two runs, the pyrometry of several
//! cases) so that runs can be compared on one figure.

use crate::image::{draw_text, Image};
use std::path::Path;

/// Image size of [`draw`], pixels.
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

/// One curve: its legend text and its points (non-finite values are left out).
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// The curves on linear axes spanning all their finite points (y padded by 5 %), five
/// numbered grid lines per axis, a legend at the top right (colours in the order of
/// [`COLOURS`]), the title above and the x axis' name below.
pub fn draw(curves: &[Curve], title: &str, x_name: &str) -> Image {
    let (left, right, top, bottom) = (100usize, 610usize, 40usize, 420usize);
    let finite = || {
        curves
            .iter()
            .flat_map(|c| c.points.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    };
    let span = |values: &mut dyn Iterator<Item = f64>| {
        values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)))
    };
    let (mut x0, mut x1) = span(&mut finite().map(|p| p.0));
    if !x0.is_finite() {
        (x0, x1) = (0.0, 1.0);
    }
    if x1 <= x0 {
        (x0, x1) = (x0 - 0.5, x1 + 0.5);
    }
    let (mut y0, mut y1) = span(&mut finite().map(|p| p.1));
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
    for (n, curve) in curves.iter().enumerate() {
        let colour = COLOURS[n % COLOURS.len()];
        let points: Vec<(f64, f64)> = curve
            .points
            .iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|&(x, y)| (px(x), py(y)))
            .collect();
        polyline(&mut img, &points, colour, 2);
        // Legend: a colour swatch and the label, one line each, top right.
        let label = curve.label.to_uppercase();
        let (lx, ly) = (
            (right - 20).saturating_sub(label.len() * 8).max(left + 20),
            top + 8 + 14 * n,
        );
        for dx in 0..10 {
            for dy in 0..4 {
                img.set(lx - 16 + dx, ly + 3 + dy, colour);
            }
        }
        draw_text(&mut img, lx, ly, &label);
    }
    draw_text(&mut img, left, 12, &title.to_uppercase());
    let x_label = x_name.to_uppercase();
    draw_text(
        &mut img,
        ((left + right) / 2).saturating_sub(x_label.len() * 4),
        bottom + 30,
        &x_label,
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
    frame(img, (left, right, top, bottom));
}

/// The black frame of the plot area `(left, right, top, bottom)`.
pub(crate) fn frame(img: &mut Image, (left, right, top, bottom): (usize, usize, usize, usize)) {
    const BLACK: [u8; 3] = [0, 0, 0];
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

/// The curves of column `x` against each column of `ys` of the CSV `text` (read from
/// `path`, named in messages): a header line of column names, then rows of numbers. A
/// cell that is not a number (empty, `nan`) leaves that point out; a missing column or a
/// row of the wrong length is refused with the file and line. Each curve is labelled
/// `label`, followed by the column's name when `ys` has more than one.
pub fn csv_curves(path: &Path, text: &str, x: &str, ys: &[String], label: &str) -> Result<Vec<Curve>, String> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| format!("{}: empty, no header line", path.display()))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let column = |name: &str| {
        names
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| format!("{}: no column `{name}` (columns: {})", path.display(), names.join(", ")))
    };
    let xc = column(x)?;
    let ycs = ys.iter().map(|y| column(y)).collect::<Result<Vec<_>, _>>()?;
    let mut curves: Vec<Curve> = ys
        .iter()
        .map(|y| Curve {
            label: if ys.len() > 1 {
                format!("{label} {y}")
            } else {
                label.to_string()
            },
            points: Vec::new(),
        })
        .collect();
    for (n, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(format!(
                "{}:{}: {} values, the header has {} columns",
                path.display(),
                n + 1,
                cells.len(),
                names.len()
            ));
        }
        let number = |c: usize| cells[c].parse::<f64>().unwrap_or(f64::NAN);
        for (curve, &yc) in curves.iter_mut().zip(&ycs) {
            let (px, py) = (number(xc), number(yc));
            if px.is_finite() && py.is_finite() {
                curve.points.push((px, py));
            }
        }
    }
    Ok(curves)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_columns_become_curves() {
        let text = "time,temperature,emissivity\n1e-9,300,1\n2e-9,,0.5\n3e-9,900,0.25\n";
        let path = Path::new("case1.csv");
        let one = csv_curves(path, text, "time", &["temperature".into()], "case1").unwrap();
        assert_eq!(
            one,
            vec![Curve {
                label: "case1".into(),
                points: vec![(1e-9, 300.0), (3e-9, 900.0)]
            }]
        );
        let two = csv_curves(path, text, "time", &["temperature".into(), "emissivity".into()], "c").unwrap();
        assert_eq!(two[1].label, "c emissivity");
        assert_eq!(two[1].points.len(), 3);
    }

    #[test]
    fn bad_csv_names_the_file_and_line() {
        let path = Path::new("a.csv");
        let missing = csv_curves(path, "x,p\n1,2\n", "x", &["q".into()], "a").unwrap_err();
        assert!(
            missing.contains("a.csv") && missing.contains("`q`") && missing.contains("x, p"),
            "{missing}"
        );
        let short = csv_curves(path, "x,p\n1,2\n3\n", "x", &["p".into()], "a").unwrap_err();
        assert!(short.starts_with("a.csv:3:"), "{short}");
        assert!(csv_curves(path, "", "x", &["p".into()], "a")
            .unwrap_err()
            .contains("empty"));
    }

    /// Each curve is drawn in its colour where its points are.
    #[test]
    fn curves_are_drawn_in_their_colours() {
        let curves = [
            Curve {
                label: "a".into(),
                points: vec![(0.0, 0.0), (1.0, 1.0)],
            },
            Curve {
                label: "b".into(),
                points: vec![(0.0, 1.0), (1.0, 0.0)],
            },
        ];
        let img = draw(&curves, "t", "x");
        let count = |c: [u8; 3]| img.pixels.iter().filter(|&&p| p == c).count();
        for colour in &COLOURS[..2] {
            // A 2-pixel diagonal across the 510 x 380 plot area, plus the swatch.
            assert!(count(*colour) > 600, "{colour:?}: {}", count(*colour));
        }
        assert_eq!(count(COLOURS[2]), 0);
    }
}
