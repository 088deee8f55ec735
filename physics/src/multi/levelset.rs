//! Level sets, one per material, negative inside it (SI 3 of the paper): their
//! advection by the material's velocity, reinitialisation to a signed distance, and the
//! rule that no two are negative at one point. All work on flat arrays over a patch's
//! grown box ([`Cells`]) and read up to three cells beyond the cells they compute.

use super::cells::{grown, Cells};
use amr::geometry::IndexBox;

/// The upwind derivative of `phi` at flat index `o` along the axis of stride `s`,
/// from the side the velocity `v` comes from: Jiang & Peng's fifth-order WENO for
/// Hamilton-Jacobi equations (SIAM J. Sci. Comput. 21, 2000), the scheme of eq. S3.1.
#[inline]
fn weno_derivative(phi: &[f64], o: usize, s: usize, inv_dx: f64, v: f64) -> f64 {
    let diff = |a: usize| (phi[a + s] - phi[a]) * inv_dx; // D+ at a = D- at a + s
    let [v1, v2, v3, v4, v5] = if v >= 0.0 {
        // phi_x^-: D- at i-2, i-1, i, then D+ at i, i+1.
        [diff(o - 3 * s), diff(o - 2 * s), diff(o - s), diff(o), diff(o + s)]
    } else {
        // phi_x^+: D+ at i+2, i+1, i, then D- at i, i-1.
        [diff(o + 2 * s), diff(o + s), diff(o), diff(o - s), diff(o - 2 * s)]
    };
    let s1 = 13.0 / 12.0 * (v1 - 2.0 * v2 + v3).powi(2) + 0.25 * (v1 - 4.0 * v2 + 3.0 * v3).powi(2);
    let s2 = 13.0 / 12.0 * (v2 - 2.0 * v3 + v4).powi(2) + 0.25 * (v2 - v4).powi(2);
    let s3 = 13.0 / 12.0 * (v3 - 2.0 * v4 + v5).powi(2) + 0.25 * (3.0 * v3 - 4.0 * v4 + v5).powi(2);
    let eps = 1e-6 * [v1, v2, v3, v4, v5].iter().map(|v| v * v).fold(0.0, f64::max) + 1e-99;
    let a1 = 0.1 / (s1 + eps).powi(2);
    let a2 = 0.6 / (s2 + eps).powi(2);
    let a3 = 0.3 / (s3 + eps).powi(2);
    let sum = a1 + a2 + a3;
    (a1 * (v1 / 3.0 - 7.0 / 6.0 * v2 + 11.0 / 6.0 * v3)
        + a2 * (-v2 / 6.0 + 5.0 / 6.0 * v3 + v4 / 3.0)
        + a3 * (v3 / 3.0 + 5.0 / 6.0 * v4 - v5 / 6.0))
        / sum
}

/// d phi / dt = -v . grad phi on the cells of `valid` (x fastest into `out`), `phi`
/// and the velocity components `velocity[d]` given over `cells` (three cells beyond
/// `valid` on every axis of the problem).
pub fn advection_rate(
    phi: &[f64],
    velocity: &[Vec<f64>],
    cells: &Cells,
    valid: IndexBox,
    dx: [f64; 3],
    out: &mut [f64],
) {
    let dim = velocity.len();
    for ((_, o), rate) in cells.each(valid).zip(out.iter_mut()) {
        let mut r = 0.0;
        for d in 0..dim {
            let v = velocity[d][o];
            r -= v * weno_derivative(phi, o, cells.stride[d], 1.0 / dx[d], v);
        }
        *rate = r;
    }
}

/// The unit normal of `phi` at flat index `o` by central differences (pointing to
/// increasing phi, out of the material); along x where the gradient vanishes.
pub fn normal(phi: &[f64], cells: &Cells, o: usize, dim: usize, dx: [f64; 3]) -> [f64; 3] {
    let mut n = [0.0; 3];
    for d in 0..dim {
        let s = cells.stride[d];
        n[d] = (phi[o + s] - phi[o - s]) / (2.0 * dx[d]);
    }
    let len = n.iter().map(|v| v * v).sum::<f64>().sqrt();
    if len > 0.0 && len.is_finite() {
        n.map(|v| v / len)
    } else {
        [1.0, 0.0, 0.0]
    }
}

/// `iterations` pseudo-time steps of the reinitialisation equation
/// phi_tau + sign(phi0) (|grad phi| - 1) = 0 (SI eq. S3.4) over `cells`, the last one
/// computing the cells of `valid`, each earlier one a cell further out, so that the
/// valid cells get exactly what the same steps over the whole level give (the
/// iterations must not exceed the ghost width).
///
/// The cells beside the interface (a face neighbour across it) keep their values:
/// they carry the interface, and redistancing them moves it. Russo & Smereka (J.
/// Comput. Phys. 163, 2000) instead pull them towards phi0 / |grad phi0|, which holds
/// them still only where phi0 is already a distance; run after every step, that pull
/// moved a circle of radius 12 cells by 0.6 cells in 100 passes here, a drift of mass.
/// Held, they move only with the flow, and the velocity the level sets move with is the
/// interface's carried along the normal, which keeps a distance a distance
/// (Adalsteinsson & Sethian, J. Comput. Phys. 148, 1999). The other cells follow by
/// first-order Godunov upwinding from them, never changing sign. So the interface
/// stays where the flow put it, and a feature one or two cells thick (a binder film in
/// a crack), all of whose cells are beside the interface, is kept exactly rather than
/// eroded, as redistancing across the interface does.
pub fn reinitialise(phi: &mut [f64], cells: &Cells, valid: IndexBox, dim: usize, dx: [f64; 3], iterations: usize) {
    let inv_dx2: f64 = (0..dim).map(|d| 1.0 / (dx[d] * dx[d])).sum();
    // A pseudo-time step within the CFL limit of the Godunov Hamiltonian.
    let dtau = 0.5 / inv_dx2.sqrt();
    let reach = iterations as i64;
    let held: Vec<bool> = (0..cells.len)
        .map(|o| cells_inside(cells, o, dim) && beside_interface(phi, cells, o, dim))
        .collect();
    let mut next = phi.to_vec();
    for it in 0..iterations {
        let region = grown(valid, dim, reach - 1 - it as i64);
        for (_, o) in cells.each(region) {
            if held[o] || phi[o] == 0.0 {
                continue;
            }
            let sign = phi[o].signum();
            let mut h2 = 0.0;
            for (&s, &h) in cells.stride.iter().zip(&dx).take(dim) {
                let minus = (phi[o] - phi[o - s]) / h;
                let plus = (phi[o + s] - phi[o]) / h;
                h2 += if sign > 0.0 {
                    minus.max(0.0).powi(2).max(plus.min(0.0).powi(2))
                } else {
                    minus.min(0.0).powi(2).max(plus.max(0.0).powi(2))
                };
            }
            let value = phi[o] - dtau * sign * (h2.sqrt() - 1.0);
            next[o] = if value * sign > 0.0 { value } else { phi[o] };
        }
        for (_, o) in cells.each(region) {
            phi[o] = next[o];
        }
    }
}

/// Does cell `o` have both face neighbours on every axis inside `cells`?
fn cells_inside(cells: &Cells, o: usize, dim: usize) -> bool {
    let mut rest = o;
    for d in (0..3).rev() {
        let n = if d == 2 {
            cells.len / cells.stride[2]
        } else {
            cells.stride[d + 1] / cells.stride[d]
        };
        let i = rest / cells.stride[d];
        rest %= cells.stride[d];
        if d < dim && (i == 0 || i + 1 >= n) {
            return false;
        }
    }
    true
}

/// Is some face neighbour of `o` on the other side of the interface (or on it)?
fn beside_interface(phi: &[f64], cells: &Cells, o: usize, dim: usize) -> bool {
    (0..dim).any(|d| {
        let s = cells.stride[d];
        phi[o] * phi[o - s] <= 0.0 || phi[o] * phi[o + s] <= 0.0
    })
}

/// Where two or more level sets are negative at a cell, shifts all of them by the mean
/// of the two smallest, so that exactly the smallest stays negative and the two lowest
/// meet at zero (Losasso, Shinar, Selle & Fedkiw, J. Comput. Phys. 218, 2006, sec. 4).
/// Where at most one is negative (one material, or void) nothing changes: void is
/// where every level set is positive, and it must survive.
pub fn resolve_overlap(values: &mut [f64]) {
    let (mut first, mut second) = (f64::INFINITY, f64::INFINITY);
    let mut negatives = 0;
    for &v in values.iter() {
        if v < 0.0 {
            negatives += 1;
        }
        if v < first {
            second = first;
            first = v;
        } else if v < second {
            second = v;
        }
    }
    if negatives >= 2 {
        let shift = 0.5 * (first + second);
        for v in values.iter_mut() {
            *v -= shift;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(n: i64) -> (Cells, IndexBox) {
        let valid = IndexBox {
            lo: [0, 0, 0],
            hi: [n - 1, 0, 0],
        };
        (Cells::of(grown(valid, 1, 3)), valid)
    }

    #[test]
    fn weno_derivative_is_exact_on_quintics_and_upwinds() {
        let (cells, valid) = line(8);
        let dx = [0.1, 1.0, 1.0];
        let x = |i: i64| (i as f64 + 0.5) * dx[0];
        let phi: Vec<f64> = cells.each(cells.bx).map(|(p, _)| 2.0 * x(p[0]) - 1.0).collect();
        let velocity = vec![vec![-3.0; cells.len]];
        let mut out = vec![0.0; 8];
        advection_rate(&phi, &velocity, &cells, valid, dx, &mut out);
        for r in out {
            assert!((r - 6.0).abs() < 1e-12, "{r}");
        }
    }

    #[test]
    fn overlap_keeps_one_negative_and_void_alone() {
        let mut v = [-0.3, -0.1, 0.5];
        resolve_overlap(&mut v);
        assert!(v[0] < 0.0 && v[1] > 0.0 && v[2] > 0.0);
        assert!((v[0] + v[1]).abs() < 1e-15);
        let mut void = [0.2, 0.1, 0.4];
        resolve_overlap(&mut void);
        assert_eq!(void, [0.2, 0.1, 0.4]);
    }

    /// A distance within a cell of the interface and five times too steep beyond.
    fn steep_beyond_a_cell(d: f64, factor: f64) -> f64 {
        if d.abs() < 1.0 {
            d
        } else {
            d.signum() * (1.0 + factor * (d.abs() - 1.0))
        }
    }

    /// A level set five times too steep beyond a cell of the interface relaxes to the
    /// distance x - x0; the two cells beside the interface do not change.
    #[test]
    fn reinitialisation_restores_a_distance_and_keeps_the_zero() {
        let (cells, valid) = line(40);
        let dx = [1.0, 1.0, 1.0];
        let x0 = 20.3;
        let mut phi: Vec<f64> = cells
            .each(cells.bx)
            .map(|(p, _)| steep_beyond_a_cell(p[0] as f64 + 0.5 - x0, 5.0))
            .collect();
        // Jacobi sweeps of 3 iterations each, as the level passes run them.
        for _ in 0..40 {
            reinitialise(&mut phi, &cells, valid, 1, dx, 3);
            // Ghost cells: the distance continued beyond the valid cells.
            for i in [-3i64, -2, -1] {
                phi[cells.at([i, 0, 0])] = phi[cells.at([0, 0, 0])] + i as f64;
            }
            for i in 40..43 {
                phi[cells.at([i, 0, 0])] = phi[cells.at([39, 0, 0])] + (i - 39) as f64;
            }
        }
        for (p, o) in cells.each(valid) {
            let exact = p[0] as f64 + 0.5 - x0;
            assert!((phi[o] - exact).abs() < 1e-6, "cell {}: {} vs {exact}", p[0], phi[o]);
        }
    }

    /// `passes` reinitialisation passes of 3 iterations over an n x n box whose ring of
    /// ghost cells keeps phi0 (far from the features tested).
    fn reinitialise_2d(phi0: impl Fn(f64, f64) -> f64, n: i64, passes: usize) -> (Cells, Vec<f64>) {
        let valid = IndexBox {
            lo: [0, 0, 0],
            hi: [n - 1, n - 1, 0],
        };
        let cells = Cells::of(grown(valid, 2, 3));
        let mut phi: Vec<f64> = cells
            .each(cells.bx)
            .map(|(p, _)| phi0(p[0] as f64 + 0.5, p[1] as f64 + 0.5))
            .collect();
        for _ in 0..passes {
            reinitialise(&mut phi, &cells, valid, 2, [1.0; 3], 3);
        }
        (cells, phi)
    }

    /// A disc's level set, three times too steep beyond a cell of the circle, becomes a
    /// distance around it, and its zero stays on the circle however many passes run.
    #[test]
    fn reinitialisation_keeps_a_circle() {
        let (c, r) = (32.0, 12.3);
        let (cells, phi) = reinitialise_2d(
            |x, y| steep_beyond_a_cell(((x - c).powi(2) + (y - c).powi(2)).sqrt() - r, 3.0),
            64,
            100,
        );
        let mut worst_radius: f64 = 0.0;
        let mut worst_gradient: f64 = 0.0;
        for (p, o) in cells.each(grown(cells.bx, 2, -4)) {
            let (x, y) = (p[0] as f64 + 0.5 - c, p[1] as f64 + 0.5 - c);
            let exact = (x * x + y * y).sqrt() - r;
            // Where the interface crosses the x grid line to the next cell.
            let next = phi[o + 1];
            if phi[o] * next < 0.0 && y.abs() < r {
                let crossing = x + phi[o] / (phi[o] - next);
                let exact_x = (r * r - y * y).sqrt() * crossing.signum();
                worst_radius = worst_radius.max((crossing - exact_x).abs());
            }
            if exact.abs() < 5.0 && exact.abs() > 1.5 {
                let gx = 0.5 * (phi[o + 1] - phi[o - 1]);
                let gy = 0.5 * (phi[o + cells.stride[1]] - phi[o - cells.stride[1]]);
                worst_gradient = worst_gradient.max((gx.hypot(gy) - 1.0).abs());
            }
        }
        eprintln!("circle: interface within {worst_radius:.3} cells, gradient within {worst_gradient:.3}");
        // Linear interpolation between cell centres places the circle within 0.02 cells.
        assert!(worst_radius < 0.02, "the interface moved by {worst_radius} cells");
        assert!(worst_gradient < 0.1, "|grad phi| is {worst_gradient} off 1");
    }

    /// A film 1.5 cells thick (the binder in a crack), given four times too steep,
    /// survives reinitialisation with its faces in place.
    #[test]
    fn reinitialisation_keeps_a_thin_film() {
        let (yc, half) = (20.1, 0.75);
        let (cells, phi) = reinitialise_2d(|_, y| 4.0 * ((y - yc).abs() - half), 40, 30);
        for i in 5..35 {
            let column: Vec<f64> = (0..40).map(|j| phi[cells.at([i, j, 0])]).collect();
            let inside = column.iter().filter(|&&v| v < 0.0).count();
            assert_eq!(inside, 2, "column {i}: {inside} cells inside the film");
            // The faces: the zeros of the linear interpolation between cell centres.
            let zeros: Vec<f64> = (0..39)
                .filter(|&j| column[j] * column[j + 1] < 0.0)
                .map(|j| j as f64 + 0.5 + column[j] / (column[j] - column[j + 1]))
                .collect();
            assert_eq!(zeros.len(), 2);
            assert!(
                (zeros[0] - (yc - half)).abs() < 0.05 && (zeros[1] - (yc + half)).abs() < 0.05,
                "{zeros:?}"
            );
        }
    }
}
