//! Filling a fine level's ghost cells from the next coarser level.
//!
//! Ghost cells of a fine patch that no fine patch (or periodic image of one) covers,
//! and that lie inside the domain on non-periodic axes, are interpolated from coarse
//! data: linearly in time between the coarse level's old and new states (ghost cells
//! included), then in space by [`crate::interpolate::prolong`]. The coarse cells a
//! region needs are its coarsening grown by one cell (for the slopes); proper nesting
//! keeps them inside the coarse patches' grown boxes. The plan below lists, for each
//! region, which coarse patch supplies which coarse cells: valid cells first, then
//! ghost cells (which coarser levels or boundary conditions filled consistently).

use crate::boxops::{box_difference, subtract_all, BoxIndex};
use crate::comm::{route, Comm};
use crate::component::ComponentInfo;
use crate::exchange::periodic_shifts;
use crate::geometry::{Geometry, IndexBox};
use crate::interpolate::prolong;
use crate::patch::Patch;
use rayon::prelude::*;

thread_local! {
    /// Storage of this thread's coarse scratch patches, reused from region to region:
    /// fills run several times per step on every fine patch.
    static SCRATCH: std::cell::Cell<Vec<f64>> = const { std::cell::Cell::new(Vec::new()) };
}

/// One region of fine ghost cells to fill from coarse data.
#[derive(Clone, Debug)]
struct Region {
    /// Fine cells to fill (fine index space).
    fine: IndexBox,
    /// The coarse cells the interpolation reads.
    coarse: IndexBox,
    /// Pieces of `coarse`: (coarse patch, its cells to copy).
    sources: Vec<(usize, IndexBox)>,
}

/// For every patch of a fine level, the regions its coarse-fine ghost fill covers.
#[derive(Clone, Debug, Default)]
pub struct CoarseFinePlan {
    regions: Vec<Vec<Region>>,
    ratio: i64,
}

/// Why a plan cannot be built: the hierarchy is not properly nested for the stencil.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("fine patch {fine_patch}: coarse cells {missing} needed for coarse-fine interpolation lie outside every coarse patch (the hierarchy is not properly nested)")]
pub struct NestingError {
    pub fine_patch: usize,
    pub missing: IndexBox,
}

impl CoarseFinePlan {
    /// Plans the coarse fill of the ghost cells of patches `fine_boxes` (ghost width
    /// `ghost`, geometry `fine_geom`) that no fine patch covers, from coarse patches
    /// with valid boxes `coarse_boxes` and ghost width `coarse_ghost`.
    pub fn for_ghosts(
        fine_boxes: &[IndexBox],
        ghost: [i64; 3],
        fine_geom: &Geometry,
        coarse_boxes: &[IndexBox],
        coarse_ghost: [i64; 3],
        ratio: i64,
    ) -> Result<Self, NestingError> {
        let dim = fine_geom.dim;
        let shifts = periodic_shifts(fine_geom);
        let covering: Vec<IndexBox> = fine_boxes
            .iter()
            .flat_map(|b| shifts.iter().map(move |s| b.shift(*s)))
            .collect();
        // Fine cells that may take coarse data: inside the domain on non-periodic axes.
        let mut allowed = fine_geom.domain;
        for d in 0..dim {
            if fine_geom.periodic[d] {
                allowed.lo[d] = i64::MIN / 4;
                allowed.hi[d] = i64::MAX / 4;
            }
        }
        let covering_index = BoxIndex::new(&covering);
        let regions: Vec<Vec<IndexBox>> = fine_boxes
            .par_iter()
            .map(|b| {
                let shell = b.grow(ghost).intersect(&allowed);
                let near: Vec<IndexBox> = covering_index
                    .intersecting(&shell)
                    .iter()
                    .map(|&n| covering[n])
                    .collect();
                subtract_all(vec![shell], &near)
            })
            .collect();
        Self::for_regions(regions, dim, coarse_boxes, coarse_ghost, ratio)
    }

    /// Plans the coarse fill of given fine regions (`regions[i]` for fine patch `i`).
    pub fn for_regions(
        regions: Vec<Vec<IndexBox>>,
        dim: usize,
        coarse_boxes: &[IndexBox],
        coarse_ghost: [i64; 3],
        ratio: i64,
    ) -> Result<Self, NestingError> {
        let coarse_grown: Vec<IndexBox> = coarse_boxes.iter().map(|b| b.grow(coarse_ghost)).collect();
        let (valid_index, grown_index) = (BoxIndex::new(coarse_boxes), BoxIndex::new(&coarse_grown));
        let mut one = [0; 3];
        one[..dim].fill(1);
        let planned = regions
            .into_par_iter()
            .enumerate()
            .map(|(i, list)| {
                list.into_iter()
                    .map(|fine| {
                        let coarse = fine.coarsen(ratio, dim).grow(one);
                        let mut sources = Vec::new();
                        let mut remaining = vec![coarse];
                        for j in valid_index.intersecting(&coarse) {
                            take(&mut remaining, &coarse_boxes[j], j, &mut sources);
                        }
                        for j in grown_index.intersecting(&coarse) {
                            take(&mut remaining, &coarse_grown[j], j, &mut sources);
                        }
                        match remaining.first() {
                            Some(missing) => Err(NestingError {
                                fine_patch: i,
                                missing: *missing,
                            }),
                            None => Ok(Region { fine, coarse, sources }),
                        }
                    })
                    .collect::<Result<Vec<Region>, NestingError>>()
            })
            .collect::<Result<Vec<Vec<Region>>, NestingError>>()?;
        Ok(CoarseFinePlan {
            regions: planned,
            ratio,
        })
    }

    /// Collective: the coarse pieces that other ranks own for the regions of this rank's
    /// fine patches, blended in time (`old + alpha (new - old)`) by their owners, the
    /// same arithmetic as a local blend. Patch `i` of the fine level is rank
    /// `fine_owners[i]`'s, coarse patch `j` rank `coarse_owners[j]`'s.
    #[allow(clippy::too_many_arguments)]
    pub fn gather_remote(
        &self,
        fine_owners: &[usize],
        coarse_owners: &[usize],
        coarse_old: &[Patch],
        coarse_new: &[Patch],
        alpha: f64,
        ncomp: usize,
        comm: &Comm,
    ) -> RemoteSources {
        let mut remote = RemoteSources::default();
        if comm.size() == 1 {
            return remote;
        }
        let mut blocks = Vec::new();
        for (i, regions) in self.regions.iter().enumerate() {
            for (r, region) in regions.iter().enumerate() {
                for (s, (j, piece)) in region.sources.iter().enumerate() {
                    if fine_owners[i] != coarse_owners[*j] {
                        blocks.push(((i, r, s), *j, *piece));
                    }
                }
            }
        }
        route(
            comm,
            blocks.len(),
            |b| coarse_owners[blocks[b].1],
            |b| fine_owners[blocks[b].0 .0],
            |b| ncomp * blocks[b].2.num_cells() as usize,
            |b, out| {
                let (_, j, piece) = blocks[b];
                let mut blended = Patch::with_storage(piece, [0; 3], ncomp, Vec::new());
                blended.blend_from(&coarse_old[j], &coarse_new[j], alpha, &piece);
                out.extend(blended.data.iter());
            },
            |b, values| {
                remote.blocks.insert(blocks[b].0, values.to_vec());
            },
        );
        remote
    }

    /// The fine cells the plan fills in patch `i`, as boxes.
    pub fn fine_regions(&self, i: usize) -> Vec<IndexBox> {
        self.regions[i].iter().map(|r| r.fine).collect()
    }

    /// Fills the planned regions of all of this rank's `fine` patches (patch `i` is rank
    /// `fine_owners[i]`'s); see [`CoarseFinePlan::fill_patch`]. Collective.
    #[allow(clippy::too_many_arguments)]
    pub fn fill(
        &self,
        fine: &mut [Patch],
        fine_owners: &[usize],
        coarse_old: &[Patch],
        coarse_new: &[Patch],
        coarse_owners: &[usize],
        alpha: f64,
        dim: usize,
        comps: &[ComponentInfo],
        comm: &Comm,
    ) {
        let remote = self.gather_remote(
            fine_owners,
            coarse_owners,
            coarse_old,
            coarse_new,
            alpha,
            comps.len(),
            comm,
        );
        let me = comm.rank();
        fine.par_iter_mut()
            .enumerate()
            .filter(|(i, _)| fine_owners[*i] == me)
            .for_each(|(i, patch)| self.fill_patch(i, patch, coarse_old, coarse_new, alpha, dim, comps, &remote));
    }

    /// Fills the planned regions of fine patch `i` from coarse data at a time between
    /// two coarse states: `old + alpha (new - old)`, exactly `old` at alpha = 0 and
    /// exactly `new` at alpha = 1 (pass the same patches twice when there is one state).
    /// Pieces of other ranks' coarse patches come from `remote`
    /// ([`CoarseFinePlan::gather_remote`], for the same time).
    #[allow(clippy::too_many_arguments)]
    pub fn fill_patch(
        &self,
        i: usize,
        patch: &mut Patch,
        coarse_old: &[Patch],
        coarse_new: &[Patch],
        alpha: f64,
        dim: usize,
        comps: &[ComponentInfo],
        remote: &RemoteSources,
    ) {
        let ncomp = comps.len();
        let mut storage = SCRATCH.take();
        for (r, region) in self.regions[i].iter().enumerate() {
            let scratch = self.assemble(i, r, coarse_old, coarse_new, alpha, ncomp, remote, storage);
            prolong(&scratch, patch, &region.fine, self.ratio, dim, comps);
            storage = scratch.into_storage();
        }
        SCRATCH.set(storage);
    }

    /// The coarse cells region `r` of fine patch `i` reads, blended in time, on `storage`.
    #[allow(clippy::too_many_arguments)]
    fn assemble(
        &self,
        i: usize,
        r: usize,
        coarse_old: &[Patch],
        coarse_new: &[Patch],
        alpha: f64,
        ncomp: usize,
        remote: &RemoteSources,
        storage: Vec<f64>,
    ) -> Patch {
        let region = &self.regions[i][r];
        // The sources tile `region.coarse`, so every scratch value is overwritten.
        let mut scratch = Patch::with_storage(region.coarse, [0; 3], ncomp, storage);
        for (s, (j, piece)) in region.sources.iter().enumerate() {
            match remote.blocks.get(&(i, r, s)) {
                Some(values) => scratch.unpack(piece, values),
                None => scratch.blend_from(&coarse_old[*j], &coarse_new[*j], alpha, piece),
            }
        }
        scratch
    }

    /// Collective: two coarse states (the ends of a coarse interval) prolonged onto every
    /// planned region of this rank's fine patches (patch `i` is rank `fine_owners[i]`'s),
    /// in one parallel pass. `into` holds results of an earlier call on this plan, whose
    /// storage is reused.
    #[allow(clippy::too_many_arguments)]
    pub fn prolong_states(
        &self,
        fine_owners: &[usize],
        coarse: [&[Patch]; 2],
        coarse_owners: &[usize],
        dim: usize,
        comps: &[ComponentInfo],
        comm: &Comm,
        into: [&mut Prolonged; 2],
    ) {
        let ncomp = comps.len();
        let remote = coarse.map(|c| self.gather_remote(fine_owners, coarse_owners, c, c, 1.0, ncomp, comm));
        let me = comm.rank();
        let [first, second] = into;
        for p in [&mut *first, &mut *second] {
            p.regions.resize_with(self.regions.len(), Vec::new);
        }
        first
            .regions
            .par_iter_mut()
            .zip(second.regions.par_iter_mut())
            .enumerate()
            .for_each(|(i, (a, b))| {
                for (n, out) in [a, b].into_iter().enumerate() {
                    if fine_owners[i] != me {
                        out.clear();
                        continue;
                    }
                    if out.len() != self.regions[i].len() {
                        *out = self.regions[i]
                            .iter()
                            .map(|region| Patch::new(region.fine, [0; 3], ncomp))
                            .collect();
                    }
                    let mut storage = SCRATCH.take();
                    for (r, region) in self.regions[i].iter().enumerate() {
                        let scratch = self.assemble(i, r, coarse[n], coarse[n], 1.0, ncomp, &remote[n], storage);
                        prolong(&scratch, &mut out[r], &region.fine, self.ratio, dim, comps);
                        storage = scratch.into_storage();
                    }
                    SCRATCH.set(storage);
                }
            });
    }

    /// Fills the planned regions of fine patch `i` with `old + alpha (new - old)` of two
    /// prolonged coarse states: exactly `old` at alpha = 0 and `new` at alpha = 1.
    pub fn fill_patch_between(&self, i: usize, patch: &mut Patch, old: &Prolonged, new: &Prolonged, alpha: f64) {
        for (r, region) in self.regions[i].iter().enumerate() {
            let (o, n) = (&old.regions[i][r], &new.regions[i][r]);
            if alpha == 0.0 {
                patch.blend_from(o, o, 1.0, &region.fine);
            } else {
                patch.blend_from(o, n, alpha, &region.fine);
            }
        }
    }
}

/// A coarse state prolonged onto the planned regions of this rank's fine patches:
/// `regions[i][r]` holds region `r` of patch `i` (nothing for other ranks' patches).
#[derive(Debug, Default)]
pub struct Prolonged {
    regions: Vec<Vec<Patch>>,
}

/// Coarse pieces received from other ranks for one fill, by (fine patch, region,
/// source) of the plan.
#[derive(Debug, Default)]
pub struct RemoteSources {
    blocks: std::collections::HashMap<(usize, usize, usize), Vec<f64>>,
}

/// Moves the parts of `remaining` inside `source` into `sources` as pieces of patch `j`.
fn take(remaining: &mut Vec<IndexBox>, source: &IndexBox, j: usize, sources: &mut Vec<(usize, IndexBox)>) {
    let mut next = Vec::new();
    for r in remaining.iter() {
        let piece = r.intersect(source);
        if piece.is_empty() {
            next.push(*r);
        } else {
            sources.push((j, piece));
            next.extend(box_difference(r, &piece));
        }
    }
    *remaining = next;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boxops::chop_aligned;

    /// The fine cells the plan fills from coarse data, for fine patch `i`.
    fn planned(plan: &CoarseFinePlan, i: usize) -> Vec<IndexBox> {
        plan.regions[i].iter().map(|r| r.fine).collect()
    }

    #[test]
    fn ghosts_across_a_periodic_boundary_come_from_fine_images_or_coarse_ghost_cells() {
        // Coarse 16 x 16 in four patches with 3 ghost cells, periodic in x only; fine
        // ratio 2 (32 x 32), ghost width 3.
        let fine_geom = Geometry::new(2, [32, 32, 1], [0.0; 3], [1.0; 3], [true, false, false]);
        let coarse_boxes = chop_aligned(&IndexBox::new([0; 3], [15, 15, 0]), 8, 8, 2);
        let ghost = [3, 3, 0];
        let lo = IndexBox::new([0, 8, 0], [7, 15, 0]);
        let plan = CoarseFinePlan::for_ghosts(&[lo], ghost, &fine_geom, &coarse_boxes, ghost, 2).unwrap();
        // Alone on the low x face: its ghost cells beyond the face (x = -3..-1) are
        // coarse-fine cells, whose coarse cells (x = -3..0) come from the valid cells and
        // the periodic ghost cells of the coarse patches on the low x face.
        let regions = planned(&plan, 0);
        assert!(regions.iter().any(|r| r.contains([-1, 10, 0])));
        for region in &plan.regions[0] {
            let cells: u64 = region.sources.iter().map(|(_, piece)| piece.num_cells()).sum();
            assert_eq!(cells, region.coarse.num_cells(), "the sources tile the coarse cells");
            for (j, piece) in &region.sources {
                if piece.lo[0] < 0 {
                    assert_eq!(coarse_boxes[*j].lo[0], 0, "periodic ghost cells of a patch at x = 0");
                }
            }
        }
        // With a fine patch on the high x face beside it through the boundary, those
        // ghost cells are that patch's image (the same-level exchange fills them).
        let hi = IndexBox::new([24, 8, 0], [31, 15, 0]);
        let plan = CoarseFinePlan::for_ghosts(&[lo, hi], ghost, &fine_geom, &coarse_boxes, ghost, 2).unwrap();
        for (i, x) in [(0, -1), (1, 32)] {
            let regions = planned(&plan, i);
            assert!(!regions.iter().any(|r| r.contains([x, 10, 0])), "patch {i}");
            assert!(
                regions.iter().any(|r| r.contains([x, 7, 0])),
                "patch {i}: beside the image"
            );
        }
    }
}
