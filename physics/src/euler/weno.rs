//! Fifth-order WENO-Z reconstruction (Borges, Carmona, Costa & Don, J. Comput. Phys. 227,
//! 2008), with the exponent p = 2 of Castro, Costa & Don (J. Comput. Phys. 230, 2011),
//! which keeps fifth order at first-order critical points.

/// Keeps the weights finite on exactly uniform data; tiny so that it never competes with
/// the smoothness indicators (they scale with the square of the data).
const EPSILON: f64 = 1e-40;

/// The value at the right face of cell `v2` from the five cells `v0..v4` centred on it.
/// For the value at a left face, pass the cells in reverse order.
#[inline(always)]
pub fn wenoz5(v0: f64, v1: f64, v2: f64, v3: f64, v4: f64) -> f64 {
    let q0 = (2.0 * v0 - 7.0 * v1 + 11.0 * v2) * (1.0 / 6.0);
    let q1 = (-v1 + 5.0 * v2 + 2.0 * v3) * (1.0 / 6.0);
    let q2 = (2.0 * v2 + 5.0 * v3 - v4) * (1.0 / 6.0);

    let d0 = v0 - 2.0 * v1 + v2;
    let e0 = v0 - 4.0 * v1 + 3.0 * v2;
    let b0 = (13.0 / 12.0) * d0 * d0 + 0.25 * e0 * e0;
    let d1 = v1 - 2.0 * v2 + v3;
    let e1 = v1 - v3;
    let b1 = (13.0 / 12.0) * d1 * d1 + 0.25 * e1 * e1;
    let d2 = v2 - 2.0 * v3 + v4;
    let e2 = 3.0 * v2 - 4.0 * v3 + v4;
    let b2 = (13.0 / 12.0) * d2 * d2 + 0.25 * e2 * e2;

    let tau = (b0 - b2).abs();
    let r0 = tau / (b0 + EPSILON);
    let r1 = tau / (b1 + EPSILON);
    let r2 = tau / (b2 + EPSILON);
    let a0 = 0.1 * (1.0 + r0 * r0);
    let a1 = 0.6 * (1.0 + r1 * r1);
    let a2 = 0.3 * (1.0 + r2 * r2);
    (a0 * q0 + a1 * q1 + a2 * q2) / (a0 + a1 + a2)
}

/// Cells a face's WENO-5 stencil reaches on each side (the ghost width of a sweep).
pub const STENCIL_GHOST: usize = 3;

/// The value at the middle face of a six-cell stencil from the left-biased cells.
#[inline(always)]
pub fn weno_left(a: &[f64; 6]) -> f64 {
    wenoz5(a[0], a[1], a[2], a[3], a[4])
}

/// The value at the middle face of a six-cell stencil from the right-biased cells.
#[inline(always)]
pub fn weno_right(a: &[f64; 6]) -> f64 {
    wenoz5(a[5], a[4], a[3], a[2], a[1])
}

/// Component-wise WENO-Z of a quantity that is its own characteristic variable.
pub fn reconstruct_plain(v: &[f64], left: &mut [f64], right: &mut [f64], nf: usize) {
    let v = &v[..nf + 2 * STENCIL_GHOST - 1];
    let (left, right) = (&mut left[..nf], &mut right[..nf]);
    for f in 0..nf {
        left[f] = wenoz5(v[f], v[f + 1], v[f + 2], v[f + 3], v[f + 4]);
        right[f] = wenoz5(v[f + 5], v[f + 4], v[f + 3], v[f + 2], v[f + 1]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cell averages of a polynomial of degree four are reconstructed exactly at a face
    /// when the data are smooth (the weights then equal the linear ones up to O(dx^4)).
    #[test]
    fn reproduces_smooth_data_to_fifth_order() {
        let f = |x: f64| (2.0 * x).sin();
        let avg = |a: f64, h: f64| ((2.0 * a).cos() - (2.0 * (a + h)).cos()) / (2.0 * h);
        let mut errors = Vec::new();
        for h in [0.1, 0.05] {
            let c: Vec<f64> = (0..5).map(|i| avg(0.3 + (i as f64 - 2.5) * h, h)).collect();
            let face = 0.3 + 0.5 * h;
            errors.push((wenoz5(c[0], c[1], c[2], c[3], c[4]) - f(face)).abs());
        }
        let order = (errors[0] / errors[1]).log2();
        assert!(order > 4.5, "order {order}, errors {errors:?}");
    }

    #[test]
    fn does_not_overshoot_at_a_jump() {
        let v = wenoz5(0.0, 0.0, 0.0, 1.0, 1.0);
        assert!((0.0..=1.0).contains(&v) && v < 0.1, "{v}");
        assert_eq!(wenoz5(2.0, 2.0, 2.0, 2.0, 2.0), 2.0);
    }
}
