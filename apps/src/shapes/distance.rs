//! The signed distance map of an image, computed once, and its sampling anywhere.
//!
//! Nodes sit at the pixel centres, with one ring of background nodes around the image
//! (so the shape always closes inside the map). The level function at the nodes
//! (`validate::levels`) places the interface on the grid edges where it changes sign,
//! at the fraction `phi_i / (phi_i - phi_j)` from node i to node j (linear
//! interpolation: halfway for labels, the threshold crossing for grey values).
//!
//! 1. Seeds: a node with such crossings on some axes takes as its closest interface
//!    point the foot of the perpendicular to the plane (line in 2-D) through its
//!    nearest crossing on each of those axes, i.e. the plane sum_a (y_a - x_a) / s_a = 1
//!    for signed crossing offsets s_a: exact when the interface is flat across the
//!    node's cell (the usual first-order initialisation next to the interface, here
//!    keeping the point, not only the distance).
//! 2. Fast sweeping (Zhao, "A fast sweeping method for Eikonal equations", Math. Comp.
//!    74, 2005): Gauss-Seidel passes in the 2^dim alternating orderings, repeated until
//!    a round changes nothing. Each node takes the closest interface point of the
//!    2^dim - 1 neighbours the sweep has just visited (diagonal ones too: with face
//!    neighbours only, the points reach some nodes by a detour and distances came out
//!    up to 0.2 pixel long) when that point is nearer to it than its own, as in the
//!    closest-point form of sweeping (Tsai, "Rapid and accurate computation of the distance function
//!    using grids", J. Comput. Phys. 178, 2002): the distances are then Euclidean
//!    distances to the seeded interface points, not first-order solutions of
//!    |grad d| = 1, so they do not drift with distance from the interface.
//! 3. Sign from the level function; sampling by bilinear (2-D) / trilinear (3-D)
//!    interpolation between nodes.
//!
//! Accuracy (`apps/tests/shapes.rs`): a label image knows a boundary only to within
//! the pixel centres on either side of it, and the interface halfway between them is
//! up to half a pixel off a flat stretch of it; the maps of label images of a disc, a
//! square with a hole and a ball keep within 0.5 pixel of the exact distances, right
//! at that limit. A grey image of covered fractions places the boundary to 0.2 pixel.
//!
//! Beyond the map (more than half a pixel outside the image), the distance is the
//! sampled one at the nearest point q of the map's box plus |x - q|: continuous,
//! positive (everything outside the image is outside the shape), an upper bound on the
//! true distance that is exact where the nearest interface point lies along the box's
//! normal through x.

use super::validate::Levels;

/// A signed distance map on the pixel-centre nodes of an image.
#[derive(Clone, Debug)]
pub(crate) struct DistanceMap {
    dim: usize,
    /// Nodes per axis, the background ring included (1 on unused axes).
    n: [usize; 3],
    /// Physical position of node 0 on each axis (the first background node).
    lo: [f64; 3],
    /// Node spacing (the pixel size).
    h: [f64; 3],
    /// Signed distances, x fastest.
    d: Vec<f64>,
}

impl DistanceMap {
    /// The map of the image whose pixels per axis are `size` with level function
    /// `levels`, its lower corner at `origin`, pixels `pixel` in size.
    pub(super) fn new(levels: &Levels, size: [usize; 3], origin: [f64; 3], pixel: [f64; 3], dim: usize) -> Self {
        let mut n = [1; 3];
        let mut lo = [0.0; 3];
        for a in 0..dim {
            n[a] = size[a] + 2;
            lo[a] = origin[a] - 0.5 * pixel[a];
        }
        let mut map = DistanceMap {
            dim,
            n,
            lo,
            h: pixel,
            d: Vec::new(),
        };
        let phi = map.node_levels(levels, size);
        let (mut dist, mut foot) = map.seeds(&phi);
        map.sweep(&mut dist, &mut foot);
        map.d = dist
            .iter()
            .zip(&phi)
            .map(|(&d, &p)| if p < 0.0 { -d } else { d })
            .collect();
        map
    }

    fn index(&self, i: [usize; 3]) -> usize {
        i[0] + self.n[0] * (i[1] + self.n[1] * i[2])
    }

    fn position(&self, i: [usize; 3]) -> [f64; 3] {
        let mut x = [0.0; 3];
        for a in 0..self.dim {
            x[a] = self.lo[a] + i[a] as f64 * self.h[a];
        }
        x
    }

    fn nodes(&self) -> impl Iterator<Item = [usize; 3]> + '_ {
        let n = self.n;
        (0..n[2]).flat_map(move |k| (0..n[1]).flat_map(move |j| (0..n[0]).map(move |i| [i, j, k])))
    }

    /// The level function on the nodes: the pixels' inside, `pad` on the ring.
    fn node_levels(&self, levels: &Levels, size: [usize; 3]) -> Vec<f64> {
        self.nodes()
            .map(|i| {
                let ring = (0..self.dim).any(|a| i[a] == 0 || i[a] == self.n[a] - 1);
                if ring {
                    levels.pad
                } else {
                    let p = |a: usize| if a < self.dim { i[a] - 1 } else { 0 };
                    levels.values[p(0) + size[0] * (p(1) + size[1] * p(2))]
                }
            })
            .collect()
    }

    /// The unsigned distance and closest interface point of each node next to the
    /// interface (infinite distance elsewhere).
    fn seeds(&self, phi: &[f64]) -> (Vec<f64>, Vec<[f64; 3]>) {
        let mut dist = vec![f64::INFINITY; phi.len()];
        let mut foot = vec![[0.0; 3]; phi.len()];
        for i in self.nodes() {
            let at = self.index(i);
            let x = self.position(i);
            // Per axis, the signed physical offset to the nearest crossing.
            let mut offset = [f64::INFINITY; 3];
            for a in 0..self.dim {
                for step in [-1i64, 1] {
                    let j = i[a] as i64 + step;
                    if j < 0 || j >= self.n[a] as i64 {
                        continue;
                    }
                    let mut nb = i;
                    nb[a] = j as usize;
                    let other = phi[self.index(nb)];
                    if (phi[at] < 0.0) != (other < 0.0) {
                        let s = phi[at] / (phi[at] - other) * self.h[a];
                        if s < offset[a].abs() {
                            offset[a] = s * step as f64;
                        }
                    }
                }
            }
            if offset.iter().all(|s| s.is_infinite()) {
                continue;
            }
            if offset.contains(&0.0) {
                dist[at] = 0.0;
                foot[at] = x;
                continue;
            }
            // The plane through the crossings: normal m_a = 1 / s_a, distance 1 / |m|,
            // foot x + m / |m|^2.
            let m: Vec<f64> = offset
                .iter()
                .map(|s| if s.is_finite() { 1.0 / s } else { 0.0 })
                .collect();
            let m2: f64 = m.iter().map(|v| v * v).sum();
            dist[at] = 1.0 / m2.sqrt();
            foot[at] = [x[0] + m[0] / m2, x[1] + m[1] / m2, x[2] + m[2] / m2];
        }
        (dist, foot)
    }

    /// Closest-point fast sweeping until a round of the 2^dim orderings changes nothing.
    fn sweep(&self, dist: &mut [f64], foot: &mut [[f64; 3]]) {
        let n = self.n;
        loop {
            let mut changed = false;
            for order in 0..1usize << self.dim {
                let forward = |a: usize| order >> a & 1 == 0;
                let range = |a: usize| -> Vec<usize> {
                    if forward(a) {
                        (0..n[a]).collect()
                    } else {
                        (0..n[a]).rev().collect()
                    }
                };
                let (ri, rj, rk) = (range(0), range(1), range(2));
                for &k in &rk {
                    for &j in &rj {
                        for &i in &ri {
                            changed |= self.relax([i, j, k], order, dist, foot);
                        }
                    }
                }
            }
            if !changed {
                break;
            }
        }
    }

    /// Takes the closest point of a neighbour the sweep `order` has just visited (on
    /// each axis the same cell or the one behind it) when it is nearer; whether it did.
    fn relax(&self, i: [usize; 3], order: usize, dist: &mut [f64], foot: &mut [[f64; 3]]) -> bool {
        let at = self.index(i);
        let x = self.position(i);
        let mut changed = false;
        for behind in 1..1usize << self.dim {
            let mut nb = i;
            let mut inside = true;
            for a in 0..self.dim {
                if behind >> a & 1 == 1 {
                    // Forward on this axis: the cell below was visited; backward: above.
                    nb[a] = if order >> a & 1 == 0 {
                        i[a].wrapping_sub(1)
                    } else {
                        i[a] + 1
                    };
                    inside &= nb[a] < self.n[a];
                }
            }
            if !inside {
                continue;
            }
            let from = self.index(nb);
            if dist[from].is_infinite() {
                continue;
            }
            let f = foot[from];
            let d = (0..self.dim).map(|b| (x[b] - f[b]).powi(2)).sum::<f64>().sqrt();
            // A relative margin so that rounding cannot make two feet trade forever.
            if d < dist[at] * (1.0 - 1e-12) {
                dist[at] = d;
                foot[at] = f;
                changed = true;
            }
        }
        changed
    }

    /// The signed distance at `x`: multilinear between nodes; beyond the map, the
    /// value at the nearest point of its box plus the distance to it.
    pub(super) fn sample(&self, x: [f64; 3]) -> f64 {
        let mut base = [0usize; 3];
        let mut t = [0.0; 3];
        let mut beyond = 0.0;
        for a in 0..self.dim {
            let last = (self.n[a] - 1) as f64;
            let u = (x[a] - self.lo[a]) / self.h[a];
            let clamped = u.clamp(0.0, last);
            beyond += ((u - clamped) * self.h[a]).powi(2);
            let i0 = (clamped.floor() as usize).min(self.n[a] - 2);
            base[a] = i0;
            t[a] = clamped - i0 as f64;
        }
        let mut value = 0.0;
        for corner in 0..1usize << self.dim {
            let mut i = base;
            let mut w = 1.0;
            for a in 0..self.dim {
                if corner >> a & 1 == 1 {
                    i[a] += 1;
                    w *= t[a];
                } else {
                    w *= 1.0 - t[a];
                }
            }
            value += w * self.d[self.index(i)];
        }
        value + beyond.sqrt()
    }
}
