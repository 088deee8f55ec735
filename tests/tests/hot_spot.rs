//! A 1-D (slab) and a 2-D (cylinder) hot spot in reacting, conducting HMX (issue #15), on
//! one level and the slab on two: the solid module with
//! Tarver's chemistry and heat conduction (RKL2) against the independent
//! reaction-diffusion calculation of [`verification::hot_spot`], the critical hot-spot
//! temperature bracketed in both.
//!
//! Problem: HMX (hmx_epp's kinetics, Table S2 conductivities mixed by mass fraction,
//! constant Cv = 2359 J/(kg K)) at 1900 kg/m^3, a hot layer `|x| < w = 0.1 um` at
//! `T_hs` in HMX at `T0 = 350 K`, symmetric at `x = 0` (a reflecting wall), insulated
//! (reflecting) at `x = L = 0.8 um`; the heat front travels `sqrt(D t)` = 0.15 um in
//! 200 ns (`D = chi / (rho Cv)` = 1.1e-7 m^2/s at 300 K), so the far wall stays cold.
//! Time scales: conduction `w^2 rho Cv / chi` = 90 ns at 300 K (1.5e-7 at the hot
//! spot's 0.29 W/(m K)); the adiabatic explosion passes 2000 K after about 20 ns from
//! 1200 K (tests/tests/thermal_explosion.rs), so the critical temperature lies near
//! there.
//!
//! Criterion, on the peak temperature: the hot spot **ignites** if it passes 2000 K by
//! `t_end` = 200 ns; it **quenches** if it never does and at `t_end` is below
//! `T_hs - 200 K` (the fast endothermic A -> B step first drops it by
//! 100 cal/g / Cv = 177 K; conduction then cools a subcritical one steadily, 1100 K
//! is at 671 K at 200 ns in the reference).
//!
//! Constant density. The module's HMX is hmx_epp with the thermal pressure and strength
//! switched off (Grüneisen parameter 1e-9, bulk modulus 1 MPa, no strength): the
//! chemistry and conduction are the module's, but nothing moves, as in the reference.
//! With hmx_epp's own Grüneisen parameter of 1.1 a hot spot at 1150 K holds
//! `Gamma rho Cv (T_hs - T0)` = 4 GPa and unloads in `w / c` = 40 ps, long before it
//! reacts (the heating time is nanoseconds), which is another problem than the
//! constant-density one that Tarver et al. solve.
//!
//! With hydrodynamics (hmx_epp itself, strength on; 64 cells, outflow far face, about
//! 2.5e5 acoustic steps, 70 s a run) the run is no verdict on ignition either, for two
//! reasons outside the chemistry (measured below, and checked by the ignored
//! `with_hydrodynamics_the_hot_spot_boils_onto_the_expanded_branch_of_the_cold_curve`).
//! An earlier measurement gave peaks at 200 ns of 4684 K from 1000 K, 4964 K from
//! 1178.9 K, 4673 K from 1300 K and 882 K from 1500 K, with the end state from 1000 K
//! beside the wall at 9.9 GPa and 660-810 kg/m^3, above complete reaction at constant
//! volume (`T_hs + 1400 cal/g / Cv` = 3483 K from 1000 K). Reproduced on this branch
//! before the fix of the chemistry's projection below (commit f6d32f4): 4700.5 K at
//! 200 ns from 1000 K, the end state at 9.97 GPa and 659-1002 kg/m^3, fully burnt; and
//! 881.8 K from 1500 K. The figures below are after that fix unless marked.
//!
//! 1. The cold curve. hmx_epp's eq. S2.11 (Birch-Murnaghan, `K0' = 9.8`) extrapolated
//!    into expansion has a van der Waals-like loop (closed forms in the docs of
//!    physics/src/materials/eos/birch_murnaghan.rs, checked in
//!    physics/tests/materials_eos.rs): its spinodal is at 1630 kg/m^3 and -0.870 GPa,
//!    `dp_c/drho < 0` from there down to 620 kg/m^3, where a second branch peaks at
//!    +2.10 GPa (`p_c > 0` below 1284 kg/m^3), and the cold energy falls to -15.0 MJ/kg
//!    as `rho -> 0`. The isentrope of HMX released from `T_hs` at 1900 kg/m^3,
//!    `p = p_c(x) + Gamma rho0 Cv (T_hs - T0) x^(Gamma + 1)`, has its least pressure on
//!    the solid branch at 1.37 GPa (x = 0.76) from 1000 K (-0.69 GPa from 350 K), so the
//!    hot spot cannot unload there to the 0.26 GPa around it: within 0.3 ns it boils
//!    onto the expanded branch (290 kg/m^3 at 2.0 GPa), and as the two branches coexist
//!    at one pressure, a front at about 270 m/s converts the cold HMX behind the
//!    compression wave (2030 kg/m^3 at 1.5 GPa) at that pressure to 280 kg/m^3: by
//!    3 ns the whole 0.8 um is at 240-620 kg/m^3 and 1.5-2.4 GPa but for one cell left
//!    on the solid branch (1806 kg/m^3). Without the chemistry the same (330-640
//!    kg/m^3 and 1.4-2.7 GPa at 3 ns, 2 cells of 64 left at 1720 kg/m^3). The
//!    EOS is consistent on that branch, and so is the temperature: the end state of the
//!    reproduction, 4700.5 K at 659.3 kg/m^3, is at `p_c` = 2.09 GPa plus
//!    `Gamma rho Cv (T - T0 x^Gamma)` = 9.97 GPa, as measured; what is unphysical is the
//!    branch itself (expanded HMX at a positive cold pressure). The products share
//!    this EOS (the paper's choice): complete reaction at constant volume from 1000 K
//!    gives 3483 K and `Gamma rho0 Cv (T - T0)` = 15.7 GPa at 1900 kg/m^3, and released
//!    they fall onto the same branch; but the chemistry is not what drives the boiling.
//! 2. The far face. An outflow (zero-gradient) face copies the last cell, so once the
//!    flow there turns inwards the domain takes mass and energy in from a reservoir of
//!    that cell's state. From 1000 K the domain's mass falls from 1.52e-3 to a least
//!    2.2e-4 kg/m^2 (the boiling pushes it out) and comes back to 5.2e-4 by 30 ns; the
//!    total with the chemical energy, `rho E + sum h_j rho Y_j`, goes from 478 J/m^2 to
//!    a least -758 and back to 407 J/m^2 by 30 ns and 994 J/m^2 by 80 ns (1830 J/m^2
//!    at 200 ns in the reproduction). With a reflecting far face that total is
//!    conserved to 2e-12 (the reaction split conserves it by construction) and the
//!    1000 K hot spot quenches (891 K at 10 ns, 691 K at 180 ns) though the cells beside
//!    the wall boil too.
//! 3. A smaller error, fixed: where the boiling flow is roughest, in the wall cell,
//!    transport can leave a slightly negative mass fraction (the sum still 1), and the
//!    chemistry's projection onto the simplex clipped it alone. With the species
//!    advected but not reacting (a threshold of 1e5 K) the fractions there sum to 1 to
//!    rounding; reacting, their sum left 1 at 1.82 ns, was 1.27 by 1.91 ns and 1.29 at
//!    2 ns, and 1.07 at 200 ns in the reproduction: species, and chemical energy, that
//!    the mass does not hold (the conserved total counts them). The projection now
//!    keeps the incoming sum (`TarverKinetics::advance`;
//!    physics/tests/materials_reaction.rs), and the sum is 1 to 4e-12 to 200 ns.
//!
//! Hence the ignition, and the temperatures above the constant-volume bound: what
//! ignites is not the hot spot but the whole boiled domain, heated by what came in, and
//! what burns is not at `T_hs`. By 40 ns all of it is at 3.35 GPa, 530-730 kg/m^3 and
//! 810-1020 K, its HMX turned to fragments (the endothermic first step); the slow
//! exothermic steps heat it (3.9 GPa and 1090-1490 K at 70 ns) until it runs away
//! beside the wall (477-500 kg/m^3 and 3000-3200 K at 80 ns), and by 90 ns the rest
//! has burnt at 8.3 GPa. The hottest cell (106 nm) was at 1488 K and 513 kg/m^3 at
//! 70 ns, fragments: burning the remaining 1500 cal/g at constant volume from there
//! gives 1488 K + 2661 K = 4149 K, and it peaks at 4162 K at 90 ns (compressed from 477
//! to 588 kg/m^3 by the later burning while its last fraction burnt), then cools to
//! 3636 K at 200 ns (7.16 GPa, 552 kg/m^3) as mass and energy leave again. The
//! reproduction's 4700 K had the same history, the later burning compressing the first
//! burnt cells more (415 to 635 kg/m^3, 2777 to 4762 K from 80 to 90 ns, with
//! 1.2e-4 kg/m^2 and 1170 J/m^2 coming in). None of it converges or is monotone in
//! `T_hs`. From 1000 K on 128 cells the same deck quenches (872 K at 200 ns; the
//! domain keeps 4.3e-4 kg/m^2), on 256 cells too (828 K at 200 ns, 4.0e-4 kg/m^2;
//! before the fix it had ignited at 40-60 ns, 5526 K and 13.3 GPa). On 64 cells from 1300 K it ignites
//! (3967 K at 100 ns, 3656 K at 200 ns), from 1500 K the boiled domain stays at
//! 830-880 K and 3.2 GPa to 200 ns (881.8 K, the issue's 882 K) while less energy comes
//! in (89 to 408 J/m^2 from 20 to 200 ns). Nor is it wall heating: the peak is at
//! 106-169 nm from 80 ns on (the 9th to 14th cell), not in the first.
//!
//! Held at its spinodal (`expansion: Spinodal`, [`physics::materials::eos::Expansion`]:
//! `p_c` = -0.870 GPa below 1630 kg/m^3, no loop, `e_c` rising in expansion) the
//! hot spot unloads along its isentrope to 1106 kg/m^3 and 543 K at 3 ns (the
//! isentrope's `T_hs x^Gamma` is 551 K; the endothermic first step and conduction take
//! the rest), the cold HMX stays solid, 8.6 % of the mass leaves through the far face,
//! and it quenches (462 K at 190 ns). From 2000 K it unloads to 608 kg/m^3 and 688 K
//! within 20 ns and quenches as well (691 K at 200 ns): with this EOS a hot spot of
//! this size cools by its expansion faster than it burns, so a hydrodynamic critical
//! temperature, if there is one, lies above 2000 K. Whether that holds for HMX is a
//! question for an EOS of HMX and of its products that is valid in expansion (the
//! paper's single Birch-Murnaghan for both, fitted in compression, is not).
//!
//! Reproduce: `amr run inputs/verification/hot_spot_hydro.ron` (the 64-cell run from
//! 1000 K; `boundaries.x.hi=Reflecting` for the closed one, `geometry.cells=[128]
//! amr.max_grid_size=128` for the finer), then `amr lineout --field density PLOTFILE`
//! (or pressure, temperature, rho_Y_hmx, ...), summed over the cells for the totals.
//!
//! Measured (release, 2 cores shared; w = 0.1 um, T0 = 350 K, t_end = 200 ns):
//! - reference, 256 cells and dt = 0.2 ns: quenches at 1165.6 K, ignites at 1168.8 K;
//!   512 cells and dt = 0.1 ns: the same bracket (1.2 s and 5.5 s for the bisections);
//! - module (CFL 0.5, 1469 steps): 128 cells quenches at 1165.6 K, ignites at
//!   1170.3 K; 256 cells 1165.2 and 1168.0 K (about 1 s and 4 s a run);
//! - the default test: 1155.5 K (1 % below the reference's 1167.2 K) ends at 740 K,
//!   1178.9 K (1 % above) at 3310 K; 2.6 s in all;
//! - on two levels (64 cells, ratio 2 where T > 400 K: 56 and 80 of the 128 fine cells
//!   at the end): 739.999 K and 3309.618 K against the uniform 128 cells' 740.005 K and
//!   3309.623 K.
//!
//! - cylinder (ignored test; radius 0.1 um, 0.5 um square quarter plane on 80 x 80
//!   cells, reference in r on 160 cells): reference quenches at 1192.2 K, ignites at
//!   1196.9 K (the same on 320 cells at half the step; 2.6 s); the module quenches
//!   1 % below (1182.6 K, 479 K at the end) and ignites 1 % above (1206.5 K, 2361 K),
//!   264 s for the two runs.
//!
//! Tarver, Chidester & Nichols (1996) tabulate critical hot-spot temperatures for HMX
//! against size; their table was not found in the sources searched, so there is no
//! comparison with it here.

use physics::materials::eos::Eos;
use physics::materials::load_material;
use physics::materials::thermal::SpecificHeat;
use verification::harness::{input, plot_field, run_text};
use verification::hot_spot::Slab;
use verification::thermal_explosion::{Explosion, Step};

const HALF_WIDTH: f64 = 1.0e-7;
const LENGTH: f64 = 8.0e-7;
const COLD: f64 = 350.0;
const DENSITY: f64 = 1900.0;
const IGNITION: f64 = 2000.0;
const FINAL_TIME: f64 = 2.0e-7;
/// A quenched hot spot ends this far below its start.
const QUENCH_DROP: f64 = 200.0;
/// The module is checked this fraction below and above the reference's critical
/// temperature (12 K; the module's own bracket lies within 3 K of the reference's).
const MARGIN: f64 = 0.01;
/// The bisected critical temperatures (midpoints of 5 K brackets) agree to this.
const AGREEMENT: f64 = 0.005;

/// The slab reference on `cells` cells, from hmx_epp's material file.
fn reference(cells: usize) -> Slab {
    reference_in(cells, LENGTH, false)
}

/// The reference on `cells` cells over `length`, slab or cylinder.
fn reference_in(cells: usize, length: f64, cylindrical: bool) -> Slab {
    let m = load_material(&input("materials/hmx_epp.ron")).expect("hmx_epp loads");
    let k = m.reaction.clone().expect("hmx_epp has kinetics");
    let SpecificHeat::Constant(cv) = m.thermal.specific_heat else {
        panic!("hmx_epp's specific heat is constant");
    };
    let step = |s: &physics::materials::reaction::ArrheniusStep| Step {
        ln_z: s.ln_z,
        activation_kcal_per_mol: s.activation_energy_kcal_per_mol,
        heat_cal_per_g: s.heat_cal_per_g,
    };
    Slab {
        chemistry: Explosion {
            steps: [step(&k.a_to_b), step(&k.b_to_c), step(&k.c_to_d)],
            cv,
        },
        conductivity: m.conductivity.clone(),
        density: DENSITY,
        half_width: HALF_WIDTH,
        length,
        cold: COLD,
        cells,
        rtol: 1e-8,
        cylindrical,
    }
}

/// The reference's bracket `(quenches, ignites)` to 5 K, with the quench criterion
/// checked at its lower end.
fn reference_bracket(cells: usize, dt: f64) -> (f64, f64) {
    bracket_of(&reference(cells), dt, 1400.0)
}

/// Bisection from 1000 K to `hottest`.
fn bracket_of(slab: &Slab, dt: f64, hottest: f64) -> (f64, f64) {
    let (lo, hi) = slab.critical(1000.0, hottest, 5.0, FINAL_TIME, dt, IGNITION);
    let quenched = slab.run(lo, FINAL_TIME, dt, IGNITION);
    assert!(
        quenched.final_peak < lo - QUENCH_DROP,
        "the reference at {lo} K neither ignites nor quenches: {} K at the end",
        quenched.final_peak
    );
    (lo, hi)
}

/// hmx_epp's material text with the thermal pressure and the strength switched off.
fn constant_density_hmx() -> String {
    let material = inline_hmx(false, |text| {
        text.replace("gruneisen: Constant(1.1)", "gruneisen: Constant(1.0e-9)")
            .replace("k0: 13.34275e9", "k0: 1.0e6")
    });
    assert!(material.contains("Constant(1.0e-9)") && material.contains("k0: 1.0e6") && !material.contains("strength"));
    material
}

/// hmx_epp's material text written inline in a deck, comments dropped, after `edit`,
/// with or without its strength.
fn inline_hmx(strength: bool, edit: impl Fn(&str) -> String) -> String {
    let text = std::fs::read_to_string(input("materials/hmx_epp.ron")).unwrap();
    let mut out = String::new();
    let mut skipping = 0i32;
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        if skipping > 0 || (!strength && code.trim_start().starts_with("strength:")) {
            skipping += code.matches('(').count() as i32 - code.matches(')').count() as i32;
            continue;
        }
        out.push_str(code);
        out.push('\n');
    }
    let replaced = edit(&out);
    // The material file's newtype variants take their struct bare (the loader's
    // `unwrap_newtypes`); a deck writes them with their own parentheses.
    let body = double_parentheses(&double_parentheses(&replaced, "BirchMurnaghan("), "Table(");
    let body = body.trim();
    body.strip_suffix(',').unwrap_or(body).to_string()
}

/// `Variant(...)` written as `Variant((...))` at the first `Variant(` of `text`.
fn double_parentheses(text: &str, variant: &str) -> String {
    let start = text.find(variant).expect("the variant is in the material") + variant.len();
    let mut depth = 1;
    let end = start
        + text[start..]
            .char_indices()
            .find(|&(_, c)| {
                depth += match c {
                    '(' => 1,
                    ')' => -1,
                    _ => 0,
                };
                depth == 0
            })
            .expect("balanced parentheses")
            .0;
    format!("{}({})){}", &text[..start], &text[start..end], &text[end + 1..])
}

fn deck(hot: f64, cells: usize) -> String {
    deck_with_amr(hot, cells, &format!("max_grid_size: {cells}, blocking_factor: 4"))
}

/// [`deck`] with the `amr` section's fields `amr`.
fn deck_with_amr(hot: f64, cells: usize, amr: &str) -> String {
    let title = format!("1-D hot spot in HMX at {hot} K");
    slab_deck(
        &title,
        &constant_density_hmx(),
        hot,
        cells,
        amr,
        "Reflecting",
        FINAL_TIME,
    )
}

/// The slab hot spot of `material` (a material name in quotes or an inline material):
/// a hot layer at `hot` K beside the reflecting wall at x = 0, `far` the other face.
fn slab_deck(title: &str, material: &str, hot: f64, cells: usize, amr: &str, far: &str, final_time: f64) -> String {
    format!(
        r#"(
    title: "{title}",
    geometry: (cells: [{cells}], prob_lo: [0.0], prob_hi: [{LENGTH:e}]),
    boundaries: (x: (lo: Reflecting, hi: {far})),
    amr: ({amr}),
    time: (final_time: {final_time:e}, cfl: 0.5),
    physics: Solid(material: {material}, reaction: (), conduction: true),
    initial: Regions(
        background: (material: "hmx_epp", density: {DENSITY}, velocity: [0.0], temperature: {COLD}),
        regions: [(shape: Box(lo: [-1.0], hi: [{HALF_WIDTH:e}]),
                   state: (material: "hmx_epp", density: {DENSITY}, velocity: [0.0], temperature: {hot}))],
    ),
    output: (plot_initial: false),
)"#
    )
}

/// The module's peak temperature at the end, and its steps.
fn module_peak(hot: f64, cells: usize) -> (f64, usize) {
    let ran = run_text(&format!("hot_spot_{hot:.0}_{cells}"), &deck(hot, cells));
    let t = plot_field(&ran, 0, "temperature");
    (t.iter().copied().fold(f64::MIN, f64::max), ran.integrals.len() - 1)
}

#[test]
fn a_slab_hot_spot_quenches_below_and_ignites_above_the_reference_critical_temperature() {
    let start = std::time::Instant::now();
    let (lo, hi) = reference_bracket(256, 2.0e-10);
    let critical = 0.5 * (lo + hi);
    eprintln!(
        "reference (256 cells, dt 0.2 ns): quenches at {lo:.1} K, ignites at {hi:.1} K ({:.1} s)",
        start.elapsed().as_secs_f64()
    );
    let cold = critical * (1.0 - MARGIN);
    let hot = critical * (1.0 + MARGIN);
    let start = std::time::Instant::now();
    let (below, steps_below) = module_peak(cold, 128);
    let (above, steps_above) = module_peak(hot, 128);
    eprintln!(
        "module (128 cells): {cold:.1} K ends at {below:.1} K ({steps_below} steps), {hot:.1} K at {above:.1} K \
         ({steps_above} steps); {:.1} s",
        start.elapsed().as_secs_f64()
    );
    check_verdicts("hot spot", (cold, below), (hot, above));
}

/// The slab hot spot on two levels, 64 cells and a level of ratio 2 wherever the
/// temperature is above 400 K (the hot layer and its heat front, the fine cells those
/// of the 128-cell grid): the same verdicts 1 % either side of the reference's critical
/// temperature as on the uniform 128 cells, and end temperatures close to theirs.
#[test]
fn a_refined_slab_hot_spot_gives_the_verdicts_of_the_uniform_fine_grid() {
    let (lo, hi) = reference_bracket(256, 2.0e-10);
    let critical = 0.5 * (lo + hi);
    let amr = r#"max_grid_size: 32, blocking_factor: 4, max_level: 1, n_error_buf: 2,
          criteria: [(name: "hot", criterion: Above(field: "temperature", value: 400.0))]"#;
    let mut peaks = Vec::new();
    for hot in [critical * (1.0 - MARGIN), critical * (1.0 + MARGIN)] {
        let ran = run_text(&format!("hot_spot_amr_{hot:.0}"), &deck_with_amr(hot, 64, amr));
        assert_eq!(ran.levels.len(), 2, "the hot layer is refined");
        let peak = (0..2)
            .flat_map(|l| plot_field(&ran, l, "temperature"))
            .fold(f64::MIN, f64::max);
        let (uniform, _) = module_peak(hot, 128);
        eprintln!(
            "two levels: {hot:.1} K ends at {peak:.3} K ({} steps, {:?} cells per level at the end), on 128 \
             uniform cells at {uniform:.3} K",
            ran.integrals.len() - 1,
            ran.summary.cells_per_level
        );
        peaks.push((hot, peak, uniform));
    }
    check_verdicts("refined hot spot", (peaks[0].0, peaks[0].1), (peaks[1].0, peaks[1].1));
    // The quenching one is the sensitive one (its end temperature is what is left
    // after 200 ns of conduction against the chemistry).
    let (_, below, uniform_below) = peaks[0];
    assert!(
        (below - uniform_below).abs() < 0.02 * uniform_below,
        "{below} K against {uniform_below} K"
    );
}

/// The bracket by bisection in both calculations, and the reference's own accuracy:
/// twice the cells and half the step (measured figures in the module docs above).
#[test]
#[ignore = "bisection with the module, about a minute in release"]
fn critical_temperature_bisected_in_the_module_and_the_refined_reference() {
    let start = std::time::Instant::now();
    let coarse = reference_bracket(256, 2.0e-10);
    let fine = reference_bracket(512, 1.0e-10);
    eprintln!(
        "reference: 256 cells, dt 0.2 ns {coarse:?}; 512 cells, dt 0.1 ns {fine:?} ({:.1} s)",
        start.elapsed().as_secs_f64()
    );
    let (mut lo, mut hi) = (1100.0, 1250.0);
    let start = std::time::Instant::now();
    for cells in [128, 256] {
        let ignites = |t: f64| {
            let (peak, _) = module_peak(t, cells);
            assert!(
                peak > IGNITION || peak < t - QUENCH_DROP,
                "the module at {t} K neither ignites nor quenches: {peak} K"
            );
            peak > IGNITION
        };
        assert!(!ignites(lo) && ignites(hi));
        let (mut a, mut b) = (lo, hi);
        while b - a > 5.0 {
            let mid = 0.5 * (a + b);
            if ignites(mid) {
                b = mid;
            } else {
                a = mid;
            }
        }
        eprintln!(
            "module, {cells} cells: quenches at {a:.1} K, ignites at {b:.1} K ({:.1} s)",
            start.elapsed().as_secs_f64()
        );
        let critical = 0.5 * (fine.0 + fine.1);
        assert!(
            (0.5 * (a + b) - critical).abs() < AGREEMENT * critical,
            "module {a}-{b} K vs reference {fine:?}"
        );
        (lo, hi) = (a - 20.0, b + 20.0);
    }
}

/// The 2-D cylinder of the same radius: a quarter of the plane (reflecting on the
/// axes), a disc `r < w` at `T_hs` (cells whose centre is inside), 0.5 um square on
/// 80 x 80 cells (6.25 nm, as the slab); the reference in `r` on 0 < r < 0.5 um. The
/// cylinder loses heat faster than the slab, so its critical temperature is higher.
#[test]
#[ignore = "two 2-D module runs of 6400 cells, about a minute in release"]
fn a_cylindrical_hot_spot_quenches_below_and_ignites_above_the_reference_critical_temperature() {
    const SIDE: f64 = 5.0e-7;
    const CELLS: usize = 80;
    let start = std::time::Instant::now();
    let (lo, hi) = bracket_of(&reference_in(160, SIDE, true), 2.0e-10, 1600.0);
    let fine = bracket_of(&reference_in(320, SIDE, true), 1.0e-10, 1600.0);
    let critical = 0.5 * (lo + hi);
    eprintln!(
        "cylinder reference: 160 cells, dt 0.2 ns quenches at {lo:.1} K, ignites at {hi:.1} K; 320 cells, dt 0.1 ns \
         {fine:?} ({:.1} s)",
        start.elapsed().as_secs_f64()
    );
    let material = constant_density_hmx();
    let deck = |hot: f64| {
        format!(
            r#"(
    title: "2-D cylindrical hot spot in HMX at {hot} K",
    geometry: (cells: [{CELLS}, {CELLS}], prob_lo: [0.0, 0.0], prob_hi: [{SIDE:e}, {SIDE:e}]),
    boundaries: (x: (lo: Reflecting, hi: Reflecting), y: (lo: Reflecting, hi: Reflecting)),
    amr: (max_grid_size: {CELLS}, blocking_factor: 4),
    time: (final_time: {FINAL_TIME:e}, cfl: 0.5),
    physics: Solid(material: {material}, reaction: (), conduction: true),
    initial: Regions(
        background: (material: "hmx_epp", density: {DENSITY}, velocity: [0.0, 0.0], temperature: {COLD}),
        regions: [(shape: Sphere(center: [0.0, 0.0], radius: {HALF_WIDTH:e}),
                   state: (material: "hmx_epp", density: {DENSITY}, velocity: [0.0, 0.0], temperature: {hot}))],
    ),
    output: (plot_initial: false),
)"#
        )
    };
    let peak = |hot: f64| {
        let ran = run_text(&format!("hot_cylinder_{hot:.0}"), &deck(hot));
        plot_field(&ran, 0, "temperature")
            .iter()
            .copied()
            .fold(f64::MIN, f64::max)
    };
    let (cold, hot) = (critical * (1.0 - MARGIN), critical * (1.0 + MARGIN));
    let start = std::time::Instant::now();
    let (below, above) = (peak(cold), peak(hot));
    eprintln!(
        "cylinder module ({CELLS} x {CELLS}): {cold:.1} K ends at {below:.1} K, {hot:.1} K at {above:.1} K ({:.1} s)",
        start.elapsed().as_secs_f64()
    );
    check_verdicts("cylinder", (cold, below), (hot, above));
}

/// The module's hot spot quenched from `cold.0` (final peak `cold.1`) and ignited from
/// `hot.0` (final peak `hot.1`).
fn check_verdicts(what: &str, cold: (f64, f64), hot: (f64, f64)) {
    assert!(
        cold.1 < cold.0 - QUENCH_DROP,
        "the module's {what} at {} K does not quench: {} K",
        cold.0,
        cold.1
    );
    assert!(
        hot.1 > IGNITION,
        "the module's {what} at {} K does not ignite: {} K",
        hot.0,
        hot.1
    );
}

/// The slab hot spot with hydrodynamics: `material` (a material name in quotes or an
/// inline material) itself, strength and Grüneisen pressure on, the far face `far`.
fn hydro_deck(material: &str, hot: f64, cells: usize, far: &str, final_time: f64) -> String {
    let title = format!("1-D hot spot in HMX at {hot} K with hydrodynamics");
    let amr = format!("max_grid_size: {cells}, blocking_factor: 4");
    slab_deck(&title, material, hot, cells, &amr, far, final_time)
}

/// The hydrodynamic run of the module docs, explained (measured figures there):
/// hmx_epp's Birch-Murnaghan cold curve, extrapolated into expansion, has a second
/// branch at positive cold pressure below 1284 kg/m^3
/// (physics/tests/materials_eos.rs), and the 1000 K hot spot, whose isentrope never
/// falls below 1.37 GPa on the solid branch, boils onto it within 0.3 ns; the front
/// then runs through the cold HMX, and by 3 ns all cells but one or two are on that
/// branch, at a positive cold pressure. Held at its spinodal (`expansion: Spinodal`) the cold
/// curve has no such branch: the hot layer unloads along its isentrope
/// (`T = T_hs (rho/rho0)^Gamma`, 3 % for the endothermic first step and conduction)
/// and the cold HMX stays solid. With the outflow far face the boiled domain then
/// takes mass and energy in through that face (what the domain holds rises while
/// nothing else adds to it); with a reflecting face the total with the chemical
/// energy is conserved to rounding.
#[test]
#[ignore = "four hydrodynamic runs of 3 to 30 ns, 20 s in release (60 s on 2 shared cores)"]
fn with_hydrodynamics_the_hot_spot_boils_onto_the_expanded_branch_of_the_cold_curve() {
    const CELLS: usize = 64;
    const HOT: f64 = 1000.0;
    let named = "\"hmx_epp\"";
    let held = inline_hmx(true, |text| {
        let edited = text.replacen("e0: 0.0,", "e0: 0.0, expansion: Spinodal,", 1);
        assert_ne!(edited, text, "hmx_epp's EOS has e0: 0.0");
        edited
    });
    let material = load_material(&input("materials/hmx_epp.ron")).unwrap();
    let rho0 = material.eos.reference_density();
    let centre = |i: usize| (i as f64 + 0.5) * LENGTH / CELLS as f64;
    let start = std::time::Instant::now();

    // Extrapolated cold curve, 3 ns: every cell below rho0 where p_c > 0.
    let ran = run_text(
        "hot_spot_hydro_boils",
        &hydro_deck(named, HOT, CELLS, "Outflow", 3.0e-9),
    );
    let rho = plot_field(&ran, 0, "density");
    let p = plot_field(&ran, 0, "pressure");
    let on_branch = rho
        .iter()
        .filter(|&&r| r < rho0 && material.eos.cold_pressure(r) > 0.0)
        .count();
    eprintln!(
        "extrapolated, 3 ns: {on_branch} of {CELLS} cells on the expanded branch; density {:.0} to {:.0} kg/m^3, \
         pressure {:.2} to {:.2} GPa",
        rho.iter().copied().fold(f64::MAX, f64::min),
        rho.iter().copied().fold(f64::MIN, f64::max),
        p.iter().copied().fold(f64::MAX, f64::min) * 1e-9,
        p.iter().copied().fold(f64::MIN, f64::max) * 1e-9
    );
    // Not quite every cell: the two branches coexist at one pressure, and a cell or two
    // can be left on the solid one (the second cell here, at 1806 kg/m^3).
    assert!(on_branch >= CELLS - 2, "cells on the expanded branch: {rho:?}");
    assert!(rho[0] < 0.2 * rho0, "the hot layer at {} kg/m^3", rho[0]);

    // Held at the spinodal, 3 ns: the cold HMX stays solid, the layer is isentropic.
    let ran = run_text("hot_spot_hydro_held", &hydro_deck(&held, HOT, CELLS, "Outflow", 3.0e-9));
    let rho = plot_field(&ran, 0, "density");
    let t = plot_field(&ran, 0, "temperature");
    let gamma = 1.1;
    let isentrope = HOT * (rho[0] / rho0).powf(gamma);
    eprintln!(
        "held at the spinodal, 3 ns: the layer at {:.0} kg/m^3 and {:.1} K (isentrope {isentrope:.1} K)",
        rho[0], t[0]
    );
    for (i, &r) in rho.iter().enumerate().filter(|&(i, _)| centre(i) > 3.0e-7) {
        assert!(r > 0.95 * rho0, "cell {i} at {r} kg/m^3");
    }
    assert!(
        (t[0] - isentrope).abs() < 0.03 * isentrope,
        "{} K vs {isentrope} K",
        t[0]
    );

    // Extrapolated, 30 ns, outflow and reflecting far faces: the totals.
    for far in ["Outflow", "Reflecting"] {
        let ran = run_text(
            &format!("hot_spot_hydro_{far}"),
            &hydro_deck(named, HOT, CELLS, far, 3.0e-8),
        );
        let solid = ran.physics.solid().expect("a solid deck");
        let l = *solid.layout();
        let h = solid.material().reaction.as_ref().unwrap().species_enthalpies();
        let total = |v: &[f64]| v[l.energy] + (0..4).map(|j| h[j] * v[l.species + j]).sum::<f64>();
        let (first, last) = (&ran.integrals[0], ran.integrals.last().unwrap());
        let least = |f: &dyn Fn(&[f64]) -> f64| ran.integrals.iter().map(|v| f(v)).fold(f64::MAX, f64::min);
        let (least_mass, least_total) = (least(&|v| v[0]), least(&total));
        eprintln!(
            "{far}, 30 ns: mass {:.4e} -> least {least_mass:.4e} -> {:.4e} kg/m^2; total energy {:.1} -> least \
             {least_total:.1} -> {:.1} J/m^2; first cell {:.0} kg/m^3",
            first[0],
            last[0],
            total(first),
            total(last),
            plot_field(&ran, 0, "density")[0]
        );
        if far == "Outflow" {
            // Measured: 2.3 times the least mass, and 2.4 times the initial total in.
            assert!(last[0] > 2.0 * least_mass, "mass comes back in");
            assert!(total(last) - least_total > total(first), "energy comes in");
        } else {
            // Rounding over 4e4 steps.
            let worst = |f: &dyn Fn(&[f64]) -> f64| {
                ran.integrals
                    .iter()
                    .map(|v| ((f(v) - f(first)) / f(first)).abs())
                    .fold(0.0, f64::max)
            };
            let (mass_drift, total_drift) = (worst(&|v| v[0]), worst(&total));
            eprintln!("{far}: drifts of mass {mass_drift:.1e}, of the total energy {total_drift:.1e}");
            assert!(mass_drift < 1e-10 && total_drift < 1e-10);
        }
    }
    eprintln!("{:.1} s", start.elapsed().as_secs_f64());
}
