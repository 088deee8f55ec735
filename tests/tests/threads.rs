//! Patches advance in parallel with rayon; the result must not depend on the thread count.

use verification::harness::{input, scratch};

#[test]
fn results_are_bit_identical_for_one_and_several_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let options = apps::run::RunOptions {
                out: Some(scratch(&format!("threads-{threads}"))),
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

/// The adaptive hierarchy (tagging, clustering, subcycling, refluxing) gives the same
/// boxes and the same bits for any thread count.
#[test]
fn amr_runs_are_bit_identical_for_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let options = apps::run::RunOptions {
                out: Some(scratch(&format!("amr-threads-{threads}"))),
                overrides: vec!["time.max_steps=6".into()],
                quiet: true,
                record_integrals: false,
                restart: None,
                stop: None,
                comm: Default::default(),
            };
            apps::run::run_file(&input("verification/amr_conservation_2d.ron"), &options).unwrap()
        })
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(one.levels.len(), two.levels.len());
    for (l, (a, b)) in one.levels.iter().zip(&two.levels).enumerate() {
        assert_eq!(a.boxes(), b.boxes(), "level {l} boxes differ");
        for (p, q) in a.patches.iter().zip(&b.patches) {
            assert!(p.data == q.data, "level {l} patch {} differs", p.valid);
        }
    }
}
