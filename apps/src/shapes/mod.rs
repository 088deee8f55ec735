//! Region shapes: what a deck writes ([`ShapeDeck`]), the checks of it ([`validate`]),
//! and the built [`Shape`], a signed distance (negative inside, positive outside, in
//! physical length units) that problem setups sample and level sets start from.
//!
//! One file per job: the deck types, the built shape and its Booleans (here); the
//! checks (`validate`); reading segmented images into a raster (`image`); the distance
//! map of an image, by fast sweeping of closest points, and its sampling (`distance`).

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

mod distance;
mod image;
mod validate;

pub use crate::validate::Refusal;
pub use validate::validate;

/// Where a region lies. The first three are exact analytic shapes; `Image` is a
/// segmented picture or a stack of slices; the last three combine shapes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ShapeDeck {
    /// Every point with coordinate `axis` above `above`.
    HalfSpace { axis: usize, above: f64 },
    /// A ball (a disc in 2-D, an interval in 1-D).
    Sphere { center: Vec<f64>, radius: f64 },
    /// An axis-aligned box.
    Box { lo: Vec<f64>, hi: Vec<f64> },
    /// The points whose coordinate along `normal` (one entry per axis, any length:
    /// it is normalised) lies between `lo` and `hi`: a plate at any angle to the grid,
    /// a half-space when one bound is far away.
    Slab { normal: Vec<f64>, lo: f64, hi: f64 },
    /// The pixels of a segmented image that `inside` selects, as a level set with
    /// subpixel interfaces (see [`Pixels`] and the `distance` module).
    ///
    /// `files`: in 2-D one image; in 3-D a stack of slices of one size, one file per
    /// slice, lowest z first. PNG (8- or 16-bit grey, or 8-bit indexed: the index is the
    /// label) or TIFF (8- or 16-bit grey or palette, first page). A relative name is
    /// taken from the deck file's folder.
    ///
    /// The image is placed as it is viewed: `origin` (one entry per axis) is the
    /// physical position of its lower-left corner (x to the right, y up, so the
    /// file's last row is the lowest y; in 3-D the first slice is the lowest z), and
    /// `pixel_size` (one entry per axis, in 3-D the last is the slice spacing) its
    /// physical pixel size. Everything outside the image is outside the shape: to
    /// keep a phase that fills the image beyond it, take a box minus the other phases.
    Image {
        files: Vec<String>,
        pixel_size: Vec<f64>,
        origin: Vec<f64>,
        inside: Pixels,
    },
    /// Points in any of the shapes (signed distance: the minimum).
    Union(Vec<ShapeDeck>),
    /// Points in all of the shapes (signed distance: the maximum).
    Intersection(Vec<ShapeDeck>),
    /// Points of the first shape not in the second (max(a, -b)).
    Difference(std::boxed::Box<ShapeDeck>, std::boxed::Box<ShapeDeck>),
}

/// Which pixels of an image are inside the shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Pixels {
    /// A label image: the pixels whose value is one of these (e.g. `Labels([1, 2])`).
    /// The interface runs halfway between a selected pixel's centre and an
    /// unselected neighbour's: within half a pixel of any boundary whose sampling at
    /// the pixel centres gave the labels (no better can be told of a flat edge).
    Labels(Vec<u16>),
    /// A grey image: the pixels whose value (0-255 or 0-65535) exceeds this threshold.
    /// The interface is where the grey values, interpolated linearly between pixel
    /// centres, cross the threshold, so a smooth (anti-aliased, partial-volume) image
    /// places it to a fraction of a pixel.
    Above(f64),
}

/// A built shape: analytic shapes as they are, images as their distance maps, the
/// Booleans over built parts. Built once per setup, then sampled anywhere.
#[derive(Clone, Debug)]
pub struct Shape {
    dim: usize,
    kind: Kind,
}

#[derive(Clone, Debug)]
enum Kind {
    HalfSpace { axis: usize, above: f64 },
    Sphere { center: [f64; 3], radius: f64 },
    Box { lo: [f64; 3], hi: [f64; 3] },
    Slab { normal: [f64; 3], lo: f64, hi: f64 },
    Image(distance::DistanceMap),
    Union(Vec<Shape>),
    Intersection(Vec<Shape>),
    Difference(std::boxed::Box<Shape>, std::boxed::Box<Shape>),
}

impl Shape {
    /// Builds `deck` for a problem of `dim` axes, reading the image files (relative
    /// names from `base_dir`) and computing their distance maps, once.
    ///
    /// The error is a [`Refusal`] whose `field` is the dotted path of the offending
    /// field relative to the shape (`radius`, `pixel_size`, `files.0`, `1.center` for
    /// the second shape of a union, `0` / `1` for a difference's parts; empty for the
    /// shape itself), so that a caller prefixes where the shape sits in its deck.
    /// Every refusal [`validate`] gives is given here too: a shape that builds is
    /// valid, and bad input is refused, never a panic.
    pub fn build(deck: &ShapeDeck, dim: usize, base_dir: &Path) -> Result<Shape, Refusal> {
        validate::check_structure(deck, dim)?;
        let kind = match deck {
            ShapeDeck::HalfSpace { axis, above } => Kind::HalfSpace {
                axis: *axis,
                above: *above,
            },
            ShapeDeck::Sphere { center, radius } => Kind::Sphere {
                center: padded(center),
                radius: *radius,
            },
            ShapeDeck::Box { lo, hi } => Kind::Box {
                lo: padded(lo),
                hi: padded(hi),
            },
            ShapeDeck::Slab { normal, lo, hi } => {
                let length = normal.iter().map(|v| v * v).sum::<f64>().sqrt();
                Kind::Slab {
                    normal: padded(normal).map(|v| v / length),
                    lo: *lo,
                    hi: *hi,
                }
            }
            ShapeDeck::Image {
                files,
                pixel_size,
                origin,
                inside,
            } => {
                let raster = image::read_stack(&resolved(files, base_dir), dim)?;
                let levels = validate::levels(&raster, inside)?;
                Kind::Image(distance::DistanceMap::new(
                    &levels,
                    raster.size,
                    padded(origin),
                    padded_with(pixel_size, 1.0),
                    dim,
                ))
            }
            ShapeDeck::Union(parts) => Kind::Union(built_parts(parts, dim, base_dir)?),
            ShapeDeck::Intersection(parts) => Kind::Intersection(built_parts(parts, dim, base_dir)?),
            ShapeDeck::Difference(a, b) => Kind::Difference(
                std::boxed::Box::new(Shape::build(a, dim, base_dir).map_err(|r| r.within("0"))?),
                std::boxed::Box::new(Shape::build(b, dim, base_dir).map_err(|r| r.within("1"))?),
            ),
        };
        Ok(Shape { dim, kind })
    }

    /// The signed distance to the shape's boundary at `x` (the first `dim` entries
    /// count): negative inside, positive outside, in physical length units. Exact for
    /// the half-space, the ball, the box and the slab; for an image, the distance to its
    /// subpixel interface, interpolated (bi/trilinearly) from the map computed at
    /// build (beyond the image, see the `distance` module); for the Booleans the
    /// min/max composition, exact outside a union and inside an intersection, a bound
    /// elsewhere whose zero set is exact.
    pub fn signed_distance(&self, x: [f64; 3]) -> f64 {
        let dim = self.dim;
        match &self.kind {
            Kind::HalfSpace { axis, above } => above - x[*axis],
            Kind::Sphere { center, radius } => {
                (0..dim).map(|d| (x[d] - center[d]).powi(2)).sum::<f64>().sqrt() - radius
            }
            Kind::Box { lo, hi } => {
                // Per axis the signed distance to the slab; outside, the Euclidean
                // norm of the positive parts, inside the largest (least negative).
                let q: Vec<f64> = (0..dim).map(|d| (lo[d] - x[d]).max(x[d] - hi[d])).collect();
                let outside = q.iter().map(|v| v.max(0.0).powi(2)).sum::<f64>().sqrt();
                let inside = q.iter().copied().fold(f64::NEG_INFINITY, f64::max).min(0.0);
                outside + inside
            }
            Kind::Slab { normal, lo, hi } => {
                let along: f64 = (0..dim).map(|d| normal[d] * x[d]).sum();
                (lo - along).max(along - hi)
            }
            Kind::Image(map) => map.sample(x),
            Kind::Union(parts) => parts.iter().map(|s| s.signed_distance(x)).fold(f64::INFINITY, f64::min),
            Kind::Intersection(parts) => parts
                .iter()
                .map(|s| s.signed_distance(x))
                .fold(f64::NEG_INFINITY, f64::max),
            Kind::Difference(a, b) => a.signed_distance(x).max(-b.signed_distance(x)),
        }
    }

    /// Whether `x` is inside: the signed distance is negative.
    pub fn inside(&self, x: [f64; 3]) -> bool {
        self.signed_distance(x) < 0.0
    }
}

fn built_parts(parts: &[ShapeDeck], dim: usize, base_dir: &Path) -> Result<Vec<Shape>, Refusal> {
    parts
        .iter()
        .enumerate()
        .map(|(n, p)| Shape::build(p, dim, base_dir).map_err(|r| r.within(&n.to_string())))
        .collect()
}

fn padded(v: &[f64]) -> [f64; 3] {
    padded_with(v, 0.0)
}

fn padded_with(v: &[f64], fill: f64) -> [f64; 3] {
    let mut out = [fill; 3];
    out[..v.len().min(3)].copy_from_slice(&v[..v.len().min(3)]);
    out
}

/// The image files of a shape, relative names taken from `base_dir`.
fn resolved(files: &[String], base_dir: &Path) -> Vec<PathBuf> {
    files.iter().map(|f| base_dir.join(f)).collect()
}

/// Makes every image file name in `shape` absolute, relative names taken from
/// `base_dir` (the deck file's folder): a loaded deck then finds its images from any
/// working directory, and so does the deck a checkpoint or plotfile records.
pub fn resolve_files(shape: &mut ShapeDeck, base_dir: &Path) {
    match shape {
        ShapeDeck::Image { files, .. } => {
            for f in files.iter_mut() {
                let joined = base_dir.join(&*f);
                let absolute = std::path::absolute(&joined).unwrap_or(joined);
                *f = absolute.to_string_lossy().into_owned();
            }
        }
        ShapeDeck::Union(parts) | ShapeDeck::Intersection(parts) => {
            parts.iter_mut().for_each(|p| resolve_files(p, base_dir));
        }
        ShapeDeck::Difference(a, b) => {
            resolve_files(a, base_dir);
            resolve_files(b, base_dir);
        }
        ShapeDeck::HalfSpace { .. } | ShapeDeck::Sphere { .. } | ShapeDeck::Box { .. } | ShapeDeck::Slab { .. } => {}
    }
}
