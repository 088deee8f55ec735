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
//! Only conserved components are refluxed. Coarse cells under fine patches need no
//! correction: average down overwrites them.

use crate::boxops::BoxIndex;
use crate::comm::Comm;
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

/// The flux register between a coarse level and the next finer one.
#[derive(Clone, Debug)]
pub struct FluxRegister {
    /// The faces of fine patch 0, then those of fine patch 1, ...
    faces: Vec<Face>,
    /// Where each fine patch's faces start in `faces` (and one past the last).
    fine_starts: Vec<usize>,
    /// `fine[face * nconserved + n]`: the fine sum of the n-th conserved component.
    fine: Vec<f64>,
    /// `coarse[face * nconserved + n]`: the coarse flux.
    coarse: Vec<f64>,
    conserved: Vec<usize>,
    ratio: i64,
    dim: usize,
}

impl FluxRegister {
    /// The register for fine patches `fine_boxes` over coarse patches `coarse_boxes`;
    /// `coarse_geom` is the coarse level's geometry, `conserved` the refluxed components.
    pub fn new(
        fine_boxes: &[IndexBox],
        coarse_boxes: &[IndexBox],
        coarse_geom: &Geometry,
        ratio: i64,
        conserved: Vec<usize>,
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
                                (
                                    owner(o).expect("proper nesting: the cell outside a fine patch is a coarse cell"),
                                    o,
                                )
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
        let fine = vec![0.0; faces.len() * conserved.len()];
        FluxRegister {
            faces,
            fine_starts,
            coarse: fine.clone(),
            fine,
            conserved,
            ratio,
            dim,
        }
    }

    /// Forgets all accumulated fluxes (at the start of a coarse step).
    pub fn reset(&mut self) {
        self.fine.fill(0.0);
        self.coarse.fill(0.0);
    }

    /// Records the coarse level's step-integrated fluxes (`sums[j]` of coarse patch `j`,
    /// whose valid boxes are `coarse_boxes`; `None` for other ranks' patches).
    pub fn add_coarse(&mut self, sums: &[Option<&FaceFluxes>], coarse_boxes: &[IndexBox]) {
        let conserved = &self.conserved;
        faces_and_parts(&self.faces, &mut self.coarse, conserved.len()).for_each(|(face, part)| {
            let Some(a) = sums[face.inside_patch] else {
                return;
            };
            let a = &a.axes[face.axis];
            let (i, j, k) = local(face.face, coarse_boxes[face.inside_patch].lo);
            for (d, &c) in part.iter_mut().zip(conserved) {
                *d += a[[c, k, j, i]];
            }
        });
    }

    /// The fine parts of the register, one per fine patch, each to add that patch's
    /// step-integrated fluxes to ([`FinePart::add`]): apart, so that the fine level's
    /// parallel pass adds each patch's right after computing them.
    pub fn fine_parts(&mut self) -> Vec<FinePart<'_>> {
        let nc = self.conserved.len();
        let mut rest = self.fine.as_mut_slice();
        self.fine_starts
            .windows(2)
            .map(|range| {
                let (part, after) = std::mem::take(&mut rest).split_at_mut((range[1] - range[0]) * nc);
                rest = after;
                FinePart {
                    faces: &self.faces[range[0]..range[1]],
                    part,
                    conserved: &self.conserved,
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
        let nc = self.conserved.len();
        let apply = |coarse: &mut [Patch], f: usize, (patch, cell): (usize, IntVect), fine: &[f64], crs: &[f64]| {
            let scale = self.faces[f].sign / dx[self.faces[f].axis];
            for (n, &c) in self.conserved.iter().enumerate() {
                let v = coarse[patch].get(c, cell) + scale * (fine[n] - crs[n]);
                coarse[patch].set(c, cell, v);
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
    conserved: &'a [usize],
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
        let nc = self.conserved.len();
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
                for (d, &c) in part.iter_mut().zip(self.conserved) {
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
