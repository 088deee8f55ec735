//! The study's plot: error against cost, one labelled point per variant, both axes
//! logarithmic over whole decades. Drawn by hand on [`Image`] with the bitmap font of
//! `amr plot`, which keeps the program free of a plotting library and its fonts.

use crate::image::{draw_text, Image};

/// One variant's point.
pub(crate) struct Point {
    pub label: String,
    pub x: f64,
    pub y: f64,
}

/// Image size in pixels.
pub(crate) const WIDTH: usize = 640;
pub(crate) const HEIGHT: usize = 480;
/// The plot area: pixel columns `LEFT..RIGHT`, rows `TOP..BOTTOM`.
const LEFT: usize = 90;
const RIGHT: usize = 610;
const TOP: usize = 40;
const BOTTOM: usize = 420;

const BLACK: [u8; 3] = [0, 0, 0];
const GREY: [u8; 3] = [215, 215, 215];
const BLUE: [u8; 3] = [31, 119, 180];

/// The decades `lo..=hi` (powers of ten) that hold the positive finite `values`; at
/// least one decade wide.
fn decades(values: impl Iterator<Item = f64>) -> (i32, i32) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v.log10()), hi.max(v.log10()))
    });
    if !lo.is_finite() {
        return (0, 1);
    }
    let (lo, hi) = (lo.floor() as i32, hi.ceil() as i32);
    (lo, hi.max(lo + 1))
}

/// Error (`y_label`) against cost (`x_label`) of `points`; those without a positive
/// finite x and y (a reference's zero error) are left out.
pub(crate) fn error_against_cost(points: &[Point], x_label: &str, y_label: &str) -> Image {
    let shown: Vec<&Point> = points
        .iter()
        .filter(|p| p.x.is_finite() && p.x > 0.0 && p.y.is_finite() && p.y > 0.0)
        .collect();
    let (x0, x1) = decades(shown.iter().map(|p| p.x));
    let (y0, y1) = decades(shown.iter().map(|p| p.y));
    let px = |x: f64| LEFT as f64 + (x.log10() - x0 as f64) / (x1 - x0) as f64 * (RIGHT - LEFT) as f64;
    let py = |y: f64| BOTTOM as f64 - (y.log10() - y0 as f64) / (y1 - y0) as f64 * (BOTTOM - TOP) as f64;

    let mut img = Image::new(WIDTH, HEIGHT, [255, 255, 255]);
    // Grid lines at the decades, ticks at 2..9 times each, labels 1eN.
    for d in x0..=x1 {
        let x = px(10f64.powi(d)).round() as usize;
        for y in TOP..BOTTOM {
            img.set(x, y, GREY);
        }
        let label = format!("1E{d}");
        draw_text(&mut img, x.saturating_sub(label.len() * 4), BOTTOM + 8, &label);
        for m in 2..10 {
            let x = px(m as f64 * 10f64.powi(d));
            if d < x1 {
                for y in BOTTOM - 4..BOTTOM {
                    img.set(x.round() as usize, y, BLACK);
                }
            }
        }
    }
    for d in y0..=y1 {
        let y = py(10f64.powi(d)).round() as usize;
        for x in LEFT..RIGHT {
            img.set(x, y, GREY);
        }
        let label = format!("1E{d}");
        draw_text(
            &mut img,
            LEFT.saturating_sub(8 + label.len() * 8),
            y.saturating_sub(5),
            &label,
        );
        for m in 2..10 {
            let y = py(m as f64 * 10f64.powi(d));
            if d < y1 {
                for x in LEFT..LEFT + 4 {
                    img.set(x, y.round() as usize, BLACK);
                }
            }
        }
    }
    crate::curves::frame(&mut img, (LEFT, RIGHT, TOP, BOTTOM));
    draw_text(
        &mut img,
        LEFT,
        12,
        &format!("{y_label} against {x_label}").to_uppercase(),
    );
    let x_label = x_label.to_uppercase();
    draw_text(&mut img, (LEFT + RIGHT) / 2 - x_label.len() * 4, BOTTOM + 30, &x_label);
    // Labels right of their point (left where they would leave the image), moved
    // down past the labels already written, so that equal points stay readable.
    let mut placed: Vec<(usize, usize, usize)> = Vec::new();
    for p in shown {
        let (x, y) = (px(p.x).round() as usize, py(p.y).round() as usize);
        for dy in 0..7 {
            for dx in 0..7 {
                img.set(x + dx - 3, y + dy - 3, BLUE);
            }
        }
        let label = p.label.to_uppercase();
        let width = label.len() * 8;
        let lx = if x + 7 + width <= WIDTH {
            x + 7
        } else {
            x.saturating_sub(7 + width)
        };
        let mut ly = y.saturating_sub(12);
        while placed
            .iter()
            .any(|&(ox, oy, ow)| lx < ox + ow && ox < lx + width && ly < oy + 12 && oy < ly + 12)
        {
            ly += 12;
        }
        placed.push((lx, ly, width));
        draw_text(&mut img, lx, ly, &label);
    }
    img
}
