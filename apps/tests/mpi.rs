//! Distributed runs: the state after a run, on one level or three (also with the refined
//! region across periodic boundaries), is the same bytes on 1, 2, 3 and 4 MPI ranks as
//! in one process without MPI, and a checkpoint written on N ranks restarts on M.
//! Needs the `mpi` feature and `mpirun` (MPICH; oversubscribed on a 2-core machine):
//! `cargo test --release -p apps --features mpi --test mpi`.
#![cfg(feature = "mpi")]

use std::path::{Path, PathBuf};
use std::process::Command;

/// A 2-D periodic shear layer on one level, 128 x 128 cells in 16 patches: every patch
/// exchanges ghost cells with patches of other ranks, across periodic images too.
const DECK: &str = "../inputs/bench/uniform_2d.ron";
const SMALL: [&str; 2] = ["geometry.cells=[128, 128]", "amr.max_grid_size=32"];

/// Three levels (ratios 2 and 4) on a periodic domain, regridded every 2 steps: ghost
/// exchange, coarse-fine interpolation in time and space, refluxing, average-down,
/// tagging and regridding all cross ranks.
const AMR_DECK: &str = "../inputs/verification/amr_conservation_2d.ron";

/// Three levels (ratios 2 and 4) whose refined region straddles the periodic boundaries
/// of both axes: proper nesting, coarse-fine fills, refluxing and regridding through
/// periodic images, across ranks.
const PERIODIC_AMR_DECK: &str = "../inputs/verification/periodic_amr_2d.ron";

/// A fresh (emptied) scratch folder under the target directory.
fn scratch(name: &str) -> PathBuf {
    let dir = scratch_path(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Where scratch folder `name` is, without emptying it.
fn scratch_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(name)
}

/// `mpirun -n RANKS amr run DECK --quiet --out OUT ARGS...` with one thread per rank,
/// which must succeed.
fn mpirun(deck: &str, ranks: usize, out: &Path, args: &[&str]) {
    let o = Command::new("mpirun")
        .args([
            "-n",
            &ranks.to_string(),
            env!("CARGO_BIN_EXE_amr"),
            "run",
            deck,
            "--quiet",
            "--out",
        ])
        .arg(out)
        .args(args)
        .env("RAYON_NUM_THREADS", "1")
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("mpirun starts (install MPICH: tools/install_system_packages.sh)");
    assert!(
        o.status.success(),
        "{ranks} ranks failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Every value of a plotfile as bits, box by box and level by level: the state, whichever
/// ranks wrote which data files.
fn plot_bits(plotfile: &Path) -> Vec<(amr::IndexBox, Vec<u64>)> {
    let pf = amr::plotfile::read_plotfile(plotfile).unwrap_or_else(|e| panic!("{e}"));
    pf.levels
        .iter()
        .flat_map(|l| l.boxes.iter().zip(&l.data))
        .map(|(b, a)| (*b, a.iter().map(|v| v.to_bits()).collect()))
        .collect()
}

/// The reference: `deck` with `overrides` for `steps` steps in this process, without
/// MPI; its last plotfile.
fn single_process_reference(deck: &str, overrides: &[&str], name: &str, steps: u64) -> PathBuf {
    let out = scratch(name);
    let mut overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    overrides.push(format!("time.max_steps={steps}"));
    let options = apps::run::RunOptions {
        out: Some(out.clone()),
        overrides,
        quiet: true,
        ..Default::default()
    };
    apps::run::run_file(Path::new(deck), &options).expect("the single-process run");
    out.join(format!("plt{steps:05}"))
}

/// [`mpirun`] of the small one-level deck.
fn mpirun_small(ranks: usize, out: &Path, args: &[&str]) {
    let all: Vec<&str> = SMALL.iter().chain(args).copied().collect();
    mpirun(DECK, ranks, out, &all);
}

#[test]
fn one_to_four_ranks_give_the_single_process_bytes() {
    let reference = plot_bits(&single_process_reference(DECK, &SMALL, "mpi-reference", 12));
    for ranks in 1..=4 {
        let out = scratch(&format!("mpi-{ranks}"));
        mpirun_small(ranks, &out, &["time.max_steps=12"]);
        assert_eq!(
            plot_bits(&out.join("plt00012")),
            reference,
            "{ranks} ranks differ from one process"
        );
        // Each rank wrote its own patches.
        let files = std::fs::read_dir(out.join("plt00012/Level_0")).unwrap().count();
        assert_eq!(files, ranks + 1, "Cell_H and one data file per rank");
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("run_summary.json")).unwrap()).unwrap();
        let cells = summary["ranks"]["cells_per_rank"].as_array().unwrap();
        assert_eq!(cells.len(), ranks);
        assert_eq!(cells.iter().map(|c| c.as_u64().unwrap()).sum::<u64>(), 128 * 128);
        // 16 equal patches: 4 ranks get 4 each; 3 ranks get 5, 5 and 6 at worst.
        assert!(summary["ranks"]["imbalance"].as_f64().unwrap() <= 1.13, "{summary}");
    }
}

#[test]
fn a_checkpoint_of_two_ranks_restarts_on_three_to_the_same_bytes() {
    let reference = plot_bits(&single_process_reference(DECK, &SMALL, "mpi-restart-reference", 16));
    let first = scratch("mpi-restart-first");
    mpirun_small(2, &first, &["time.max_steps=8", "output.checkpoint_every_steps=8"]);
    let checkpoint = first.join("chk00008.h5");
    assert!(checkpoint.exists(), "no checkpoint in {}", first.display());
    let second = scratch("mpi-restart-second");
    mpirun_small(
        3,
        &second,
        &["time.max_steps=16", "--restart", checkpoint.to_str().unwrap()],
    );
    assert_eq!(plot_bits(&second.join("plt00016")), reference);
}

#[test]
fn a_refined_run_is_the_same_bytes_on_one_to_four_ranks() {
    let plotfile = single_process_reference(AMR_DECK, &[], "mpi-amr-reference", 8);
    let levels = amr::plotfile::read_plotfile(&plotfile).unwrap().levels.len();
    assert_eq!(levels, 3, "the run refines twice");
    let reference = plot_bits(&plotfile);
    for ranks in 1..=4 {
        let out = scratch(&format!("mpi-amr-{ranks}"));
        mpirun(AMR_DECK, ranks, &out, &["time.max_steps=8"]);
        assert_eq!(
            plot_bits(&out.join("plt00008")),
            reference,
            "{ranks} ranks differ from one process"
        );
    }
}

#[test]
fn a_refined_checkpoint_of_three_ranks_restarts_on_two() {
    let reference = plot_bits(&single_process_reference(
        AMR_DECK,
        &[],
        "mpi-amr-restart-reference",
        12,
    ));
    let first = scratch("mpi-amr-restart-first");
    mpirun(
        AMR_DECK,
        3,
        &first,
        &["time.max_steps=6", "output.checkpoint_every_steps=6"],
    );
    let second = scratch("mpi-amr-restart-second");
    let checkpoint = first.join("chk00006.h5");
    mpirun(
        AMR_DECK,
        2,
        &second,
        &["time.max_steps=12", "--restart", checkpoint.to_str().unwrap()],
    );
    assert_eq!(plot_bits(&second.join("plt00012")), reference);
}

#[test]
fn refinement_across_periodic_boundaries_is_the_same_bytes_on_one_two_and_four_ranks() {
    // 48 steps: the refined region leaves the x boundary it starts on and crosses the y
    // boundary.
    let reference = plot_bits(&single_process_reference(
        PERIODIC_AMR_DECK,
        &[],
        "mpi-periodic-amr-reference",
        48,
    ));
    for ranks in [1, 2, 4] {
        let out = scratch(&format!("mpi-periodic-amr-{ranks}"));
        mpirun(PERIODIC_AMR_DECK, ranks, &out, &["time.max_steps=48"]);
        assert_eq!(
            plot_bits(&out.join("plt00048")),
            reference,
            "{ranks} ranks differ from one process"
        );
    }
}

/// Writes deck `text` into a fresh scratch folder `name`; its path.
fn deck_file(name: &str, text: &str) -> String {
    let dir = scratch(name);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("deck.ron");
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

/// Runs `deck` for `steps` steps in one process and on each rank count of `ranks`, and
/// asserts the same final plotfile bytes; returns the number of levels.
fn same_bytes_on(deck: &str, name: &str, steps: u64, ranks: &[usize]) -> usize {
    let plotfile = single_process_reference(deck, &[], &format!("{name}-reference"), steps);
    let levels = amr::plotfile::read_plotfile(&plotfile).unwrap().levels.len();
    let reference = plot_bits(&plotfile);
    let max_steps = format!("time.max_steps={steps}");
    for &n in ranks {
        let out = scratch(&format!("{name}-{n}"));
        mpirun(deck, n, &out, &[&max_steps]);
        assert_eq!(
            plot_bits(&out.join(format!("plt{steps:05}"))),
            reference,
            "{name}: {n} ranks differ from one process"
        );
    }
    levels
}

/// 1-D with physical boundaries (outflow at both ends) on three levels: Sod's tube,
/// whose waves and refined patches are spread over the ranks.
#[test]
fn a_refined_1d_run_with_outflow_boundaries_is_the_same_bytes_on_one_to_three_ranks() {
    let levels = same_bytes_on("../inputs/verification/sod_amr.ron", "mpi-sod-1d", 40, &[1, 2, 3]);
    assert_eq!(levels, 3);
}

/// 3-D with a physical boundary of each kind: reflecting walls in x, outflow in y,
/// periodic in z, and an off-centre blast whose waves reach the walls within the run,
/// on two levels.
#[test]
fn a_refined_3d_run_with_walls_and_outflow_is_the_same_bytes_on_one_two_and_four_ranks() {
    let deck = deck_file(
        "mpi-blast-3d-deck",
        r#"(
    geometry: (cells: [16, 16, 16], prob_lo: [0.0, 0.0, 0.0], prob_hi: [1.0, 1.0, 1.0]),
    boundaries: (x: (lo: Reflecting, hi: Reflecting), y: (lo: Outflow, hi: Outflow), z: (lo: Periodic, hi: Periodic)),
    amr: (max_grid_size: 8, blocking_factor: 4, max_level: 1, ref_ratio: [2], regrid_int: 2,
          criteria: [(name: "pressure", criterion: RelativeGradient(field: "pressure", threshold: 0.1))]),
    time: (final_time: 1.0, cfl: 0.5),
    physics: Euler(materials: {"gas": (gamma: 1.4)}),
    initial: Regions(
        background: (material: "gas", density: 1.0, velocity: [0.0, 0.0, 0.0], pressure: 1.0),
        regions: [(shape: Sphere(center: [0.3, 0.6, 0.5], radius: 0.2),
                   state: (material: "gas", density: 1.0, velocity: [0.0, 0.0, 0.0], pressure: 10.0))],
    ),
    output: (plot_initial: false),
)"#,
    );
    let levels = same_bytes_on(&deck, "mpi-blast-3d", 16, &[1, 2, 4]);
    assert_eq!(levels, 2);
}

/// An elastoplastic solid on two levels: a copper block at 400 m/s strikes a copper
/// plate against a reflecting wall (elastic precursor, plastic shock, shear at the
/// block's edges), outflow elsewhere.
#[test]
fn a_refined_solid_impact_is_the_same_bytes_on_one_two_and_three_ranks() {
    let deck = deck_file(
        "mpi-solid-deck",
        r#"(
    geometry: (cells: [32, 32], prob_lo: [0.0, 0.0], prob_hi: [0.002, 0.002]),
    boundaries: (x: (lo: Reflecting, hi: Outflow), y: (lo: Outflow, hi: Outflow)),
    amr: (max_grid_size: 16, blocking_factor: 4, max_level: 1, ref_ratio: [2], regrid_int: 2,
          criteria: [(name: "fronts", criterion: Physics(name: "shock", threshold: 2e-4))]),
    time: (final_time: 1.0, cfl: 0.5),
    physics: Solid(material: "copper"),
    initial: Regions(
        background: (material: "copper", density: 8930.0, velocity: [0.0, 0.0], pressure: 0.0),
        regions: [(shape: Box(lo: [0.0005, 0.0005], hi: [0.0015, 0.0015]),
                   state: (material: "copper", density: 8930.0, velocity: [-400.0, 0.0], pressure: 0.0))],
    ),
    output: (plot_initial: false),
)"#,
    );
    let levels = same_bytes_on(&deck, "mpi-solid", 20, &[1, 2, 3]);
    assert_eq!(levels, 2);
}

/// A time-dependent inflow (a ramp from rest to Mach 2 over the run) into a refined
/// 2-D channel: the inflow face's state interpolated in time on every rank, also for
/// the fine ghost cells; and a checkpoint of two ranks taken during the ramp restarts
/// on three to the same bytes.
#[test]
fn a_ramped_inflow_is_the_same_bytes_on_one_to_three_ranks_and_across_a_restart() {
    let deck = deck_file(
        "mpi-inflow-deck",
        r#"(
    geometry: (cells: [64, 16], prob_lo: [0.0, 0.0], prob_hi: [4.0, 1.0]),
    boundaries: (
        x: (lo: Inflow([(time: 0.0, state: (material: "gas", density: 1.0, velocity: [0.0, 0.0], pressure: 1.0)),
                        (time: 0.5, state: (material: "gas", density: 2.0, velocity: [2.4, 0.0], pressure: 3.0))]),
            hi: Outflow),
        y: (lo: Reflecting, hi: Reflecting),
    ),
    amr: (max_grid_size: 16, blocking_factor: 4, max_level: 1, ref_ratio: [2], regrid_int: 2,
          criteria: [(name: "inlet", criterion: Region(lo: [0.0, 0.0], hi: [0.5, 1.0])),
                     (name: "waves", criterion: RelativeGradient(field: "pressure", threshold: 0.05))]),
    time: (final_time: 1.0, cfl: 0.5),
    physics: Euler(materials: {"gas": (gamma: 1.4)}),
    initial: Regions(
        background: (material: "gas", density: 1.0, velocity: [0.0, 0.0], pressure: 1.0),
        regions: [(shape: Sphere(center: [2.0, 0.5], radius: 0.25),
                   state: (material: "gas", density: 3.0, velocity: [0.0, 0.0], pressure: 1.0))],
    ),
    output: (plot_initial: false),
)"#,
    );
    let levels = same_bytes_on(&deck, "mpi-inflow", 24, &[1, 2, 3]);
    assert_eq!(levels, 2);
    let reference = plot_bits(&scratch_path("mpi-inflow-reference").join("plt00024"));
    let first = scratch("mpi-inflow-restart-first");
    mpirun(
        &deck,
        2,
        &first,
        &["time.max_steps=12", "output.checkpoint_every_steps=12"],
    );
    let second = scratch("mpi-inflow-restart-second");
    let checkpoint = first.join("chk00012.h5");
    mpirun(
        &deck,
        3,
        &second,
        &["time.max_steps=24", "--restart", checkpoint.to_str().unwrap()],
    );
    assert_eq!(plot_bits(&second.join("plt00024")), reference);
}

/// Three levels in 3-D across periodic boundaries (the 3-D verification deck) on one,
/// two and three ranks.
#[test]
fn a_refined_3d_periodic_run_is_the_same_bytes_on_one_two_and_three_ranks() {
    let levels = same_bytes_on(
        "../inputs/verification/periodic_amr_3d.ron",
        "mpi-periodic-3d",
        12,
        &[1, 2, 3],
    );
    assert_eq!(levels, 3);
}

/// Two materials on three levels (a water disc in air, moving across a periodic face):
/// the mixture parameters' face velocities travel with the flux register's parts.
#[test]
fn a_refined_two_material_run_is_the_same_bytes_on_one_two_and_three_ranks() {
    let levels = same_bytes_on(
        "../inputs/verification/interface_disc_2d.ron",
        "mpi-interface",
        16,
        &[1, 2, 3],
    );
    assert_eq!(levels, 3);
}

/// Sharp material interfaces (level sets, ghost values set by level passes and before
/// every stage) on two refined levels, the interface crossing a periodic face.
#[test]
fn sharp_interfaces_on_refined_levels_are_the_same_bytes_on_one_to_three_ranks() {
    let levels = same_bytes_on(
        "../inputs/verification/interface_disc_sharp_2d.ron",
        "mpi-sharp-disc",
        8,
        &[1, 2, 3],
    );
    assert_eq!(levels, 3);
}

/// Sharp interfaces in 3-D: a shock about to strike a helium sphere, on two levels.
#[test]
fn sharp_interfaces_in_3d_are_the_same_bytes_on_one_and_two_ranks() {
    let levels = same_bytes_on(
        "../inputs/verification/interface_shock_bubble_3d.ron",
        "mpi-sharp-3d",
        4,
        &[1, 2],
    );
    assert_eq!(levels, 2);
}

/// Tarver's chemistry and heat conduction (RKL2 stages, refluxed) on two levels.
#[test]
fn a_reacting_conducting_run_is_the_same_bytes_on_one_to_three_ranks() {
    let levels = same_bytes_on(
        "../inputs/verification/reacting_slab_amr.ron",
        "mpi-reacting",
        12,
        &[1, 2, 3],
    );
    assert_eq!(levels, 2);
}

/// Solids across sharp interfaces (the aluminium flyer on Estane, void around) on three
/// refined levels, and the 30-degree impact in 2-D on four patches.
#[test]
fn solid_flyer_interfaces_are_the_same_bytes_on_one_to_three_ranks() {
    let levels = same_bytes_on(
        "../inputs/verification/flyer_estane_amr_1d.ron",
        "mpi-flyer-amr",
        12,
        &[1, 2, 3],
    );
    assert_eq!(levels, 3);
    same_bytes_on(
        "../inputs/verification/flyer_estane_30deg_2d.ron",
        "mpi-flyer-30",
        6,
        &[2, 3],
    );
}
