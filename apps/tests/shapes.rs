//! Shapes against exact answers: the analytic shapes' signed distances, areas of
//! Boolean combinations, and images (a disc, a square with a hole, a sphere as a stack
//! of slices) turned into distance maps: areas and volumes by a smoothed Heaviside,
//! distances in a band about the interface, and refusals of bad input.

mod support;

use apps::shapes::{Pixels, Shape, ShapeDeck};
use std::f64::consts::PI;
use std::path::Path;

fn build(deck: &ShapeDeck, dim: usize) -> Shape {
    Shape::build(deck, dim, Path::new("")).unwrap_or_else(|r| panic!("`{}` {}", r.field, r.reason))
}

fn sphere(center: &[f64], radius: f64) -> ShapeDeck {
    ShapeDeck::Sphere {
        center: center.to_vec(),
        radius,
    }
}

fn cuboid(lo: &[f64], hi: &[f64]) -> ShapeDeck {
    ShapeDeck::Box {
        lo: lo.to_vec(),
        hi: hi.to_vec(),
    }
}

/// The smoothed Heaviside of -phi over half-width `eps` (1 inside, 0 outside): summed
/// over samples of a signed distance it measures the inside with an error of order
/// eps^2 times the curvature, far below that of counting samples.
fn heaviside_inside(phi: f64, eps: f64) -> f64 {
    if phi <= -eps {
        1.0
    } else if phi >= eps {
        0.0
    } else {
        let s = -phi / eps;
        0.5 * (1.0 + s + (PI * s).sin() / PI)
    }
}

/// The measure of the inside of `shape` over the box `lo..hi` (the first `dim` axes),
/// from `n` samples per axis at cell centres.
fn measure(shape: &Shape, dim: usize, lo: [f64; 3], hi: [f64; 3], n: usize) -> f64 {
    let h: Vec<f64> = (0..dim).map(|a| (hi[a] - lo[a]) / n as f64).collect();
    let eps = 1.5 * h.iter().cloned().fold(0.0, f64::max);
    let cell: f64 = h.iter().product();
    let nk = if dim == 3 { n } else { 1 };
    let mut sum = 0.0;
    for k in 0..nk {
        for j in 0..n {
            for i in 0..n {
                let idx = [i, j, k];
                let mut x = [0.0; 3];
                for a in 0..dim {
                    x[a] = lo[a] + (idx[a] as f64 + 0.5) * h[a];
                }
                sum += heaviside_inside(shape.signed_distance(x), eps);
            }
        }
    }
    sum * cell
}

fn relative(measured: f64, exact: f64) -> f64 {
    (measured - exact).abs() / exact
}

/// The box's signed distance is the exact Euclidean one: to the nearest face inside,
/// to the nearest face, edge or corner outside; the ball's and half-space's too.
#[test]
fn analytic_signed_distances_are_exact() {
    let b = build(&cuboid(&[0.0, 0.0], &[2.0, 1.0]), 2);
    let cases = [
        ([1.0, 0.5], -0.5),
        ([0.2, 0.5], -0.2),
        ([1.9, 0.7], -0.1),
        ([3.0, 0.5], 1.0),
        ([1.0, -0.25], 0.25),
        ([3.0, 2.0], 2f64.sqrt()),
        ([-0.3, -0.4], 0.5),
        ([2.0, 0.5], 0.0),
    ];
    for (x, want) in cases {
        let got = b.signed_distance([x[0], x[1], 7.0]);
        assert!((got - want).abs() < 1e-15, "box at {x:?}: {got} != {want}");
        assert_eq!(b.inside([x[0], x[1], 0.0]), want < 0.0);
    }
    let b3 = build(&cuboid(&[0.0, 0.0, 0.0], &[2.0, 1.0, 1.0]), 3);
    assert!((b3.signed_distance([3.0, 2.0, -1.0]) - 3f64.sqrt()).abs() < 1e-15);
    assert!((b3.signed_distance([3.0, 0.5, -1.0]) - 2f64.sqrt()).abs() < 1e-15);
    assert!((b3.signed_distance([1.0, 0.5, 0.4]) + 0.4).abs() < 1e-15);
    let s = build(&sphere(&[1.0, 2.0], 0.5), 2);
    assert!((s.signed_distance([4.0, 6.0, 0.0]) - 4.5).abs() < 1e-15);
    assert!((s.signed_distance([1.0, 2.0, 9.0]) + 0.5).abs() < 1e-15);
    let h = build(&ShapeDeck::HalfSpace { axis: 1, above: 0.3 }, 2);
    assert!((h.signed_distance([5.0, 1.0, 0.0]) + 0.7).abs() < 1e-15);
    assert!(!h.inside([0.0, 0.3, 0.0]) && h.inside([0.0, 0.31, 0.0]));
    // A slab at 30 degrees, 0.2 thick, its normal given unnormalised: the distance
    // along the normal to the nearer face, and its area inside the unit square (the
    // band's length across the square times its thickness, the bands' ends clear of
    // the corners).
    let (c, s30) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let slab = build(
        &ShapeDeck::Slab {
            normal: vec![2.0 * c, 2.0 * s30],
            lo: 0.5,
            hi: 0.7,
        },
        2,
    );
    for (along, want) in [(0.6, -0.1), (0.55, -0.05), (0.9, 0.2), (0.1, 0.4)] {
        let x = [along * c - 0.3 * s30, along * s30 + 0.3 * c, 0.0];
        assert!((slab.signed_distance(x) - want).abs() < 1e-14, "slab at {along}");
    }
    let area = measure(&slab, 2, [0.0, 0.0, 0.0], [1.0, 1.0, 0.0], 800);
    // Points of the square with 0.5 <= c x + s y <= 0.7: integrate the band's width in
    // y over x (each x a segment of the line family clipped to [0, 1]).
    let exact: f64 = {
        let n = 200_000;
        (0..n)
            .map(|i| {
                let x = (i as f64 + 0.5) / n as f64;
                let y_lo = ((0.5 - c * x) / s30).clamp(0.0, 1.0);
                let y_hi = ((0.7 - c * x) / s30).clamp(0.0, 1.0);
                (y_hi - y_lo) / n as f64
            })
            .sum()
    };
    assert!(relative(area, exact) < 1e-3, "slab area {area} vs {exact}");
}

/// Areas of Booleans of discs and boxes with known areas, within 0.1 % from 800^2
/// samples; and the union's distance outside both parts is exact.
#[test]
fn booleans_have_the_areas_of_the_exact_shapes() {
    let r = 1.0;
    let sep = 1.0;
    let a = sphere(&[0.0, 0.0], r);
    let b = sphere(&[sep, 0.0], r);
    // The lens two unit discs a distance `sep` apart share.
    let lens = 2.0 * r * r * (sep / (2.0 * r)).acos() - 0.5 * sep * (4.0 * r * r - sep * sep).sqrt();
    let (lo, hi) = ([-2.0, -2.0, 0.0], [3.0, 2.0, 0.0]);
    let union = build(&ShapeDeck::Union(vec![a.clone(), b.clone()]), 2);
    let both = build(&ShapeDeck::Intersection(vec![a.clone(), b.clone()]), 2);
    let cases = [
        (
            "union of two discs",
            measure(&union, 2, lo, hi, 800),
            2.0 * PI * r * r - lens,
        ),
        ("intersection of two discs", measure(&both, 2, lo, hi, 800), lens),
    ];
    let holed = build(
        &ShapeDeck::Difference(
            Box::new(cuboid(&[-2.0, -1.0], &[2.0, 1.0])),
            Box::new(sphere(&[0.0, 0.0], 0.5)),
        ),
        2,
    );
    // A quarter of the disc lies in the box.
    let bitten = build(
        &ShapeDeck::Difference(
            Box::new(cuboid(&[0.0, 0.0], &[2.0, 2.0])),
            Box::new(sphere(&[0.0, 0.0], 1.0)),
        ),
        2,
    );
    let more = [
        (
            "box minus a disc",
            measure(&holed, 2, [-2.5, -1.5, 0.0], [2.5, 1.5, 0.0], 800),
            8.0 - PI * 0.25,
        ),
        (
            "box minus a disc on its corner",
            measure(&bitten, 2, [-1.0, -1.0, 0.0], [3.0, 3.0, 0.0], 800),
            4.0 - PI / 4.0,
        ),
    ];
    for (what, got, want) in cases.into_iter().chain(more) {
        let err = relative(got, want);
        println!("{what}: area {got:.6}, exact {want:.6}, error {:.4} %", 100.0 * err);
        assert!(err < 1e-3, "{what}: {got} != {want}");
    }
    // Outside both discs the union's distance is the distance to the nearer one.
    assert!((union.signed_distance([-3.0, 0.0, 0.0]) - 2.0).abs() < 1e-15);
    assert!((union.signed_distance([5.0, 0.0, 0.0]) - 3.0).abs() < 1e-15);
    // Inside the hole, the difference is outside by the distance to the hole's rim.
    assert!((holed.signed_distance([0.1, 0.0, 0.0]) - 0.4).abs() < 1e-15);
}

/// Writes an 8-bit grey PNG; `value(i, j)` for pixel column i and row j counted from
/// the bottom (the file stores the top row first).
fn write_png8(path: &Path, w: usize, h: usize, value: impl Fn(usize, usize) -> u8) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut enc = png::Encoder::new(file, w as u32, h as u32);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Eight);
    let data: Vec<u8> = (0..h)
        .rev()
        .flat_map(|j| (0..w).map(move |i| (i, j)))
        .map(|(i, j)| value(i, j))
        .collect();
    enc.write_header().unwrap().write_image_data(&data).unwrap();
}

/// Writes a 16-bit grey TIFF, rows as for [`write_png8`].
fn write_tiff16(path: &Path, w: usize, h: usize, value: impl Fn(usize, usize) -> u16) {
    let file = std::fs::File::create(path).unwrap();
    let data: Vec<u16> = (0..h)
        .rev()
        .flat_map(|j| (0..w).map(move |i| (i, j)))
        .map(|(i, j)| value(i, j))
        .collect();
    let mut enc = tiff::encoder::TiffEncoder::new(file).unwrap();
    enc.write_image::<tiff::encoder::colortype::Gray16>(w as u32, h as u32, &data)
        .unwrap();
}

fn image(files: Vec<String>, pixel_size: Vec<f64>, origin: Vec<f64>, inside: Pixels) -> ShapeDeck {
    ShapeDeck::Image {
        files,
        pixel_size,
        origin,
        inside,
    }
}

fn name(path: &Path) -> String {
    path.to_string_lossy().into_owned()
}

/// The largest |signed distance - exact| over samples of spacing `step` in the image
/// box (first `dim` axes) where |exact| < `band` and `checked` holds.
fn max_distance_error(
    shape: &Shape,
    exact: impl Fn([f64; 3]) -> f64,
    checked: impl Fn([f64; 3]) -> bool,
    dim: usize,
    (lo, hi): ([f64; 3], [f64; 3]),
    step: f64,
    band: f64,
) -> (f64, usize) {
    let n: Vec<usize> = (0..3)
        .map(|a| if a < dim { ((hi[a] - lo[a]) / step) as usize } else { 1 })
        .collect();
    let mut worst: f64 = 0.0;
    let mut count = 0;
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let idx = [i, j, k];
                let mut x = [0.0; 3];
                for a in 0..dim {
                    x[a] = lo[a] + (idx[a] as f64 + 0.5) * step;
                }
                let e = exact(x);
                if e.abs() < band && checked(x) {
                    let err = (shape.signed_distance(x) - e).abs();
                    worst = worst.max(err);
                    count += 1;
                }
            }
        }
    }
    (worst, count)
}

const PX: f64 = 0.01;
const ORIGIN: [f64; 3] = [0.3, -0.2, 0.1];

/// Pixel centre (i, j[, k]) in pixel units from the image's lower corner.
fn centre_px(i: usize) -> f64 {
    i as f64 + 0.5
}

/// A physical point in pixel units from the image's lower corner.
fn to_px(x: [f64; 3], dim: usize) -> [f64; 3] {
    let mut p = [0.0; 3];
    for a in 0..dim {
        p[a] = (x[a] - ORIGIN[a]) / PX;
    }
    p
}

/// A disc, 128 pixels on a side, as an 8-bit label PNG (1 inside, pixels whose centre
/// lies in the disc) and as a 16-bit grey TIFF of each pixel's covered fraction: the
/// area within 0.5 % of pi r^2 and the distances within half a pixel of |x - c| - r
/// up to 5 pixels from the circle.
#[test]
fn a_disc_image_has_the_discs_area_and_distances() {
    let dir = support::scratch("shapes-disc");
    let (n, c, r) = (128, [64.2, 63.7], 40.3);
    let dist_px = |x: f64, y: f64| ((x - c[0]).powi(2) + (y - c[1]).powi(2)).sqrt() - r;
    let png = dir.join("disc.png");
    write_png8(&png, n, n, |i, j| u8::from(dist_px(centre_px(i), centre_px(j)) < 0.0));
    let tif = dir.join("disc.tif");
    write_tiff16(&tif, n, n, |i, j| {
        let sub = 8;
        let covered = (0..sub * sub)
            .filter(|s| {
                let x = i as f64 + ((s % sub) as f64 + 0.5) / sub as f64;
                let y = j as f64 + ((s / sub) as f64 + 0.5) / sub as f64;
                dist_px(x, y) < 0.0
            })
            .count();
        (65535.0 * covered as f64 / (sub * sub) as f64).round() as u16
    });
    let origin = ORIGIN[..2].to_vec();
    let hi = [ORIGIN[0] + n as f64 * PX, ORIGIN[1] + n as f64 * PX, 0.0];
    let mut results = Vec::new();
    for (what, deck) in [
        (
            "8-bit label PNG",
            image(vec![name(&png)], vec![PX, PX], origin.clone(), Pixels::Labels(vec![1])),
        ),
        (
            "16-bit grey TIFF",
            image(vec![name(&tif)], vec![PX, PX], origin.clone(), Pixels::Above(32767.5)),
        ),
    ] {
        let shape = build(&deck, 2);
        let area = measure(&shape, 2, ORIGIN, hi, 640);
        let exact = PI * (r * PX).powi(2);
        let err = relative(area, exact);
        let (worst, count) = max_distance_error(
            &shape,
            |x| {
                let p = to_px(x, 2);
                dist_px(p[0], p[1]) * PX
            },
            |_| true,
            2,
            (ORIGIN, hi),
            0.37 * PX,
            5.0 * PX,
        );
        println!(
            "disc, {what}: area error {:.4} %, largest distance error {:.4} px ({count} points)",
            100.0 * err,
            worst / PX
        );
        // Beyond the image, on the disc's centre line: the distance at the image's
        // edge plus the way to it, exact here.
        let left = [ORIGIN[0] - 20.0 * PX, ORIGIN[1] + c[1] * PX, 0.0];
        let beyond = (shape.signed_distance(left) / PX - (c[0] - r + 20.0)).abs();
        assert!(beyond < 0.5, "{what}: {beyond} px off 20 px left of the image");
        results.push((what, err, area, exact, worst));
    }
    for (what, err, area, exact, worst) in results {
        assert!(err < 5e-3, "{what}: area {area} != {exact}");
        assert!(worst < 0.5 * PX, "{what}: distance off by {} px", worst / PX);
    }
}

/// A square with a round hole, 8-bit labels: area within 0.5 %, distances within half
/// a pixel up to 5 pixels from the boundary, checked more than 8 pixels from the
/// square's corners (where the exact distance is not smooth and the image cannot place
/// the corner to better than a pixel).
#[test]
fn a_square_with_a_hole_has_its_area_and_distances() {
    let dir = support::scratch("shapes-square");
    let n = 128;
    let (lo, hi_sq) = ([20.3, 18.6], [107.9, 106.2]);
    let (c, r) = ([63.1, 62.4], 20.7);
    let exact_px = |x: f64, y: f64| {
        let q = [(lo[0] - x).max(x - hi_sq[0]), (lo[1] - y).max(y - hi_sq[1])];
        let square = (q[0].max(0.0).powi(2) + q[1].max(0.0).powi(2)).sqrt() + q[0].max(q[1]).min(0.0);
        let hole = ((x - c[0]).powi(2) + (y - c[1]).powi(2)).sqrt() - r;
        square.max(-hole)
    };
    let png = dir.join("square.png");
    // Label 7 for the holed square, 0 elsewhere.
    write_png8(&png, n, n, |i, j| {
        7 * u8::from(exact_px(centre_px(i), centre_px(j)) < 0.0)
    });
    let shape = build(
        &image(
            vec![name(&png)],
            vec![PX, PX],
            ORIGIN[..2].to_vec(),
            Pixels::Labels(vec![7]),
        ),
        2,
    );
    let hi = [ORIGIN[0] + n as f64 * PX, ORIGIN[1] + n as f64 * PX, 0.0];
    let area = measure(&shape, 2, ORIGIN, hi, 640);
    let exact = ((hi_sq[0] - lo[0]) * (hi_sq[1] - lo[1]) - PI * r * r) * PX * PX;
    let err = relative(area, exact);
    let corners = [
        [lo[0], lo[1]],
        [lo[0], hi_sq[1]],
        [hi_sq[0], lo[1]],
        [hi_sq[0], hi_sq[1]],
    ];
    let (worst, count) = max_distance_error(
        &shape,
        |x| {
            let p = to_px(x, 2);
            exact_px(p[0], p[1]) * PX
        },
        |x| {
            let p = to_px(x, 2);
            corners.iter().all(|k| (p[0] - k[0]).hypot(p[1] - k[1]) > 8.0)
        },
        2,
        (ORIGIN, hi),
        0.37 * PX,
        5.0 * PX,
    );
    println!(
        "square with a hole: area error {:.4} %, largest distance error {:.4} px ({count} points)",
        100.0 * err,
        worst / PX
    );
    assert!(err < 5e-3, "area {area} != {exact}");
    assert!(worst < 0.5 * PX, "distance off by {} px", worst / PX);
}

/// A ball as a stack of 40 label slices of 40 x 40: volume within 1 % of 4/3 pi r^3,
/// distances within half a voxel up to 4 voxels from the sphere.
#[test]
fn a_stack_of_slices_of_a_ball_has_its_volume_and_distances() {
    let dir = support::scratch("shapes-ball");
    let (n, c, r) = (40, [20.2, 19.6, 20.4], 13.3);
    let dist_px = |p: [f64; 3]| ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt() - r;
    let mut files = Vec::new();
    for k in 0..n {
        let path = dir.join(format!("slice_{k:03}.png"));
        write_png8(&path, n, n, |i, j| {
            2 * u8::from(dist_px([centre_px(i), centre_px(j), centre_px(k)]) < 0.0)
        });
        files.push(name(&path));
    }
    let shape = build(&image(files, vec![PX; 3], ORIGIN.to_vec(), Pixels::Labels(vec![2])), 3);
    let hi = ORIGIN.map(|o| o + n as f64 * PX);
    let volume = measure(&shape, 3, ORIGIN, hi, 120);
    let exact = 4.0 / 3.0 * PI * (r * PX).powi(3);
    let err = relative(volume, exact);
    let (worst, count) = max_distance_error(
        &shape,
        |x| dist_px(to_px(x, 3)) * PX,
        |_| true,
        3,
        (ORIGIN, hi),
        0.61 * PX,
        4.0 * PX,
    );
    println!(
        "ball from slices: volume error {:.4} %, largest distance error {:.4} voxel ({count} points)",
        100.0 * err,
        worst / PX
    );
    assert!(err < 1e-2, "volume {volume} != {exact}");
    assert!(worst < 0.5 * PX, "distance off by {} voxel", worst / PX);
}

/// Bad images are refused by field, never a panic: a missing file, a pixel size of the
/// wrong length, a selection of no pixel, a colour image, slices of different sizes,
/// two files in 2-D; and through a deck, with the field's full path.
#[test]
fn bad_images_are_refused_by_field() {
    let dir = support::scratch("shapes-refusals");
    let grey = dir.join("grey.png");
    write_png8(&grey, 4, 3, |i, _| i as u8);
    let small = dir.join("small.png");
    write_png8(&small, 2, 2, |_, _| 1);
    let rgb = dir.join("rgb.png");
    {
        let file = std::io::BufWriter::new(std::fs::File::create(&rgb).unwrap());
        let mut enc = png::Encoder::new(file, 2, 2);
        enc.set_color(png::ColorType::Rgb);
        enc.write_header().unwrap().write_image_data(&[0; 12]).unwrap();
    }
    let missing = dir.join("missing.png");
    let img = |files: Vec<&Path>, pixel_size: Vec<f64>, inside: Pixels| {
        let origin = vec![0.0; pixel_size.len()];
        image(files.into_iter().map(name).collect(), pixel_size, origin, inside)
    };
    let cases = [
        (
            img(vec![&missing], vec![1.0, 1.0], Pixels::Labels(vec![1])),
            2,
            "files.0",
            "cannot read",
        ),
        (
            img(vec![&grey], vec![1.0], Pixels::Labels(vec![1])),
            2,
            "pixel_size",
            "one per axis",
        ),
        (
            img(vec![&grey], vec![1.0, 1.0], Pixels::Labels(vec![9])),
            2,
            "inside",
            "selects no pixel",
        ),
        (
            img(vec![&grey], vec![1.0, 1.0], Pixels::Above(3.0)),
            2,
            "inside",
            "selects no pixel",
        ),
        (
            img(vec![&rgb], vec![1.0, 1.0], Pixels::Labels(vec![1])),
            2,
            "files.0",
            "8- or 16-bit grey",
        ),
        (
            img(vec![&grey, &small], vec![1.0, 1.0, 1.0], Pixels::Labels(vec![1])),
            3,
            "files.1",
            "the first slice 4 x 3",
        ),
        (
            img(vec![&grey, &grey], vec![1.0, 1.0], Pixels::Labels(vec![1])),
            2,
            "files",
            "one file",
        ),
        (
            ShapeDeck::Difference(
                Box::new(cuboid(&[0.0, 0.0], &[1.0, 1.0])),
                Box::new(img(vec![&missing], vec![1.0, 1.0], Pixels::Labels(vec![1]))),
            ),
            2,
            "1.files.0",
            "cannot read",
        ),
    ];
    for (deck, dim, field, reason) in cases {
        let refusal = Shape::build(&deck, dim, Path::new("")).expect_err(field);
        assert_eq!(refusal.field, field, "{}", refusal.reason);
        assert!(refusal.reason.contains(reason), "{field}: {}", refusal.reason);
        let again = apps::shapes::validate(&deck, dim, Path::new("")).expect_err(field);
        assert_eq!(again, refusal);
    }
    // Relative names are taken from the base folder.
    build_in(
        &img(vec![Path::new("grey.png")], vec![1.0, 1.0], Pixels::Labels(vec![2])),
        &dir,
    );
}

fn build_in(deck: &ShapeDeck, base: &Path) -> Shape {
    Shape::build(deck, 2, base).unwrap_or_else(|r| panic!("`{}` {}", r.field, r.reason))
}

fn crystal_deck() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../inputs/examples/crystal_image.ron")
}

/// The example deck finds its image from the deck's folder (the loaded deck names it
/// absolutely), its crystal covers the crystal's pixels (within 1 %), and it runs a step.
#[test]
fn the_crystal_image_example_loads_and_runs_a_step() {
    let (deck, resolved) = apps::deck::load_deck(&crystal_deck(), &[]).unwrap_or_else(|e| panic!("{e}"));
    let apps::deck::InitialDeck::Regions { regions, .. } = &deck.initial else {
        panic!("regions expected");
    };
    let ShapeDeck::Image { files, .. } = &regions[1].shape else {
        panic!("the crystal is an image");
    };
    assert!(
        Path::new(&files[0]).is_absolute() && Path::new(&files[0]).exists(),
        "{files:?}"
    );
    // The resolved deck (what outputs and checkpoints record) loads from anywhere.
    apps::deck::parse_deck(&resolved, Path::new("/elsewhere/deck.ron"), &[]).unwrap_or_else(|e| panic!("{e}"));
    let crystal = build(&regions[1].shape, 2);
    let (pixels, size) = (30948.0, 0.2e-6);
    let area = measure(&crystal, 2, [8e-6, 8e-6, 0.0], [72e-6, 72e-6, 0.0], 640);
    let err = relative(area, pixels * size * size);
    println!(
        "crystal: area {area:.4e} m^2, {:.3} % from its pixel count",
        100.0 * err
    );
    assert!(err < 1e-2);

    let dir = support::scratch("shapes-crystal-run");
    let out = dir.join("out");
    let deck_path = crystal_deck();
    let run = support::amr(&[
        "run",
        deck_path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "time.max_steps=1",
    ]);
    assert!(run.status.success(), "{}", support::stderr(&run));
}

/// Through a deck, an image's refusal names the field by its whole path.
#[test]
fn the_crystal_decks_bad_images_are_refused_by_path() {
    let path = crystal_deck();
    let text = std::fs::read_to_string(&path).unwrap();
    let cases = [
        (
            "pixel_size: [0.2e-6, 0.2e-6],\n                          origin: [8e-6, 8e-6], inside: Labels([1, 2, 3])",
            "pixel_size: [0.2e-6],\n                          origin: [8e-6, 8e-6], inside: Labels([1, 2, 3])",
            "initial.regions.0.shape.0.1.pixel_size",
        ),
        (
            "inside: Labels([1]))",
            "inside: Labels([7]))",
            "initial.regions.1.shape.inside",
        ),
        (
            "[\"../images/hmx_crystal.png\"], pixel_size: [0.2e-6, 0.2e-6],\n                      origin: [8e-6, 8e-6], inside: Labels([3])",
            "[\"../images/missing.png\"], pixel_size: [0.2e-6, 0.2e-6],\n                      origin: [8e-6, 8e-6], inside: Labels([3])",
            "initial.regions.0.shape.1.files.0",
        ),
    ];
    for (from, to, want) in cases {
        assert!(text.contains(from), "the deck has no `{from}`");
        match apps::deck::parse_deck(&text.replacen(from, to, 1), &path, &[]) {
            Err(apps::deck::DeckError::Invalid { field, reason, .. }) => {
                assert_eq!(field, want, "{reason}");
            }
            other => panic!("`{to}`: expected a refusal of {want}, got {other:?}"),
        }
    }
}

/// The same labels as an 8-bit PNG, a 16-bit PNG, an 8-bit TIFF and an indexed PNG give
/// the same shape.
#[test]
fn every_kind_of_label_image_gives_the_same_shape() {
    let dir = support::scratch("shapes-kinds");
    let (w, h) = (23, 17);
    let label = |i: usize, j: usize| u8::from((i as f64 - 11.3).hypot(j as f64 - 7.8) < 6.2);
    let png8 = dir.join("labels8.png");
    write_png8(&png8, w, h, label);
    let rows_top_first = |scale: u16| -> Vec<u16> {
        (0..h)
            .rev()
            .flat_map(|j| (0..w).map(move |i| scale * u16::from(label(i, j))))
            .collect()
    };
    let png16 = dir.join("labels16.png");
    {
        let file = std::io::BufWriter::new(std::fs::File::create(&png16).unwrap());
        let mut enc = png::Encoder::new(file, w as u32, h as u32);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Sixteen);
        let bytes: Vec<u8> = rows_top_first(1000).iter().flat_map(|v| v.to_be_bytes()).collect();
        enc.write_header().unwrap().write_image_data(&bytes).unwrap();
    }
    let tif8 = dir.join("labels8.tif");
    {
        let data: Vec<u8> = rows_top_first(1).iter().map(|&v| v as u8).collect();
        let mut enc = tiff::encoder::TiffEncoder::new(std::fs::File::create(&tif8).unwrap()).unwrap();
        enc.write_image::<tiff::encoder::colortype::Gray8>(w as u32, h as u32, &data)
            .unwrap();
    }
    let indexed = dir.join("indexed.png");
    {
        let file = std::io::BufWriter::new(std::fs::File::create(&indexed).unwrap());
        let mut enc = png::Encoder::new(file, w as u32, h as u32);
        enc.set_color(png::ColorType::Indexed);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_palette(vec![0, 0, 0, 255, 255, 255, 9, 9, 9]);
        let data: Vec<u8> = rows_top_first(2).iter().map(|&v| v as u8).collect();
        enc.write_header().unwrap().write_image_data(&data).unwrap();
    }
    let shape = |path: &Path, selected: u16| {
        build(
            &image(
                vec![name(path)],
                vec![1.0, 1.0],
                vec![0.0, 0.0],
                Pixels::Labels(vec![selected]),
            ),
            2,
        )
    };
    let reference = shape(&png8, 1);
    for other in [shape(&png16, 1000), shape(&tif8, 1), shape(&indexed, 2)] {
        for k in 0..400 {
            let x = [-2.0 + 0.07 * k as f64, 1.0 + 0.04 * k as f64, 0.0];
            assert_eq!(other.signed_distance(x), reference.signed_distance(x), "at {x:?}");
        }
    }
    // Not a mirror image: the disc's centre is 7.8 pixels above the bottom edge.
    assert!(reference.inside([11.8, 3.0, 0.0]) && !reference.inside([11.8, 15.5, 0.0]));
}
