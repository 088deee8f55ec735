//! Tagging (refinement criteria on a level) and regridding: new boxes clustered from the
//! tags, and the rebuild of the levels whose boxes changed.

use super::average_down::copy_overlaps;
use super::{Activity, CriterionFlags, Hierarchy, HierarchyError};
use crate::cluster::{cover_for_finer, make_fine_boxes, morton_order, TagBitmap};
use crate::coarse_fine::CoarseFinePlan;
use crate::geometry::IndexBox;
use crate::integrator::patch_geometry;
use crate::physics::LevelEvent;
use crate::tagging::{evaluate, NamedCriterion, PatchFields};
use ndarray::Array4;
use rayon::prelude::*;

impl Hierarchy<'_> {
    /// Tags of level `l` (ghost cells filled) at time `t` from every criterion that
    /// applies there, buffered by `n_error_buf`; adds to the per-criterion counts.
    pub(super) fn tag_level(&mut self, l: usize, t: f64) -> Result<TagBitmap, HierarchyError> {
        let per_criterion = self.evaluate_criteria(l, t)?;
        let geom = &self.geoms[l];
        // The bitmap spans the level's patches and the buffer around them, not the whole
        // (possibly huge) domain of a fine level.
        let boxes = self.levels[l].level.boxes();
        let mut bbox = boxes[0];
        for b in &boxes[1..] {
            for d in 0..3 {
                bbox.lo[d] = bbox.lo[d].min(b.lo[d]);
                bbox.hi[d] = bbox.hi[d].max(b.hi[d]);
            }
        }
        let mut grow = [0; 3];
        grow[..geom.dim].fill(self.params.regrid.n_error_buf);
        let mut tags = TagBitmap::new(bbox.grow(grow).intersect(&geom.domain));
        let mut counts = Vec::new();
        for criterion in &per_criterion {
            let mut count = 0;
            for (patch, flags) in self.levels[l].level.patches.iter().zip(&criterion.per_patch) {
                let (lo, s) = (patch.valid.lo, patch.valid.size());
                for (i, _) in flags.iter().enumerate().filter(|(_, &flag)| flag) {
                    let i = i as i64;
                    tags.set([lo[0] + i % s[0], lo[1] + i / s[0] % s[1], lo[2] + i / (s[0] * s[1])]);
                    count += 1;
                }
            }
            counts.push(count);
        }
        if self.comm.size() > 1 {
            // Every rank tags its own patches; all ranks cluster the union.
            let mine: Vec<u64> = tags.tagged_cells().flat_map(|p| p.map(|x| x as u64)).collect();
            for cells in self.comm.all_gather_u64(&mine) {
                for p in cells.chunks_exact(3) {
                    tags.set([p[0] as i64, p[1] as i64, p[2] as i64]);
                }
            }
            let all = self.comm.all_gather_u64(&counts);
            counts = (0..counts.len()).map(|n| all.iter().map(|c| c[n]).sum()).collect();
        }
        for (criterion, count) in per_criterion.iter().zip(counts) {
            self.tag_counts
                .get_mut(&criterion.name)
                .expect("every criterion is counted")[l] += count;
        }
        tags.buffer_periodic(self.params.regrid.n_error_buf, geom);
        Ok(tags)
    }

    /// For every criterion that applies on level `l`, its flags on every patch (valid
    /// cells, x fastest). Level `l`'s ghost cells must be filled.
    pub fn evaluate_criteria(&self, l: usize, t: f64) -> Result<Vec<CriterionFlags>, HierarchyError> {
        let level = &self.levels[l].level;
        let pg = patch_geometry(level);
        let applicable: Vec<&NamedCriterion> = self.params.criteria.iter().filter(|c| c.applies_on(l)).collect();
        if applicable.is_empty() {
            return Ok(Vec::new());
        }
        // Criteria that read only state components get them copied from the patch:
        // deriving every plot field of every patch would cost as much as the criteria.
        let components: Vec<String> = self.comps.iter().map(|c| c.name.clone()).collect();
        let derived = applicable
            .iter()
            .flat_map(|c| c.criterion.fields())
            .any(|f| !components.iter().any(|n| n == f));
        let names = if derived {
            self.physics.plot_fields()
        } else {
            components
        };
        let mut one = [0; 3];
        one[..pg.dim].fill(1);
        let flags: Vec<Vec<Vec<bool>>> = level
            .patches
            .par_iter()
            .enumerate()
            .map(|(i, patch)| {
                if !level.is_local(i) {
                    return Ok(vec![Vec::new(); applicable.len()]);
                }
                let region = patch.valid.grow(one);
                let s = region.size();
                let values = if derived {
                    let mut values = Array4::zeros((names.len(), s[2] as usize, s[1] as usize, s[0] as usize));
                    self.physics.derive_plot_fields(patch, &region, &mut values);
                    values.into_raw_vec_and_offset().0
                } else {
                    let mut values = Vec::new();
                    patch.pack(&region, &mut values);
                    values
                };
                let physics_tag = |name: &str, threshold: f64| self.physics.tag(name, threshold, patch, &pg);
                let pf = PatchFields {
                    valid: patch.valid,
                    region,
                    names: &names,
                    values: &values,
                    geom: &pg,
                    time: t,
                    physics: &physics_tag,
                };
                applicable
                    .iter()
                    .map(|c| {
                        evaluate(&c.criterion, &pf).map_err(|reason| HierarchyError::Criterion {
                            name: c.name.clone(),
                            reason,
                        })
                    })
                    .collect::<Result<Vec<Vec<bool>>, HierarchyError>>()
            })
            .collect::<Result<_, _>>()?;
        Ok(applicable
            .iter()
            .enumerate()
            .map(|(n, c)| CriterionFlags {
                name: c.name.clone(),
                per_patch: flags.iter().map(|per_patch| per_patch[n].clone()).collect(),
            })
            .collect())
    }

    /// New boxes of level l + 1 from the tags of level l, also covering (with the
    /// proper-nesting margin, wrapped across periodic boundaries: [`cover_for_finer`])
    /// the coarsened boxes `finer` of the new level l + 2, in Morton order.
    pub(super) fn fine_boxes(&self, l: usize, tags: &TagBitmap, finer: &[IndexBox]) -> Vec<IndexBox> {
        let mut tags = tags.clone();
        let r1 = self.params.ref_ratios[l];
        if !finer.is_empty() {
            let r2 = self.params.ref_ratios[l + 1];
            let n_proper = self.params.regrid.n_proper;
            for need in cover_for_finer(finer, &self.geoms[l], r1, r2, n_proper) {
                for p in need.cells() {
                    tags.set(p);
                }
            }
        }
        let boxes = make_fine_boxes(
            &tags,
            &self.levels[l].level.boxes(),
            &self.geoms[l],
            r1,
            &self.params.regrid,
        );
        morton_order(&boxes).into_iter().map(|i| boxes[i]).collect()
    }

    /// Regrids the levels above `lbase` when `lbase` has taken a multiple of
    /// `regrid_int` steps and no regrid based at or below it happened at this time.
    pub(super) fn regrid_if_due(&mut self, lbase: usize, t: f64) -> Result<(), HierarchyError> {
        let lev = &self.levels[lbase];
        let due = lbase < self.params.max_level
            && lev.steps > 0
            && lev.steps % self.params.regrid_int == 0
            && self.last_regrid[lbase] != Some(t);
        if due {
            self.regrid(lbase, t)?;
        }
        Ok(())
    }

    /// Regrids the levels above `lbase` at time `t` (levels `lbase` and up are
    /// synchronised there): tags, clusters from the finest level down, then rebuilds
    /// from level lbase + 1 up, filling new patches from old data of their level where
    /// it exists and from the coarser level elsewhere. Level `lbase` keeps its boxes.
    pub fn regrid(&mut self, lbase: usize, t: f64) -> Result<(), HierarchyError> {
        self.activity = Activity {
            level: lbase,
            what: "regridding the levels above it",
        };
        let start = std::time::Instant::now();
        // Ghost cells of the levels that are tagged (the finest level at max_level is
        // not; it only receives data).
        let top = self.finest().min(self.params.max_level - 1);
        for l in lbase..=top {
            self.fill_ghosts(l, t);
        }
        let mut tags = vec![None; top + 1];
        for (l, slot) in tags.iter_mut().enumerate().skip(lbase) {
            *slot = Some(self.tag_level(l, t)?);
        }
        let mut new_boxes: Vec<Vec<IndexBox>> = vec![Vec::new(); top + 2];
        for l in (lbase..=top).rev() {
            let finer = new_boxes[l + 2..].first().cloned().unwrap_or_default();
            new_boxes[l + 1] = self.fine_boxes(l, tags[l].as_ref().expect("tagged above"), &finer);
        }
        let new_finest = (lbase + 1..=top + 1)
            .take_while(|&l| !new_boxes[l].is_empty())
            .last()
            .unwrap_or(lbase);
        // Whether the level below the one being rebuilt changed its boxes.
        let mut coarser_changed = false;
        let mut rebuilt = Vec::new();
        for (l, boxes) in new_boxes.iter().enumerate().take(new_finest + 1).skip(lbase + 1) {
            let coarser_rebuilt = coarser_changed;
            if l < self.levels.len() && self.levels[l].level.boxes() == *boxes {
                // Same layout: keep the data; relink only if the coarser level moved.
                if coarser_changed {
                    self.rebuild_links(l)?;
                }
                coarser_changed = false;
                continue;
            }
            coarser_changed = true;
            rebuilt.push(l);
            let (mut level, reused) = self.replacement_level(l, boxes);
            // Old data of this level where it exists (the patches that moved over whole
            // have all of theirs)...
            let mut remaining: Vec<Vec<IndexBox>> = boxes
                .iter()
                .zip(&reused)
                .map(|(b, &r)| if r { Vec::new() } else { vec![*b] })
                .collect();
            if l < self.levels.len() {
                let old = &self.levels[l].level;
                // Every overlap of a new patch with an old one, per new patch: copied in
                // parallel when one rank owns both, else sent by the old patch's owner.
                let old_boxes = old.boxes();
                let mut overlaps: Vec<Vec<(usize, IndexBox)>> = vec![Vec::new(); boxes.len()];
                let fresh = boxes
                    .iter()
                    .zip(remaining.iter_mut())
                    .zip(overlaps.iter_mut())
                    .zip(&reused);
                let old_index = crate::boxops::BoxIndex::new(&old_boxes);
                for (((b, rem), list), _) in fresh.filter(|(_, &r)| !r) {
                    for o in old_index.intersecting(b) {
                        let overlap = b.intersect(&old_boxes[o]);
                        list.push((o, overlap));
                        *rem = rem
                            .iter()
                            .flat_map(|r| crate::boxops::box_difference(r, &overlap))
                            .collect();
                    }
                }
                copy_overlaps(
                    &self.comm,
                    self.comps.len(),
                    |o| &old.patches[o],
                    &old.owners,
                    &mut level.patches,
                    &level.owners,
                    &overlaps,
                );
            }
            // ...and interpolated from the coarser level elsewhere (whose ghost cells
            // were filled above, unless it was just rebuilt).
            if coarser_rebuilt {
                self.fill_ghosts(l - 1, t);
            }
            let coarse = &self.levels[l - 1].level;
            let plan = CoarseFinePlan::for_regions(
                remaining,
                self.geoms[l].dim,
                &coarse.boxes(),
                self.ghost(l - 1),
                self.params.ref_ratios[l - 1],
            )?;
            plan.fill(
                &mut level.patches,
                &level.owners,
                &coarse.patches,
                &coarse.patches,
                &coarse.owners,
                1.0,
                self.geoms[l].dim,
                self.comps(),
                &self.comm,
            );
            let (pg, rank, physics) = (patch_geometry(&level), self.comm.rank(), self.physics);
            let owners = &level.owners;
            level
                .patches
                .par_iter_mut()
                .enumerate()
                .filter(|(i, _)| owners[*i] == rank)
                .for_each(|(i, patch)| {
                    let regions = plan.fine_regions(i);
                    if !regions.is_empty() {
                        physics.after_prolongation(patch, &pg, &regions);
                    }
                });
            let mut wrapped = self.wrap_level(level, t);
            wrapped.steps = self.levels.get(l).map_or(0, |old| old.steps);
            if l < self.levels.len() {
                self.levels[l] = wrapped;
            } else {
                self.levels.push(wrapped);
            }
            self.rebuild_links(l)?;
        }
        self.levels.truncate(new_finest + 1);
        self.levels[new_finest].register = None;
        self.regrids += 1;
        for slot in &mut self.last_regrid[lbase..] {
            *slot = Some(t);
        }
        self.timers.regrid += start.elapsed();
        if self.physics.level_passes(LevelEvent::Regridded) > 0 {
            for &l in rebuilt.iter().filter(|&&l| l <= new_finest) {
                // A coarser level the passes changed has stale ghost cells, which this
                // level's coarse-fine fills read.
                if rebuilt.contains(&(l - 1)) {
                    self.fill_ghosts(l - 1, t);
                }
                self.run_level_passes(l, LevelEvent::Regridded, t)?;
            }
        }
        Ok(())
    }
}
