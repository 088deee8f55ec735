//! Patches advance in parallel with rayon; the result must not depend on the thread count.

use verification::harness::{input, scratch};

#[test]
fn results_are_bit_identical_for_one_and_several_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let dir = scratch(&format!("threads-{threads}"));
        pool.install(|| {
            let options = apps::run::RunOptions {
                out: Some(dir.to_path_buf()),
                overrides: vec![
                    "geometry.cells=[128, 128]".into(),
                    "amr.max_grid_size=32".into(),
                    "time.max_steps=5".into(),
                ],
                quiet: true,
                record_integrals: false,
                restart: None,
                stop: None,
                comm: Default::default(),
            };
            apps::run::run_file(&input("bench/uniform_2d.ron"), &options).unwrap()
        })
    };
    let one = run(1);
    for threads in [2, 3] {
        let many = run(threads);
        assert_eq!(many.summary.threads, threads);
        for (a, b) in one.level().patches.iter().zip(&many.level().patches) {
            assert_eq!(a.valid, b.valid);
            assert!(a.data == b.data, "patch {} differs with {threads} threads", a.valid);
        }
    }
}

/// `deck` with `overrides` on a pool of `threads` threads; the final state.
fn run_on_threads(deck: &str, overrides: &[&str], name: &str, threads: usize) -> apps::run::RunOutcome {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let dir = scratch(&format!("{name}-{threads}"));
    pool.install(|| {
        let options = apps::run::RunOptions {
            out: Some(dir.to_path_buf()),
            overrides: overrides.iter().map(|s| s.to_string()).collect(),
            quiet: true,
            record_integrals: false,
            restart: None,
            stop: None,
            comm: Default::default(),
        };
        apps::run::run_file(&input(deck), &options).unwrap()
    })
}

/// Asserts that two runs have the same levels, boxes and bits.
fn assert_same_state(one: &apps::run::RunOutcome, two: &apps::run::RunOutcome, name: &str) {
    assert_eq!(one.levels.len(), two.levels.len(), "{name}: level counts differ");
    for (l, (a, b)) in one.levels.iter().zip(&two.levels).enumerate() {
        assert_eq!(a.boxes(), b.boxes(), "{name}: level {l} boxes differ");
        for (p, q) in a.patches.iter().zip(&b.patches) {
            assert!(p.data == q.data, "{name}: level {l} patch {} differs", p.valid);
        }
    }
}

/// The adaptive hierarchy (tagging, clustering, subcycling, refluxing) gives the same
/// boxes and the same bits for any thread count.
#[test]
fn amr_runs_are_bit_identical_for_one_and_two_threads() {
    let deck = "verification/amr_conservation_2d.ron";
    let one = run_on_threads(deck, &["time.max_steps=6"], "amr-threads", 1);
    let two = run_on_threads(deck, &["time.max_steps=6"], "amr-threads", 2);
    assert_same_state(&one, &two, "2-D");
}

/// The same in 3-D: three levels across periodic boundaries.
#[test]
fn amr_runs_in_3d_are_bit_identical_for_one_and_two_threads() {
    let deck = "verification/periodic_amr_3d.ron";
    let one = run_on_threads(deck, &["time.max_steps=8"], "amr-3d-threads", 1);
    let two = run_on_threads(deck, &["time.max_steps=8"], "amr-3d-threads", 2);
    assert_eq!(one.levels.len(), 3, "the 3-D run refines twice");
    assert_same_state(&one, &two, "3-D");
}
