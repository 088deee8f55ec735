//! A level: the patches that tile part of one index space, and their exchange plan.

use crate::boundary::Boundaries;
use crate::component::ComponentInfo;
use crate::exchange::ExchangePlan;
use crate::geometry::{Geometry, IndexBox, IntVect};
use crate::patch::Patch;
use rayon::prelude::*;

/// The exchange values gathered for every patch of a level.
pub struct GatheredExchange<'a> {
    plan: &'a ExchangePlan,
    values: &'a [Vec<f64>],
}

impl GatheredExchange<'_> {
    /// Writes patch `i`'s ghost cells that other patches (or periodic images) cover.
    pub fn scatter(&self, i: usize, patch: &mut Patch) {
        self.plan.scatter(i, patch, &self.values[i]);
    }
}

/// The patches of one refinement level.
#[derive(Clone, Debug)]
pub struct Level {
    pub geom: Geometry,
    pub patches: Vec<Patch>,
    plan: ExchangePlan,
    /// The exchange's gathered values, kept so that their storage is reused.
    exchange_buffers: Vec<Vec<f64>>,
}

impl Level {
    /// A level of zeroed patches on `boxes`.
    pub fn new(geom: Geometry, boxes: &[IndexBox], ghost: IntVect, ncomp: usize) -> Self {
        let patches = boxes.iter().map(|b| Patch::new(*b, ghost, ncomp)).collect();
        let plan = ExchangePlan::new(boxes, ghost, &geom);
        Level {
            geom,
            patches,
            plan,
            exchange_buffers: Vec::new(),
        }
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
        let (patches, exchange) = self.patches_and_exchange();
        patches.par_iter_mut().enumerate().for_each(|(i, p)| {
            exchange.scatter(i, p);
            rest(i, p);
        });
    }

    /// The first half of a ghost fill: collects the values the exchange copies between
    /// patches (after the last change of the valid cells, before any ghost cell is
    /// written).
    pub fn gather_exchange(&mut self) {
        self.plan.gather(&self.patches, &mut self.exchange_buffers);
    }

    /// The patches, writable, and the values [`Level::gather_exchange`] collected, to
    /// scatter into them patch by patch (in a parallel pass that also does other work).
    pub fn patches_and_exchange(&mut self) -> (&mut [Patch], GatheredExchange<'_>) {
        (
            &mut self.patches,
            GatheredExchange {
                plan: &self.plan,
                values: &self.exchange_buffers,
            },
        )
    }

    /// Sum of each component times cell volume over the valid cells (conservation checks).
    pub fn integrals(&self) -> Vec<f64> {
        let dx = self.geom.dx();
        let vol = dx[0] * dx[1] * dx[2];
        let ncomp = self.patches.first().map_or(0, |p| p.ncomp());
        let mut sums = vec![0.0; ncomp];
        for p in &self.patches {
            for (c, s) in sums.iter_mut().enumerate() {
                *s += p.valid.cells().map(|q| p.get(c, q)).sum::<f64>() * vol;
            }
        }
        sums
    }
}
