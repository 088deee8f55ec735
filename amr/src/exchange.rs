//! Same-level ghost-cell exchange, periodic images included.
//!
//! A plan lists, for every patch, which regions of its ghost cells come from which other
//! patch's valid cells. It is built once per box layout and reused every stage.

use crate::comm::{route, Comm};
use crate::geometry::{iv_add, Geometry, IndexBox, IntVect};
use crate::patch::Patch;
use rayon::prelude::*;

/// One copy: cells `region` of the destination patch take the values of cells
/// `region + shift` of patch `source` (a nonzero shift is a periodic image).
#[derive(Clone, Debug, PartialEq)]
pub struct CopyItem {
    pub source: usize,
    pub region: IndexBox,
    pub shift: IntVect,
}

/// The copies that fill the ghost cells of every patch of one level.
#[derive(Clone, Debug, Default)]
pub struct ExchangePlan {
    pub copies: Vec<Vec<CopyItem>>,
}

impl ExchangePlan {
    /// Plans the exchange among patches with valid boxes `boxes` and ghost width `ghost`.
    pub fn new(boxes: &[IndexBox], ghost: IntVect, geom: &Geometry) -> Self {
        let shifts = periodic_shifts(geom);
        let copies = boxes
            .par_iter()
            .enumerate()
            .map(|(dst, dst_box)| {
                let grown = dst_box.grow(ghost);
                let mut items = Vec::new();
                for (src, src_box) in boxes.iter().enumerate() {
                    for &shift in &shifts {
                        if src == dst && shift == [0; 3] {
                            continue;
                        }
                        // Destination cells p whose image p + shift lies in src's valid box.
                        let region = grown.intersect(&src_box.shift([-shift[0], -shift[1], -shift[2]]));
                        if !region.is_empty() {
                            items.push(CopyItem {
                                source: src,
                                region,
                                shift,
                            });
                        }
                    }
                }
                items
            })
            .collect();
        ExchangePlan { copies }
    }

    /// Fills every ghost cell covered by another patch (or a periodic image), all
    /// patches in this process.
    pub fn fill(&self, patches: &mut [Patch]) {
        let mut buffers = Vec::new();
        let ncomp = patches.first().map_or(0, |p| p.ncomp());
        self.gather(patches, &vec![0; patches.len()], &Comm::single(), ncomp, &mut buffers);
        patches
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, patch)| self.scatter(i, patch, &buffers[i]));
    }

    /// Collects the values (`ncomp` components) every destination patch of this rank
    /// receives into `buffers` (one per destination, the copies one after another; the
    /// caller keeps them so that their storage is reused from fill to fill): from this
    /// rank's patches directly, from other ranks' patches (`owners[j]` owns patch `j`)
    /// through [`route`].
    /// Gathering everything before writing anything means no patch is read while it is
    /// written, so the result does not depend on the number of threads or ranks.
    pub fn gather(&self, patches: &[Patch], owners: &[usize], comm: &Comm, ncomp: usize, buffers: &mut Vec<Vec<f64>>) {
        let me = comm.rank();
        let size = |it: &CopyItem| ncomp * it.region.num_cells() as usize;
        buffers.resize_with(self.copies.len(), Vec::new);
        self.copies
            .par_iter()
            .zip(buffers.par_iter_mut())
            .enumerate()
            .filter(|(dst, _)| owners[*dst] == me)
            .for_each(|(_, (items, buf))| {
                buf.clear();
                for it in items {
                    if owners[it.source] == me {
                        patches[it.source].gather(&it.region.shift(it.shift), buf);
                    } else {
                        // Filled from the owner's message below.
                        buf.resize(buf.len() + size(it), 0.0);
                    }
                }
            });
        if comm.size() == 1 {
            return;
        }
        // The copies between ranks, with where each lands in its destination's buffer.
        let mut across = Vec::new();
        for (dst, items) in self.copies.iter().enumerate() {
            let mut offset = 0;
            for it in items {
                if owners[it.source] != owners[dst] {
                    across.push((dst, it, offset));
                }
                offset += size(it);
            }
        }
        route(
            comm,
            across.len(),
            |k| owners[across[k].1.source],
            |k| owners[across[k].0],
            |k| size(across[k].1),
            |k, out| {
                let it = across[k].1;
                patches[it.source].gather(&it.region.shift(it.shift), out);
            },
            |k, values| {
                let (dst, _, offset) = across[k];
                buffers[dst][offset..offset + values.len()].copy_from_slice(values);
            },
        );
    }

    /// Writes the values [`ExchangePlan::gather`] collected for patch `i` into it.
    pub fn scatter(&self, i: usize, patch: &mut Patch, values: &[f64]) {
        let mut rest = values;
        for it in &self.copies[i] {
            let (mine, after) = rest.split_at(patch.ncomp() * it.region.num_cells() as usize);
            patch.scatter(&it.region, mine);
            rest = after;
        }
    }
}

/// The shifts by which periodic images of the domain are displaced (zero included).
pub fn periodic_shifts(geom: &Geometry) -> Vec<IntVect> {
    let len = geom.domain.size();
    let mut shifts = vec![[0i64; 3]];
    for d in 0..geom.dim {
        if !geom.periodic[d] {
            continue;
        }
        let mut more = Vec::new();
        for s in &shifts {
            for sign in [-1, 1] {
                let mut e = [0; 3];
                e[d] = sign * len[d];
                more.push(iv_add(*s, e));
            }
        }
        shifts.extend(more);
    }
    shifts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boxops::chop_aligned;

    #[test]
    fn periodic_exchange_fills_every_ghost_with_its_image() {
        let geom = Geometry::new(2, [16, 12, 1], [0.0; 3], [1.0; 3], [true, true, false]);
        let boxes = chop_aligned(&geom.domain, 8, 4, 2);
        let ghost = [3, 3, 0];
        let value = |p: IntVect| (p[0].rem_euclid(16) * 100 + p[1].rem_euclid(12)) as f64;
        let mut patches: Vec<Patch> = boxes
            .iter()
            .map(|b| {
                let mut p = Patch::new(*b, ghost, 1);
                for c in b.cells() {
                    p.set(0, c, value(c));
                }
                p
            })
            .collect();
        ExchangePlan::new(&boxes, ghost, &geom).fill(&mut patches);
        for p in &patches {
            for c in p.grown().cells() {
                assert_eq!(p.get(0, c), value(c), "cell {c:?} of patch {}", p.valid);
            }
        }
    }
}
