//! Average-down: the data of a coarse level under a finer one replaced by volume averages
//! of the finer level.

use super::{Activity, Hierarchy};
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
        let fine_owners = &fine.owners;
        let averages: Vec<Option<Patch>> = fine
            .patches
            .par_iter()
            .zip(fine_owners)
            .map(|(f, &o)| {
                (o == me).then(|| {
                    let cb = f.valid.coarsen(ratio, dim);
                    let mut a = Patch::new(cb, [0; 3], ncomp);
                    restrict(f, &mut a, &cb, ratio, dim);
                    a
                })
            })
            .collect();
        // ...then copied into the coarse patches of this rank...
        let coarsened: Vec<IndexBox> = fine.patches.iter().map(|f| f.valid.coarsen(ratio, dim)).collect();
        let under = crate::boxops::BoxIndex::new(&coarsened);
        let coarse_owners = coarse.owners.clone();
        coarse
            .patches
            .par_iter_mut()
            .zip(&coarse_owners)
            .filter(|(_, &o)| o == me)
            .for_each(|(c, _)| {
                for i in under.intersecting(&c.valid) {
                    if let Some(a) = &averages[i] {
                        c.blend_from(a, a, 1.0, &a.valid.intersect(&c.valid));
                    }
                }
            });
        if self.comm.size() == 1 {
            return;
        }
        // ...and sent to the other ranks' coarse patches.
        let coarse_index = crate::boxops::BoxIndex::new(&coarse.boxes());
        let mut pairs = Vec::new();
        for (i, cf) in coarsened.iter().enumerate() {
            for j in coarse_index.intersecting(cf) {
                if fine_owners[i] != coarse_owners[j] {
                    pairs.push((i, j, cf.intersect(&coarse.patches[j].valid)));
                }
            }
        }
        crate::comm::route(
            &self.comm,
            pairs.len(),
            |k| fine_owners[pairs[k].0],
            |k| coarse_owners[pairs[k].1],
            |k| ncomp * pairs[k].2.num_cells() as usize,
            |k, out| {
                let (i, _, region) = pairs[k];
                averages[i]
                    .as_ref()
                    .expect("the sender owns the fine patch")
                    .gather(&region, out);
            },
            |k, values| coarse.patches[pairs[k].1].scatter(&pairs[k].2, values),
        );
    }
}
