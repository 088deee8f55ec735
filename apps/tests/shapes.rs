//! Shapes against exact answers: the analytic shapes' signed distances, areas of
//! Boolean combinations, and images (a disc, a square with a hole, a sphere as a stack
//! of slices) turned into distance maps: areas and volumes by a smoothed Heaviside,
//! distances in a band about the interface, and refusals of bad input.

mod support;

use apps::shapes::{Shape, ShapeDeck};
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
