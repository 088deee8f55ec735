//! The checks of a shape: its structure for the problem's dimension, and for images
//! that every file reads and the selection picks some pixel. Refusals name the field
//! relative to the shape (see [`super::Shape::build`]).
//!
//! Comparisons are written `!(x > 0.0)` on purpose: they also refuse NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::image::{read_stack, Raster};
use super::{resolved, Pixels, Refusal, ShapeDeck};
use crate::validate::refuse;
use std::path::Path;

/// Checks `deck` for a problem of `dim` axes, reading its images (relative names from
/// `base_dir`; a loaded deck's are absolute already) but computing no distance map.
pub fn validate(deck: &ShapeDeck, dim: usize, base_dir: &Path) -> Result<(), Refusal> {
    check_structure(deck, dim)?;
    match deck {
        ShapeDeck::Image { files, inside, .. } => {
            let raster = read_stack(&resolved(files, base_dir), dim)?;
            levels(&raster, inside).map(|_| ())
        }
        ShapeDeck::Union(parts) | ShapeDeck::Intersection(parts) => {
            for (n, p) in parts.iter().enumerate() {
                validate(p, dim, base_dir).map_err(|r| r.within(&n.to_string()))?;
            }
            Ok(())
        }
        ShapeDeck::Difference(a, b) => {
            validate(a, dim, base_dir).map_err(|r| r.within("0"))?;
            validate(b, dim, base_dir).map_err(|r| r.within("1"))
        }
        ShapeDeck::HalfSpace { .. } | ShapeDeck::Sphere { .. } | ShapeDeck::Box { .. } | ShapeDeck::Slab { .. } => {
            Ok(())
        }
    }
}

/// Everything but the files: lengths, signs, counts.
pub(super) fn check_structure(deck: &ShapeDeck, dim: usize) -> Result<(), Refusal> {
    match deck {
        ShapeDeck::HalfSpace { axis, .. } if *axis >= dim => refuse("axis", format!("must be below {dim}")),
        ShapeDeck::HalfSpace { .. } => Ok(()),
        ShapeDeck::Sphere { center, radius } => {
            if center.len() != dim {
                return refuse("center", format!("needs {dim} entries"));
            }
            if !(*radius > 0.0) {
                return refuse("radius", "must be positive");
            }
            Ok(())
        }
        ShapeDeck::Box { lo, hi } => {
            if lo.len() != dim || hi.len() != dim {
                return refuse("", format!("lo and hi need {dim} entries"));
            }
            if (0..dim).any(|d| !(hi[d] > lo[d])) {
                return refuse("hi", "must exceed lo on every axis");
            }
            Ok(())
        }
        ShapeDeck::Slab { normal, lo, hi } => {
            if normal.len() != dim {
                return refuse("normal", format!("needs {dim} entries"));
            }
            let length = normal.iter().map(|v| v * v).sum::<f64>().sqrt();
            if !(length > 0.0 && length.is_finite()) {
                return refuse("normal", "must be a finite, non-zero vector");
            }
            if !(hi > lo) || !lo.is_finite() || !hi.is_finite() {
                return refuse("hi", "must be finite and exceed lo");
            }
            Ok(())
        }
        ShapeDeck::Image {
            files,
            pixel_size,
            origin,
            inside,
        } => {
            if !(2..=3).contains(&dim) {
                return refuse(
                    "",
                    format!("is an image; a {dim}-D problem takes none (2-D or 3-D only)"),
                );
            }
            match (dim, files.len()) {
                (2, 1) => {}
                (2, n) => return refuse("files", format!("has {n} entries; a 2-D image is one file")),
                (_, 0) => {
                    return refuse(
                        "files",
                        "has no entries; a 3-D image is a stack of slices, one file each",
                    )
                }
                _ => {}
            }
            per_axis("pixel_size", pixel_size, dim)?;
            if pixel_size.iter().any(|h| !(*h > 0.0 && h.is_finite())) {
                return refuse("pixel_size", "must be positive and finite on every axis");
            }
            per_axis("origin", origin, dim)?;
            if origin.iter().any(|o| !o.is_finite()) {
                return refuse("origin", "must be finite");
            }
            match inside {
                Pixels::Labels(labels) if labels.is_empty() => refuse("inside", "selects no label"),
                Pixels::Above(t) if !(*t >= 0.0 && t.is_finite()) => {
                    refuse("inside", "the threshold must be a grey value, at least 0")
                }
                _ => Ok(()),
            }
        }
        ShapeDeck::Union(parts) | ShapeDeck::Intersection(parts) => {
            if parts.is_empty() {
                return refuse("", "combines no shape");
            }
            for (n, p) in parts.iter().enumerate() {
                check_structure(p, dim).map_err(|r| r.within(&n.to_string()))?;
            }
            Ok(())
        }
        ShapeDeck::Difference(a, b) => {
            check_structure(a, dim).map_err(|r| r.within("0"))?;
            check_structure(b, dim).map_err(|r| r.within("1"))
        }
    }
}

/// An image's list with one entry per axis.
fn per_axis(field: &str, v: &[f64], dim: usize) -> Result<(), Refusal> {
    if v.len() != dim {
        return refuse(
            field,
            format!("has {} entries; it needs {dim}, one per axis of the image", v.len()),
        );
    }
    Ok(())
}

/// A level function at the pixel centres: negative at the selected pixels, positive
/// elsewhere, and the value it takes beyond the image (`pad`, not selected).
pub(super) struct Levels {
    pub values: Vec<f64>,
    pub pad: f64,
}

/// The level function of `raster` under the selection: +-1/2 for labels (so the
/// interface runs halfway between pixel centres), `threshold - value` for grey values
/// (so it runs where they cross the threshold, beyond the image as if it went on
/// black). Refused when no pixel is selected.
pub(super) fn levels(raster: &Raster, inside: &Pixels) -> Result<Levels, Refusal> {
    let levels = match inside {
        Pixels::Labels(labels) => Levels {
            values: raster
                .values
                .iter()
                .map(|v| if labels.contains(v) { -0.5 } else { 0.5 })
                .collect(),
            pad: 0.5,
        },
        Pixels::Above(t) => Levels {
            values: raster.values.iter().map(|&v| t - f64::from(v)).collect(),
            pad: *t,
        },
    };
    if !levels.values.iter().any(|&v| v < 0.0) {
        let largest = raster.values.iter().max().copied().unwrap_or(0);
        return refuse(
            "inside",
            format!("selects no pixel of the image (its values run up to {largest})"),
        );
    }
    Ok(levels)
}
