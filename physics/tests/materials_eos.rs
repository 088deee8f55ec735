//! Thermodynamic consistency of the equations of state (issue 6, item 6).

use std::path::PathBuf;

use physics::materials::eos::{
    BirchMurnaghan, ColdCurve, Eos, EosModel, Expansion, Gruneisen, IdealGas, MieGruneisen, StiffenedGas, Tension,
};
use physics::materials::load_material;
use physics::materials::numerics::gauss_legendre;

fn material_eos(name: &str) -> EosModel {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../inputs/materials")
        .join(format!("{name}.ron"));
    load_material(&path).unwrap().eos
}

fn estane_like(tension: Tension, cold_curve: ColdCurve) -> MieGruneisen {
    MieGruneisen {
        rho0: 1190.0,
        c0: 1750.0,
        s: 2.2,
        gamma0: 1.0,
        e0: 0.0,
        tension,
        cold_curve,
    }
}

/// A Birch-Murnaghan EOS with HMX's parameters (K0 = 13.34 GPa, K0' = 9.8, Gamma 1.1).
fn hmx_like_bm(expansion: Expansion) -> BirchMurnaghan {
    BirchMurnaghan {
        rho0: 1900.0,
        k0: 13.34e9,
        k0_prime: 9.8,
        gruneisen: Gruneisen::Constant(1.1),
        e0: 0.0,
        expansion,
    }
}

fn all_models() -> Vec<(&'static str, EosModel)> {
    vec![
        (
            "ideal",
            EosModel::IdealGas(IdealGas {
                gamma: 1.4,
                rho0: 1.225,
                p0: 101325.0,
            }),
        ),
        (
            "stiffened",
            EosModel::StiffenedGas(StiffenedGas {
                gamma: 4.4,
                p_inf: 6e8,
                rho0: 1000.0,
                p0: 1e5,
            }),
        ),
        (
            "mg-linear",
            EosModel::MieGruneisen(estane_like(Tension::Linear, ColdCurve::Isentrope)),
        ),
        (
            "mg-robinson",
            EosModel::MieGruneisen(estane_like(Tension::Isentropic { cutoff: 0.85 }, ColdCurve::Isentrope)),
        ),
        (
            "bm-const",
            EosModel::BirchMurnaghan(hmx_like_bm(Expansion::Extrapolated)),
        ),
        (
            "bm-menikoff-gamma",
            EosModel::BirchMurnaghan(BirchMurnaghan {
                rho0: 1871.2,
                k0: 14e9,
                k0_prime: 9.8,
                gruneisen: Gruneisen::LinearInVolume { a: 0.0, b: 0.9 },
                e0: 1.0e4,
                expansion: Expansion::Extrapolated,
            }),
        ),
        (
            "bm-spinodal",
            EosModel::BirchMurnaghan(hmx_like_bm(Expansion::Spinodal)),
        ),
        ("hmx.ron", material_eos("hmx")),
        ("aluminum.ron", material_eos("aluminum")),
        ("estane.ron", material_eos("estane")),
    ]
}

/// Density ratios and energies (relative to the ambient energy scale) to probe, away
/// from the branch points of the tensile treatments (checked separately below).
fn probe_states(eos: &EosModel) -> Vec<(f64, f64)> {
    let rho0 = eos.reference_density();
    let c0 = eos.sound_speed(rho0, eos.reference_energy());
    let escale = c0 * c0;
    let mut out = Vec::new();
    for x in [0.8, 0.9, 0.97, 1.03, 1.2, 1.5] {
        for de in [0.0, 0.01, 0.2] {
            let rho = x * rho0;
            if rho < eos.max_shock_density() {
                out.push((rho, eos.reference_energy() + de * escale + eos.cold_energy(rho)));
            }
        }
    }
    out
}

#[test]
fn sound_speed_matches_isentropic_finite_difference() {
    // c^2 = (dp/drho)_s; the isentrope through (rho, e) has de = p/rho^2 drho. A central
    // difference with h = 1e-5 rho is second-order accurate: tolerance 1e-6 relative
    // plus 1e-9 c0^2 (below the eq. (4) cutoff the cold isentrope has c^2 = 0 exactly:
    // it sustains no further tension).
    for (name, eos) in all_models() {
        let rho0 = eos.reference_density();
        let c0 = eos.sound_speed(rho0, eos.reference_energy());
        for (rho, e) in probe_states(&eos) {
            let p = eos.pressure(rho, e);
            let h = 1e-5 * rho;
            let de = p / (rho * rho) * h;
            let fd = (eos.pressure(rho + h, e + de) - eos.pressure(rho - h, e - de)) / (2.0 * h);
            let c2 = eos.sound_speed_squared(rho, e);
            let rel = (c2 - fd).abs() / c2.abs().max(1e-300);
            assert!(
                (c2 - fd).abs() < 1e-6 * c2.abs() + 1e-9 * c0 * c0,
                "{name}: rho = {rho}, e = {e}: c^2 = {c2}, finite difference {fd}, rel {rel:e}"
            );
        }
    }
}

#[test]
fn energy_pressure_round_trip() {
    // e(rho, p(rho, e)) = e to 1e-10 relative to the energy scale c0^2.
    for (name, eos) in all_models() {
        let rho0 = eos.reference_density();
        let c0 = eos.sound_speed(rho0, eos.reference_energy());
        for (rho, e) in probe_states(&eos) {
            let p = eos.pressure(rho, e);
            let back = eos.energy(rho, p);
            assert!(
                (back - e).abs() < 1e-10 * c0 * c0,
                "{name}: rho = {rho}: e = {e}, round trip {back}"
            );
            // And p(rho, e(rho, p)) = p to 1e-10 of rho0 c0^2.
            let p2 = eos.pressure(rho, eos.energy(rho, p));
            assert!((p2 - p).abs() < 1e-10 * rho0 * c0 * c0, "{name}: {p} vs {p2}");
        }
    }
}

#[test]
fn ambient_state_has_ambient_pressure() {
    // p(rho0, e0) = p0 (0 for the solids) to 1e-9 of rho0 c0^2.
    for (name, eos) in all_models() {
        let rho0 = eos.reference_density();
        let p = eos.reference_pressure();
        let expected = match &eos {
            EosModel::IdealGas(g) => g.p0,
            EosModel::StiffenedGas(g) => g.p0,
            _ => 0.0,
        };
        let c0 = eos.sound_speed(rho0, eos.reference_energy());
        assert!(
            (p - expected).abs() < 1e-9 * rho0 * c0 * c0,
            "{name}: p(rho0, e0) = {p}, expected {expected}"
        );
    }
}

#[test]
fn mie_gruneisen_ambient_sound_speed_is_c0() {
    // For eq. (3)/(4) and for the BM form, c(rho0, e0) = sqrt(K0/rho0): exact, 1e-12.
    let mg = estane_like(Tension::Isentropic { cutoff: 0.85 }, ColdCurve::Ambient);
    assert!((mg.sound_speed(1190.0, 0.0) - 1750.0).abs() < 1e-12 * 1750.0);
    let hmx = material_eos("hmx");
    let c = hmx.sound_speed(1900.0, 0.0);
    assert!((c - 2650.0).abs() < 1e-9 * 2650.0, "HMX c0 = {c} (Table S1: 2650)");
}

#[test]
fn us_up_reference_is_the_hugoniot() {
    // On theta = up/(c0 + s up) with e - e0 = up^2/2, p must equal rho0 (c0 + s up) up
    // (the linear Us-up Hugoniot) to 1e-12 relative, for any Gamma0 and both tensions.
    for g in [0.5, 1.0, 1.99] {
        let mut mg = estane_like(Tension::Linear, ColdCurve::Ambient);
        mg.gamma0 = g;
        for up in [10.0, 500.0, 2302.0, 5000.0] {
            let us = mg.c0 + mg.s * up;
            let rho = mg.rho0 * us / (us - up);
            let p = mg.pressure(rho, 0.5 * up * up);
            let ph = mg.rho0 * us * up;
            assert!(((p - ph) / ph).abs() < 1e-12, "Gamma {g} up {up}: {p} vs {ph}");
        }
    }
}

#[test]
fn tensile_branches_are_continuous() {
    // Value continuity at theta = 0 and at the cutoff theta_min (density 0.85 rho0):
    // the jump across +-1e-9 relative in density is below 1e-6 of rho0 c0^2 * 1e-3.
    // Eq. (4) is also continuous in slope at theta = 0 (dp/drho = c0^2 both sides).
    let robinson = estane_like(Tension::Isentropic { cutoff: 0.85 }, ColdCurve::Ambient);
    let linear = estane_like(Tension::Linear, ColdCurve::Ambient);
    let k0 = robinson.k0();
    for (mg, points) in [(&robinson, vec![1190.0, 0.85 * 1190.0]), (&linear, vec![1190.0])] {
        for rho_b in points {
            for e in [0.0, 1e4, 1e5] {
                let below = mg.pressure(rho_b * (1.0 - 1e-12), e);
                let above = mg.pressure(rho_b * (1.0 + 1e-12), e);
                assert!(
                    (below - above).abs() < 1e-9 * k0,
                    "jump at rho = {rho_b}, e = {e}: {below} vs {above}"
                );
            }
        }
    }
    let (_, d_below) = robinson.reference_curve(1190.0 * (1.0 - 1e-10));
    let (_, d_above) = robinson.reference_curve(1190.0 * (1.0 + 1e-10));
    let c02 = 1750.0f64.powi(2);
    assert!((d_below - c02).abs() < 1e-6 * c02 && (d_above - c02).abs() < 1e-6 * c02);
    // Below the cutoff the reference pressure no longer grows in tension: at e = 0 and
    // rho < 0.85 rho0 the pressure is K0 theta_min [1 - Gamma0 rho (2 theta - theta_min)/(2 rho0)],
    // evaluated here by hand at rho = 0.7 rho0.
    let theta_min = 1.0 - 1.0 / 0.85;
    let x = 0.7;
    let theta = 1.0 - 1.0 / x;
    let expected = k0 * theta_min * (1.0 - 0.5 * x * (2.0 * theta - theta_min));
    let got = robinson.pressure(0.7 * 1190.0, 0.0);
    assert!(((got - expected) / expected).abs() < 1e-12, "{got} vs {expected}");
}

#[test]
fn cold_energy_satisfies_eq_s1_8() {
    // d e_c / d rho = p_c / rho^2 (eqs. S1.7-S1.8), central difference, 1e-6 relative
    // (plus 1e-9 of c0^2 per unit density for states where p_c ~ 0).
    for (name, eos) in all_models() {
        let rho0 = eos.reference_density();
        let c0 = eos.sound_speed(rho0, eos.reference_energy());
        for x in [0.75, 0.9, 0.99, 1.01, 1.1, 1.4] {
            let rho = x * rho0;
            let h = 1e-5 * rho;
            let fd = (eos.cold_energy(rho + h) - eos.cold_energy(rho - h)) / (2.0 * h);
            let exact = eos.cold_pressure(rho) / (rho * rho);
            assert!(
                (fd - exact).abs() < 1e-6 * exact.abs() + 1e-9 * c0 * c0 / rho0,
                "{name} x = {x}: d e_c/d rho = {fd}, p_c/rho^2 = {exact}"
            );
        }
        assert!(eos.cold_energy(rho0).abs() < 1e-12 * c0 * c0, "{name}: e_c(rho0) != 0");
    }
}

#[test]
fn isentrope_cold_curve_is_consistent_with_the_eos() {
    // For the MG "Isentrope" cold curve, p_c(rho) = p(rho, e0 + e_c(rho)): 1e-9 of K0.
    let mg = estane_like(Tension::Isentropic { cutoff: 0.85 }, ColdCurve::Isentrope);
    for x in [0.7, 0.84, 0.86, 0.95, 1.05, 1.3, 1.6] {
        let rho = x * mg.rho0;
        let pc = mg.cold_pressure(rho);
        let p = mg.pressure(rho, mg.e0 + mg.cold_energy(rho));
        assert!((pc - p).abs() < 1e-9 * mg.k0(), "x = {x}: {pc} vs {p}");
    }
}

/// The cold isentrope's energy, `rho^Gamma0 int_{rho0}^{rho} F(r) r^(-2-Gamma0) dr`,
/// against the same integral on 400 Gauss-Legendre panels (split at the tensile
/// cutoff), for the paper's aluminium and an Estane-like MG whose Hugoniot limit
/// `x = s / (s - 1)` = 1.83 is close. Measured: at most 6.4e-17 of `c0^2` from tension
/// to x = 1.6; 5.9e-11 at x = 1.75 beside the limit, where the panels reach their cap
/// of 8 (the fixed 8 panels used before gave the same).
#[test]
fn isentrope_energy_matches_a_fine_quadrature() {
    let al = MieGruneisen {
        rho0: 2785.0,
        c0: 5386.0,
        s: 1.339,
        gamma0: 2.0,
        e0: 0.0,
        tension: Tension::Isentropic { cutoff: 0.85 },
        cold_curve: ColdCurve::Isentrope,
    };
    let estane = estane_like(Tension::Isentropic { cutoff: 0.85 }, ColdCurve::Isentrope);
    for (name, mg) in [("aluminium", &al), ("estane-like", &estane)] {
        let g = mg.gamma0;
        let integrand = |r: f64| mg.reference_curve(r).0 * r.powf(-2.0 - g);
        for x in [0.7, 0.84, 0.86, 0.95, 0.999, 1.001, 1.05, 1.2, 1.4, 1.6, 1.75] {
            let rho = x * mg.rho0;
            let cut = 0.85 * mg.rho0;
            let integral = if rho < cut {
                gauss_legendre(integrand, mg.rho0, cut, 400) + gauss_legendre(integrand, cut, rho, 400)
            } else {
                gauss_legendre(integrand, mg.rho0, rho, 400)
            };
            let fine = rho.powf(g) * integral;
            let difference = (mg.cold_energy(rho) - fine).abs() / (mg.c0 * mg.c0);
            let bound = if x > 1.7 { 1e-10 } else { 1e-15 };
            assert!(difference < bound, "{name} at x = {x}: {difference:e} of c0^2");
        }
    }
}

#[test]
fn birch_murnaghan_matches_eq_s2_11_by_hand() {
    // eq. S2.11 evaluated independently at x = rho/rho0 = 1.3, K0 = 13.34 GPa,
    // K0' = 9.8: 1.5 K0 (x^(7/3) - x^(5/3)) (1 + 0.75 (K0'-4)(x^(2/3) - 1)).
    let bm = hmx_like_bm(Expansion::Extrapolated);
    let x: f64 = 1.3;
    let expected =
        1.5 * 13.34e9 * (x.powf(7.0 / 3.0) - x.powf(5.0 / 3.0)) * (1.0 + 0.75 * 5.8 * (x.powf(2.0 / 3.0) - 1.0));
    let got = bm.cold_pressure(1.3 * 1900.0);
    assert!(((got - expected) / expected).abs() < 1e-13, "{got} vs {expected}");
    // Thermal pressure: p - p_c = Gamma rho (e - e_c).
    let rho = 1.3 * 1900.0;
    let e = bm.cold_energy(rho) + 2.0e5;
    let p = bm.pressure(rho, e);
    assert!(((p - got) - 1.1 * rho * 2.0e5).abs() < 1e-6 * p);
}

/// hmx_epp's Birch-Murnaghan EOS, extrapolated (as in its file) or held at the spinodal.
fn hmx_epp_bm(expansion: Expansion) -> BirchMurnaghan {
    match material_eos("hmx_epp") {
        EosModel::BirchMurnaghan(bm) => BirchMurnaghan { expansion, ..bm },
        other => panic!("hmx_epp is Birch-Murnaghan, not {}", other.kind()),
    }
}

/// Eq. S2.11 in expansion for hmx_epp (K0 = 13.34 GPa, K0' = 9.8), against closed
/// forms derived in the module docs of `birch_murnaghan.rs`: the spinodal at
/// `x^(2/3) = z_s`, the largest root of `9 xi z^2 + 7 (1 - 2 xi) z - 5 (1 - xi)`
/// (`xi = 4.35`: `z_s = (53.9 + sqrt(282.24)) / 78.3`), `p_c = 0` at
/// `x = (1 - 1/xi)^(3/2)`, `e_c(0) = -9 K0 (K0' - 6) / (16 rho0)`; and the end state of
/// the hydrodynamic hot spot (tests/tests/hot_spot.rs: 4700.5 K at 659.3 kg/m^3,
/// 9.969 GPa) is this EOS's pressure, `p_c + Gamma rho Cv (T - T0 x^Gamma)`.
#[test]
fn birch_murnaghan_in_expansion_has_a_second_branch_at_positive_pressure() {
    let bm = hmx_epp_bm(Expansion::Extrapolated);
    let (rho0, k0) = (bm.rho0, bm.k0);
    let xi: f64 = 0.75 * (bm.k0_prime - 4.0);
    let q = |z: f64| 9.0 * xi * z * z + 7.0 * (1.0 - 2.0 * xi) * z - 5.0 * (1.0 - xi);
    let z_s = (-7.0 * (1.0 - 2.0 * xi) + (49.0 - 16.0 * xi + 16.0 * xi * xi).sqrt()) / (18.0 * xi);
    assert!(q(z_s).abs() < 1e-12, "z_s is a root");
    let rho_s = bm.spinodal_density().expect("a spinodal");
    assert!((rho_s - rho0 * z_s.powf(1.5)).abs() < 1e-9 * rho0, "{rho_s}");
    // 1630.2 kg/m^3 at -0.870 GPa, a minimum with zero slope (1e-6 of K0/rho0).
    assert!((rho_s - 1630.2).abs() < 0.1, "spinodal {rho_s}");
    let (p_s, slope) = bm.cold_curve(rho_s);
    assert!((p_s + 0.870e9).abs() < 1e6, "spinodal pressure {p_s}");
    assert!(slope.abs() < 1e-6 * k0 / rho0, "slope {slope}");
    // Below it the loop: dp_c/drho < 0 down to the second extremum, a maximum.
    let z_max = (-7.0 * (1.0 - 2.0 * xi) - (49.0 - 16.0 * xi + 16.0 * xi * xi).sqrt()) / (18.0 * xi);
    let rho_max = rho0 * z_max.powf(1.5);
    assert!((rho_max - 619.8).abs() < 0.1, "{rho_max}");
    for rho in [700.0, 1000.0, 1300.0, 1600.0] {
        assert!(bm.cold_curve(rho).1 < 0.0, "unstable at {rho}");
    }
    let p_max = bm.cold_pressure(rho_max);
    assert!((p_max - 2.098e9).abs() < 1e6, "second maximum {p_max}");
    let rho_zero = rho0 * (1.0 - 1.0 / xi).powf(1.5);
    assert!(bm.cold_pressure(rho_zero).abs() < 1e-12 * k0);
    assert!((rho_zero - 1284.0).abs() < 0.1, "{rho_zero}");
    assert!(bm.cold_pressure(0.99 * rho_zero) > 0.0);
    // The cold energy peaks there (de_c/drho = p_c/rho^2 = 0) and falls to e_c(0).
    assert!((bm.cold_energy(rho_zero) - 0.1392e6).abs() < 1e2);
    let e_floor = -9.0 * k0 * (bm.k0_prime - 6.0) / (16.0 * rho0);
    assert!((e_floor + 15.01e6).abs() < 0.01e6, "{e_floor}");
    assert!((bm.cold_energy(1e-9 * rho0) - e_floor).abs() < 1e-5 * e_floor.abs());
    // The hot spot's end state beside the wall.
    let (rho, t, gamma, cv, t0) = (659.3, 4700.5, 1.1, 2359.0, 298.0);
    let x: f64 = rho / rho0;
    let by_hand = bm.cold_pressure(rho) + gamma * rho * cv * (t - t0 * x.powf(gamma));
    let e = bm.cold_energy(rho) + cv * (t - t0 * x.powf(gamma));
    let p = bm.pressure(rho, e);
    assert!((p - by_hand).abs() < 1e-9 * p, "{p} vs {by_hand}");
    assert!((p - 9.969e9).abs() < 0.01e9, "end state {p}");
}

/// [`Expansion::Spinodal`]: eq. S2.11 untouched above the spinodal; below it
/// `p_c = p_s` (monotone, continuous in value and slope) and
/// `e_c = e_c(rho_s) + p_s (1/rho_s - 1/rho)`, so the cold energy rises in expansion
/// instead of falling to -15 MJ/kg, and cold HMX at 350 K keeps a real sound speed
/// where the extrapolated curve's is imaginary.
#[test]
fn the_spinodal_expansion_holds_the_cold_curve_at_its_minimum() {
    let ext = hmx_epp_bm(Expansion::Extrapolated);
    let held = hmx_epp_bm(Expansion::Spinodal);
    let rho_s = held.spinodal_density().unwrap();
    let (p_s, _) = ext.cold_curve(rho_s);
    for rho in [1700.0, 1900.0, 2500.0] {
        assert_eq!(held.cold_curve(rho), ext.cold_curve(rho));
        assert_eq!(held.cold_energy(rho), ext.cold_energy(rho));
    }
    // Continuity at rho_s: value (1e-12 of K0) and the slope's zero (1e-6 of K0/rho0).
    let (below, above) = (
        held.cold_curve(rho_s * (1.0 - 1e-12)),
        held.cold_curve(rho_s * (1.0 + 1e-12)),
    );
    assert!((below.0 - above.0).abs() < 1e-12 * held.k0);
    assert!((below.1 - above.1).abs() < 1e-6 * held.k0 / held.rho0);
    let e_s = ext.cold_energy(rho_s);
    assert!((held.cold_energy(rho_s * (1.0 - 1e-12)) - e_s).abs() < 1e-9 * e_s.abs());
    let mut previous = e_s;
    for rho in [1600.0, 1284.0, 1000.0, 620.0, 300.0, 100.0] {
        let (p, slope) = held.cold_curve(rho);
        assert_eq!((p, slope), (p_s, 0.0), "held at {rho}");
        let e = held.cold_energy(rho);
        let expected = e_s + p_s * (1.0 / rho_s - 1.0 / rho);
        assert!((e - expected).abs() < 1e-9 * expected.abs(), "{rho}: {e} vs {expected}");
        assert!(
            e > previous,
            "{rho}: the cold energy rises in expansion, {e} after {previous}"
        );
        previous = e;
        // Cold HMX at 350 K: e - e_c = Cv (350 K - T0 x^Gamma).
        let thermal = 2359.0 * (350.0 - 298.0 * (rho / 1900.0f64).powf(1.1));
        let c2 = |eos: &BirchMurnaghan| eos.sound_speed_squared(rho, eos.cold_energy(rho) + thermal);
        assert!(c2(&held) > 0.0, "{rho}: held c^2 = {}", c2(&held));
        if (700.0..1600.0).contains(&rho) {
            assert!(c2(&ext) < 0.0, "{rho}: extrapolated c^2 = {}", c2(&ext));
        }
    }
}
