//! Same-level ghost-cell exchange, periodic images included.
//!
//! A plan lists, for every patch, which regions of its ghost cells come from which other
//! patch's valid cells. It is built once per box layout and reused every stage.
//!
//! An exchange goes through outboxes, one per source patch: the source *publishes* the
//! values of all its copies into its outbox, the copies that cross ranks are
//! *delivered* into the destination rank's copy of that outbox, and each destination
//! *scatters* from the outboxes of its sources. Writing every outbox before reading any
//! means no patch is read while it is written, so the result does not depend on the
//! number of threads or ranks. Because the source writes its own outbox, the publishing
//! can happen inside the same parallel pass that updated the patch (see
//! [`crate::level::Level::patches_and_exchange`]), while the data are in cache.

use crate::boxops::BoxIndex;
use crate::comm::{route, Comm};
use crate::geometry::{iv_add, Geometry, IndexBox, IntVect};
use crate::patch::Patch;
use rayon::prelude::*;

/// One copy: cells `region` of the destination patch take the values of cells
/// `region + shift` of patch `source` (a nonzero shift is a periodic image). The values
/// start `offset` cells (times the component count) into the source's outbox.
#[derive(Clone, Debug, PartialEq)]
pub struct CopyItem {
    pub source: usize,
    pub region: IndexBox,
    pub shift: IntVect,
    pub offset: usize,
}

/// The copies that fill the ghost cells of every patch of one level.
#[derive(Clone, Debug, Default)]
pub struct ExchangePlan {
    /// `copies[i]`: the copies into patch `i`.
    pub copies: Vec<Vec<CopyItem>>,
    /// `sends[j]`: the copies out of patch `j`, as (destination, index in its copies), in
    /// the order of `j`'s outbox.
    sends: Vec<Vec<(usize, usize)>>,
    /// Cells in each patch's outbox.
    outbox_cells: Vec<usize>,
}

impl ExchangePlan {
    /// Plans the exchange among patches with valid boxes `boxes` and ghost width `ghost`.
    pub fn new(boxes: &[IndexBox], ghost: IntVect, geom: &Geometry) -> Self {
        let shifts = periodic_shifts(geom);
        let index = BoxIndex::new(boxes);
        let mut copies: Vec<Vec<CopyItem>> = boxes
            .par_iter()
            .enumerate()
            .map(|(dst, dst_box)| {
                let grown = dst_box.grow(ghost);
                // (source, shift) of the source boxes whose image meets the grown box, in
                // source order, then shift order.
                let mut pairs: Vec<(usize, usize)> = shifts
                    .iter()
                    .enumerate()
                    .flat_map(|(n, shift)| {
                        index
                            .intersecting(&grown.shift(*shift))
                            .into_iter()
                            .map(move |src| (src, n))
                    })
                    .filter(|&(src, n)| src != dst || shifts[n] != [0; 3])
                    .collect();
                pairs.sort_unstable();
                pairs
                    .into_iter()
                    .map(|(src, n)| {
                        let shift = shifts[n];
                        // Destination cells p whose image p + shift lies in src's valid box.
                        CopyItem {
                            source: src,
                            region: grown.intersect(&boxes[src].shift([-shift[0], -shift[1], -shift[2]])),
                            shift,
                            offset: 0,
                        }
                    })
                    .collect()
            })
            .collect();
        // Outboxes in destination order, so every rank lays them out alike.
        let mut sends = vec![Vec::new(); boxes.len()];
        let mut outbox_cells = vec![0; boxes.len()];
        for (dst, items) in copies.iter_mut().enumerate() {
            for (k, it) in items.iter_mut().enumerate() {
                it.offset = outbox_cells[it.source];
                outbox_cells[it.source] += it.region.num_cells() as usize;
                sends[it.source].push((dst, k));
            }
        }
        ExchangePlan {
            copies,
            sends,
            outbox_cells,
        }
    }

    /// Fills every ghost cell covered by another patch (or a periodic image), all
    /// patches in this process.
    pub fn fill(&self, patches: &mut [Patch]) {
        let mut outboxes = Outboxes::default();
        let owners = vec![0; patches.len()];
        let ncomp = patches.first().map_or(0, |p| p.ncomp());
        outboxes.gather(self, patches, &owners, &Comm::single(), ncomp);
        let (exchange, _) = outboxes.reader_and_next(self, &owners, 0, patches.len());
        patches
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, patch)| exchange.scatter(i, patch));
    }

    /// Writes the values of every copy out of patch `j` into `outbox`.
    pub fn publish(&self, j: usize, patch: &Patch, outbox: &mut Vec<f64>) {
        outbox.clear();
        for &(dst, k) in &self.sends[j] {
            let it = &self.copies[dst][k];
            patch.pack(&it.region.shift(it.shift), outbox);
        }
    }
}

/// The outboxes of a level's exchange: two sets, so that a pass can publish the next
/// fill's values while scattering the current one's, and the values this rank received
/// from other ranks' patches. The storage is kept from fill to fill.
#[derive(Clone, Debug, Default)]
pub struct Outboxes {
    sets: [Vec<Vec<f64>>; 2],
    received: Vec<Vec<f64>>,
    /// The set the next scatter reads.
    current: usize,
}

impl Outboxes {
    /// Collective: every patch of this rank publishes into the current set from its
    /// present valid cells, and the copies across ranks are delivered.
    pub fn gather(&mut self, plan: &ExchangePlan, patches: &[Patch], owners: &[usize], comm: &Comm, ncomp: usize) {
        let me = comm.rank();
        let set = &mut self.sets[self.current];
        set.resize_with(plan.sends.len(), Vec::new);
        set.par_iter_mut()
            .enumerate()
            .filter(|(j, _)| owners[*j] == me)
            .for_each(|(j, outbox)| plan.publish(j, &patches[j], outbox));
        self.deliver(plan, owners, comm, ncomp);
    }

    /// Collective: after every patch of this rank published into the next set, delivers
    /// its copies across ranks and makes it the current set.
    pub fn published(&mut self, plan: &ExchangePlan, owners: &[usize], comm: &Comm, ncomp: usize) {
        self.current = 1 - self.current;
        self.deliver(plan, owners, comm, ncomp);
    }

    /// Sends the current set's copies between ranks into `received`.
    fn deliver(&mut self, plan: &ExchangePlan, owners: &[usize], comm: &Comm, ncomp: usize) {
        if comm.size() == 1 {
            return;
        }
        let me = comm.rank();
        self.received.resize_with(plan.sends.len(), Vec::new);
        for (j, inbox) in self.received.iter_mut().enumerate() {
            if owners[j] != me {
                inbox.resize(ncomp * plan.outbox_cells[j], 0.0);
            }
        }
        // (destination, copy) of every copy whose ends are on different ranks.
        let across: Vec<(usize, &CopyItem)> = plan
            .copies
            .iter()
            .enumerate()
            .flat_map(|(dst, items)| items.iter().map(move |it| (dst, it)))
            .filter(|(dst, it)| owners[it.source] != owners[*dst])
            .collect();
        let (set, received) = (&self.sets[self.current], &mut self.received);
        route(
            comm,
            across.len(),
            |k| owners[across[k].1.source],
            |k| owners[across[k].0],
            |k| ncomp * across[k].1.region.num_cells() as usize,
            |k, out| {
                let it = across[k].1;
                let at = ncomp * it.offset;
                out.extend_from_slice(&set[it.source][at..at + ncomp * it.region.num_cells() as usize]);
            },
            |k, values| {
                let it = across[k].1;
                let at = ncomp * it.offset;
                received[it.source][at..at + values.len()].copy_from_slice(values);
            },
        );
    }

    /// What the next scatter reads, and the other set (one outbox per patch), which a
    /// pass may publish into.
    pub fn reader_and_next<'a>(
        &'a mut self,
        plan: &'a ExchangePlan,
        owners: &'a [usize],
        me: usize,
        npatches: usize,
    ) -> (GatheredExchange<'a>, &'a mut [Vec<f64>]) {
        let [a, b] = &mut self.sets;
        let (current, next) = if self.current == 0 { (a, b) } else { (b, a) };
        next.resize_with(npatches, Vec::new);
        let reader = GatheredExchange {
            plan,
            set: current,
            received: &self.received,
            owners,
            me,
        };
        (reader, next)
    }
}

/// The values of one fill, gathered in the outboxes, to scatter patch by patch.
pub struct GatheredExchange<'a> {
    plan: &'a ExchangePlan,
    set: &'a [Vec<f64>],
    received: &'a [Vec<f64>],
    owners: &'a [usize],
    me: usize,
}

impl GatheredExchange<'_> {
    /// Writes patch `i`'s ghost cells that other patches (or periodic images) cover.
    pub fn scatter(&self, i: usize, patch: &mut Patch) {
        let ncomp = patch.ncomp();
        for it in &self.plan.copies[i] {
            let outbox = if self.owners[it.source] == self.me {
                &self.set[it.source]
            } else {
                &self.received[it.source]
            };
            let at = ncomp * it.offset;
            patch.unpack(&it.region, &outbox[at..at + ncomp * it.region.num_cells() as usize]);
        }
    }

    /// Writes the values of every copy out of patch `j` (updated) into `outbox`, for
    /// the next fill.
    pub fn publish(&self, j: usize, patch: &Patch, outbox: &mut Vec<f64>) {
        self.plan.publish(j, patch, outbox);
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
