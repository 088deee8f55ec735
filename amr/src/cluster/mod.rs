//! Clustering of tagged cells into the boxes of a finer level.
//!
//! The pipeline of a regrid, as in AMReX's `AmrMesh::MakeNewGrids`:
//! 1. the caller tags cells of level `l` in a [`TagBitmap`] and buffers them by
//!    `n_error_buf` cells ([`TagBitmap::buffer_periodic`]);
//! 2. [`make_fine_boxes`] drops the tags outside the [`proper_nesting_region`], coarsens
//!    the rest by `blocking_factor / ratio`, clusters them with
//!    [`berger_rigoutsos`], refines the clusters back, clips them to the nesting region,
//!    refines them to level `l+1` and chops them to `max_grid_size`;
//! 3. [`distribute`] assigns the new boxes to ranks along a Morton curve.
//!
//! Nothing here depends on the thread count or on hash ordering: the same tags give the
//! same boxes in the same order on every run.

mod br;
mod distribute;
mod nesting;

pub use crate::boxops::{box_difference, chop_aligned, covered_by, make_disjoint, merge_boxes, subtract_all};
pub use br::{berger_rigoutsos, choose_cut, find_hole, find_inflection, Cut, CutKind, Signatures};
pub use distribute::{distribute, morton_order};
pub use nesting::{cover_for_finer, is_properly_nested, proper_nesting_region};

use crate::geometry::{Geometry, IndexBox, IntVect};

/// Tagged cells of one level on a box: one byte per cell, x fastest (the layout of
/// [`IndexBox::offset`]). Bytes rather than packed bits keep signature sums and buffering
/// simple, branch-free loops; a tag map is short-lived and small next to the level's
/// data.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TagBitmap {
    pub region: IndexBox,
    bits: Vec<u8>,
}

impl TagBitmap {
    /// No tags on `region`.
    pub fn new(region: IndexBox) -> Self {
        TagBitmap {
            region,
            bits: vec![0; region.num_cells() as usize],
        }
    }

    /// Tags cell `p`.
    ///
    /// # Panics
    /// If `p` is outside the region: a tag that would be dropped silently is a bug.
    pub fn set(&mut self, p: IntVect) {
        assert!(
            self.region.contains(p),
            "tag {p:?} outside the tag region {}",
            self.region
        );
        let o = self.region.offset(p);
        self.bits[o] = 1;
    }

    /// Removes the tag of cell `p` (nothing happens outside the region).
    pub fn unset(&mut self, p: IntVect) {
        if self.region.contains(p) {
            let o = self.region.offset(p);
            self.bits[o] = 0;
        }
    }

    /// Tags every cell of `b` that lies in the region (e.g. the cells under a finer
    /// level's boxes, so that regridding level `l+1` keeps room for level `l+2`).
    pub fn set_box(&mut self, b: &IndexBox) {
        let c = b.intersect(&self.region);
        if c.is_empty() {
            return;
        }
        let nx = c.size()[0] as usize;
        for k in c.lo[2]..=c.hi[2] {
            for j in c.lo[1]..=c.hi[1] {
                let o = self.region.offset([c.lo[0], j, k]);
                self.bits[o..o + nx].fill(1);
            }
        }
    }

    /// Whether `p` is tagged; `false` outside the region.
    pub fn get(&self, p: IntVect) -> bool {
        self.region.contains(p) && self.bits[self.region.offset(p)] != 0
    }

    /// Number of tagged cells.
    pub fn count(&self) -> u64 {
        self.bits.iter().map(|&b| u64::from(b)).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.bits.iter().all(|&b| b == 0)
    }

    /// The tagged cells, x fastest.
    pub fn tagged_cells(&self) -> impl Iterator<Item = IntVect> + '_ {
        self.region
            .cells()
            .zip(self.bits.iter())
            .filter_map(|(p, &b)| (b != 0).then_some(p))
    }

    /// The smallest box holding every tag, `None` without tags.
    pub fn bounding_box(&self, dim: usize) -> Option<IndexBox> {
        Signatures::of(self, &self.region).tight_box(&self.region, dim.min(3))
    }

    /// The raw cell bytes (0 or 1), in [`IndexBox::offset`] order of the region.
    pub(crate) fn raw(&self) -> &[u8] {
        &self.bits
    }

    /// Grows every tag by `n` cells on each of the first `dim` axes, diagonals included
    /// (AMReX's `n_error_buf`: every cell within a cube of half-width `n` of a tag gets
    /// tagged), clipped to the region. The buffer gives a moving feature room to travel
    /// for `regrid_int` steps before it leaves the fine level.
    pub fn buffer(&mut self, n: i64, dim: usize) {
        self.dilate(n, dim, [None; 3]);
    }

    /// [`buffer`](Self::buffer), but across a periodic boundary the buffer wraps around:
    /// a tag next to it also tags the cells on the other side that lie in the region
    /// (whether or not the region spans the domain). On an axis where the region sticks
    /// out of the domain there is no wrapping (the cells outside would be images).
    pub fn buffer_periodic(&mut self, n: i64, geom: &Geometry) {
        let mut wrap = [None; 3];
        for (d, w) in wrap.iter_mut().enumerate().take(geom.dim.min(3)) {
            let inside = self.region.lo[d] >= geom.domain.lo[d] && self.region.hi[d] <= geom.domain.hi[d];
            if geom.periodic[d] && inside {
                let period = geom.domain.hi[d] - geom.domain.lo[d] + 1;
                *w = Some((period, self.region.lo[d] - geom.domain.lo[d]));
            }
        }
        self.dilate(n, geom.dim, wrap);
    }

    /// Separable dilation by a cube: dilating by a segment along x, then y, then z, is
    /// dilating by their product. Along axis `d` the bitmap is `outer` blocks of `len`
    /// rows of `inner` contiguous bytes (`inner` = the stride of axis `d`); each output
    /// row is the OR of the at most `2 n + 1` input rows in its window, so the work is
    /// O(cells n) per axis in contiguous byte loops that the compiler vectorises.
    /// `wrap[d] = Some((period, offset))`: axis `d` is periodic with that period and the
    /// region starts `offset` cells into it.
    fn dilate(&mut self, n: i64, dim: usize, wrap: [Option<(i64, i64)>; 3]) {
        if n <= 0 || self.region.is_empty() {
            return;
        }
        let size = self.region.size();
        let mut input = Vec::new();
        for d in 0..dim.min(3) {
            let len = size[d] as usize;
            let inner: usize = size[..d].iter().product::<i64>() as usize;
            // The rows of the region in the window of row i: offsets -n..=n, wrapped on a
            // periodic axis, dropped outside the region.
            let window: Vec<Vec<usize>> = (0..len as i64)
                .map(|i| {
                    (i - n..=i + n)
                        .filter_map(|e| {
                            let e = match wrap[d] {
                                Some((period, off)) => (off + e).rem_euclid(period) - off,
                                None => e,
                            };
                            (0..len as i64).contains(&e).then_some(e as usize)
                        })
                        .collect()
                })
                .collect();
            for block in self.bits.chunks_exact_mut(len * inner) {
                input.clear();
                input.extend_from_slice(block);
                if inner == 1 {
                    // Along x a row is one byte: OR the window's bytes directly.
                    for (out, sources) in block.iter_mut().zip(&window) {
                        *out = sources.iter().fold(0, |acc, &s| acc | input[s]);
                    }
                    continue;
                }
                for (row, sources) in block.chunks_exact_mut(inner).zip(&window) {
                    row.fill(0);
                    for &s in sources {
                        for (out, &v) in row.iter_mut().zip(&input[s * inner..(s + 1) * inner]) {
                            *out |= v;
                        }
                    }
                }
            }
        }
    }

    /// Removes every tag outside the union of `allowed`.
    pub fn clear_outside(&mut self, allowed: &[IndexBox]) {
        let mut keep = TagBitmap::new(self.region);
        for a in allowed {
            keep.set_box(a);
        }
        for (b, k) in self.bits.iter_mut().zip(&keep.bits) {
            *b &= *k;
        }
    }
}

/// Parameters of [`cluster`]: clustering in the tags' own index space.
#[derive(Clone, Debug, PartialEq)]
pub struct ClusterParams {
    /// Smallest accepted fraction of tagged cells in a box (in blocks; see [`cluster`]).
    pub grid_eff: f64,
    /// Every box is a union of aligned blocks of this many cells per side (clipped to
    /// the region).
    pub blocking_factor: i64,
    /// Longest box side in cells.
    pub max_grid_size: i64,
    /// Shortest box side, in blocks, that a Berger-Rigoutsos cut may leave.
    pub min_width: i64,
}

/// The clustering [`RegridParams::default`] asks for (`min_width` 1).
impl Default for ClusterParams {
    fn default() -> Self {
        let regrid = RegridParams::default();
        ClusterParams {
            grid_eff: regrid.grid_eff,
            blocking_factor: regrid.blocking_factor,
            max_grid_size: regrid.max_grid_size,
            min_width: 1,
        }
    }
}

/// Regridding parameters. The defaults are the deck's (`amr.*` in `apps/src/deck`):
/// `grid_eff` 0.7, `n_error_buf` 1, `blocking_factor` 8 and `n_proper` 1, as in AMReX,
/// and `max_grid_size` 64 in every dimension (AMReX's has varied with its version and
/// the dimension, 32 to 128).
#[derive(Clone, Debug, PartialEq)]
pub struct RegridParams {
    /// Smallest accepted fraction of tagged blocks in a cluster.
    pub grid_eff: f64,
    /// Cells of buffer around each tag; applied by the caller
    /// ([`TagBitmap::buffer_periodic`]) before [`make_fine_boxes`].
    pub n_error_buf: i64,
    /// Fine boxes are aligned to this many fine cells (their corners and sizes are
    /// multiples of it, except where the domain or the nesting region cuts them).
    pub blocking_factor: i64,
    /// Longest fine box side in fine cells.
    pub max_grid_size: i64,
    /// Width in coarse cells of the band of the coarse level that the fine level keeps
    /// clear of.
    pub n_proper: i64,
}

impl Default for RegridParams {
    fn default() -> Self {
        RegridParams {
            grid_eff: 0.7,
            n_error_buf: 1,
            blocking_factor: 8,
            max_grid_size: 64,
            n_proper: 1,
        }
    }
}

/// Greatest common divisor of two positive numbers.
fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Where clusters may go: `allowed`, disjoint boxes whose union is `bound \ forbidden`.
#[derive(Clone, Copy)]
struct Zone<'a> {
    allowed: &'a [IndexBox],
    forbidden: &'a [IndexBox],
    bound: &'a IndexBox,
}

/// Clusters the tags of `tags` that lie in `zone.allowed` in blocks of `block` cells, and returns the clusters in the tags'
/// index space, clipped to the allowed region (pieces merged where they form boxes).
///
/// Clustering whole blocks is what aligns the boxes: a cluster of blocks, refined back,
/// has its faces on the block lattice. A tagged cell may sit in a block that pokes out of
/// the allowed region (the nesting region's faces are not on the lattice); such a
/// cluster is clipped, which keeps every tag covered and the box nested at the price of
/// an unaligned face there.
fn blocked_clusters(
    tags: &TagBitmap,
    zone: &Zone,
    block: i64,
    dim: usize,
    grid_eff: f64,
    min_width: i64,
) -> Vec<IndexBox> {
    let Zone {
        allowed,
        forbidden,
        bound,
    } = *zone;
    let within = tags.region.intersect(bound);
    if within.is_empty() {
        return Vec::new();
    }
    let mut coarse = TagBitmap::new(within.coarsen(block, dim));
    for a in allowed {
        let r = a.intersect(&within);
        if r.is_empty() {
            continue;
        }
        let nx = r.size()[0] as usize;
        for k in r.lo[2]..=r.hi[2] {
            for j in r.lo[1]..=r.hi[1] {
                let o = tags.region.offset([r.lo[0], j, k]);
                let row = &tags.bits[o..o + nx];
                for (i, _) in row.iter().enumerate().filter(|(_, &t)| t != 0) {
                    let p = [r.lo[0] + i as i64, j, k];
                    let mut q = p;
                    for d in 0..dim {
                        q[d] = p[d].div_euclid(block);
                    }
                    coarse.set(q);
                }
            }
        }
    }
    let mut out = Vec::new();
    for c in berger_rigoutsos(&coarse, dim, grid_eff, min_width) {
        let b = c.refine(block, dim).intersect(bound);
        if b.is_empty() {
            continue;
        }
        if covered_by(&b, allowed) {
            out.push(b);
        } else {
            out.extend(merge_boxes(subtract_all(vec![b], forbidden)));
        }
    }
    out
}

/// Clusters `tags` into boxes in their own index space: tags coarsened by
/// `blocking_factor`, clustered with [`berger_rigoutsos`] (efficiency counted in
/// blocks), refined back, clipped to `tags.region`, chopped to `max_grid_size` at
/// multiples of `blocking_factor`. The boxes are disjoint, cover every tag, and are
/// aligned to the blocking factor except where the region cuts them.
pub fn cluster(tags: &TagBitmap, dim: usize, params: &ClusterParams) -> Vec<IndexBox> {
    let dim = dim.min(3);
    let bf = params.blocking_factor.max(1);
    let region = tags.region;
    let zone = Zone {
        allowed: &[region],
        forbidden: &[],
        bound: &region,
    };
    blocked_clusters(tags, &zone, bf, dim, params.grid_eff, params.min_width)
        .iter()
        .flat_map(|b| chop_aligned(b, params.max_grid_size, bf, dim))
        .collect()
}

/// The boxes of the new level `l+1` (level `l+1` index space) from the tags of level `l`
/// (level `l` index space, already buffered by the caller), AMReX style.
///
/// - Only tags inside the [`proper_nesting_region`] of `level_boxes` count; every one
///   of them is covered.
/// - Tags are coarsened by `c = blocking_factor / gcd(blocking_factor, ratio)` (AMReX's
///   `blocking_factor / ratio` when the ratio divides it), clustered with
///   [`berger_rigoutsos`] at `grid_eff` (in blocks of `c` cells), refined back and
///   clipped to the nesting region, so the fine boxes' corners and sizes are multiples
///   of `lcm(blocking_factor, ratio)` (which is the blocking factor when the ratio
///   divides it), except for faces on the domain boundary of a domain that is not a
///   multiple of it, or on the boundary of the nesting region where a tag sits in a
///   block partly outside it.
/// - Refined by `ratio` and chopped at multiples of `lcm(blocking_factor, ratio)` to at
///   most `max_grid_size` fine cells per side.
///
/// The boxes are disjoint, inside the fine domain, properly nested
/// ([`is_properly_nested`]), and never wrap around a periodic boundary (the nesting
/// region does treat periodic images of the level boxes as present).
///
/// # Panics
/// If `ratio`, `blocking_factor` or `max_grid_size` is not positive, or `max_grid_size`
/// is smaller than `lcm(blocking_factor, ratio)`.
pub fn make_fine_boxes(
    tags: &TagBitmap,
    level_boxes: &[IndexBox],
    geom: &Geometry,
    ratio: i64,
    params: &RegridParams,
) -> Vec<IndexBox> {
    assert!(ratio >= 1, "refinement ratio {ratio} must be positive");
    assert!(params.blocking_factor >= 1, "blocking_factor must be positive");
    let dim = geom.dim.min(3);
    let bf = params.blocking_factor;
    let unit = bf / gcd(bf, ratio) * ratio;
    assert!(
        params.max_grid_size >= unit,
        "max_grid_size {} must be at least lcm(blocking_factor {bf}, ratio {ratio}) = {unit}",
        params.max_grid_size
    );
    let block = unit / ratio;
    let (allowed, forbidden) = nesting::nesting_sets(level_boxes, geom, params.n_proper);
    let zone = Zone {
        allowed: &allowed,
        forbidden: &forbidden,
        bound: &geom.domain,
    };
    blocked_clusters(tags, &zone, block, dim, params.grid_eff, 1)
        .iter()
        .flat_map(|b| chop_aligned(&b.refine(ratio, dim), params.max_grid_size, unit, dim))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffer_grows_a_cube_and_clips() {
        let mut t = TagBitmap::new(IndexBox::new([0, 0, 0], [9, 9, 0]));
        t.set([0, 5, 0]);
        t.buffer(2, 2);
        assert_eq!(t.count(), 3 * 5);
        assert!(t.get([2, 7, 0]) && t.get([0, 3, 0]) && !t.get([3, 5, 0]));
        // periodic wrap in x only
        let geom = Geometry::new(2, [10, 10, 1], [0.0; 3], [1.0; 3], [true, false, false]);
        let mut t = TagBitmap::new(geom.domain);
        t.set([0, 0, 0]);
        t.buffer_periodic(1, &geom);
        let cells: Vec<IntVect> = t.tagged_cells().collect();
        assert_eq!(
            cells,
            vec![[0, 0, 0], [1, 0, 0], [9, 0, 0], [0, 1, 0], [1, 1, 0], [9, 1, 0]]
        );
        // a region that does not span the periodic axis (x = 0..8 of 0..9) still gets
        // the wrapped part of the buffer that falls inside it
        let mut t = TagBitmap::new(IndexBox::new([0, 0, 0], [8, 9, 0]));
        t.set([8, 4, 0]);
        t.set([0, 9, 0]);
        t.buffer_periodic(2, &geom);
        assert!(t.get([0, 4, 0]) && !t.get([1, 4, 0]), "8 + 2 wraps to 0");
        assert!(t.get([8, 9, 0]) && !t.get([7, 9, 0]), "0 - 2 wraps to 8");
        assert!(
            t.get([2, 7, 0]) && !t.get([0, 1, 0]) && !t.get([8, 1, 0]),
            "y is not periodic"
        );
        assert_eq!(t.count(), 4 * 3 + 4 * 5);
    }

    #[test]
    fn clear_outside_keeps_allowed_tags() {
        let mut t = TagBitmap::new(IndexBox::new([0, 0, 0], [7, 0, 0]));
        t.set_box(&IndexBox::new([0, 0, 0], [7, 0, 0]));
        t.clear_outside(&[IndexBox::new([2, 0, 0], [3, 0, 0]), IndexBox::new([6, 0, 0], [9, 0, 0])]);
        let cells: Vec<i64> = t.tagged_cells().map(|p| p[0]).collect();
        assert_eq!(cells, vec![2, 3, 6, 7]);
    }
}
