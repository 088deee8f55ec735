//! Tarver kinetics: constant-volume adiabatic explosion against an independent
//! high-accuracy explicit integration of the same rates (issue 6, items 3 and 6).

use std::path::PathBuf;

use physics::materials::reaction::{ReactionState, TarverKinetics};
use physics::materials::thermal::{SpecificHeat, Thermal};
use physics::materials::{load_material, Material};

fn material(name: &str) -> Material {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../inputs/materials")
        .join(format!("{name}.ron"));
    load_material(&path).unwrap()
}

/// Right-hand side written independently from verification.md's table (ln Z in 1/s,
/// E in kcal/mol, Q in cal/g, positive endothermic; 1 cal = 4.184 J,
/// R = 8.314462618 J/(mol K)), constant Cv. State: Y_A, Y_B, Y_C, Y_D, T.
fn reference_rhs(u: &[f64; 5], cv: f64) -> [f64; 5] {
    let r = 8.314462618;
    let k = |ln_z: f64, e_kcal: f64| (ln_z - e_kcal * 4184.0 / (r * u[4])).exp();
    let r1 = k(48.7, 52.7) * u[0];
    let r2 = k(37.3, 44.1) * u[1];
    let r3 = k(28.1, 34.1) * u[2] * u[2];
    let q = -(100.0 * r1 - 300.0 * r2 - 1200.0 * r3) * 4184.0;
    [-r1, r1 - r2, r2 - r3, r3, q / cv]
}

/// One Dormand-Prince 5(4) step (Dormand & Prince, J. Comput. Appl. Math. 6 (1980)
/// 19): returns the 5th-order solution and the error estimate.
fn dopri_step<const N: usize>(f: &dyn Fn(&[f64; N]) -> [f64; N], y: &[f64; N], h: f64) -> ([f64; N], [f64; N]) {
    const A: [[f64; 6]; 6] = [
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    const B4: [f64; 7] = [
        5179.0 / 57600.0,
        0.0,
        7571.0 / 16695.0,
        393.0 / 640.0,
        -92097.0 / 339200.0,
        187.0 / 2100.0,
        1.0 / 40.0,
    ];
    let mut k = [[0.0; N]; 7];
    k[0] = f(y);
    for s in 0..6 {
        let mut ys = *y;
        for (j, kj) in k.iter().enumerate().take(s + 1) {
            for i in 0..N {
                ys[i] += h * A[s][j] * kj[i];
            }
        }
        k[s + 1] = f(&ys);
        if s == 5 {
            // Row 6 of A is the 5th-order solution (FSAL).
            let mut err = [0.0; N];
            for i in 0..N {
                let mut e4 = y[i];
                for (j, kj) in k.iter().enumerate() {
                    e4 += h * B4[j] * kj[i];
                }
                err[i] = ys[i] - e4;
            }
            return (ys, err);
        }
    }
    unreachable!()
}

/// Adaptive Dormand-Prince integration until `stop(y)` first holds; returns the time
/// of the event, located by bisection on the last step to 1e-12 relative.
fn reference_event_time<const N: usize>(
    f: &dyn Fn(&[f64; N]) -> [f64; N],
    y0: [f64; N],
    mut h: f64,
    rtol: f64,
    atol: f64,
    stop: &dyn Fn(&[f64; N]) -> bool,
) -> f64 {
    let mut y = y0;
    let mut t = 0.0;
    for _ in 0..5_000_000 {
        let (y1, err) = dopri_step(f, &y, h);
        let mut norm: f64 = 0.0;
        for i in 0..N {
            norm = norm.max(err[i].abs() / (atol + rtol * y[i].abs().max(y1[i].abs())));
        }
        if norm <= 1.0 {
            if stop(&y1) {
                let (mut lo, mut hi) = (0.0, h);
                while hi - lo > 1e-12 * (t + h) {
                    let mid = 0.5 * (lo + hi);
                    if stop(&dopri_step(f, &y, mid).0) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return t + 0.5 * (lo + hi);
            }
            t += h;
            y = y1;
        }
        h *= (0.9 * norm.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
    }
    panic!("reference integration did not reach the event");
}

#[test]
fn dormand_prince_reference_is_fifth_order_accurate() {
    // Sanity check of the test's own reference integrator: y' = -y, event y <= 0.5,
    // exact time ln 2; tolerance 1e-9.
    let f = |y: &[f64; 1]| [-y[0]];
    let t = reference_event_time(&f, [1.0], 1e-3, 1e-12, 1e-14, &|y| y[0] <= 0.5);
    assert!((t - 2f64.ln()).abs() < 1e-9, "t = {t}");
}

/// Ignition criterion: temperature first exceeds the initial temperature by 300 K
/// (after the endothermic A -> B dip).
const IGNITION_RISE: f64 = 300.0;

/// Time to ignition with the library's implicit integrator over fixed outer steps of
/// `dt`, refining the outer step that crosses with 1000 sub-steps.
fn implicit_ignition_time(kin: &TarverKinetics, thermal: &Thermal, t0: f64, dt: f64) -> f64 {
    let threshold = t0 + IGNITION_RISE;
    let mut state = ReactionState {
        mass_fractions: [1.0, 0.0, 0.0, 0.0],
        temperature: t0,
    };
    let mut t = 0.0;
    for _ in 0..100_000 {
        let before = state;
        kin.advance(&mut state, 1900.0, dt, thermal).unwrap();
        if state.temperature >= threshold {
            let mut fine = before;
            let sub = dt / 1000.0;
            let mut prev_t = before.temperature;
            for k in 0..1000 {
                kin.advance(&mut fine, 1900.0, sub, thermal).unwrap();
                if fine.temperature >= threshold {
                    let w = (threshold - prev_t) / (fine.temperature - prev_t);
                    return t + (k as f64 + w) * sub;
                }
                prev_t = fine.temperature;
            }
            return t + dt;
        }
        t += dt;
    }
    panic!("no ignition from {t0} K");
}

#[test]
fn adiabatic_explosion_time_to_ignition_matches_reference() {
    // Constant volume, adiabatic, constant Cv = 2359 J/(kg K) (hmx_epp.ron), pure HMX
    // at T0. Reference: Dormand-Prince with rtol 1e-10 on the independently coded
    // rates; library: 400 fixed outer steps per ignition time through the implicit
    // integrator (rtol 1e-6). Tolerance on the time to ignition: 4e-6 relative, 1.23
    // times the measured worst (-3.25e-6 at 800 K; the others -1.2e-6 to -2.0e-6), a
    // few times the integrator's rtol.
    let m = material("hmx_epp");
    let kin = m.reaction.clone().unwrap();
    let cv = 2359.0;
    assert_eq!(m.thermal.specific_heat, SpecificHeat::Constant(cv));
    let f = |u: &[f64; 5]| reference_rhs(u, cv);
    let mut last_time = f64::INFINITY;
    for t0 in [800.0, 900.0, 1000.0, 1200.0, 1500.0] {
        let k1 = (48.7f64 - 52.7 * 4184.0 / (8.314462618 * t0)).exp();
        let t_ref = reference_event_time(&f, [1.0, 0.0, 0.0, 0.0, t0], 1e-3 / k1, 1e-10, 1e-14, &|u| {
            u[4] >= t0 + IGNITION_RISE
        });
        let t_imp = implicit_ignition_time(&kin, &m.thermal, t0, t_ref / 400.0);
        let rel = (t_imp - t_ref) / t_ref;
        println!("T0 = {t0} K: t_ign reference {t_ref:.6e} s, implicit {t_imp:.6e} s, rel {rel:.2e}");
        assert!(rel.abs() < 4e-6, "T0 = {t0} K: relative error {rel:.3e}");
        assert!(t_ref < last_time, "ignition must be faster when hotter");
        last_time = t_ref;
    }
}

#[test]
fn explosion_with_temperature_dependent_cv() {
    // Same comparison with hmx.ron's Debye Cv (eqs. S2.12-S2.13 + floor); the
    // reference integrates dT/dt = Qdot / Cv(T) using the library's Cv. Tolerance:
    // 8.5e-6 relative, 1.24 times the measured worst (-6.87e-6 at 900 K; -1.12e-6 at
    // 1200 K).
    let m = material("hmx");
    let kin = m.reaction.clone().unwrap();
    let thermal = m.thermal.clone();
    for t0 in [900.0, 1200.0] {
        let f = |u: &[f64; 5]| {
            let mut d = reference_rhs(u, 1.0);
            d[4] /= thermal.cv(1900.0, u[4]);
            d
        };
        let k1 = (48.7f64 - 52.7 * 4184.0 / (8.314462618 * t0)).exp();
        let t_ref = reference_event_time(&f, [1.0, 0.0, 0.0, 0.0, t0], 1e-3 / k1, 1e-10, 1e-14, &|u| {
            u[4] >= t0 + IGNITION_RISE
        });
        let t_imp = implicit_ignition_time(&kin, &thermal, t0, t_ref / 400.0);
        let rel = (t_imp - t_ref) / t_ref;
        println!("Debye Cv, T0 = {t0} K: reference {t_ref:.6e} s, implicit {t_imp:.6e} s, rel {rel:.2e}");
        assert!(rel.abs() < 8.5e-6, "Debye Cv, T0 = {t0} K: relative error {rel:.3e}");
    }
}

#[test]
fn one_huge_step_through_ignition_conserves_energy() {
    // A single outer step of 1000 ignition times (far beyond the explicit stability
    // limit): the implicit integrator must finish with mass fractions in [0, 1]
    // summing to 1 (1e-12), HMX consumed (Y_A < 1e-9), and the temperature given by
    // the energy released, T = T0 + heat/Cv (1e-9 relative), with heat between the
    // energy of full conversion to C and to D.
    let m = material("hmx_epp");
    let kin = m.reaction.clone().unwrap();
    let mut s = ReactionState {
        mass_fractions: [1.0, 0.0, 0.0, 0.0],
        temperature: 1200.0,
    };
    let step = kin.advance(&mut s, 1900.0, 1.0e-3, &m.thermal).unwrap();
    let y = s.mass_fractions;
    assert!(y.iter().all(|v| (0.0..=1.0).contains(v)), "{y:?}");
    assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    assert!(y[0] < 1e-9, "{y:?}");
    let t_expected = 1200.0 + step.heat_released / 2359.0;
    assert!(((s.temperature - t_expected) / t_expected).abs() < 1e-9);
    let to_c = 200.0 * 4184.0; // -(Q1 + Q2) cal/g
    let to_d = 1400.0 * 4184.0; // -(Q1 + Q2 + Q3) cal/g
    assert!(step.heat_released > to_c && step.heat_released <= to_d * (1.0 + 1e-12));
    println!("after 1 ms: Y = {y:?}, T = {:.1} K, {:?}", s.temperature, step.stats);
    // The released heat matches -sum h_j dY_j of the final species.
    let h = kin.species_enthalpies();
    let heat: f64 = -(h[1] * y[1] + h[2] * y[2] + h[3] * y[3]);
    assert!((heat - step.heat_released).abs() < 1e-9 * heat);
}

#[test]
fn rates_match_the_table() {
    // Library rates from hmx.ron against the independently coded table rates at a
    // hand-made state: 1e-12 relative.
    let kin = material("hmx").reaction.unwrap();
    let y = [0.4, 0.3, 0.2, 0.1];
    let t = 1100.0;
    let dy = kin.species_rates(&y, t);
    let reference = reference_rhs(&[y[0], y[1], y[2], y[3], t], 1.0);
    for i in 0..4 {
        assert!((dy[i] - reference[i]).abs() < 1e-12 * reference[i].abs().max(1e-300));
    }
    let q = kin.heat_release_rate(&y, t);
    assert!((q - reference[4]).abs() < 1e-12 * reference[4].abs());
}

/// Transport can leave a cell with a slightly negative partial density (a face's
/// reconstructed fraction above the cell's own drains more than the cell holds), its
/// fractions still summing to 1. The split's projection onto the simplex must keep that
/// sum: clipping the negative fraction alone made it 1.03 here, and in the wall cell of
/// the hydrodynamic hot spot of tests/tests/hot_spot.rs 1.27 after 1.9 ns and 1.07 at
/// 200 ns (more species, and chemical energy, than mass).
/// Fractions non-negative and summing to the incoming total to 1e-14; the released heat
/// is still `-sum h_j dY_j`, so `e + sum h_j Y_j` is conserved.
#[test]
fn a_negative_incoming_fraction_keeps_the_sum_of_the_mass_fractions() {
    let m = material("hmx_epp");
    let kin = m.reaction.clone().unwrap();
    let h = kin.species_enthalpies();
    for (y, t0, dt) in [
        ([-0.03, 1.02, 0.01, 0.0], 1300.0, 2.0e-12),
        ([-0.05, 1.034, 0.016, 0.0], 1600.0, 1.0e-13),
        ([0.02, 1.0, 0.0, -0.02], 1000.0, 1.0e-12),
        ([-0.034, 1.032, 0.0025, 0.0], 2900.0, 1.2e-12),
    ] {
        let mut s = ReactionState {
            mass_fractions: y,
            temperature: t0,
        };
        let step = kin.advance(&mut s, 1400.0, dt, &m.thermal).unwrap();
        let new = s.mass_fractions;
        let total: f64 = y.iter().sum();
        assert!(new.iter().all(|v| *v >= 0.0), "{y:?} -> {new:?}");
        assert!((new.iter().sum::<f64>() - total).abs() < 1e-14, "{y:?} -> {new:?}");
        let heat: f64 = -(0..4).map(|j| h[j] * (new[j] - y[j])).sum::<f64>();
        assert!((heat - step.heat_released).abs() < 1e-9 * heat.abs().max(1.0));
    }
}
