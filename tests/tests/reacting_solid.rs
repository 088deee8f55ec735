//! A reacting solid on an adaptive hierarchy (issue #15): a slab of HMX at 850 K in
//! HMX at 650 K (both molten: above the 551 K melt of hmx_epp), all streaming at
//! 1000 m/s through a periodic domain whose second level (ratio 2, subcycled) follows
//! the temperature gradient. In the slab the endothermic first step of Tarver's model
//! (A -> B, k1 = 4e7 /s at 850 K) runs, outside it barely (2.7e3 /s at 650 K); the
//! slab's excess pressure (Gamma rho Cv 200 K = 1 GPa) sends waves both ways, and the
//! fragments are carried with the material across coarse-fine faces, where refluxing
//! corrects their partial densities like the other conserved components. Checked after every step: mass,
//! momentum, the species partial densities adding up to the density, and the total
//! energy with the chemical energy `sum_j h_j rho Y_j` (enthalpies from the heats of
//! reaction, written out here), all to round-off.

use verification::harness::run_text;

const DECK: &str = r#"(
    title: "reacting HMX slab on two levels",
    geometry: (cells: [64], prob_lo: [0.0], prob_hi: [4.0e-3]),
    boundaries: (x: (lo: Periodic, hi: Periodic)),
    amr: (max_grid_size: 16, blocking_factor: 4, max_level: 1, ref_ratio: [2], n_error_buf: 2,
          criteria: [(name: "hot", criterion: Gradient(field: "temperature", threshold: 20.0))]),
    time: (final_time: 0.6e-6, cfl: 0.4),
    physics: Solid(material: "hmx_epp", reaction: ()),
    initial: Regions(
        background: (material: "hmx_epp", density: 1900.0, velocity: [1000.0], temperature: 650.0),
        regions: [(shape: Box(lo: [1.0e-3], hi: [1.5e-3]),
                   state: (material: "hmx_epp", density: 1900.0, velocity: [1000.0], temperature: 850.0))],
    ),
    output: (plot_initial: false),
)"#;

#[test]
fn species_and_total_energy_are_conserved_on_two_levels() {
    let ran = run_text("reacting_slab", DECK);
    let solid = ran.physics.solid().expect("a solid deck");
    let l = *solid.layout();
    assert_eq!(ran.levels.len(), 2, "the slab is refined");
    let k = solid.material().reaction.as_ref().expect("HMX reacts");
    // 1 cal/g = 4184 J/kg; enthalpies relative to A: 0, Q1, Q1 + Q2, Q1 + Q2 + Q3.
    let q = [k.a_to_b, k.b_to_c, k.c_to_d].map(|s| s.heat_cal_per_g * 4184.0);
    let h = [0.0, q[0], q[0] + q[1], q[0] + q[1] + q[2]];
    let first = &ran.integrals[0];
    let mass = first[0];
    let total = |v: &[f64]| v[l.energy] + (0..4).map(|j| h[j] * v[l.species + j]).sum::<f64>();
    let momentum_scale = mass * 1000.0;
    let mut worst = [0.0f64; 4];
    for v in &ran.integrals {
        let species: f64 = (0..4).map(|j| v[l.species + j]).sum();
        let drifts = [
            (v[0] - mass).abs() / mass,
            (v[1] - first[1]).abs() / momentum_scale,
            (species - v[0]).abs() / mass,
            (total(v) - total(first)).abs() / total(first).abs(),
        ];
        for (w, d) in worst.iter_mut().zip(drifts) {
            *w = w.max(if d.is_nan() { f64::INFINITY } else { d });
        }
    }
    let last = ran.integrals.last().unwrap();
    let fragments = last[l.species + 1] / mass;
    eprintln!(
        "{} steps; drifts: mass {:.1e}, momentum {:.1e}, species sum {:.1e}, total energy {:.1e}; \
         mass fraction of fragments {fragments:.4e}",
        ran.integrals.len() - 1,
        worst[0],
        worst[1],
        worst[2],
        worst[3]
    );
    // The slab holds 1/8 of the mass and converts about half of its HMX before the
    // endothermic step has cooled it (177 K for complete conversion); the background
    // converts 0.2 %.
    assert!(fragments > 0.02 && fragments < 0.13, "fragments {fragments}");
    for (what, w) in ["mass", "momentum", "species sum", "total energy"].iter().zip(worst) {
        assert!(w < 1e-12, "{what} drifts by {w:e}");
    }
}

/// Refinement where the temperature or the rate of heat release passes a threshold
/// (issue #15: the deck's `Above` / `Below` criteria on the plot fields
/// `temperature` and `reaction_rate`): the hot, reacting slab is refined, the
/// background is not. The slab's first step is endothermic, so its rate is negative:
/// about -3e16 W/m^3 at 850 K, -2e12 at 650 K.
#[test]
fn refinement_follows_temperature_and_reaction_rate() {
    let deck = DECK
        .replace(
            r#"criteria: [(name: "hot", criterion: Gradient(field: "temperature", threshold: 20.0))]"#,
            r#"criteria: [(name: "hot", criterion: Above(field: "temperature", value: 800.0)),
                      (name: "reacting", criterion: Below(field: "reaction_rate", value: -1e14))]"#,
        )
        .replace("final_time: 0.6e-6", "final_time: 0.6e-6, max_steps: 1");
    let ran = run_text("reacting_slab_criteria", &deck);
    assert_eq!(ran.levels.len(), 2, "the slab is refined");
    // The slab spans coarse cells 16 to 23 (of 6.25e-5 m); each criterion tags those.
    for name in ["hot", "reacting"] {
        let tagged = ran.summary.tagged_cells[name][0];
        assert!((8..=10).contains(&tagged), "{name} tagged {tagged} coarse cells");
    }
    let fine: Vec<amr::IndexBox> = ran.levels[1].patches.iter().map(|p| p.valid).collect();
    // Fine cells are 3.125e-5 m: the slab is fine cells 32 to 47, the far background
    // (from 2.5e-3 m) 80 and beyond.
    assert!(fine.iter().any(|b| b.contains([40, 0, 0])), "{fine:?}");
    assert!(!fine.iter().any(|b| b.hi[0] >= 80), "{fine:?}");
}

/// Chemistry and conduction under AMR continue from a checkpoint to the same bytes as
/// the run straight through (the MPI counterpart is in apps/tests/mpi.rs).
#[test]
fn a_reacting_conducting_restart_gives_the_same_bytes() {
    let deck = "verification/reacting_slab_amr.ron";
    let steps: Vec<String> = [
        "time.max_steps=12",
        "output.plot_every_steps=6",
        "output.checkpoint_every_steps=6",
    ]
    .map(String::from)
    .to_vec();
    let full =
        verification::harness::assert_restart_identity(deck, "reacting-restart", &steps, "chk00006.h5", "plt00012");
    assert_eq!(full.levels.len(), 2, "the slab is refined");
}
