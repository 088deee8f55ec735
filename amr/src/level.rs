//! A level: the patches that tile part of one index space, and their exchange plan.
//!
//! Every rank knows every patch's box and owner; only the owner holds its data (the
//! others keep a placeholder without storage, so that patch indices are global and every
//! plan is the same on every rank).

use crate::boundary::Boundaries;
use crate::boxops::BoxIndex;
use crate::comm::Comm;
use crate::component::ComponentInfo;
use crate::exchange::{ExchangePlan, GatheredExchange, Outboxes};
use crate::geometry::{Geometry, IndexBox, IntVect};
use crate::patch::Patch;
use ndarray::Array4;
use rayon::prelude::*;

/// The patches of one refinement level.
#[derive(Clone, Debug)]
pub struct Level {
    pub geom: Geometry,
    /// Every patch of the level, in the global order; those of other ranks are
    /// placeholders without data ([`Level::is_local`]).
    pub patches: Vec<Patch>,
    /// The rank that owns each patch.
    pub owners: Vec<usize>,
    pub comm: Comm,
    /// Components of every patch's data.
    pub ncomp: usize,
    plan: ExchangePlan,
    /// The exchange's values, kept so that their storage is reused.
    outboxes: Outboxes,
}

impl Level {
    /// A level of zeroed patches on `boxes`, all owned by this (the only) process.
    pub fn new(geom: Geometry, boxes: &[IndexBox], ghost: IntVect, ncomp: usize) -> Self {
        Self::replacing(geom, boxes, ghost, ncomp, vec![0; boxes.len()], Comm::single(), None).0
    }

    /// A level of patches on `boxes`, patch `i` owned by rank `owners[i]` of `comm`:
    /// zeroed here when this rank owns it, a placeholder otherwise. Given an `old`
    /// level (a regrid's new layout of it), a patch of this rank whose box an old patch
    /// of this rank has takes that patch whole (its valid data stay; its ghost cells are
    /// stale until the next fill), and the old one becomes a placeholder: a regrid that
    /// moves a few boxes then allocates and copies only those. Also returns which
    /// patches were taken.
    pub fn replacing(
        geom: Geometry,
        boxes: &[IndexBox],
        ghost: IntVect,
        ncomp: usize,
        owners: Vec<usize>,
        comm: Comm,
        mut old: Option<&mut Level>,
    ) -> (Self, Vec<bool>) {
        assert_eq!(owners.len(), boxes.len(), "one owner per patch");
        let me = comm.rank();
        // The old boxes are disjoint: the one holding a new box's low corner is the only
        // candidate for the same box.
        let old_index = old.as_deref().map(|l| BoxIndex::new(&l.boxes()));
        let mut taken: Vec<Option<Patch>> = boxes
            .iter()
            .zip(&owners)
            .map(|(b, &o)| {
                let old = old.as_deref_mut().filter(|_| o == me)?;
                let j = old_index.as_ref()?.containing(b.lo)?;
                let same = old.patches[j].valid == *b && old.patches[j].ghost == ghost && old.owners[j] == me;
                same.then(|| std::mem::replace(&mut old.patches[j], Patch::placeholder(*b, ghost)))
            })
            .collect();
        let reused = taken.iter().map(Option::is_some).collect();
        let patches = taken
            .par_iter_mut()
            .zip(boxes)
            .zip(&owners)
            .map(|((t, b), &o)| match t.take() {
                Some(p) => p,
                None if o == me => Patch::new(*b, ghost, ncomp),
                None => Patch::placeholder(*b, ghost),
            })
            .collect();
        let plan = ExchangePlan::new(boxes, ghost, &geom);
        let level = Level {
            geom,
            patches,
            owners,
            comm,
            ncomp,
            plan,
            outboxes: Outboxes::default(),
        };
        (level, reused)
    }

    /// Whether this rank holds the data of patch `i`.
    pub fn is_local(&self, i: usize) -> bool {
        self.owners[i] == self.comm.rank()
    }

    pub fn boxes(&self) -> Vec<IndexBox> {
        self.patches.iter().map(|p| p.valid).collect()
    }

    pub fn num_cells(&self) -> u64 {
        self.patches.iter().map(|p| p.valid.num_cells()).sum()
    }

    /// Fills all ghost cells of a level that has no coarser level: from neighbouring
    /// patches and periodic images, then from the physical boundary conditions.
    pub fn fill_ghosts(&mut self, bcs: &Boundaries, comps: &[ComponentInfo], time: f64) {
        let geom = self.geom.clone();
        self.fill_ghosts_with(|_, p| bcs.fill(p, &geom, comps, time));
    }

    /// Fills all ghost cells: from neighbouring patches and periodic images, then
    /// `rest(i, patch)` (coarse-fine interpolation, physical boundaries). One parallel
    /// pass over the patches after the exchange's gather.
    pub fn fill_ghosts_with(&mut self, rest: impl Fn(usize, &mut Patch) + Sync) {
        self.gather_exchange();
        let (patches, exchange, _, local) = self.patches_and_exchange();
        patches
            .par_iter_mut()
            .enumerate()
            .filter(|(i, _)| local(*i))
            .for_each(|(i, p)| {
                exchange.scatter(i, p);
                rest(i, p);
            });
    }

    /// The first half of a ghost fill (collective): collects the values the exchange
    /// copies between patches (after the last change of the valid cells, before any
    /// ghost cell is written).
    pub fn gather_exchange(&mut self) {
        self.outboxes
            .gather(&self.plan, &self.patches, &self.owners, &self.comm, self.ncomp);
    }

    /// For a parallel pass over the patches that also does other work: the patches,
    /// writable; the values [`Level::gather_exchange`] collected, to scatter into them
    /// patch by patch; one outbox per patch, into which the pass may publish each
    /// patch's updated values for the next fill ([`GatheredExchange::publish`], then
    /// [`Level::exchange_published`] instead of the next gather); and which patches are
    /// this rank's.
    pub fn patches_and_exchange(
        &mut self,
    ) -> (
        &mut [Patch],
        GatheredExchange<'_>,
        &mut [Vec<f64>],
        impl Fn(usize) -> bool + Sync + '_,
    ) {
        let (owners, me) = (&self.owners, self.comm.rank());
        let n = self.patches.len();
        let (reader, next) = self.outboxes.reader_and_next(&self.plan, owners, me, n);
        (&mut self.patches, reader, next, move |i: usize| owners[i] == me)
    }

    /// Collective: after a pass in which every patch of this rank published its values
    /// (see [`Level::patches_and_exchange`]), makes them what the next fill scatters.
    pub fn exchange_published(&mut self) {
        self.outboxes
            .published(&self.plan, &self.owners, &self.comm, self.ncomp);
    }

    /// Collective: arrays of `ncomp` components on the valid box of every patch, given
    /// for this rank's patches (`local[i]` for patch `i`, `None` for the others),
    /// collected on rank 0 in patch order (`None` on the other ranks). Checkpoints and
    /// plotfiles are written from rank 0.
    pub fn gather_to_root(&self, mut local: Vec<Option<Array4<f64>>>, ncomp: usize) -> Option<Vec<Array4<f64>>> {
        let me = self.comm.rank();
        let shape = |i: usize| {
            let s = self.patches[i].valid.size();
            (ncomp, s[2] as usize, s[1] as usize, s[0] as usize)
        };
        if self.comm.size() == 1 {
            return Some(local.into_iter().map(|a| a.expect("every patch is local")).collect());
        }
        let mut outgoing = vec![Vec::new(); self.comm.size()];
        for a in local.iter().flatten() {
            outgoing[0].extend(a.iter());
        }
        let incoming = self.comm.exchange(outgoing);
        if me != 0 {
            return None;
        }
        let mut read = vec![0usize; self.comm.size()];
        let arrays = (0..self.patches.len())
            .map(|i| {
                let from = self.owners[i];
                if from == 0 {
                    return local[i].take().expect("rank 0 gave its patches");
                }
                let sh = shape(i);
                let n = sh.0 * sh.1 * sh.2 * sh.3;
                let values = incoming[from][read[from]..read[from] + n].to_vec();
                read[from] += n;
                Array4::from_shape_vec(sh, values).expect("sizes agree")
            })
            .collect();
        Some(arrays)
    }

    /// This rank's patches, in parallel, with their global indices.
    pub fn local_patches_mut(&mut self) -> impl ParallelIterator<Item = (usize, &mut Patch)> + '_ {
        let (owners, me) = (&self.owners, self.comm.rank());
        self.patches
            .par_iter_mut()
            .enumerate()
            .filter(move |(i, _)| owners[*i] == me)
    }
}
