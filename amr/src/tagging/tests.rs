//! Unit tests of the refinement criteria, in 1-D, 2-D and 3-D, against expectations
//! computed by cell index in the tests.

use super::*;
use crate::IntVect;

fn patch_fields<'a>(
    valid: IndexBox,
    region: IndexBox,
    names: &'a [String],
    values: &'a [f64],
    geom: &'a PatchGeometry,
    time: f64,
    physics: &'a dyn Fn(&str, f64) -> Option<Vec<bool>>,
) -> PatchFields<'a> {
    PatchFields {
        valid,
        region,
        names,
        values,
        geom,
        time,
        physics,
    }
}

#[test]
fn gradients_thresholds_regions_and_combinations() {
    // 1-D: f = 0 for i < 5, 1 from 5 on; cells 0..9 valid, region -1..10.
    let valid = IndexBox::new([0, 0, 0], [9, 0, 0]);
    let region = IndexBox::new([-1, 0, 0], [10, 0, 0]);
    let f: Vec<f64> = (-1..=10).map(|i| if i >= 5 { 1.0 } else { 0.0 }).collect();
    let names = vec!["rho".to_string()];
    let geom = PatchGeometry {
        dim: 1,
        dx: [0.1, 1.0, 1.0],
        prob_lo: [0.0; 3],
    };
    let none = |_: &str, _: f64| None;
    let pf = patch_fields(valid, region, &names, &f, &geom, 0.5, &none);
    let tagged = |c: &Criterion| -> Vec<usize> {
        evaluate(c, &pf)
            .unwrap()
            .iter()
            .enumerate()
            .filter(|(_, t)| **t)
            .map(|(i, _)| i)
            .collect()
    };
    let grad = Criterion::Gradient {
        field: "rho".into(),
        threshold: 0.25,
    };
    assert_eq!(tagged(&grad), vec![4, 5]);
    let above = Criterion::Above {
        field: "rho".into(),
        value: 0.5,
    };
    assert_eq!(tagged(&above), vec![5, 6, 7, 8, 9]);
    let region_c = Criterion::Region {
        lo: vec![0.0],
        hi: vec![0.3],
    };
    assert_eq!(tagged(&region_c), vec![0, 1, 2]);
    assert_eq!(tagged(&Criterion::All(vec![grad.clone(), above.clone()])), vec![5]);
    assert_eq!(
        tagged(&Criterion::Any(vec![grad.clone(), region_c])),
        vec![0, 1, 2, 4, 5]
    );
    let lohner = Criterion::Loehner {
        field: "rho".into(),
        threshold: 0.8,
        noise: 0.01,
    };
    assert_eq!(tagged(&lohner), vec![4, 5]);
    let late = Criterion::TimeWindow { start: 0.6, end: 1.0 };
    assert!(tagged(&late).is_empty());
    assert!(evaluate(
        &Criterion::Above {
            field: "nope".into(),
            value: 0.0
        },
        &pf
    )
    .is_err());
}

/// A test patch of a `dim`-D problem: the valid box `lo..=hi` (axes from `dim` on
/// are the single index 0) and fields sampled by closures on the valid box grown
/// by one cell on the problem's axes, laid out x fastest as `PatchFields` says.
/// Expected tags are computed from the closures by cell index, never from the
/// offsets and strides the code under test uses.
struct TestPatch {
    valid: IndexBox,
    region: IndexBox,
    names: Vec<String>,
    values: Vec<f64>,
    geom: PatchGeometry,
}

type Field<'a> = &'a dyn Fn(IntVect) -> f64;

impl TestPatch {
    fn new(dim: usize, lo: IntVect, hi: IntVect, fields: &[(&str, Field)]) -> Self {
        let mut glo = lo;
        let mut ghi = hi;
        for d in 0..dim {
            glo[d] -= 1;
            ghi[d] += 1;
        }
        let mut values = Vec::new();
        for (_, f) in fields {
            for k in glo[2]..=ghi[2] {
                for j in glo[1]..=ghi[1] {
                    for i in glo[0]..=ghi[0] {
                        values.push(f([i, j, k]));
                    }
                }
            }
        }
        TestPatch {
            valid: IndexBox::new(lo, hi),
            region: IndexBox::new(glo, ghi),
            names: fields.iter().map(|(n, _)| n.to_string()).collect(),
            values,
            geom: PatchGeometry {
                dim,
                dx: [0.1, 0.2, 0.4],
                prob_lo: [0.0; 3],
            },
        }
    }

    /// The valid cells, x fastest (the order of the tags).
    fn cells(&self) -> Vec<IntVect> {
        let (lo, hi) = (self.valid.lo, self.valid.hi);
        let mut out = Vec::new();
        for k in lo[2]..=hi[2] {
            for j in lo[1]..=hi[1] {
                for i in lo[0]..=hi[0] {
                    out.push([i, j, k]);
                }
            }
        }
        out
    }

    fn evaluate_with(
        &self,
        c: &Criterion,
        time: f64,
        physics: &dyn Fn(&str, f64) -> Option<Vec<bool>>,
    ) -> Result<Vec<bool>, String> {
        let pf = patch_fields(
            self.valid,
            self.region,
            &self.names,
            &self.values,
            &self.geom,
            time,
            physics,
        );
        evaluate(c, &pf)
    }

    /// The cells `c` tags at `time` (no physics criteria).
    fn tagged(&self, c: &Criterion, time: f64) -> Vec<IntVect> {
        let flags = self.evaluate_with(c, time, &|_, _| None).unwrap();
        assert_eq!(flags.len(), self.valid.num_cells() as usize, "one flag per valid cell");
        self.cells()
            .into_iter()
            .zip(flags)
            .filter(|(_, t)| *t)
            .map(|(p, _)| p)
            .collect()
    }

    /// The valid cells where `pred` holds, in tag order.
    fn cells_where(&self, pred: impl Fn(IntVect) -> bool) -> Vec<IntVect> {
        self.cells().into_iter().filter(|&p| pred(p)).collect()
    }
}

/// `p` moved by `s` cells along axis `d`.
fn step(p: IntVect, d: usize, s: i64) -> IntVect {
    let mut q = p;
    q[d] += s;
    q
}

/// A reproducible value in [0, 1) per cell (splitmix64 of the index).
fn hash01(p: IntVect) -> f64 {
    let mut z = (p[0] as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (p[1] as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ (p[2] as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// max over the problem's axes of |f(p + e_d) - f(p - e_d)| / 2, by cell index.
fn half_difference_by_hand(f: Field, p: IntVect, dim: usize) -> f64 {
    (0..dim)
        .map(|d| 0.5 * (f(step(p, d, 1)) - f(step(p, d, -1))).abs())
        .fold(0.0, f64::max)
}

/// Löhner's estimator in FLASH's form, axis terms only, by cell index:
/// sqrt(sum_d (f+ - 2 f0 + f-)^2 / sum_d (|f+ - f0| + |f0 - f-| + noise (|f+| + 2 |f0| + |f-|))^2).
fn loehner_by_hand(f: Field, p: IntVect, dim: usize, noise: f64) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for d in 0..dim {
        let (a, b, c) = (f(step(p, d, -1)), f(p), f(step(p, d, 1)));
        num += (c - 2.0 * b + a) * (c - 2.0 * b + a);
        let t = (c - b).abs() + (b - a).abs() + noise * (c.abs() + 2.0 * b.abs() + a.abs());
        den += t * t;
    }
    if den > 0.0 {
        (num / den).sqrt()
    } else {
        0.0
    }
}

/// The valid boxes of the multi-D tests: away from the origin and of a different
/// extent on every axis, so that a stride taken from the wrong axis (or an offset
/// computed from the wrong corner) reads the wrong neighbour.
fn test_box(dim: usize) -> (IntVect, IntVect) {
    match dim {
        2 => ([2, -3, 0], [6, 0, 0]),
        3 => ([2, -3, 1], [6, 0, 3]),
        _ => unreachable!(),
    }
}

fn gradient(field: &str, threshold: f64) -> Criterion {
    Criterion::Gradient {
        field: field.into(),
        threshold,
    }
}

fn relative_gradient(field: &str, threshold: f64) -> Criterion {
    Criterion::RelativeGradient {
        field: field.into(),
        threshold,
    }
}

fn loehner(field: &str, threshold: f64, noise: f64) -> Criterion {
    Criterion::Loehner {
        field: field.into(),
        threshold,
        noise,
    }
}

/// A unit step across the face between cells m - 1 and m of one axis is seen by
/// every stencil along that axis, in 2-D and 3-D, and only there: the half
/// difference is 1/2 in exactly the two cells beside the face (tagged at threshold
/// 0.25, not at 0.5, the comparison being strict) and 0 along the other axes;
/// Löhner's estimator is 1 / (1 + noise) = 0.990 below the face and
/// 1 / sqrt((1 + 4 noise)^2 + (dim - 1) (4 noise)^2) = 0.96 above it (> 0.8), and 0
/// elsewhere (second difference 0).
#[test]
fn every_stencil_sees_a_step_along_each_axis_in_2d_and_3d() {
    for dim in [2, 3] {
        let (lo, hi) = test_box(dim);
        for axis in 0..dim {
            let m = lo[axis] + 2;
            let f = move |p: IntVect| if p[axis] >= m { 1.0 } else { 0.0 };
            let tp = TestPatch::new(dim, lo, hi, &[("rho", &f)]);
            let beside = tp.cells_where(|p| p[axis] == m - 1 || p[axis] == m);
            let what = format!("{dim}-D, step along axis {axis}");
            assert_eq!(tp.tagged(&gradient("rho", 0.25), 0.0), beside, "{what}: Gradient");
            assert!(tp.tagged(&gradient("rho", 0.5), 0.0).is_empty(), "{what}: strict");
            assert_eq!(tp.tagged(&loehner("rho", 0.8, 0.01), 0.0), beside, "{what}: Loehner");
            // |f| = 1 on the high side, where the relative gradient is 1/2; on the
            // low side f = 0 and any difference counts (|f| is floored, not 0/0).
            assert_eq!(
                tp.tagged(&relative_gradient("rho", 0.4), 0.0),
                beside,
                "{what}: RelativeGradient"
            );
            assert_eq!(
                tp.tagged(&relative_gradient("rho", 0.6), 0.0),
                tp.cells_where(|p| p[axis] == m - 1),
                "{what}: RelativeGradient above 1/2 only where f = 0"
            );
        }
    }
}

/// At the patch edges the stencils read the ghost cells: a field that is 1 only in
/// the ghost layer of one face (0 in the valid cells) tags exactly the valid cells
/// next to that face (half difference 1/2, Löhner 1 / (1 + noise)). The edge and
/// corner ghost cells, which an axis stencil never reads, hold 1e30: any stencil
/// reading them (a diagonal, or an offset wrapped to the next row) would tag more.
#[test]
fn stencils_read_the_face_ghost_cells_and_not_the_corners() {
    for dim in [2, 3] {
        let (lo, hi) = test_box(dim);
        for axis in 0..dim {
            for high in [false, true] {
                let face = if high { hi[axis] + 1 } else { lo[axis] - 1 };
                let f = move |p: IntVect| {
                    let outside = (0..dim).filter(|&d| p[d] < lo[d] || p[d] > hi[d]).count();
                    match outside {
                        0 => 0.0,
                        1 if p[axis] == face => 1.0,
                        1 => 0.0,
                        _ => 1e30,
                    }
                };
                let tp = TestPatch::new(dim, lo, hi, &[("rho", &f)]);
                let edge = if high { hi[axis] } else { lo[axis] };
                let next_to_face = tp.cells_where(|p| p[axis] == edge);
                let what = format!("{dim}-D, ghost face {} of axis {axis}", if high { "hi" } else { "lo" });
                assert_eq!(tp.tagged(&gradient("rho", 0.25), 0.0), next_to_face, "{what}: Gradient");
                assert_eq!(
                    tp.tagged(&relative_gradient("rho", 0.25), 0.0),
                    next_to_face,
                    "{what}: RelativeGradient"
                );
                assert_eq!(
                    tp.tagged(&loehner("rho", 0.8, 0.01), 0.0),
                    next_to_face,
                    "{what}: Loehner"
                );
            }
        }
    }
}

/// On an irregular field (a hash of the cell index, both signs, so that
/// RelativeGradient's |f| matters) every gradient criterion tags exactly the cells
/// its formula, evaluated by hand from the neighbours by index, puts above the
/// threshold, in 2-D and 3-D. The thresholds split the cells: both tagged and
/// untagged cells are asserted to exist, so the test cannot pass vacuously. The
/// criterion's field is the second of two, so its values must be found by name.
#[test]
fn gradient_criteria_match_their_formulas_on_an_irregular_field() {
    for dim in [2, 3] {
        let (lo, hi) = test_box(dim);
        let f = |p: IntVect| hash01(p) - 0.3;
        let tp = TestPatch::new(dim, lo, hi, &[("other", &|p| 7.0 * hash01(step(p, 0, 100))), ("q", &f)]);
        let n = tp.valid.num_cells() as usize;
        let cases: [(Criterion, &dyn Fn(IntVect) -> bool); 4] = [
            (gradient("q", 0.3), &|p| half_difference_by_hand(&f, p, dim) > 0.3),
            (relative_gradient("q", 1.0), &|p| {
                half_difference_by_hand(&f, p, dim) > 1.0 * f(p).abs()
            }),
            (loehner("q", 0.6, 0.01), &|p| loehner_by_hand(&f, p, dim, 0.01) > 0.6),
            (loehner("q", 0.9, 0.0), &|p| loehner_by_hand(&f, p, dim, 0.0) > 0.9),
        ];
        for (c, by_hand) in &cases {
            let want = tp.cells_where(by_hand);
            assert!(
                !want.is_empty() && want.len() < n,
                "{dim}-D {c:?}: {} of {n} tagged",
                want.len()
            );
            assert_eq!(tp.tagged(c, 0.0), want, "{dim}-D {c:?}");
        }
    }
}

/// RelativeGradient divides by |f(i)|, whatever the sign of f. On f = -(1 + j)^2
/// (j the index along y in 2-D, along z in 3-D) the half difference at index j is
/// ((j + 2)^2 - j^2) / 2 = 2 (j + 1) and |f| = (j + 1)^2: the ratio 2 / (j + 1) is
/// above 0.6 for j = 0, 1, 2 only (2, 1, 0.67; then 0.5, 0.4). Dividing by f
/// instead of |f| would tag every cell, dropping the |.| of the difference none.
#[test]
fn relative_gradient_uses_the_magnitude_of_a_negative_field() {
    for dim in [2, 3] {
        let axis = dim - 1;
        let f = move |p: IntVect| -((1 + p[axis]) as f64).powi(2);
        let hi = if dim == 2 { [3, 4, 0] } else { [3, 2, 4] };
        let tp = TestPatch::new(dim, [0, 0, 0], hi, &[("p", &f)]);
        assert_eq!(
            tp.tagged(&relative_gradient("p", 0.6), 0.0),
            tp.cells_where(|p| p[axis] <= 2),
            "{dim}-D"
        );
        // The absolute gradient 2 (j + 1) grows instead: above 5 for j >= 2.
        assert_eq!(
            tp.tagged(&gradient("p", 5.0), 0.0),
            tp.cells_where(|p| p[axis] >= 2),
            "{dim}-D"
        );
    }
}

/// Löhner's `noise` term: ripples of +-0.01 along y (2-D) or z (3-D) on a constant
/// 100. By hand, at a crest (f = 100.01 between two 99.99) the ripple axis gives
/// (f+ - 2 f0 + f-)^2 = 0.04^2 and (|f+ - f0| + |f0 - f-|)^2 = 0.04^2, the other axes
/// add 0 to both: E = 1 without noise, so every cell is tagged at 0.8. With noise 0.01 the
/// ripple axis's denominator is (0.04 + 0.01 x 400)^2 and each other axis adds
/// (0.01 x 400.04)^2: E = 0.04 / sqrt(4.04^2 + (dim - 1) 4.0004^2) = 0.00704 (2-D),
/// 0.00576 (3-D), and nothing is tagged. A real jump (100 to 200) stays tagged with
/// noise: E = 100 / sqrt(105^2 + (dim - 1) 4^2) = 0.951 (2-D) at the cell below it.
/// Thresholds a millionth either side of the by-hand E at the two cells pin the
/// formula itself (the weight of each term), not only its order of magnitude.
#[test]
fn loehner_noise_filters_ripples_on_a_large_constant() {
    for dim in [2, 3] {
        let axis = dim - 1;
        let (lo, hi) = test_box(dim);
        let ripple = move |p: IntVect| 100.0 + if p[axis].rem_euclid(2) == 0 { 0.01 } else { -0.01 };
        let tp = TestPatch::new(dim, lo, hi, &[("rho", &ripple)]);
        // Two cells by hand: a crest and a trough, the values written out.
        let crest = tp.cells_where(|p| p[axis].rem_euclid(2) == 0)[0];
        let trough = tp.cells_where(|p| p[axis].rem_euclid(2) == 1)[0];
        let others = (dim - 1) as f64;
        for (p, f0, f1) in [(crest, 100.01, 99.99), (trough, 99.99, 100.01)] {
            let num: f64 = (f1 - 2.0 * f0 + f1) * (f1 - 2.0 * f0 + f1);
            let jumps: f64 = (f1 - f0).abs() + (f0 - f1).abs();
            let e0 = (num / (jumps * jumps)).sqrt();
            let ripple_den: f64 = jumps + 0.01 * (f1.abs() + 2.0 * f0.abs() + f1.abs());
            let other_den: f64 = 0.01 * 4.0 * f0.abs();
            let e1 = (num / (ripple_den * ripple_den + others * other_den * other_den)).sqrt();
            assert!((e0 - 1.0).abs() < 1e-9, "{e0}");
            let want = if dim == 2 { 0.00704 } else { 0.00576 };
            assert!((e1 - want).abs() < 1e-5, "{dim}-D: {e1}");
            // The by-hand helper agrees with the values written out.
            assert!((loehner_by_hand(&ripple, p, dim, 0.0) - e0).abs() < 1e-12);
            assert!((loehner_by_hand(&ripple, p, dim, 0.01) - e1).abs() < 1e-12);
            // The criterion's own estimate at this cell is the one by hand: a
            // threshold a millionth below it tags the cell, one above does not.
            for (noise, e) in [(0.0, e0), (0.01, e1)] {
                let below = tp.tagged(&loehner("rho", e * (1.0 - 1e-6), noise), 0.0);
                let above = tp.tagged(&loehner("rho", e * (1.0 + 1e-6), noise), 0.0);
                assert!(
                    below.contains(&p) && !above.contains(&p),
                    "{dim}-D {p:?}, noise {noise}: E = {e}"
                );
            }
        }
        assert_eq!(
            tp.tagged(&loehner("rho", 0.8, 0.0), 0.0),
            tp.cells(),
            "{dim}-D, noise 0"
        );
        assert!(
            tp.tagged(&loehner("rho", 0.8, 0.01), 0.0).is_empty(),
            "{dim}-D, noise 0.01"
        );
        // The same estimator still finds a real jump through the noise filter.
        let m = lo[axis] + 2;
        let jump = move |p: IntVect| if p[axis] >= m { 200.0 } else { 100.0 };
        let tp = TestPatch::new(dim, lo, hi, &[("rho", &jump)]);
        let e = 100.0 / (105.0f64 * 105.0 + others * 16.0).sqrt();
        let below = tp.cells_where(|p| p[axis] == m - 1)[0];
        assert!((loehner_by_hand(&jump, below, dim, 0.01) - e).abs() < 1e-12);
        assert!(e > 0.8 && (dim == 3 || (e - 0.951).abs() < 1e-3), "{e}");
        let tagged = tp.tagged(&loehner("rho", 0.8, 0.01), 0.0);
        assert!(tagged.contains(&below), "{dim}-D: the jump is filtered out");
    }
}

/// Above and Below compare strictly: on f = i + 10 j + 100 k the cell holding the
/// value itself is tagged by neither, and the two tag complementary sets otherwise.
#[test]
fn above_and_below_are_strict_in_2d_and_3d() {
    for dim in [2, 3] {
        let (lo, hi) = test_box(dim);
        let f = |p: IntVect| (p[0] + 10 * p[1] + 100 * p[2]) as f64;
        let tp = TestPatch::new(dim, lo, hi, &[("e", &f)]);
        let value = f([4, -2, if dim == 3 { 2 } else { 0 }]);
        let above = Criterion::Above {
            field: "e".into(),
            value,
        };
        let below = Criterion::Below {
            field: "e".into(),
            value,
        };
        let (a, b) = (tp.tagged(&above, 0.0), tp.tagged(&below, 0.0));
        assert_eq!(a, tp.cells_where(|p| f(p) > value), "{dim}-D Above");
        assert_eq!(b, tp.cells_where(|p| f(p) < value), "{dim}-D Below");
        assert_eq!(
            a.len() + b.len() + 1,
            tp.cells().len(),
            "{dim}-D: one cell equals the value"
        );
        assert!(!a.is_empty() && !b.is_empty());
    }
}

/// Region tags the cells whose centre prob_lo + (i + 1/2) dx lies in [lo, hi],
/// bounds included, on each axis of the problem. With prob_lo (-1, 2, 0.5) and dx
/// (0.25, 0.5, 0.125) the centres are x = -0.625 + 0.25 (i - 1), y = 2.25 + 0.5 j,
/// z = 0.8125 + 0.125 (k - 2) (all exact in binary): the box x in [-0.375, 0.2],
/// y in [2.5, 3.25], z in [1.0, 1.3125] holds i = 2..=4 (lo on the centre of i = 2),
/// j = 1..=2 (hi on the centre of j = 2) and k = 4..=6 (hi on the centre of k = 6).
#[test]
fn regions_select_cell_centres_in_2d_and_3d() {
    for dim in [2, 3] {
        let lo = [1, 0, if dim == 3 { 2 } else { 0 }];
        let hi = [6, 3, if dim == 3 { 7 } else { 0 }];
        let mut tp = TestPatch::new(dim, lo, hi, &[]);
        tp.geom.dx = [0.25, 0.5, 0.125];
        tp.geom.prob_lo = [-1.0, 2.0, 0.5];
        let region = Criterion::Region {
            lo: vec![-0.375, 2.5, 1.0][..dim].to_vec(),
            hi: vec![0.2, 3.25, 1.3125][..dim].to_vec(),
        };
        let want = tp.cells_where(|p| {
            (2..=4).contains(&p[0]) && (1..=2).contains(&p[1]) && (dim == 2 || (4..=6).contains(&p[2]))
        });
        assert_eq!(want.len(), if dim == 2 { 6 } else { 18 });
        assert_eq!(tp.tagged(&region, 0.0), want, "{dim}-D");
        // Fewer bounds than axes (a deck written for fewer dimensions) is an error
        // naming the cause, not an index out of bounds.
        let short = Criterion::Region {
            lo: vec![0.0; dim - 1],
            hi: vec![1.0; dim],
        };
        let err = tp.evaluate_with(&short, 0.0, &|_, _| None).unwrap_err();
        assert!(err.contains("bound per axis"), "{err}");
    }
}

/// TimeWindow tags every cell for start <= t <= end, both edges included, and no
/// cell just outside (t one ulp-scale step before start or after end).
#[test]
fn time_window_includes_its_edges() {
    let (lo, hi) = test_box(2);
    let tp = TestPatch::new(2, lo, hi, &[]);
    let window = Criterion::TimeWindow { start: 0.25, end: 0.5 };
    for (t, inside) in [
        (0.0, false),
        (0.25 - 1e-12, false),
        (0.25, true),
        (0.375, true),
        (0.5, true),
        (0.5 + 1e-12, false),
        (1.0, false),
    ] {
        let want = if inside { tp.cells() } else { Vec::new() };
        assert_eq!(tp.tagged(&window, t), want, "t = {t}");
    }
}

/// Any tags the union and All the intersection of their criteria's tags, cell by
/// cell, nested too; a time window inside All switches another criterion on and
/// off; a physics-module criterion passes through; an error inside a combination
/// (an unknown field, an unknown physics criterion) is reported, not skipped.
#[test]
fn any_and_all_combine_cell_by_cell() {
    let (lo, hi) = test_box(3);
    let f = |p: IntVect| (p[0] + p[1] + p[2]) as f64;
    let mut tp = TestPatch::new(3, lo, hi, &[("s", &f)]);
    tp.geom.dx = [1.0; 3];
    // Cell centres are i + 1/2: x in [3, 5] holds i = 3, 4.
    let region = Criterion::Region {
        lo: vec![3.0, -10.0, -10.0],
        hi: vec![5.0, 10.0, 10.0],
    };
    let above = Criterion::Above {
        field: "s".into(),
        value: 3.5,
    };
    let in_region = |p: IntVect| (3..=4).contains(&p[0]);
    let is_above = |p: IntVect| f(p) > 3.5;
    let both = tp.cells_where(|p| in_region(p) && is_above(p));
    let either = tp.cells_where(|p| in_region(p) || is_above(p));
    // Neither set contains the other, so union and intersection differ from both.
    assert!(!both.is_empty() && both.len() < tp.cells_where(in_region).len());
    assert!(both.len() < tp.cells_where(is_above).len() && either.len() < tp.cells().len());
    let all = Criterion::All(vec![region.clone(), above.clone()]);
    let any = Criterion::Any(vec![region.clone(), above.clone()]);
    assert_eq!(tp.tagged(&all, 0.0), both, "All");
    assert_eq!(tp.tagged(&any, 0.0), either, "Any");
    let window = Criterion::TimeWindow { start: 1.0, end: 2.0 };
    let late = Criterion::All(vec![window.clone(), above.clone()]);
    assert!(tp.tagged(&late, 0.5).is_empty(), "before the window");
    assert_eq!(tp.tagged(&late, 1.5), tp.cells_where(is_above), "in the window");
    let nested = Criterion::Any(vec![all.clone(), Criterion::All(vec![window, region.clone()])]);
    assert_eq!(tp.tagged(&nested, 0.5), both, "nested, before the window");
    assert_eq!(
        tp.tagged(&nested, 1.5),
        tp.cells_where(in_region),
        "nested, in the window"
    );
    // A physics criterion: the module's flags (here every third cell) pass through.
    let n = tp.cells().len();
    let thirds: Vec<bool> = (0..n).map(|i| i % 3 == 0).collect();
    let module = |name: &str, threshold: f64| (name == "shock" && threshold == 0.1).then(|| thirds.clone());
    let shock = Criterion::Physics {
        name: "shock".into(),
        threshold: 0.1,
    };
    let flags = tp
        .evaluate_with(&Criterion::All(vec![shock.clone(), region.clone()]), 0.0, &module)
        .unwrap();
    let want: Vec<bool> = tp
        .cells()
        .iter()
        .zip(&thirds)
        .map(|(&p, &t)| t && in_region(p))
        .collect();
    assert_eq!(flags, want, "All with a physics criterion");
    let unknown = Criterion::Physics {
        name: "nope".into(),
        threshold: 0.1,
    };
    let broken = Criterion::Any(vec![shock, unknown]);
    assert!(tp.evaluate_with(&broken, 0.0, &module).is_err());
    let broken = Criterion::All(vec![above, gradient("nope", 1.0)]);
    assert!(tp.evaluate_with(&broken, 0.0, &module).is_err());
}
