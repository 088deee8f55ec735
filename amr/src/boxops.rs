//! Box algebra for regridding: differences, merging, covering tests and aligned chopping.
//!
//! Everything here is a pure function of its inputs with a fixed iteration order, so the
//! regridder built on it is deterministic.

use crate::geometry::{IndexBox, IntVect};
use rustc_hash::FxHashMap;

/// Finds the boxes of a list that meet a given box without testing every one: each box
/// is filed under the bins (cubes as wide as the widest box) it touches, so a query
/// reads a few bins. Plans between levels of many patches would otherwise cost the
/// product of the patch counts. Answers come in ascending index order, the order of a
/// linear scan, so results built from them do not change.
#[derive(Clone, Debug)]
pub struct BoxIndex {
    boxes: Vec<IndexBox>,
    bin: i64,
    /// Hashed with Fx: the plans look up a bin per face or cell, and the default
    /// SipHash made those lookups most of a flux register's construction.
    bins: FxHashMap<IntVect, Vec<usize>>,
}

impl BoxIndex {
    pub fn new(boxes: &[IndexBox]) -> Self {
        let bin = boxes
            .iter()
            .filter(|b| !b.is_empty())
            .flat_map(|b| b.size())
            .max()
            .unwrap_or(1)
            .max(1);
        let mut index = BoxIndex {
            boxes: boxes.to_vec(),
            bin,
            bins: FxHashMap::default(),
        };
        for (n, b) in boxes.iter().enumerate().filter(|(_, b)| !b.is_empty()) {
            for key in index.bins_of(b).cells() {
                index.bins.entry(key).or_default().push(n);
            }
        }
        index
    }

    /// The bins box `b` touches, as a box of bin coordinates.
    fn bins_of(&self, b: &IndexBox) -> IndexBox {
        IndexBox::new(
            b.lo.map(|x| x.div_euclid(self.bin)),
            b.hi.map(|x| x.div_euclid(self.bin)),
        )
    }

    /// The indices, ascending, of the boxes that intersect `q`.
    pub fn intersecting(&self, q: &IndexBox) -> Vec<usize> {
        if q.is_empty() {
            return Vec::new();
        }
        let range = self.bins_of(q);
        let mut found: Vec<usize> = if range.num_cells() as usize > self.bins.len() {
            (0..self.boxes.len()).collect()
        } else {
            range
                .cells()
                .filter_map(|key| self.bins.get(&key))
                .flatten()
                .copied()
                .collect()
        };
        found.sort_unstable();
        found.dedup();
        found.retain(|&n| self.boxes[n].intersects(q));
        found
    }

    /// The first box (lowest index) that contains cell `p`.
    pub fn containing(&self, p: IntVect) -> Option<usize> {
        let key = p.map(|x| x.div_euclid(self.bin));
        self.bins
            .get(&key)?
            .iter()
            .copied()
            .filter(|&n| self.boxes[n].contains(p))
            .min()
    }
}

/// `a \ b` as at most six disjoint boxes. Slabs are peeled off axis by axis (low side,
/// then high side; x, then y, then z), so the pieces and their order depend only on the
/// two boxes.
pub fn box_difference(a: &IndexBox, b: &IndexBox) -> Vec<IndexBox> {
    if a.is_empty() {
        return Vec::new();
    }
    let overlap = a.intersect(b);
    if overlap.is_empty() {
        return vec![*a];
    }
    let mut out = Vec::with_capacity(6);
    let mut core = *a;
    for d in 0..3 {
        if core.lo[d] < overlap.lo[d] {
            let mut slab = core;
            slab.hi[d] = overlap.lo[d] - 1;
            out.push(slab);
            core.lo[d] = overlap.lo[d];
        }
        if core.hi[d] > overlap.hi[d] {
            let mut slab = core;
            slab.lo[d] = overlap.hi[d] + 1;
            out.push(slab);
            core.hi[d] = overlap.hi[d];
        }
    }
    out
}

/// The disjoint pieces `pieces \ (cut[0] ∪ cut[1] ∪ ...)`. `pieces` must be disjoint; the
/// boxes of `cut` may overlap.
pub fn subtract_all(pieces: Vec<IndexBox>, cut: &[IndexBox]) -> Vec<IndexBox> {
    let mut cur = pieces;
    for c in cut.iter().filter(|c| !c.is_empty()) {
        if !cur.iter().any(|p| p.intersects(c)) {
            continue;
        }
        let mut next = Vec::with_capacity(cur.len() + 4);
        for p in &cur {
            if p.intersects(c) {
                next.extend(box_difference(p, c));
            } else {
                next.push(*p);
            }
        }
        cur = next;
    }
    cur
}

/// Makes a list of possibly overlapping boxes disjoint: each box loses the parts that
/// earlier boxes already cover.
pub fn make_disjoint(boxes: &[IndexBox]) -> Vec<IndexBox> {
    let mut out: Vec<IndexBox> = Vec::with_capacity(boxes.len());
    for b in boxes.iter().filter(|b| !b.is_empty()) {
        let pieces = subtract_all(vec![*b], &out);
        out.extend(pieces);
    }
    out
}

/// Whether `b` lies inside the union of the disjoint boxes `region` (counting cells, so
/// the region may be cut into pieces in any way).
pub fn covered_by(b: &IndexBox, region: &[IndexBox]) -> bool {
    if b.is_empty() {
        return true;
    }
    let inside: u64 = region.iter().map(|r| b.intersect(r).num_cells()).sum();
    inside == b.num_cells()
}

/// The union of two boxes when it is itself a box (they share a whole face), else `None`.
fn try_merge(a: &IndexBox, b: &IndexBox) -> Option<IndexBox> {
    for d in 0..3 {
        let same_cross_section = (0..3)
            .filter(|&e| e != d)
            .all(|e| a.lo[e] == b.lo[e] && a.hi[e] == b.hi[e]);
        if !same_cross_section {
            continue;
        }
        if a.hi[d] + 1 == b.lo[d] || b.hi[d] + 1 == a.lo[d] {
            let mut m = *a;
            m.lo[d] = a.lo[d].min(b.lo[d]);
            m.hi[d] = a.hi[d].max(b.hi[d]);
            return Some(m);
        }
    }
    None
}

/// Merges disjoint boxes that share a whole face until no pair does. Box differences
/// cut along every face of the subtracted boxes; merging undoes the cuts that were not
/// needed, so fewer and larger patches come out. The first box of a mergeable pair
/// absorbs the second, scanning pairs in order, so the result is deterministic.
pub fn merge_boxes(mut boxes: Vec<IndexBox>) -> Vec<IndexBox> {
    'again: loop {
        for i in 0..boxes.len() {
            for j in i + 1..boxes.len() {
                if let Some(m) = try_merge(&boxes[i], &boxes[j]) {
                    boxes[i] = m;
                    boxes.remove(j);
                    continue 'again;
                }
            }
        }
        return boxes;
    }
}

/// Splits `bx` into boxes of at most `max_grid_size` cells per axis, cutting only at
/// absolute multiples of `unit` (an index divisible by `unit`), and spreading the units
/// of an axis evenly over its pieces (sizes differ by at most one unit).
///
/// The cuts stay on the global unit lattice even for a box whose ends are not aligned
/// (a box clipped by the proper-nesting region or the domain): the fine level's boxes must
/// remain unions of whole coarse cells and keep their interior faces on the blocking
/// factor. Pieces are ordered x fastest, then y, then z. Level 0 is cut the same way.
///
/// # Panics
/// If `max_grid_size < unit` on an axis that needs cutting (no aligned cut can honour it).
pub fn chop_aligned(bx: &IndexBox, max_grid_size: i64, unit: i64, dim: usize) -> Vec<IndexBox> {
    if bx.is_empty() {
        return Vec::new();
    }
    let unit = unit.max(1);
    let mut cuts: Vec<Vec<(i64, i64)>> = Vec::with_capacity(3);
    for d in 0..3 {
        let (lo, hi) = (bx.lo[d], bx.hi[d]);
        if d >= dim || hi - lo < max_grid_size {
            cuts.push(vec![(lo, hi)]);
            continue;
        }
        assert!(
            max_grid_size >= unit,
            "max_grid_size {max_grid_size} is smaller than the alignment unit {unit}"
        );
        let first_unit = lo.div_euclid(unit);
        let units = hi.div_euclid(unit) - first_unit + 1;
        let per_piece = max_grid_size / unit;
        let pieces = (units + per_piece - 1) / per_piece;
        let base = units / pieces;
        let extra = units % pieces;
        let mut axis = Vec::with_capacity(pieces as usize);
        let mut u = first_unit;
        let mut start = lo;
        for n in 0..pieces {
            u += base + i64::from(n < extra);
            let end = (u * unit - 1).min(hi);
            axis.push((start, end));
            start = end + 1;
        }
        cuts.push(axis);
    }
    let mut out = Vec::new();
    for &(zl, zh) in &cuts[2] {
        for &(yl, yh) in &cuts[1] {
            for &(xl, xh) in &cuts[0] {
                out.push(IndexBox::new([xl, yl, zl], [xh, yh, zh]));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn b2(lo: [i64; 2], hi: [i64; 2]) -> IndexBox {
        IndexBox::new([lo[0], lo[1], 0], [hi[0], hi[1], 0])
    }

    #[test]
    fn box_index_answers_as_a_linear_scan() {
        // Boxes of mixed sizes (overlapping, negative coordinates, one empty), queried
        // with boxes and cells all over and around them.
        let mut seed = 12345u64;
        let mut next = |n: i64| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 33) % n as u64) as i64
        };
        let mut boxes: Vec<IndexBox> = (0..60)
            .map(|_| {
                let lo = [next(80) - 20, next(80) - 20];
                b2(lo, [lo[0] + next(12), lo[1] + next(24)])
            })
            .collect();
        boxes.push(IndexBox::new([5, 5, 0], [4, 4, 0]));
        let index = BoxIndex::new(&boxes);
        for _ in 0..500 {
            let lo = [next(120) - 40, next(120) - 40];
            let q = b2(lo, [lo[0] + next(30), lo[1] + next(30)]);
            let scan: Vec<usize> = (0..boxes.len()).filter(|&n| boxes[n].intersects(&q)).collect();
            assert_eq!(index.intersecting(&q), scan, "query {q}");
            let p = [lo[0], lo[1], 0];
            assert_eq!(
                index.containing(p),
                boxes.iter().position(|b| b.contains(p)),
                "cell {p:?}"
            );
        }
        assert!(index.intersecting(&b2([0, 0], [-1, 0])).is_empty());
        assert_eq!(
            index.intersecting(&b2([-1000, -1000], [1000, 1000])).len(),
            boxes.len() - 1
        );
    }

    #[test]
    fn difference_is_exact_and_disjoint() {
        let a = b2([0, 0], [9, 9]);
        let b = b2([3, 4], [5, 12]);
        let d = box_difference(&a, &b);
        let total: u64 = d.iter().map(|x| x.num_cells()).sum();
        assert_eq!(total, a.num_cells() - a.intersect(&b).num_cells());
        for (i, x) in d.iter().enumerate() {
            assert!(!x.intersects(&b));
            assert!(a.contains_box(x));
            for y in &d[i + 1..] {
                assert!(!x.intersects(y));
            }
        }
        assert_eq!(box_difference(&a, &b2([20, 20], [21, 21])), vec![a]);
        assert!(box_difference(&a, &a).is_empty());
    }

    #[test]
    fn merging_undoes_unneeded_cuts() {
        let a = b2([0, 0], [15, 15]);
        let pieces = subtract_all(vec![a], &[b2([4, 4], [7, 7])]);
        let mut all = pieces.clone();
        all.push(b2([4, 4], [7, 7]));
        assert_eq!(merge_boxes(all), vec![a]);
    }

    #[test]
    fn aligned_chop_keeps_the_unit_lattice() {
        // A clipped box: ends off the lattice of 8, interior cuts on it.
        let bx = IndexBox::new([2, 0, 0], [77, 0, 0]);
        let pieces = chop_aligned(&bx, 32, 8, 1);
        assert_eq!(pieces.first().unwrap().lo[0], 2);
        assert_eq!(pieces.last().unwrap().hi[0], 77);
        for w in pieces.windows(2) {
            assert_eq!(w[0].hi[0] + 1, w[1].lo[0]);
            assert_eq!(w[1].lo[0] % 8, 0);
        }
        assert!(pieces.iter().all(|p| p.size()[0] <= 32));
        // An aligned box gives even pieces.
        let sizes: Vec<i64> = chop_aligned(&IndexBox::new([0, 0, 0], [95, 0, 0]), 64, 8, 1)
            .iter()
            .map(|p| p.size()[0])
            .collect();
        assert_eq!(sizes, vec![48, 48]);
    }
}
