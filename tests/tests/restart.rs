//! Checkpoint and restart: a run continued from a checkpoint writes plotfiles whose data
//! are byte-identical to the uninterrupted run's, with any thread count; damaged or
//! foreign checkpoints are refused with the file and the problem named.

use amr::checkpoint::read_checkpoint;
use apps::run::{run_file, RunOptions, RunOutcome};
use std::path::{Path, PathBuf};
use verification::harness::{input, plotfile_data_files, scratch, Scratch};

fn run(out: &Path, restart: Option<PathBuf>, overrides: &[&str], threads: usize) -> Result<RunOutcome, String> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let options = RunOptions {
            out: Some(out.to_path_buf()),
            overrides: overrides.iter().map(|s| s.to_string()).collect(),
            quiet: true,
            record_integrals: false,
            restart,
            stop: None,
            comm: Default::default(),
        };
        run_file(&input("verification/restart_2d.ron"), &options).map_err(|e| e.to_string())
    })
}

/// The error of a run that must fail.
fn refused(out: &Path, restart: PathBuf, overrides: &[&str]) -> String {
    match run(out, Some(restart), overrides, 2) {
        Ok(_) => panic!("the restart must be refused"),
        Err(e) => e,
    }
}

#[test]
fn restart_is_byte_identical_for_any_thread_count() {
    let full = scratch("restart-full");
    run(&full, None, &[], 2).unwrap();
    let checkpoints: Vec<String> = std::fs::read_dir(&full)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.starts_with("chk"))
        .collect();
    assert_eq!(checkpoints.len(), 4, "{checkpoints:?}");
    assert!(
        !checkpoints.iter().any(|n| n.ends_with(".tmp")),
        "no temporary file stays"
    );
    for threads in [1, 2] {
        let cont = scratch(&format!("restart-cont-{threads}"));
        let out = run(&cont, Some(full.join("chk00006.h5")), &[], threads).unwrap();
        assert_eq!(out.summary.steps, 12);
        for plt in ["plt00008", "plt00012"] {
            for (a, b) in plotfile_data_files(&full.join(plt))
                .iter()
                .zip(plotfile_data_files(&cont.join(plt)))
            {
                let (x, y) = (std::fs::read(a).unwrap(), std::fs::read(&b).unwrap());
                assert!(x == y, "{} differs after a restart with {threads} threads", b.display());
            }
        }
        // The restarted run does not write the plotfiles before its start.
        assert!(!cont.join("plt00004").exists());
    }
}

#[test]
fn restart_may_change_refinement_but_not_physics() {
    let full = scratch("restart-change");
    run(&full, None, &["time.max_steps=6"], 2).unwrap();
    let chk = full.join("chk00006.h5");
    let cont = scratch("restart-change-cont");
    let out = run(&cont, Some(chk.clone()), &["amr.max_level=1"], 2).unwrap();
    assert_eq!(out.levels.len(), 2, "the new max_level is honoured at once");
    let err = refused(
        &scratch("restart-physics"),
        chk.clone(),
        &["physics.materials.gas.gamma=1.6"],
    );
    assert!(
        err.contains("chk00006.h5") && err.contains("`physics` differs"),
        "{err}"
    );
    let err = refused(&scratch("restart-geometry"), chk.clone(), &["geometry.cells=[32, 32]"]);
    assert!(err.contains("`geometry` differs"), "{err}");
    let err = refused(
        &scratch("restart-boundaries"),
        chk,
        &["boundaries.x=(lo: Outflow, hi: Outflow)"],
    );
    assert!(err.contains("`boundaries` differs"), "{err}");
}

/// The checkpoints a run of restart_2d.ron (12 steps) writes with `overrides`, in order,
/// the run, and the directory that holds them.
fn checkpoints_written(name: &str, overrides: &[&str]) -> (Vec<PathBuf>, RunOutcome, Scratch) {
    let dir = scratch(name);
    let out = run(&dir, None, overrides, 2).unwrap();
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with("chk"))
        .collect();
    paths.sort();
    (paths, out, dir)
}

fn file_names(paths: &[PathBuf]) -> Vec<String> {
    paths
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().to_string())
        .collect()
}

/// Checkpoints by simulated time: one at the first step that reaches each multiple of
/// the interval, and one at the last step; by wall time: with an interval shorter than
/// any step, one after every step (the newest 10 kept).
#[test]
fn checkpoints_by_simulated_and_by_wall_time() {
    let every = 0.004;
    let (paths, out, _dir) = checkpoints_written(
        "checkpoint-every-time",
        &[
            "output.checkpoint_every_steps=None",
            "output.checkpoint_every_time=0.004",
        ],
    );
    let names = file_names(&paths);
    let times: Vec<f64> = paths
        .iter()
        .map(|p| read_checkpoint(p).unwrap().hierarchy.levels[0].t_new)
        .collect();
    let final_time = out.summary.final_time;
    let multiples = (final_time / every).floor() as usize;
    assert_eq!(
        names.len(),
        multiples + 1,
        "{names:?} at {times:?}, final time {final_time}"
    );
    for (k, t) in times.iter().take(multiples).enumerate() {
        let due = (k + 1) as f64 * every;
        assert!(
            *t >= due && *t - due < 0.0025,
            "checkpoint {k} at t = {t}, due at {due}"
        );
    }
    assert_eq!(*times.last().unwrap(), final_time);
    let (paths, _, _dir) = checkpoints_written(
        "checkpoint-every-seconds",
        &[
            "output.checkpoint_every_steps=None",
            "output.checkpoint_every_seconds=1e-9",
        ],
    );
    let want: Vec<String> = (3..=12).map(|s| format!("chk{s:05}.h5")).collect();
    assert_eq!(file_names(&paths), want);
}

#[test]
fn old_checkpoints_beyond_the_kept_number_are_deleted() {
    let dir = scratch("restart-keep");
    run(&dir, None, &["output.checkpoint_keep=2"], 2).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.starts_with("chk"))
        .collect();
    names.sort();
    assert_eq!(names, vec!["chk00009.h5", "chk00012.h5"]);
}

/// A fresh checkpoint to damage, and the directory it is in.
fn checkpoint(name: &str) -> (PathBuf, Scratch) {
    let dir = scratch(name);
    run(&dir, None, &["time.max_steps=3"], 2).unwrap();
    (dir.join("chk00003.h5"), dir)
}

#[test]
fn damaged_checkpoints_are_refused_with_the_file_and_the_problem() {
    // Truncated.
    let (chk, _dir) = checkpoint("bad-truncated");
    let bytes = std::fs::read(&chk).unwrap();
    std::fs::write(&chk, &bytes[..bytes.len() / 2]).unwrap();
    let err = read_checkpoint(&chk).unwrap_err().to_string();
    assert!(
        err.contains(&*chk.to_string_lossy()) && err.contains("truncated or damaged"),
        "{err}"
    );

    // Wrong format version.
    let (chk, _dir) = checkpoint("bad-version");
    {
        let f = hdf5::File::open_rw(&chk).unwrap();
        f.delete_attr("format_version").unwrap();
        f.new_attr::<u32>()
            .create("format_version")
            .unwrap()
            .write_scalar(&99u32)
            .unwrap();
    }
    let err = read_checkpoint(&chk).unwrap_err().to_string();
    assert!(
        err.contains("format version 99") && err.contains("reads versions 1 to 2"),
        "{err}"
    );

    // A value changed behind the checksum's back.
    let (chk, _dir) = checkpoint("bad-checksum");
    {
        let f = hdf5::File::open_rw(&chk).unwrap();
        let ds = f.dataset("level_1/data").unwrap();
        let mut v: Vec<f64> = ds.read_raw().unwrap();
        v[17] += 1e-9;
        ds.write_raw(&v).unwrap();
    }
    let err = read_checkpoint(&chk).unwrap_err().to_string();
    assert!(err.contains("checksum mismatch in dataset `level_1/data`"), "{err}");

    // A missing dataset.
    let (chk, _dir) = checkpoint("bad-missing");
    {
        let f = hdf5::File::open_rw(&chk).unwrap();
        f.unlink("level_0/boxes").unwrap();
    }
    let err = read_checkpoint(&chk).unwrap_err().to_string();
    assert!(err.contains("missing dataset `level_0/boxes`"), "{err}");

    // No such file, and through the program: exit code and message.
    let missing = scratch("bad-none").join("chk00042.h5");
    let err = read_checkpoint(&missing).unwrap_err().to_string();
    assert!(
        err.contains("chk00042.h5") && err.contains("no such checkpoint"),
        "{err}"
    );
    let err = refused(&scratch("bad-run"), chk.clone(), &[]);
    assert!(
        err.contains("missing dataset `level_0/boxes`") && err.contains("chk00003.h5"),
        "{err}"
    );
}

/// Overwrites scalar attribute `name` of `object` (the file or a group) with `value`.
fn set_attr<T: hdf5::H5Type>(object: &hdf5::Group, name: &str, value: &T) {
    object.delete_attr(name).unwrap();
    object
        .new_attr::<T>()
        .create(name)
        .unwrap()
        .write_scalar(value)
        .unwrap();
}

/// The values stored as attributes (the deck text, the step counter, a level's time)
/// are covered by a checksum too: a changed one is refused, not restarted from.
#[test]
fn checkpoints_with_changed_attributes_or_deck_text_are_refused() {
    use hdf5::types::VarLenUnicode;
    let damaged = |name: &str, damage: &dyn Fn(&hdf5::File)| {
        let (chk, dir) = checkpoint(name);
        read_checkpoint(&chk).expect("the undamaged checkpoint reads");
        damage(&hdf5::File::open_rw(&chk).unwrap());
        (read_checkpoint(&chk).unwrap_err().to_string(), chk, dir)
    };
    let expect_refused = |err: &str| {
        assert!(
            err.contains("chk00003.h5") && err.contains("checksum mismatch in the attributes"),
            "{err}"
        );
    };
    let (err, _, _dir) = damaged("attr-step", &|f| set_attr(f, "step", &4u64));
    expect_refused(&err);
    let (err, _, _dir) = damaged("attr-time", &|f| {
        let g = f.group("level_1").unwrap();
        let t: f64 = g.attr("t_new").unwrap().read_scalar().unwrap();
        set_attr(&g, "t_new", &(t * (1.0 + 1e-15)));
    });
    expect_refused(&err);
    let (err, chk, _dir) = damaged("attr-deck", &|f| {
        let deck: VarLenUnicode = f.attr("deck").unwrap().read_scalar().unwrap();
        let changed = deck.as_str().replacen("1.4", "1.5", 1);
        assert_ne!(changed, deck.as_str());
        set_attr(f, "deck", &changed.parse::<VarLenUnicode>().unwrap());
    });
    expect_refused(&err);
    // Through the program: a bad-input refusal naming the file.
    let err = refused(&scratch("attr-deck-run"), chk, &[]);
    expect_refused(&err);
}

/// Files of format version 1 (before the attributes had a checksum) still restart.
#[test]
fn version_1_checkpoints_still_restart() {
    let (chk, _dir) = checkpoint("version-1");
    let current = read_checkpoint(&chk).unwrap();
    {
        let f = hdf5::File::open_rw(&chk).unwrap();
        f.delete_attr("attributes_checksum").unwrap();
        set_attr(&f, "format_version", &1u32);
    }
    assert_eq!(read_checkpoint(&chk).unwrap(), current);
}
