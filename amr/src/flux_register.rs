//! Berger-Colella refluxing (J. Comput. Phys. 82, 1989).
//!
//! Where a coarse cell borders a fine patch, the coarse update used the coarse flux
//! through the shared face; the fine level's fluxes through the same face, summed over
//! its RK stages and subcycles, are the better ones. The register keeps, per coarse face
//! on a fine patch boundary, the fine sum (dt F area-averaged, accumulated by the fine
//! patch's rank) and the coarse flux (dt F, by the rank of the coarse patch inside), and
//! reflux adds -/+ (fine - coarse) / dx to the coarse cell outside the fine patch, on
//! that cell's rank, which receives both parts. Keeping the parts apart until then
//! fixes the order of the additions, so the result is the same on any rank count.
//! Conserved components gain the flux difference. A scalar advected in quasi-conservative
//! form (`Reflux::Advected`, d phi/dt = -div(u phi) + phi div u) gains the difference of
//! its flux minus phi times the difference of the face velocity, the same update its
//! source term makes, so that a uniform phi stays uniform across a coarse-fine face (the
//! mixture parameters of two materials keep pressure and velocity in equilibrium).
//! Coarse cells under fine patches need no correction: average down overwrites them.

use crate::boxops::BoxIndex;
use crate::comm::Comm;
use crate::component::{ComponentInfo, Reflux};
use crate::geometry::{Geometry, IndexBox, IntVect};
use crate::patch::Patch;
use crate::physics::FaceFluxes;
use rayon::prelude::*;

/// One coarse face on the boundary of a fine patch.
#[derive(Clone, Debug)]
struct Face {
    axis: usize,
    /// +1 when the outside coarse cell lies above the face (the fine patch's high side).
    sign: f64,
    /// Index of the coarse face: the cell just above it.
    face: IntVect,
    /// Coarse patch that owns the coarse cell inside the fine region (its fluxes).
    inside_patch: usize,
    /// Fine patch whose boundary this is, and its first fine face under the coarse one.
    fine_patch: usize,
    fine_face: IntVect,
    /// Coarse patch and cell that receive the correction, if the outside cell is not
    /// itself under a fine patch and lies in the domain.
    target: Option<(usize, IntVect)>,
}

/// How one component is corrected, from the recorded face values.
#[derive(Clone, Debug)]
struct Correction {
    component: usize,
    /// Position of the component's flux among the recorded face-flux slots.
    flux: usize,
    /// For an advected scalar, the position of the face velocity among them.
    face_velocity: Option<usize>,
}

/// The flux register between a coarse level and the next finer one.
#[derive(Clone, Debug)]
pub struct FluxRegister {
    /// The faces of fine patch 0, then those of fine patch 1, ...
    faces: Vec<Face>,
    /// Where each fine patch's faces start in `faces` (and one past the last).
    fine_starts: Vec<usize>,
    /// `fine[face * slots.len() + n]`: the fine sum of face-flux slot `slots[n]`.
    fine: Vec<f64>,
    /// `coarse[face * slots.len() + n]`: the coarse value.
    coarse: Vec<f64>,
    /// The face-flux slots recorded: the fluxes of the refluxed components, and the face
    /// velocities advected scalars need.
    slots: Vec<usize>,
    corrections: Vec<Correction>,
    /// Per coarse patch, the cells reflux corrects (each once, in index order).
    corrected: Vec<Vec<IntVect>>,
    ratio: i64,
    dim: usize,
}

/// The face-flux slots to record and the corrections to make for components `comps`.
fn plan(comps: &[ComponentInfo]) -> (Vec<usize>, Vec<Correction>) {
    let mut slots = Vec::new();
    let mut position = |slot: usize| match slots.iter().position(|&s| s == slot) {
        Some(n) => n,
        None => {
            slots.push(slot);
            slots.len() - 1
        }
    };
    let corrections = comps
        .iter()
        .enumerate()
        .filter_map(|(c, info)| {
            let face_velocity = match info.reflux {
                Reflux::None => return None,
                Reflux::Conserved => None,
                Reflux::Advected { face_velocity } => Some(position(face_velocity)),
            };
            Some(Correction {
                component: c,
                flux: position(c),
                face_velocity,
            })
        })
        .collect();
    (slots, corrections)
}

impl FluxRegister {
    /// The register for fine patches `fine_boxes` over coarse patches `coarse_boxes`;
    /// `coarse_geom` is the coarse level's geometry, `comps` the state's components.
    pub fn new(
        fine_boxes: &[IndexBox],
        coarse_boxes: &[IndexBox],
        coarse_geom: &Geometry,
        ratio: i64,
        comps: &[ComponentInfo],
    ) -> Self {
        let dim = coarse_geom.dim;
        let fine_coarsened: Vec<IndexBox> = fine_boxes.iter().map(|b| b.coarsen(ratio, dim)).collect();
        // Cells asked about lie in the domain (wrapped on periodic axes), where the fine
        // patches are: no periodic images needed.
        let (fine_index, coarse_index) = (BoxIndex::new(&fine_coarsened), BoxIndex::new(coarse_boxes));
        let covered = |p: IntVect| fine_index.containing(p).is_some();
        let owner = |p: IntVect| coarse_index.containing(p);
        let wrap = |p: IntVect| -> Option<IntVect> {
            let mut q = p;
            let dom = coarse_geom.domain;
            for (d, x) in q.iter_mut().enumerate().take(dim) {
                let n = dom.hi[d] - dom.lo[d] + 1;
                if *x < dom.lo[d] || *x > dom.hi[d] {
                    if !coarse_geom.periodic[d] {
                        return None;
                    }
                    *x = dom.lo[d] + (*x - dom.lo[d]).rem_euclid(n);
                }
            }
            Some(q)
        };
        let faces: Vec<Face> = fine_coarsened
            .par_iter()
            .enumerate()
            .flat_map_iter(|(fp, fc)| {
                let mut faces = Vec::new();
                for axis in 0..dim {
                    for (sign, face_index) in [(-1.0, fc.lo[axis]), (1.0, fc.hi[axis] + 1)] {
                        let mut slab = *fc;
                        slab.lo[axis] = face_index;
                        slab.hi[axis] = face_index;
                        for face in slab.cells() {
                            let mut inside = face;
                            let mut outside = face;
                            if sign > 0.0 {
                                inside[axis] -= 1;
                            } else {
                                outside[axis] -= 1;
                            }
                            let inside_patch = owner(inside).expect("fine patches lie inside the coarse level");
                            let target = wrap(outside).filter(|o| !covered(*o)).map(|o| {
                                let patch = owner(o).unwrap_or_else(|| {
                                    panic!("not properly nested: coarse cell {o:?} beside fine patch {fp} ({fc}) is in no coarse patch")
                                });
                                (patch, o)
                            });
                            let mut fine_face = face;
                            for d in 0..dim {
                                fine_face[d] = face[d] * ratio;
                            }
                            faces.push(Face {
                                axis,
                                sign,
                                face,
                                inside_patch,
                                fine_patch: fp,
                                fine_face,
                                target,
                            });
                        }
                    }
                }
                faces
            })
            .collect();
        let mut fine_starts = vec![0; fine_boxes.len() + 1];
        for face in &faces {
            fine_starts[face.fine_patch + 1] += 1;
        }
        for i in 0..fine_boxes.len() {
            fine_starts[i + 1] += fine_starts[i];
        }
        let (slots, corrections) = plan(comps);
        let fine = vec![0.0; faces.len() * slots.len()];
        let mut corrected = vec![Vec::new(); coarse_boxes.len()];
        for (patch, cell) in faces.iter().filter_map(|f| f.target) {
            corrected[patch].push(cell);
        }
        for cells in &mut corrected {
            // A cell beside a fine corner borders the fine region through several faces.
            cells.sort_unstable_by_key(|p| [p[2], p[1], p[0]]);
            cells.dedup();
        }
        FluxRegister {
            faces,
            fine_starts,
            coarse: fine.clone(),
            fine,
            slots,
            corrections,
            corrected,
            ratio,
            dim,
        }
    }

    /// The cells of coarse patch `patch` that [`FluxRegister::reflux`] corrects: the
    /// cells outside the fine patches, in the domain, across a face from one.
    pub fn corrected_cells(&self, patch: usize) -> &[IntVect] {
        &self.corrected[patch]
    }

    /// Forgets all accumulated fluxes (at the start of a coarse step).
    pub fn reset(&mut self) {
        self.fine.fill(0.0);
        self.coarse.fill(0.0);
    }

    /// Records the coarse level's step-integrated fluxes (`sums[j]` of coarse patch `j`,
    /// whose valid boxes are `coarse_boxes`; `None` for other ranks' patches).
    pub fn add_coarse(&mut self, sums: &[Option<&FaceFluxes>], coarse_boxes: &[IndexBox]) {
        let slots = &self.slots;
        faces_and_parts(&self.faces, &mut self.coarse, slots.len()).for_each(|(face, part)| {
            let Some(a) = sums[face.inside_patch] else {
                return;
            };
            let a = &a.axes[face.axis];
            let (i, j, k) = local(face.face, coarse_boxes[face.inside_patch].lo);
            for (d, &c) in part.iter_mut().zip(slots) {
                *d += a[[c, k, j, i]];
            }
        });
    }

    /// The fine parts of the register, one per fine patch, each to add that patch's
    /// step-integrated fluxes to ([`FinePart::add`]): apart, so that the fine level's
    /// parallel pass adds each patch's right after computing them.
    pub fn fine_parts(&mut self) -> Vec<FinePart<'_>> {
        let nc = self.slots.len();
        let mut rest = self.fine.as_mut_slice();
        self.fine_starts
            .windows(2)
            .map(|range| {
                let (part, after) = std::mem::take(&mut rest).split_at_mut((range[1] - range[0]) * nc);
                rest = after;
                FinePart {
                    faces: &self.faces[range[0]..range[1]],
                    part,
                    slots: &self.slots,
                    ratio: self.ratio,
                    dim: self.dim,
                }
            })
            .collect()
    }

    /// Applies the corrections to this rank's coarse cells outside the fine patches
    /// (collective): each face's fine part comes from the fine patch's rank
    /// (`fine_owners`), its coarse part from the rank of the coarse patch inside
    /// (`coarse_owners`), both to the rank of the corrected cell.
    pub fn reflux(
        &self,
        coarse: &mut [Patch],
        coarse_owners: &[usize],
        fine_owners: &[usize],
        comm: &Comm,
        dx: [f64; 3],
    ) {
        let nc = self.slots.len();
        let apply = |coarse: &mut [Patch], f: usize, (patch, cell): (usize, IntVect), fine: &[f64], crs: &[f64]| {
            let scale = self.faces[f].sign / dx[self.faces[f].axis];
            for correction in &self.corrections {
                let (c, n) = (correction.component, correction.flux);
                let old = coarse[patch].get(c, cell);
                let mut difference = fine[n] - crs[n];
                if let Some(v) = correction.face_velocity {
                    difference -= old * (fine[v] - crs[v]);
                }
                coarse[patch].set(c, cell, old + scale * difference);
            }
        };
        if comm.size() == 1 {
            // Both parts of every face are here.
            for (f, face) in self.faces.iter().enumerate() {
                if let Some(target) = face.target {
                    let part = f * nc..(f + 1) * nc;
                    apply(coarse, f, target, &self.fine[part.clone()], &self.coarse[part]);
                }
            }
            return;
        }
        let targets: Vec<(usize, (usize, IntVect))> = self
            .faces
            .iter()
            .enumerate()
            .filter_map(|(f, face)| face.target.map(|target| (f, target)))
            .collect();
        // Block 2k: the fine part of target k's face; block 2k + 1: its coarse part.
        let mut received = vec![0.0; 2 * targets.len() * nc];
        crate::comm::route(
            comm,
            2 * targets.len(),
            |b| {
                let face = &self.faces[targets[b / 2].0];
                if b % 2 == 0 {
                    fine_owners[face.fine_patch]
                } else {
                    coarse_owners[face.inside_patch]
                }
            },
            |b| coarse_owners[targets[b / 2].1 .0],
            |_| nc,
            |b, out| {
                let f = targets[b / 2].0;
                let part = if b % 2 == 0 { &self.fine } else { &self.coarse };
                out.extend_from_slice(&part[f * nc..(f + 1) * nc]);
            },
            |b, values| received[b * nc..(b + 1) * nc].copy_from_slice(values),
        );
        let me = comm.rank();
        for (k, &(f, target)) in targets.iter().enumerate() {
            if coarse_owners[target.0] == me {
                let (fine, crs) = received[2 * k * nc..(2 * k + 2) * nc].split_at(nc);
                apply(coarse, f, target, fine, crs);
            }
        }
    }
}

/// The part of a [`FluxRegister`] that one fine patch's fluxes go to.
pub struct FinePart<'a> {
    faces: &'a [Face],
    part: &'a mut [f64],
    slots: &'a [usize],
    ratio: i64,
    dim: usize,
}

impl FinePart<'_> {
    /// Adds the fine patch's step-integrated fluxes `sums` (the patch's valid box is
    /// `fine_box`), averaged over the fine faces under each coarse face.
    pub fn add(&mut self, sums: &FaceFluxes, fine_box: &IndexBox) {
        let (dim, r) = (self.dim, self.ratio);
        let subfaces = r.pow(dim as u32 - 1);
        let weight = 1.0 / subfaces as f64;
        let nc = self.slots.len();
        for (face, part) in self.faces.iter().zip(self.part.chunks_exact_mut(nc.max(1))) {
            let a = &sums.axes[face.axis];
            let (shape, values) = (a.shape(), a.as_slice().expect("flux arrays are contiguous"));
            let (nx, ny, nz) = (shape[3], shape[2], shape[1]);
            for s in 0..subfaces {
                // The s-th fine face under the coarse one: offsets on the transverse axes.
                let mut p = face.fine_face;
                let mut rest = s;
                for d in (0..dim).filter(|&d| d != face.axis) {
                    p[d] += rest % r;
                    rest /= r;
                }
                let (i, j, k) = local(p, fine_box.lo);
                let cell = (k * ny + j) * nx + i;
                for (d, &c) in part.iter_mut().zip(self.slots) {
                    *d += weight * values[c * nx * ny * nz + cell];
                }
            }
        }
    }
}

/// Every face with its part (`nc` values each), in parallel: faces are independent, so
/// the sums do not depend on the thread count.
fn faces_and_parts<'a>(
    faces: &'a [Face],
    part: &'a mut [f64],
    nc: usize,
) -> impl IndexedParallelIterator<Item = (&'a Face, &'a mut [f64])> {
    faces.par_iter().zip(part.par_chunks_mut(nc.max(1))).with_min_len(256)
}

/// `(i, j, k)` of face or cell `p` relative to a box's low corner.
fn local(p: IntVect, lo: IntVect) -> (usize, usize, usize) {
    (
        (p[0] - lo[0]) as usize,
        (p[1] - lo[1]) as usize,
        (p[2] - lo[2]) as usize,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boxops::chop_aligned;

    /// The corrections that reflux makes to zeroed coarse data (one component, 16 x 16
    /// cells, periodic, in four patches, dx = 1) when every coarse face carries a flux
    /// of 1 and every fine face under `fine` (ratio 2) a flux of 3: -/+ 2 on the coarse
    /// cells outside each fine patch face that no fine patch covers.
    fn corrections(fine: &[IndexBox]) -> Vec<Patch> {
        let geom = Geometry::new(2, [16, 16, 1], [0.0; 3], [1.0; 3], [true, true, false]);
        let coarse_boxes = chop_aligned(&geom.domain, 8, 8, 2);
        let uniform = |b: &IndexBox, v: f64| {
            let mut f = FaceFluxes::new(b, 2, 1);
            f.axes.iter_mut().for_each(|a| a.fill(v));
            f
        };
        let comps = [ComponentInfo::conserved_scalar("u")];
        let mut register = FluxRegister::new(fine, &coarse_boxes, &geom, 2, &comps);
        let coarse_sums: Vec<FaceFluxes> = coarse_boxes.iter().map(|b| uniform(b, 1.0)).collect();
        register.add_coarse(&coarse_sums.iter().map(Some).collect::<Vec<_>>(), &coarse_boxes);
        for (part, b) in register.fine_parts().iter_mut().zip(fine) {
            part.add(&uniform(b, 3.0), b);
        }
        let mut coarse: Vec<Patch> = coarse_boxes.iter().map(|b| Patch::new(*b, [0; 3], 1)).collect();
        let (coarse_owners, fine_owners) = (vec![0; coarse.len()], vec![0; fine.len()]);
        register.reflux(&mut coarse, &coarse_owners, &fine_owners, &Comm::single(), [1.0; 3]);
        coarse
    }

    fn value(coarse: &[Patch], p: IntVect) -> f64 {
        let patch = coarse.iter().find(|c| c.valid.contains(p)).expect("a coarse cell");
        patch.get(0, p)
    }

    #[test]
    fn periodic_images_are_the_neighbours_of_a_fine_patch_on_the_boundary() {
        // A fine patch on the low x face, coarse cells (0..3, 4..7): the coarse cells
        // left of it are those of column 15, on the other side of the domain.
        let lo = IndexBox::new([0, 8, 0], [7, 15, 0]);
        let c = corrections(&[lo]);
        for j in 4..=7 {
            assert_eq!(value(&c, [15, j, 0]), -2.0, "left of the patch, through the boundary");
            assert_eq!(value(&c, [4, j, 0]), 2.0, "right of the patch");
        }
        assert_eq!(value(&c, [0, 3, 0]), -2.0);
        assert_eq!(value(&c, [3, 8, 0]), 2.0);
        // A fine patch on the high x face next to it through the boundary covers column
        // 15: neither patch corrects a cell across the boundary, the other sides are
        // corrected as before.
        let hi = IndexBox::new([24, 8, 0], [31, 15, 0]);
        let c = corrections(&[lo, hi]);
        for j in 4..=7 {
            assert_eq!(value(&c, [15, j, 0]), 0.0, "under the image of the neighbour");
            assert_eq!(value(&c, [0, j, 0]), 0.0, "under the fine patch");
            assert_eq!(value(&c, [4, j, 0]), 2.0);
            assert_eq!(value(&c, [11, j, 0]), -2.0);
        }
        // Uniform fluxes: the corrections of every patch add up to nothing.
        for c in [corrections(&[lo]), c] {
            let total: f64 = c.iter().flat_map(|p| p.valid.cells().map(move |q| p.get(0, q))).sum();
            assert_eq!(total, 0.0);
        }
    }

    /// An advected scalar phi = 0.5 everywhere, carried with face velocity 1 on the
    /// coarse faces and 3 on the fine ones (its flux u phi, slot 1; the velocity, slot
    /// 2): the density beside the fine patch gains -/+ 2 as before, phi stays 0.5
    /// exactly (flux difference 1 minus phi times the velocity difference 2).
    #[test]
    fn a_uniform_advected_scalar_stays_uniform() {
        let geom = Geometry::new(2, [16, 16, 1], [0.0; 3], [1.0; 3], [true, true, false]);
        let coarse_boxes = chop_aligned(&geom.domain, 8, 8, 2);
        let fine = [IndexBox::new([8, 8, 0], [15, 15, 0])];
        let comps = [
            ComponentInfo::conserved_scalar("rho"),
            ComponentInfo::advected_scalar("phi", 2),
        ];
        let faces = |b: &IndexBox, u: f64| {
            let mut f = FaceFluxes::new(b, 2, 3);
            for a in &mut f.axes {
                for (slot, v) in [u, 0.5 * u, u].into_iter().enumerate() {
                    a.index_axis_mut(ndarray::Axis(0), slot).fill(v);
                }
            }
            f
        };
        let mut register = FluxRegister::new(&fine, &coarse_boxes, &geom, 2, &comps);
        let coarse_sums: Vec<FaceFluxes> = coarse_boxes.iter().map(|b| faces(b, 1.0)).collect();
        register.add_coarse(&coarse_sums.iter().map(Some).collect::<Vec<_>>(), &coarse_boxes);
        for (part, b) in register.fine_parts().iter_mut().zip(&fine) {
            part.add(&faces(b, 3.0), b);
        }
        let mut coarse: Vec<Patch> = coarse_boxes.iter().map(|b| Patch::new(*b, [0; 3], 2)).collect();
        for p in &mut coarse {
            p.data.index_axis_mut(ndarray::Axis(0), 1).fill(0.5);
        }
        register.reflux(&mut coarse, &[0; 4], &[0], &Comm::single(), [1.0; 3]);
        let at = |c: usize, q: IntVect| coarse.iter().find(|p| p.valid.contains(q)).unwrap().get(c, q);
        assert_eq!(at(0, [3, 5, 0]), -2.0, "left of the fine patch");
        assert_eq!(at(0, [8, 5, 0]), 2.0, "right of it");
        for p in &coarse {
            for q in p.valid.cells() {
                assert_eq!(p.get(1, q), 0.5, "phi at {q:?}");
            }
        }
    }
}
