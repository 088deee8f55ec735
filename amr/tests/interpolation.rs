//! Coarse-fine transfer operators (`amr::interpolate`): conservation, exactness on linear
//! data, monotonicity at jumps, the shared limiter, piecewise-constant copies,
//! restriction, time interpolation and the order of accuracy of prolongation.
//!
//! Each test states its tolerance; the measured worst cases are printed (run with
//! `--nocapture` to see them).

use amr::component::{ComponentInfo, Interpolation};
use amr::geometry::{IndexBox, IntVect};
use amr::interpolate::{interpolate_in_time, prolong, restrict};
use amr::patch::Patch;
use std::f64::consts::PI;

/// The box of `n` cells from 0 on each used axis.
fn cube(dim: usize, n: i64) -> IndexBox {
    IndexBox::new([0; 3], std::array::from_fn(|d| if d < dim { n - 1 } else { 0 }))
}

/// `g` on the used axes, 0 on the others.
fn gvec(dim: usize, g: i64) -> IntVect {
    std::array::from_fn(|d| if d < dim { g } else { 0 })
}

fn piecewise_constant(name: &str) -> ComponentInfo {
    ComponentInfo {
        interpolation: Interpolation::PiecewiseConstant,
        ..ComponentInfo::pointwise_scalar(name)
    }
}

/// Centre of cell `p` for cell width `h` (unused axes at 0).
fn centre(p: IntVect, h: f64, dim: usize) -> [f64; 3] {
    std::array::from_fn(|d| if d < dim { (p[d] as f64 + 0.5) * h } else { 0.0 })
}

/// Sets component `c` on the whole grown box of `patch` to `f(cell)`.
fn fill(patch: &mut Patch, c: usize, f: impl Fn(IntVect) -> f64) {
    for p in patch.grown().cells() {
        patch.set(c, p, f(p));
    }
}

/// The coarse cell containing fine cell `p`.
fn parent(p: IntVect, ratio: i64, dim: usize) -> IntVect {
    std::array::from_fn(|d| if d < dim { p[d].div_euclid(ratio) } else { p[d] })
}

/// A small deterministic generator (64-bit LCG, Knuth's MMIX constants), values in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Every cell of `b` grown by one on the used axes: the 3^dim neighbourhood.
fn neighbourhood(p: IntVect, dim: usize) -> IndexBox {
    IndexBox::new(p, p).grow(gvec(dim, 1))
}

/// A four-component state: three ConservativeLinear components and one piecewise
/// constant.
fn euler_like() -> Vec<ComponentInfo> {
    vec![
        ComponentInfo::conserved_scalar("density"),
        ComponentInfo::conserved_vector_component("momentum_x", 0),
        ComponentInfo::conserved_scalar("total_energy"),
        piecewise_constant("phase"),
    ]
}

/// Coarse data on the unit cube with `n` cells per axis: smooth, or with a jump
/// oblique to the grid plus noise.
fn coarse_state(dim: usize, n: i64, discontinuous: bool, seed: u64) -> Patch {
    let valid = cube(dim, n);
    let mut coarse = Patch::new(valid, gvec(dim, 1), 4);
    let h = 1.0 / n as f64;
    let mut rng = Lcg(seed);
    let noise: Vec<f64> = (0..coarse.grown().num_cells() * 3).map(|_| rng.next()).collect();
    let g = coarse.grown();
    for p in g.cells() {
        let x = centre(p, h, dim);
        let smooth = (2.0 * PI * x[0]).sin() * (2.0 * PI * x[1] + 0.4).cos() * (2.0 * PI * x[2] + 0.1).cos();
        let o = 3 * g.offset(p);
        let (rho, u, e) = if discontinuous {
            let jump = if x[0] + 0.3 * x[1] - 0.2 * x[2] > 0.45 {
                7.0
            } else {
                0.0
            };
            (
                1.0 + jump + 0.5 * noise[o],
                smooth - 3.0 * noise[o + 1],
                2.5 + jump * noise[o + 2],
            )
        } else {
            (2.0 + smooth, 0.5 * smooth - 0.2, 3.0 + 0.5 * smooth * smooth)
        };
        coarse.set(0, p, rho);
        coarse.set(1, p, rho * u);
        coarse.set(2, p, e);
        coarse.set(3, p, if x[1] > 0.5 { 1.0 / 3.0 } else { -0.1 });
    }
    coarse
}

/// restrict(prolong(c)) == c to 1e-14 relative to each component's largest magnitude,
/// in 1-, 2- and 3-D, ratios 2 and 4, smooth and discontinuous data.
#[test]
fn prolongation_conserves() {
    let comps = euler_like();
    let mut worst: f64 = 0.0;
    for dim in 1..=3 {
        for ratio in [2, 4] {
            for discontinuous in [false, true] {
                let n = [16, 8, 4][dim - 1];
                let coarse = coarse_state(dim, n, discontinuous, 7 + dim as u64);
                let valid = coarse.valid;
                let fine_valid = valid.refine(ratio, dim);
                let mut fine = Patch::new(fine_valid, gvec(dim, 2), comps.len());
                prolong(&coarse, &mut fine, &fine_valid, ratio, dim, &comps);
                let mut back = Patch::new(valid, gvec(dim, 1), comps.len());
                restrict(&fine, &mut back, &valid, ratio, dim);
                for c in 0..comps.len() {
                    let scale = valid.cells().map(|p| coarse.get(c, p).abs()).fold(0.0, f64::max);
                    for p in valid.cells() {
                        let e = (back.get(c, p) - coarse.get(c, p)).abs() / scale;
                        worst = worst.max(e);
                        assert!(
                            e <= 1e-14,
                            "dim {dim} ratio {ratio} discontinuous {discontinuous} comp {c} cell {p:?}: {e:e}"
                        );
                    }
                }
            }
        }
    }
    eprintln!("conservation: worst relative error {worst:e} (tolerance 1e-14)");
}

/// Linear data are reproduced exactly (no limiting is active for them): every fine value
/// equals the linear function at the fine cell centre to 1e-14 relative to the data's
/// magnitude.
#[test]
fn prolongation_reproduces_linear_data() {
    let comps = vec![
        ComponentInfo::conserved_scalar("a"),
        ComponentInfo::conserved_scalar("b"),
    ];
    let lin = |c: usize, x: [f64; 3]| {
        if c == 0 {
            1.5 + 0.7 * x[0] - 0.4 * x[1] + 0.25 * x[2]
        } else {
            -3.0 - 2.0 * x[0] + 0.9 * x[1] + 1.3 * x[2]
        }
    };
    let mut worst: f64 = 0.0;
    for dim in 1..=3 {
        for ratio in [2, 4] {
            let valid = cube(dim, 6);
            let mut coarse = Patch::new(valid, gvec(dim, 1), 2);
            for c in 0..2 {
                fill(&mut coarse, c, |p| lin(c, centre(p, 1.0, dim)));
            }
            let fine_valid = valid.refine(ratio, dim);
            let mut fine = Patch::new(fine_valid, [0; 3], 2);
            prolong(&coarse, &mut fine, &fine_valid, ratio, dim, &comps);
            for c in 0..2 {
                for p in fine_valid.cells() {
                    let exact = lin(c, centre(p, 1.0 / ratio as f64, dim));
                    let e = (fine.get(c, p) - exact).abs() / 10.0;
                    worst = worst.max(e);
                    assert!(e <= 1e-14, "dim {dim} ratio {ratio} comp {c} cell {p:?}: {e:e}");
                }
            }
        }
    }
    eprintln!("linear data: worst error {worst:e} relative to 10 (tolerance 1e-14)");
}

/// No new extrema: every fine value lies within the range of its coarse cell's 3^dim
/// neighbourhood (to 1e-14 of the data range). In 1-D for arbitrary (random, jumpy)
/// data; in 2-D and 3-D for sums of random one-axis profiles with jumps (planar fronts
/// are the case the per-axis limiter guarantees, see the module documentation); and a
/// two-valued oblique step in 2-D, which must come out two-valued.
#[test]
fn prolongation_creates_no_new_extrema() {
    let comps = vec![ComponentInfo::conserved_scalar("q")];
    let mut rng = Lcg(12345);
    for dim in 1..=3 {
        for ratio in [2, 4] {
            let n = [32, 10, 5][dim - 1];
            let valid = cube(dim, n);
            let mut coarse = Patch::new(valid, gvec(dim, 1), 1);
            let g = coarse.grown();
            if dim == 1 {
                let vals: Vec<f64> = (0..g.num_cells())
                    .map(|i| if i % 7 < 3 { 10.0 } else { 0.0 } + rng.next())
                    .collect();
                fill(&mut coarse, 0, |p| vals[g.offset(p)]);
            } else {
                let prof: Vec<Vec<f64>> = (0..dim)
                    .map(|_| {
                        (0..n + 2)
                            .map(|i| if i > n / 2 { 5.0 } else { 0.0 } + rng.next())
                            .collect()
                    })
                    .collect();
                fill(&mut coarse, 0, |p| (0..dim).map(|d| prof[d][(p[d] + 1) as usize]).sum());
            }
            let fine_valid = valid.refine(ratio, dim);
            let mut fine = Patch::new(fine_valid, [0; 3], 1);
            prolong(&coarse, &mut fine, &fine_valid, ratio, dim, &comps);
            for p in fine_valid.cells() {
                let nb = neighbourhood(parent(p, ratio, dim), dim);
                let lo = nb.cells().map(|q| coarse.get(0, q)).fold(f64::INFINITY, f64::min);
                let hi = nb.cells().map(|q| coarse.get(0, q)).fold(f64::NEG_INFINITY, f64::max);
                let v = fine.get(0, p);
                let tol = 1e-14 * 20.0;
                assert!(
                    v >= lo - tol && v <= hi + tol,
                    "dim {dim} ratio {ratio} cell {p:?}: {v} not in [{lo}, {hi}]"
                );
            }
        }
    }

    // Oblique two-valued step: every slope is limited to zero at the step.
    let dim = 2;
    let valid = cube(dim, 12);
    let mut coarse = Patch::new(valid, gvec(dim, 1), 1);
    fill(&mut coarse, 0, |p| if p[0] + 2 * p[1] > 14 { 1.0 } else { 0.0 });
    let fine_valid = valid.refine(4, dim);
    let mut fine = Patch::new(fine_valid, [0; 3], 1);
    prolong(&coarse, &mut fine, &fine_valid, 4, dim, &comps);
    for p in fine_valid.cells() {
        let v = fine.get(0, p);
        assert!(v == 0.0 || v == 1.0, "oblique step: {v} at {p:?}");
    }
}

/// One limiter for all ConservativeLinear components of a cell. 1-D, coarse cells 0..7:
/// density 1, 1, 1, 2, 7, 7, ... limits cell 3 to alpha = min(2*1, 2*5, 3)/3 = 2/3 and
/// cells 2 and 4 to 0; the smooth momentum 2 + 0.1 i must take exactly these factors
/// (fine = u + alpha 0.1 xi), and a piecewise-constant component with a jump at cell 6
/// must not limit anything. Tolerance 1e-14 absolute (values O(1)).
#[test]
fn limiter_is_shared_by_components() {
    let comps = vec![
        ComponentInfo::conserved_scalar("density"),
        ComponentInfo::conserved_vector_component("momentum_x", 0),
        piecewise_constant("tracer"),
    ];
    let valid = cube(1, 8);
    let mut coarse = Patch::new(valid, [1, 0, 0], 3);
    fill(&mut coarse, 0, |p| match p[0] {
        i if i <= 2 => 1.0,
        3 => 2.0,
        _ => 7.0,
    });
    fill(&mut coarse, 1, |p| 2.0 + 0.1 * p[0] as f64);
    fill(&mut coarse, 2, |p| if p[0] >= 6 { 100.0 } else { 0.0 });
    for ratio in [2, 4] {
        let fine_valid = valid.refine(ratio, 1);
        let mut fine = Patch::new(fine_valid, [0; 3], 3);
        prolong(&coarse, &mut fine, &fine_valid, ratio, 1, &comps);
        for p in fine_valid.cells() {
            let ic = p[0].div_euclid(ratio);
            let xi = (p[0] - ic * ratio) as f64 / ratio as f64 + 0.5 / ratio as f64 - 0.5;
            let alpha = match ic {
                2 | 4 => 0.0,
                3 => 2.0 / 3.0,
                _ => 1.0,
            };
            let mom = 2.0 + 0.1 * ic as f64 + alpha * 0.1 * xi;
            assert!(
                (fine.get(1, p) - mom).abs() <= 1e-14,
                "ratio {ratio} cell {p:?}: momentum {}",
                fine.get(1, p)
            );
            let dens = coarse.get(0, [ic, 0, 0]) + if ic == 3 { 2.0 * xi } else { 0.0 };
            assert!(
                (fine.get(0, p) - dens).abs() <= 1e-14,
                "ratio {ratio} cell {p:?}: density {}",
                fine.get(0, p)
            );
            assert_eq!(fine.get(2, p), coarse.get(2, [ic, 0, 0]));
        }
    }
}

/// Limiter groups: two materials' densities, the first with the jump of
/// `limiter_is_shared_by_components` (cells 2 to 4 limited), the second smooth, each
/// with a smooth partial density `2 + 0.1 i` in its own group. The first material's
/// partial takes the jump's factors, the second's keeps its full slope (exact linear
/// data), and so does the smooth material's density. With all four in one group, the
/// smooth ones would be flattened too (checked). Tolerance 1e-14 absolute.
#[test]
fn limiter_groups_limit_apart() {
    let in_group = |name: &str, group: usize| ComponentInfo {
        interpolation: Interpolation::ConservativeLinear { group },
        ..ComponentInfo::conserved_scalar(name)
    };
    let grouped = vec![
        in_group("rho_a", 0),
        in_group("partial_a", 0),
        in_group("rho_b", 7),
        in_group("partial_b", 7),
    ];
    let shared: Vec<ComponentInfo> = grouped.iter().map(|c| in_group(&c.name, 0)).collect();
    let valid = cube(1, 8);
    let mut coarse = Patch::new(valid, [1, 0, 0], 4);
    fill(&mut coarse, 0, |p| match p[0] {
        i if i <= 2 => 1.0,
        3 => 2.0,
        _ => 7.0,
    });
    for c in 1..4 {
        fill(&mut coarse, c, |p| 2.0 + 0.1 * p[0] as f64);
    }
    let ratio = 2;
    let fine_valid = valid.refine(ratio, 1);
    for (comps, smooth_kept) in [(&grouped, true), (&shared, false)] {
        let mut fine = Patch::new(fine_valid, [0; 3], 4);
        prolong(&coarse, &mut fine, &fine_valid, ratio, 1, comps);
        let mut flattened = 0;
        for p in fine_valid.cells() {
            let ic = p[0].div_euclid(ratio);
            let xi = (p[0] - ic * ratio) as f64 / ratio as f64 + 0.5 / ratio as f64 - 0.5;
            let alpha = match ic {
                2 | 4 => 0.0,
                3 => 2.0 / 3.0,
                _ => 1.0,
            };
            let linear = 2.0 + 0.1 * (ic as f64 + xi);
            let limited = 2.0 + 0.1 * ic as f64 + alpha * 0.1 * xi;
            assert!((fine.get(1, p) - limited).abs() <= 1e-14, "cell {p:?}: partial_a");
            for c in 2..4 {
                let want = if smooth_kept { linear } else { limited };
                assert!((fine.get(c, p) - want).abs() <= 1e-14, "cell {p:?}: component {c}");
                flattened += usize::from((fine.get(c, p) - linear).abs() > 1e-3);
            }
        }
        assert_eq!(flattened > 0, !smooth_kept, "{flattened} flattened values");
    }
}

/// Limiter noise: a group of a momentum oscillating at 1e-9 of either sign, unevenly (a resting
/// material's noise, an extremum at every cell) and a linear energy `2 + 0.1 i`.
/// Without noise the momentum zeroes the group's factor and the energy is prolonged
/// piecewise constant; with a limiter noise of 1e-6 on the momentum the energy keeps
/// its full slope (exact linear data, 1e-14) while the momentum stays within its noise.
/// An energy that truly has an extremum is still limited.
#[test]
fn limiter_noise_keeps_a_noisy_component_from_flattening_its_group() {
    let noisy = |noise: f64| {
        vec![
            ComponentInfo {
                limiter_noise: noise,
                ..ComponentInfo::conserved_vector_component("momentum", 0)
            },
            ComponentInfo::conserved_scalar("energy"),
        ]
    };
    let valid = cube(1, 8);
    let mut coarse = Patch::new(valid, [1, 0, 0], 2);
    let sign = |i: i64| if i.rem_euclid(2) == 0 { 1.0 } else { -1.0 };
    fill(&mut coarse, 0, |p| sign(p[0]) * 1e-9 * (1.0 + 0.1 * p[0] as f64));
    fill(&mut coarse, 1, |p| 2.0 + 0.1 * p[0] as f64);
    let ratio = 2;
    let fine_valid = valid.refine(ratio, 1);
    for (noise, kept) in [(0.0, false), (1e-6, true)] {
        let mut fine = Patch::new(fine_valid, [0; 3], 2);
        prolong(&coarse, &mut fine, &fine_valid, ratio, 1, &noisy(noise));
        for p in fine_valid.cells() {
            let ic = p[0].div_euclid(ratio);
            let xi = (p[0] - ic * ratio) as f64 / ratio as f64 + 0.5 / ratio as f64 - 0.5;
            let want = 2.0 + 0.1 * ic as f64 + if kept { 0.1 * xi } else { 0.0 };
            assert!(
                (fine.get(1, p) - want).abs() <= 1e-14,
                "noise {noise}, cell {p:?}: {}",
                fine.get(1, p)
            );
            assert!(
                fine.get(0, p).abs() <= 2e-9,
                "noise {noise}, cell {p:?}: momentum {}",
                fine.get(0, p)
            );
        }
    }
    // A real extremum of the energy (a peak at cell 4) still zeroes the slope there.
    fill(&mut coarse, 1, |p| 2.0 - 0.1 * (p[0] - 4).abs() as f64);
    let mut fine = Patch::new(fine_valid, [0; 3], 2);
    prolong(&coarse, &mut fine, &fine_valid, ratio, 1, &noisy(1e-6));
    for p in fine_valid.cells().filter(|p| p[0].div_euclid(ratio) == 4) {
        assert_eq!(fine.get(1, p), 2.0, "cell {p:?}");
    }
}

/// UnlimitedLinear takes the central differences unlimited: across an extremum (the
/// kink of |x - 0.5|, a level set's distance) and a jump alike, every fine value is
/// `u + dc xi`, and the fine cells average back to the coarse value to round-off. A
/// limited component at the same kink gets a zero slope there.
#[test]
fn unlimited_linear_keeps_central_slopes() {
    let comps = vec![
        ComponentInfo {
            interpolation: Interpolation::UnlimitedLinear,
            ..ComponentInfo::pointwise_scalar("distance")
        },
        ComponentInfo::conserved_scalar("limited"),
    ];
    let valid = cube(1, 8);
    let mut coarse = Patch::new(valid, [1, 0, 0], 2);
    let distance = |i: i64| ((i as f64 + 0.5) / 8.0 - 0.45).abs() + if i >= 6 { 1.0 } else { 0.0 };
    fill(&mut coarse, 0, |p| distance(p[0]));
    fill(&mut coarse, 1, |p| distance(p[0]));
    for ratio in [2, 4] {
        let fine_valid = valid.refine(ratio, 1);
        let mut fine = Patch::new(fine_valid, [0; 3], 2);
        prolong(&coarse, &mut fine, &fine_valid, ratio, 1, &comps);
        for ic in 0..8 {
            let dc = 0.5 * (distance(ic + 1) - distance(ic - 1));
            let mut sum = 0.0;
            for m in 0..ratio {
                let p = [ic * ratio + m, 0, 0];
                let xi = (2 * m + 1 - ratio) as f64 / (2 * ratio) as f64;
                let want = distance(ic) + dc * xi;
                assert!((fine.get(0, p) - want).abs() <= 1e-15, "ratio {ratio}, cell {p:?}");
                sum += fine.get(0, p);
            }
            assert!(
                (sum / ratio as f64 - distance(ic)).abs() <= 1e-15,
                "ratio {ratio}, coarse cell {ic}"
            );
        }
        // Coarse cell 3 holds the minimum of the distance: the MC limiter zeroes its slope.
        let at_minimum = [3 * ratio, 0, 0];
        assert_eq!(fine.get(1, at_minimum), distance(3));
        assert_ne!(fine.get(0, at_minimum), distance(3));
    }
}

/// The shared factor is per axis: in 2-D a density jump normal to x zeroes the x-slope
/// of the smooth momentum next to the jump but leaves its y-slope alone. Tolerance 1e-14.
#[test]
fn shared_limiter_is_per_axis() {
    let comps = vec![
        ComponentInfo::conserved_scalar("density"),
        ComponentInfo::conserved_vector_component("momentum_y", 1),
    ];
    let dim = 2;
    let valid = cube(dim, 8);
    let mut coarse = Patch::new(valid, gvec(dim, 1), 2);
    fill(&mut coarse, 0, |p| if p[0] >= 4 { 5.0 } else { 1.0 });
    fill(&mut coarse, 1, |p| 1.0 + 0.1 * p[0] as f64 + 0.2 * p[1] as f64);
    let ratio = 2;
    let fine_valid = valid.refine(ratio, dim);
    let mut fine = Patch::new(fine_valid, [0; 3], 2);
    prolong(&coarse, &mut fine, &fine_valid, ratio, dim, &comps);
    for p in fine_valid.cells() {
        let pc = parent(p, ratio, dim);
        let xi = |d: usize| if p[d] - pc[d] * ratio == 0 { -0.25 } else { 0.25 };
        let ax = if pc[0] == 3 || pc[0] == 4 { 0.0 } else { 1.0 };
        let expected = coarse.get(1, pc) + ax * 0.1 * xi(0) + 0.2 * xi(1);
        assert!(
            (fine.get(1, p) - expected).abs() <= 1e-14,
            "cell {p:?}: {} vs {expected}",
            fine.get(1, p)
        );
    }
}

/// PiecewiseConstant components copy the coarse value bit for bit (signed zeros too),
/// need no coarse neighbours (the coarse patch here has no ghost cells), and cells
/// outside the fine region are left alone.
#[test]
fn piecewise_constant_copies() {
    let comps = vec![piecewise_constant("a"), piecewise_constant("b")];
    let mut rng = Lcg(99);
    for dim in 1..=3 {
        for ratio in [2, 4] {
            let valid = cube(dim, 4);
            let mut coarse = Patch::new(valid, [0; 3], 2);
            for c in 0..2 {
                let vals: Vec<f64> = (0..valid.num_cells()).map(|_| rng.next() * 1e3 - 500.0).collect();
                fill(&mut coarse, c, |p| {
                    if p == [1, 0, 0] {
                        -0.0
                    } else {
                        vals[valid.offset(p)]
                    }
                });
            }
            let fine_valid = valid.refine(ratio, dim);
            let mut fine = Patch::new(fine_valid, [0; 3], 2);
            fine.data.fill(12345.0);
            // Not aligned with coarse cells: starts one fine cell in.
            let region = IndexBox::new(gvec(dim, 1), fine_valid.hi);
            prolong(&coarse, &mut fine, &region, ratio, dim, &comps);
            for c in 0..2 {
                for p in fine_valid.cells() {
                    let v = fine.get(c, p);
                    if region.contains(p) {
                        assert_eq!(
                            v.to_bits(),
                            coarse.get(c, parent(p, ratio, dim)).to_bits(),
                            "cell {p:?}"
                        );
                    } else {
                        assert_eq!(v, 12345.0, "cell {p:?} outside the region was written");
                    }
                }
            }
        }
    }
}

/// A fine region not aligned with coarse cells (the ghost shell of width 3 of a fine
/// patch, ratio 2) gets bit for bit the values of prolonging the whole area: each fine
/// cell depends only on its coarse cell.
#[test]
fn unaligned_region_matches_full_prolongation() {
    let comps = euler_like();
    for dim in 1..=3 {
        let ratio = 2;
        let coarse = coarse_state(dim, 8, true, 3);
        let all = coarse.valid.refine(ratio, dim);
        let mut reference = Patch::new(all, [0; 3], comps.len());
        prolong(&coarse, &mut reference, &all, ratio, dim, &comps);
        let inner = IndexBox::new(gvec(dim, 5), std::array::from_fn(|d| if d < dim { 10 } else { 0 }));
        let mut fine = Patch::new(inner, gvec(dim, 3), comps.len());
        let grown = fine.grown();
        prolong(&coarse, &mut fine, &grown, ratio, dim, &comps);
        for c in 0..comps.len() {
            for p in grown.cells() {
                assert_eq!(
                    fine.get(c, p).to_bits(),
                    reference.get(c, p).to_bits(),
                    "dim {dim} comp {c} {p:?}"
                );
            }
        }
    }
}

/// Restriction of a constant gives the constant bit for bit (pairwise sums of a
/// power-of-two count of equal terms are exact), including awkward values; cells
/// outside the coarse region are untouched.
#[test]
fn restriction_of_constant_is_exact() {
    let values = [
        1.0 / 3.0,
        -7.3e-5,
        1.0 + f64::EPSILON,
        0.1,
        1e300,
        5e-324,
        -0.0,
        123456.789,
    ];
    for dim in 1..=3 {
        for ratio in [2, 4] {
            let cvalid = cube(dim, 4);
            let fvalid = cvalid.refine(ratio, dim);
            let mut fine = Patch::new(fvalid, gvec(dim, 1), values.len());
            for (c, &v) in values.iter().enumerate() {
                fill(&mut fine, c, |_| v);
            }
            let mut coarse = Patch::new(cvalid, gvec(dim, 1), values.len());
            coarse.data.fill(7.0);
            let region = IndexBox::new([0; 3], std::array::from_fn(|d| if d < dim { 2 } else { 0 }));
            restrict(&fine, &mut coarse, &region, ratio, dim);
            for (c, &v) in values.iter().enumerate() {
                for p in coarse.grown().cells() {
                    let expected = if region.contains(p) { v } else { 7.0 };
                    assert_eq!(
                        coarse.get(c, p).to_bits(),
                        expected.to_bits(),
                        "dim {dim} ratio {ratio} value {v}"
                    );
                }
            }
        }
    }
}

/// Restriction is the volume average: on linear data it returns the coarse-centre value
/// (to 1e-14 relative to the data's magnitude).
#[test]
fn restriction_averages() {
    for dim in 1..=3 {
        for ratio in [2, 4] {
            let cvalid = cube(dim, 3);
            let fvalid = cvalid.refine(ratio, dim);
            let lin = |x: [f64; 3]| 2.0 + 0.3 * x[0] - 1.1 * x[1] + 0.6 * x[2];
            let mut fine = Patch::new(fvalid, [0; 3], 1);
            fill(&mut fine, 0, |p| lin(centre(p, 1.0 / ratio as f64, dim)));
            let mut coarse = Patch::new(cvalid, [0; 3], 1);
            restrict(&fine, &mut coarse, &cvalid, ratio, dim);
            for p in cvalid.cells() {
                let e = (coarse.get(0, p) - lin(centre(p, 1.0, dim))).abs() / 5.0;
                assert!(e <= 1e-14, "dim {dim} ratio {ratio} {p:?}: {e:e}");
            }
        }
    }
}

/// Time interpolation: bit for bit `a` at `ta` and `b` at `tb` (signed zero included),
/// linear in between (to 1e-15 relative to |a| + |b|), only the region written.
#[test]
fn time_interpolation_is_exact_at_ends_and_linear() {
    let valid = cube(2, 6);
    let ghost = gvec(2, 2);
    let mut a = Patch::new(valid, ghost, 2);
    let mut b = Patch::new(valid, ghost, 2);
    let mut rng = Lcg(5);
    for v in a.data.iter_mut() {
        *v = rng.next() * 10.0 - 3.0;
    }
    for v in b.data.iter_mut() {
        *v = rng.next() * 1e-3 + 4.0;
    }
    a.set(0, [0, 0, 0], -0.0);
    b.set(0, [0, 0, 0], 1.0);
    a.set(1, [1, 0, 0], 1.0);
    b.set(1, [1, 0, 0], -0.0);
    let (ta, tb) = (0.1, 0.1 + 0.3);
    let region = IndexBox::new([-2, -1, 0], [6, 7, 0]);
    let mut out = Patch::new(valid, ghost, 2);
    let sentinel = -99.0;

    for (t, src) in [(ta, &a), (tb, &b)] {
        out.data.fill(sentinel);
        interpolate_in_time(&a, ta, &b, tb, t, &region, &mut out);
        for c in 0..2 {
            for p in out.grown().cells() {
                let expected = if region.contains(p) { src.get(c, p) } else { sentinel };
                assert_eq!(out.get(c, p).to_bits(), expected.to_bits(), "t = {t}, cell {p:?}");
            }
        }
    }

    let mut worst: f64 = 0.0;
    for frac in [0.25, 0.5, 0.8] {
        let t = ta + frac * (tb - ta);
        out.data.fill(sentinel);
        interpolate_in_time(&a, ta, &b, tb, t, &region, &mut out);
        for c in 0..2 {
            for p in out.grown().cells() {
                let v = out.get(c, p);
                if region.contains(p) {
                    let (x0, x1) = (a.get(c, p), b.get(c, p));
                    let e = (v - (x0 + frac * (x1 - x0))).abs() / (x0.abs() + x1.abs());
                    worst = worst.max(e);
                    assert!(e <= 1e-15, "t = {t}, cell {p:?}: {e:e}");
                } else {
                    assert_eq!(v, sentinel);
                }
            }
        }
    }
    eprintln!("time interpolation: worst relative deviation from linear {worst:e} (tolerance 1e-15)");
}

/// Cell average over [lo, lo + h] of sin(2 pi x + phase).
fn avg_sin(lo: f64, h: f64, phase: f64) -> f64 {
    let k = 2.0 * PI;
    ((k * lo + phase).cos() - (k * (lo + h) + phase).cos()) / (k * h)
}

/// Cell average over [lo, lo + h] of exp(k x).
fn avg_exp(lo: f64, h: f64, k: f64) -> f64 {
    ((k * (lo + h)).exp() - (k * lo).exp()) / (k * h)
}

/// Exact cell average of a separable smooth function on the used axes: monotone
/// `prod_d exp(k_d x_d)` (no extrema, so the limiter never acts) or
/// `1 + prod_d sin(2 pi x_d + phase_d)` (extrema, where MC clips the slopes).
fn smooth_average(p: IntVect, h: f64, dim: usize, with_extrema: bool) -> f64 {
    if with_extrema {
        let phase = [0.3, 1.1, 2.0];
        1.0 + (0..dim).map(|d| avg_sin(p[d] as f64 * h, h, phase[d])).product::<f64>()
    } else {
        let k = [1.3, -0.9, 0.7];
        (0..dim).map(|d| avg_exp(p[d] as f64 * h, h, k[d])).product::<f64>()
    }
}

/// Max-norm error of prolonging exact cell averages on `n` coarse cells per axis of the
/// unit cube, against the exact fine cell averages.
fn prolongation_error(dim: usize, n: i64, ratio: i64, with_extrema: bool) -> f64 {
    let comps = vec![ComponentInfo::conserved_scalar("f")];
    let valid = cube(dim, n);
    let h = 1.0 / n as f64;
    let mut coarse = Patch::new(valid, gvec(dim, 1), 1);
    fill(&mut coarse, 0, |p| smooth_average(p, h, dim, with_extrema));
    let fine_valid = valid.refine(ratio, dim);
    let mut fine = Patch::new(fine_valid, [0; 3], 1);
    prolong(&coarse, &mut fine, &fine_valid, ratio, dim, &comps);
    let hf = h / ratio as f64;
    fine_valid
        .cells()
        .map(|p| (fine.get(0, p) - smooth_average(p, hf, dim, with_extrema)).abs())
        .fold(0.0, f64::max)
}

/// Second order on smooth data: halving the coarse spacing divides the max-norm error
/// by about 4 (asserted > 3.5 for each halving), on monotone data where the limiter does
/// not act. In 1-D with ratio 2 the h^2 term of the error vanishes (both fine cells of a
/// coarse cell have the same quadratic error and conservation makes their mean zero), so
/// the ratio there is about 8.
#[test]
fn prolongation_is_second_order() {
    let cases: [(usize, i64, &[i64]); 6] = [
        (1, 2, &[16, 32, 64]),
        (1, 4, &[16, 32, 64]),
        (2, 2, &[8, 16, 32]),
        (2, 4, &[8, 16, 32]),
        (3, 2, &[4, 8, 16]),
        (3, 4, &[8, 16]),
    ];
    for (dim, ratio, ns) in cases {
        let errors: Vec<f64> = ns.iter().map(|&n| prolongation_error(dim, n, ratio, false)).collect();
        for w in 0..ns.len() - 1 {
            let rate = errors[w] / errors[w + 1];
            eprintln!(
                "order: dim {dim} ratio {ratio}: N {} -> {}: max error {:.3e} -> {:.3e}, ratio {rate:.3}",
                ns[w],
                ns[w + 1],
                errors[w],
                errors[w + 1]
            );
            assert!(rate > 3.5, "dim {dim} ratio {ratio} N {}: error ratio {rate}", ns[w]);
        }
    }
}

/// With smooth extrema the MC limiter clips slopes in the cells at and next to each
/// extremum, where the clipped slope is itself O(h) so the error stays O(h^2), but with a
/// constant that depends on where the extremum falls in its cell: the error ratio per
/// halving is erratic (from about 0.3 to 29 here). What holds is the second-order
/// bound: max error <= |f''|_max h^2 / 2 with |f''|_max = 4 pi^2 (a zero slope where
/// the true one is up to |f''| h^2 / 2 per coarse cell, times |xi| <= 3/8, on each of
/// two axes, plus the unclipped h^2 terms), checked from N = 16 to 256 in 1-D and 16
/// to 64 in 2-D.
#[test]
fn prolongation_error_is_bounded_by_h_squared_at_extrema() {
    for (dim, ns) in [(1usize, &[16i64, 32, 64, 128, 256][..]), (2, &[16, 32, 64][..])] {
        for ratio in [2, 4] {
            for &n in ns {
                let e = prolongation_error(dim, n, ratio, true);
                let c = e * (n * n) as f64 / (4.0 * PI * PI);
                eprintln!("extrema: dim {dim} ratio {ratio} N {n}: max error {e:.3e}, error / (|f''| h^2) = {c:.3}");
                assert!(c <= 0.5, "dim {dim} ratio {ratio} N {n}: error / (|f''| h^2) = {c}");
            }
        }
    }
}

/// Missing coarse neighbours for the slopes are an error, not a silent read of the
/// wrong cells.
#[test]
#[should_panic(expected = "coarse cells")]
fn prolongation_checks_the_coarse_stencil() {
    let comps = vec![ComponentInfo::conserved_scalar("q")];
    let valid = cube(2, 4);
    let coarse = Patch::new(valid, [0; 3], 1);
    let fine_valid = valid.refine(2, 2);
    let mut fine = Patch::new(fine_valid, [0; 3], 1);
    prolong(&coarse, &mut fine, &fine_valid, 2, 2, &comps);
}
