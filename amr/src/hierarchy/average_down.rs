//! Average-down (the data of a coarse level under a finer one replaced by volume averages
//! of the finer level), and the copy where two lists of patches overlap, which it and the
//! regrid (old data of a level into its new patches) share.

use super::{Activity, Hierarchy};
use crate::comm::Comm;
use crate::geometry::IndexBox;
use crate::interpolate::restrict;
use crate::patch::Patch;
use rayon::prelude::*;

impl Hierarchy<'_> {
    /// Replaces the data of level l - 1 under level l by volume averages of level l.
    pub(super) fn average_down(&mut self, l: usize) {
        self.activity = Activity {
            level: l,
            what: "averaging down onto the coarser level",
        };
        let ratio = self.params.ref_ratios[l - 1];
        let dim = self.geoms[l].dim;
        let ncomp = self.comps.len();
        let (coarser, rest) = self.levels.split_at_mut(l);
        let fine = &rest[0].level;
        let coarse = &mut coarser[l - 1].level;
        let me = self.comm.rank();
        // Every fine patch of this rank averaged onto its coarsening, in parallel over
        // the fine patches (which balances better than over the coarse ones: a few
        // coarse patches hold most of the fine level)...
        let averages: Vec<Option<Patch>> = fine
            .patches
            .par_iter()
            .zip(&fine.owners)
            .map(|(f, &o)| {
                (o == me).then(|| {
                    let cb = f.valid.coarsen(ratio, dim);
                    let mut a = Patch::new(cb, [0; 3], ncomp);
                    restrict(f, &mut a, &cb, ratio, dim);
                    a
                })
            })
            .collect();
        // ...then copied into the coarse patches under them: in parallel on this rank,
        // sent to the other ranks'.
        let coarsened: Vec<IndexBox> = fine.patches.iter().map(|f| f.valid.coarsen(ratio, dim)).collect();
        let under = crate::boxops::BoxIndex::new(&coarsened);
        let overlaps: Vec<Vec<(usize, IndexBox)>> = coarse
            .patches
            .par_iter()
            .map(|c| {
                under
                    .intersecting(&c.valid)
                    .into_iter()
                    .map(|i| (i, coarsened[i].intersect(&c.valid)))
                    .collect()
            })
            .collect();
        copy_overlaps(
            &self.comm,
            ncomp,
            |i| averages[i].as_ref().expect("this rank owns the fine patch"),
            &fine.owners,
            &mut coarse.patches,
            &coarse.owners,
            &overlaps,
        );
    }
}

/// Copies the cells where two lists of patches overlap: into every destination patch `d`
/// of this rank, the cells `region` of source patch `s` for each `(s, region)` in
/// `overlaps[d]`. In parallel over the destinations where one rank owns both patches;
/// sent by the source's owner otherwise. `source(s)` is asked only for this rank's
/// sources. Collective: every rank passes the same `overlaps` and owners.
pub(super) fn copy_overlaps<'s>(
    comm: &Comm,
    ncomp: usize,
    source: impl Fn(usize) -> &'s Patch + Sync,
    source_owners: &[usize],
    dest: &mut [Patch],
    dest_owners: &[usize],
    overlaps: &[Vec<(usize, IndexBox)>],
) {
    let me = comm.rank();
    dest.par_iter_mut()
        .zip(overlaps)
        .zip(dest_owners)
        .filter(|(_, &o)| o == me)
        .for_each(|((d, list), _)| {
            for (s, region) in list.iter().filter(|(s, _)| source_owners[*s] == me) {
                let from = source(*s);
                d.blend_from(from, from, 1.0, region);
            }
        });
    let across: Vec<(usize, usize, IndexBox)> = overlaps
        .iter()
        .enumerate()
        .flat_map(|(d, list)| list.iter().map(move |&(s, region)| (d, s, region)))
        .filter(|&(d, s, _)| dest_owners[d] != source_owners[s])
        .collect();
    crate::comm::route(
        comm,
        across.len(),
        |k| source_owners[across[k].1],
        |k| dest_owners[across[k].0],
        |k| ncomp * across[k].2.num_cells() as usize,
        |k, out| source(across[k].1).pack(&across[k].2, out),
        |k, values| dest[across[k].0].unpack(&across[k].2, values),
    );
}
