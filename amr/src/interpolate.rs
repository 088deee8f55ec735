//! Coarse-fine transfer in space and time: prolongation (coarse to fine), restriction
//! (fine to coarse) and linear interpolation between two coarse time levels.
//!
//! These run on every coarse-fine ghost fill and every regrid, so they work on the raw
//! contiguous storage of [`Patch`] (x fastest) with precomputed strides, allocate only a
//! few small buffers per call (never per cell), and have one code path for 1-, 2- and
//! 3-D: axes `d >= dim` have extent one, are never refined and get no slope.
//!
//! All operators assume a uniform Cartesian mesh, where the conserved quantity of a cell
//! is its plain average; curvilinear (r-z) coordinates would need volume weights.
//!
//! # Prolongation
//!
//! Conservative limited linear reconstruction, the scheme of AMReX's
//! `CellConservativeLinear` interpolater (`mf_cell_cons_lin_interp_mcslope` in
//! `AMReX_MFInterp_{1,2,3}D_C.H`):
//!
//! 1. for each component and used axis of a coarse cell, the central difference
//!    `dc = (u[+1] - u[-1]) / 2` and the monotonised-central (MC) slope of van Leer
//!    (B. van Leer, "Towards the ultimate conservative difference scheme IV", J. Comput.
//!    Phys. 23 (1977) 276-299; the "MC limiter" of LeVeque, *Finite Volume Methods for
//!    Hyperbolic Problems*, 2002):
//!    `s = minmod(2 (u - u[-1]), 2 (u[+1] - u), dc)`;
//! 2. per axis, ONE factor for the cell and limiter group: `alpha_d = min over the
//!    ConservativeLinear components of the group of s / dc` (components with `dc == 0`
//!    impose nothing, nor do those whose one-sided differences are both within their
//!    [`ComponentInfo::limiter_noise`]), so `0 <= alpha_d <= 1`;
//! 3. every ConservativeLinear component uses its group's slope `alpha_d * dc` on axis
//!    `d`, and the fine cell value is `u + sum_d alpha_d dc_d xi_d`, with `xi_d` the
//!    offset of the fine cell centre from the coarse one in coarse cell widths.
//!
//! The factor is shared within a group so that the fine cells see a consistent state:
//! limiting density at a contact but not the momentum or energy would create spurious
//! velocities and pressures, and limiting one mass fraction of a mixture but not another
//! would break their sum. A module puts each material's state in a group of its own, so
//! that a jump in one material does not flatten the slopes of another. It is taken *per
//! axis* (as AMReX does) so that a jump normal to x does not also flatten the perfectly
//! smooth variation along y. The offsets `xi` of the fine cells
//! of one coarse cell are symmetric about zero and sum to zero, so the fine cells average
//! back to the coarse value (conservation) up to round-off; in 1-D the fine values stay
//! within the range of the coarse cell and its neighbours (`|alpha dc xi| < min(|dl|,|dr|)`
//! as `|xi| < 1/2`). In several dimensions the per-axis limiter bounds each axis's
//! contribution the same way, which keeps data that vary along one axis (planar fronts)
//! or are sums of one-axis profiles within the range of the 3^dim neighbourhood; for
//! general data a corner fine cell can slightly exceed it, as in AMReX.
//!
//! UnlimitedLinear components use the central differences `dc` themselves (factor 1):
//! conservative the same way, exact for linear data everywhere, but not bounded by the
//! neighbours.
//!
//! PiecewiseConstant components copy the coarse value into every fine cell (bit for bit)
//! and take no part in the shared limiter.

use crate::component::{ComponentInfo, Interpolation};
use crate::geometry::{IndexBox, IntVect};
use crate::patch::Patch;

/// Strides of a patch's contiguous storage: cell `p` of component `c` is at
/// `c * comp + sum_d (p[d] - lo[d]) * axis[d]`.
#[derive(Clone, Copy, Debug)]
struct Strides {
    lo: IntVect,
    axis: [usize; 3],
    comp: usize,
}

impl Strides {
    fn of(p: &Patch) -> Self {
        let g = p.grown();
        let n = g.size();
        let (nx, ny, nz) = (n[0] as usize, n[1] as usize, n[2] as usize);
        debug_assert_eq!(p.data.shape(), &[p.ncomp(), nz, ny, nx]);
        Strides {
            lo: g.lo,
            axis: [1, nx, nx * ny],
            comp: nx * ny * nz,
        }
    }

    /// Offset of cell `p` in component 0.
    #[inline]
    fn cell(&self, p: IntVect) -> usize {
        (p[0] - self.lo[0]) as usize * self.axis[0]
            + (p[1] - self.lo[1]) as usize * self.axis[1]
            + (p[2] - self.lo[2]) as usize * self.axis[2]
    }
}

/// `ratio` on the used axes, 1 on the others.
fn axis_ratios(ratio: i64, dim: usize) -> [i64; 3] {
    std::array::from_fn(|d| if d < dim { ratio } else { 1 })
}

/// `g` on the used axes, 0 on the others.
fn used_axes(g: i64, dim: usize) -> IntVect {
    std::array::from_fn(|d| if d < dim { g } else { 0 })
}

fn check_args(ratio: i64, dim: usize) {
    assert!(ratio >= 1, "refinement ratio must be positive, got {ratio}");
    assert!((1..=3).contains(&dim), "dimension must be 1, 2 or 3, got {dim}");
}

/// Offsets `xi_m = (m + 1/2) / r - 1/2` (in coarse cell widths) of the centres of the `r`
/// fine cells of a coarse cell from its centre, written as `(2m + 1 - r) / (2r)`: exact in
/// binary for r = 2 and 4 and exactly antisymmetric (`xi_{r-1-m} = -xi_m`) for any r,
/// which is what makes the fine values average back to the coarse value.
fn fine_offsets(ratio: i64) -> Vec<f64> {
    (0..ratio)
        .map(|m| (2 * m + 1 - ratio) as f64 / (2 * ratio) as f64)
        .collect()
}

/// Fills cells `fine_region` (fine index space) of `fine` from `coarse` by conservative
/// MC-limited linear interpolation (see the module documentation), component by
/// component according to `comps[c].interpolation`.
///
/// `coarse` must store (valid or ghost cells) every coarse cell under `fine_region`
/// and, when any component is ConservativeLinear, one more cell on each side of each
/// used axis, the stencil of the slopes. `fine_region` need not be aligned with coarse
/// cells (a ghost shell of odd width is fine): each fine cell takes the value of the
/// reconstruction in the coarse cell containing it. Cells of `fine` outside
/// `fine_region` are not touched.
///
/// # Panics
/// If the boxes are not stored in the patches, `comps` does not match the component
/// count of both patches, `ratio < 1` or `dim` is not 1, 2 or 3.
pub fn prolong(
    coarse: &Patch,
    fine: &mut Patch,
    fine_region: &IndexBox,
    ratio: i64,
    dim: usize,
    comps: &[ComponentInfo],
) {
    check_args(ratio, dim);
    let ncomp = comps.len();
    assert_eq!(
        coarse.ncomp(),
        ncomp,
        "prolong: coarse patch has {} components, comps lists {ncomp}",
        coarse.ncomp()
    );
    assert_eq!(
        fine.ncomp(),
        ncomp,
        "prolong: fine patch has {} components, comps lists {ncomp}",
        fine.ncomp()
    );
    if fine_region.is_empty() {
        return;
    }
    assert!(
        fine.grown().contains_box(fine_region),
        "prolong: fine region {fine_region} outside the fine patch's storage {}",
        fine.grown()
    );
    let cbox = fine_region.coarsen(ratio, dim);
    let transfers = Transfers::of(comps);
    let any_linear = transfers.kinds.iter().any(|k| !matches!(k, Transfer::Constant));
    let needed = if any_linear { cbox.grow(used_axes(1, dim)) } else { cbox };
    assert!(
        coarse.grown().contains_box(&needed),
        "prolong: coarse cells {needed} needed, the coarse patch stores {}",
        coarse.grown()
    );

    let r = axis_ratios(ratio, dim);
    let xi = fine_offsets(ratio);
    let cs = Strides::of(coarse);
    let fs = Strides::of(fine);
    let cdata = coarse.data.as_slice().expect("patch data is contiguous");
    let fdata = fine.data.as_slice_mut().expect("patch data is contiguous");
    // Coarse row by coarse row: the limiting factors and then each component's slopes of
    // the row's cells, in loops over contiguous storage that the compiler vectorises;
    // then the fine rows under the coarse row, coarse cell by coarse cell. (Ghost shells
    // are thin: work per region must scale with its cells, not with its bounding
    // stretch of storage.)
    let ncx = (cbox.hi[0] - cbox.lo[0] + 1) as usize;
    let nfx = (fine_region.hi[0] - fine_region.lo[0] + 1) as usize;
    // Per limiter group, then one of ones for unlimited components.
    let ngroups = transfers.groups.len();
    let mut factors = vec![1.0; (ngroups + 1) * dim * ncx];
    let mut slopes = vec![0.0; dim * ncx];
    // The fine cells of coarse cell index `pc` on axis `d` that lie in the region.
    let fine_range = |d: usize, pc: i64| {
        let lo = (pc * r[d]).max(fine_region.lo[d]);
        let hi = (pc * r[d] + r[d] - 1).min(fine_region.hi[d]);
        lo..=hi
    };
    for kc in cbox.lo[2]..=cbox.hi[2] {
        for jc in cbox.lo[1]..=cbox.hi[1] {
            let row = cs.cell([cbox.lo[0], jc, kc]);
            for (g, members) in transfers.groups.iter().enumerate() {
                let group_factors = &mut factors[g * dim * ncx..(g + 1) * dim * ncx];
                limiting_factors(cdata, &cs, row, ncx, members, group_factors);
            }
            for (c, kind) in transfers.kinds.iter().enumerate() {
                let base = c * cs.comp + row;
                let u = &cdata[base..base + ncx];
                let factor_slot = match *kind {
                    Transfer::Constant => None,
                    Transfer::Limited(g) => Some(g),
                    Transfer::Unlimited => Some(ngroups),
                };
                let is_linear = factor_slot.is_some();
                if let Some(slot) = factor_slot {
                    // The factor times the central difference.
                    let own = &factors[slot * dim * ncx..(slot + 1) * dim * ncx];
                    for (d, (s, a)) in slopes.chunks_exact_mut(ncx).zip(own.chunks_exact(ncx)).enumerate() {
                        let st = cs.axis[d];
                        let (lower, upper) = (&cdata[base - st..][..ncx], &cdata[base + st..][..ncx]);
                        for (((s, &a), &ul), &ur) in s.iter_mut().zip(a).zip(lower).zip(upper) {
                            *s = a * (0.5 * (ur - ul));
                        }
                    }
                }
                for kf in fine_range(2, kc) {
                    for jf in fine_range(1, jc) {
                        let o = c * fs.comp + fs.cell([fine_region.lo[0], jf, kf]);
                        let out = &mut fdata[o..o + nfx];
                        let mut q = 0;
                        for (ic, &uc) in u.iter().enumerate() {
                            let x0 = (cbox.lo[0] + ic as i64) * r[0];
                            let m = fine_range(0, cbox.lo[0] + ic as i64);
                            let (m0, n) = ((m.start() - x0) as usize, (m.end() - m.start() + 1) as usize);
                            let cells = &mut out[q..q + n];
                            q += n;
                            if !is_linear {
                                cells.fill(uc);
                                continue;
                            }
                            let cy = if dim > 1 {
                                slopes[ncx + ic] * xi[(jf - jc * r[1]) as usize]
                            } else {
                                0.0
                            };
                            let cz = if dim > 2 {
                                slopes[2 * ncx + ic] * xi[(kf - kc * r[2]) as usize]
                            } else {
                                0.0
                            };
                            // The correction of the mirror-image fine cell is the exact
                            // negative of this one (every term flips sign), so the sum over
                            // the coarse cell's fine cells cancels to round-off in u.
                            for (f, &x) in cells.iter_mut().zip(&xi[m0..m0 + n]) {
                                *f = uc + ((slopes[ic] * x + cy) + cz);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// How prolongation treats one component.
#[derive(Clone, Copy, Debug)]
enum Transfer {
    Constant,
    /// MC-limited with the factor of limiter group number `n` (an index into
    /// [`Transfers::groups`], not the component's group id).
    Limited(usize),
    Unlimited,
}

/// Each component's transfer, and the components of each limiter group with their
/// limiter noise.
struct Transfers {
    kinds: Vec<Transfer>,
    groups: Vec<Vec<(usize, f64)>>,
}

impl Transfers {
    fn of(comps: &[ComponentInfo]) -> Self {
        let mut ids: Vec<usize> = Vec::new();
        let mut groups: Vec<Vec<(usize, f64)>> = Vec::new();
        let kinds = comps
            .iter()
            .enumerate()
            .map(|(c, info)| match info.interpolation {
                Interpolation::PiecewiseConstant => Transfer::Constant,
                Interpolation::UnlimitedLinear => Transfer::Unlimited,
                Interpolation::ConservativeLinear { group } => {
                    let n = ids.iter().position(|&g| g == group).unwrap_or_else(|| {
                        ids.push(group);
                        groups.push(Vec::new());
                        ids.len() - 1
                    });
                    groups[n].push((c, info.limiter_noise));
                    Transfer::Limited(n)
                }
            })
            .collect();
        Transfers { kinds, groups }
    }
}

/// The shared per-axis limiting factors (step 2 of the module documentation) of the `n`
/// coarse cells of one row starting at offset `row` of component 0's storage, into
/// `factors` (`factors[d * n + i]` is `alpha_d` of cell `i`): the minimum over the
/// components `members` (one limiter group, each with its limiter noise) of `limited
/// slope / central difference`, or 1 where no component imposes a limit. The neighbours
/// along each used axis must be stored.
fn limiting_factors(data: &[f64], cs: &Strides, row: usize, n: usize, members: &[(usize, f64)], factors: &mut [f64]) {
    factors.fill(1.0);
    for &(c, noise) in members {
        let base = c * cs.comp + row;
        for (d, alpha) in factors.chunks_exact_mut(n).enumerate() {
            let st = cs.axis[d];
            let lower = &data[base - st..base - st + n];
            let centre = &data[base..base + n];
            let upper = &data[base + st..base + st + n];
            for (((a, &ul), &u), &ur) in alpha.iter_mut().zip(lower).zip(centre).zip(upper) {
                *a = a.min(limiter_ratio(ul, u, ur, noise));
            }
        }
    }
}

/// `limited slope / central difference` of one component along one axis: the MC slope
/// of van Leer (1977), `minmod(2 dl, 2 dr, dc)` with `dl = u - ul`, `dr = ur - u`,
/// `dc = (ur - ul) / 2`, divided by `dc`, that is `min(|dc|, 2|dl|, 2|dr|) / |dc|` where
/// `dl` and `dr` share a sign, 0 at an extremum (signs differ or one is zero), and 1 where
/// `dc` is zero (no limit imposed). The signs are compared rather than the product
/// `dl * dr` so that tiny differences cannot underflow to a spurious zero. Also 1 where
/// both `|dl|` and `|dr|` are within `noise` (the component's limiter noise): its
/// variation there is not worth limiting the group for. Written without early returns
/// so that the loop over cells vectorises.
#[inline]
fn limiter_ratio(ul: f64, u: f64, ur: f64, noise: f64) -> f64 {
    let dl = u - ul;
    let dr = ur - u;
    let dc = 0.5 * (ur - ul);
    let monotone = (dl > 0.0 && dr > 0.0) || (dl < 0.0 && dr < 0.0);
    let ratio = dc.abs().min(2.0 * dl.abs()).min(2.0 * dr.abs()) / dc.abs();
    if dc == 0.0 || (dl.abs() <= noise && dr.abs() <= noise) {
        1.0
    } else if monotone {
        ratio
    } else {
        0.0
    }
}

/// Sum of `v` by recursive halving (pairwise summation). Equal terms then add exactly
/// when their count is a power of two (`c + c = 2c`, `2c + 2c = 4c`, ...), which a
/// left-to-right sum does not guarantee (`2c + c` can round), and the round-off of
/// unequal terms grows like log n. The counts of the refinement ratios in use are
/// spelled out (in the same order as the halving) so that they need no recursion.
#[inline]
fn pairwise(v: &[f64]) -> f64 {
    match v.len() {
        1 => v[0],
        2 => v[0] + v[1],
        3 => v[0] + (v[1] + v[2]),
        4 => (v[0] + v[1]) + (v[2] + v[3]),
        _ => pairwise_halves(v),
    }
}

/// [`pairwise`] of five or more terms, by halving (kept apart so that `pairwise` itself
/// is not recursive and inlines).
#[cold]
fn pairwise_halves(v: &[f64]) -> f64 {
    let (a, b) = v.split_at(v.len() / 2);
    pairwise(a) + pairwise(b)
}

/// Averages the fine cells under each coarse cell of `coarse_region` (coarse index space)
/// into `coarse`, for every component: restriction, or average-down.
///
/// The plain average is the conservative restriction on a uniform Cartesian mesh (the
/// coarse cell's volume is the sum of its fine cells'). Sums are pairwise, axis by axis,
/// and divided once by the cell count, so for ratios 2 and 4 the average of a constant is
/// that constant bit for bit. `fine` must store (valid or ghost cells) every fine cell
/// under `coarse_region`. Cells of `coarse` outside `coarse_region` are not touched.
///
/// # Panics
/// If the boxes are not stored in the patches, the component counts differ, `ratio < 1`
/// or `dim` is not 1, 2 or 3.
pub fn restrict(fine: &Patch, coarse: &mut Patch, coarse_region: &IndexBox, ratio: i64, dim: usize) {
    check_args(ratio, dim);
    let ncomp = coarse.ncomp();
    assert_eq!(fine.ncomp(), ncomp, "restrict: component counts differ");
    if coarse_region.is_empty() {
        return;
    }
    assert!(
        coarse.grown().contains_box(coarse_region),
        "restrict: coarse region {coarse_region} outside the coarse patch's storage {}",
        coarse.grown()
    );
    let fbox = coarse_region.refine(ratio, dim);
    assert!(
        fine.grown().contains_box(&fbox),
        "restrict: fine cells {fbox} needed, the fine patch stores {}",
        fine.grown()
    );

    let r = axis_ratios(ratio, dim);
    let count = (r[0] * r[1] * r[2]) as f64;
    let (rx, ry, rz) = (r[0] as usize, r[1] as usize, r[2] as usize);
    let cs = Strides::of(coarse);
    let fs = Strides::of(fine);
    let fdata = fine.data.as_slice().expect("patch data is contiguous");
    let cdata = coarse.data.as_slice_mut().expect("patch data is contiguous");

    // Coarse row by coarse row: the sums along x of each fine row under it, then those
    // summed pairwise over y within each plane, then over the planes, element-wise over
    // the row. This is the same order of additions as a pairwise sum per coarse cell,
    // in loops over contiguous rows.
    let nxc = coarse_region.size()[0] as usize;
    let mut x_sums = vec![0.0; ry * rz * nxc];
    let mut plane_sums = vec![0.0; rz * nxc];
    for c in 0..ncomp {
        for kc in coarse_region.lo[2]..=coarse_region.hi[2] {
            for jc in coarse_region.lo[1]..=coarse_region.hi[1] {
                for (q, sums) in x_sums.chunks_exact_mut(nxc).enumerate() {
                    let (jj, kk) = ((q % ry) as i64, (q / ry) as i64);
                    let fine_cell = [coarse_region.lo[0] * r[0], jc * r[1] + jj, kc * r[2] + kk];
                    let row = &fdata[c * fs.comp + fs.cell(fine_cell)..][..nxc * rx];
                    for (sum, cell) in sums.iter_mut().zip(row.chunks_exact(rx)) {
                        *sum = pairwise(cell);
                    }
                }
                for (plane, sums) in plane_sums.chunks_exact_mut(nxc).zip(x_sums.chunks_exact(ry * nxc)) {
                    pairwise_rows(sums, nxc, plane);
                }
                let out = &mut cdata[c * cs.comp + cs.cell([coarse_region.lo[0], jc, kc])..][..nxc];
                pairwise_rows(&plane_sums, nxc, out);
                for v in out.iter_mut() {
                    *v /= count;
                }
            }
        }
    }
}

/// `out[i]` = [`pairwise`] sum of element `i` of the rows of length `n` that `rows` holds
/// one after another: the same additions in the same order, row against row.
fn pairwise_rows(rows: &[f64], n: usize, out: &mut [f64]) {
    let row = |m: usize| &rows[m * n..(m + 1) * n];
    match rows.len() / n {
        1 => out.copy_from_slice(row(0)),
        2 => {
            for ((o, a), b) in out.iter_mut().zip(row(0)).zip(row(1)) {
                *o = a + b;
            }
        }
        4 => {
            for ((((o, a), b), c), d) in out.iter_mut().zip(row(0)).zip(row(1)).zip(row(2)).zip(row(3)) {
                *o = (a + b) + (c + d);
            }
        }
        m => {
            // As `pairwise`: the halves summed apart, then added.
            let (low, high) = rows.split_at(m / 2 * n);
            let mut second = vec![0.0; n];
            pairwise_rows(low, n, out);
            pairwise_rows(high, n, &mut second);
            for (o, b) in out.iter_mut().zip(&second) {
                *o += b;
            }
        }
    }
}

/// Linear interpolation in time between two states of the same patch layout, into cells
/// `region` of `out`: `out = a + (t - ta) / (tb - ta) * (b - a)`.
///
/// Fine ghost cells at an intermediate (subcycle or Runge-Kutta stage) time take coarse
/// data interpolated this way (Berger & Colella, J. Comput. Phys. 82 (1989) 64-84). At
/// `t == ta` the values of `a` and at `t == tb` those of `b` are copied bit for bit (the
/// formula alone does not give `b` exactly, and `-0.0 + 0.0` is `+0.0`), so a fill at a
/// coarse time level reproduces that level's data exactly. Times outside `[ta, tb]`
/// extrapolate linearly. Cells of `out` outside `region` are not touched.
///
/// # Panics
/// If `a`, `b` and `out` differ in box, ghost width or component count, `region` is not
/// stored in them, or `ta == tb` while `t` is neither.
pub fn interpolate_in_time(a: &Patch, ta: f64, b: &Patch, tb: f64, t: f64, region: &IndexBox, out: &mut Patch) {
    for (p, name) in [(b, "b"), (&*out, "out")] {
        assert!(
            p.valid == a.valid && p.ghost == a.ghost && p.ncomp() == a.ncomp(),
            "interpolate_in_time: patch {name} has a different shape from a"
        );
    }
    if region.is_empty() {
        return;
    }
    assert!(
        a.grown().contains_box(region),
        "interpolate_in_time: region {region} outside the patches' storage {}",
        a.grown()
    );
    let st = Strides::of(a);
    let nx = region.size()[0] as usize;
    let ad = a.data.as_slice().expect("patch data is contiguous");
    let bd = b.data.as_slice().expect("patch data is contiguous");
    let od = out.data.as_slice_mut().expect("patch data is contiguous");
    let rows = (0..a.ncomp()).flat_map(|c| {
        (region.lo[2]..=region.hi[2])
            .flat_map(move |k| (region.lo[1]..=region.hi[1]).map(move |j| c * st.comp + st.cell([region.lo[0], j, k])))
    });
    if t == ta || t == tb {
        let src = if t == ta { ad } else { bd };
        for o in rows {
            od[o..o + nx].copy_from_slice(&src[o..o + nx]);
        }
        return;
    }
    assert!(tb != ta, "interpolate_in_time: ta == tb == {ta} but t = {t}");
    let w = (t - ta) / (tb - ta);
    for o in rows {
        for ((y, &x0), &x1) in od[o..o + nx].iter_mut().zip(&ad[o..o + nx]).zip(&bd[o..o + nx]) {
            *y = x0 + w * (x1 - x0);
        }
    }
}
