//! The coarse-fine transfer operators on the shapes a run gives them: prolongation onto
//! the 3-cell ghost shell of a 16 x 32 fine patch (ratio 2, four conserved components,
//! the coarse-fine fill of a 2-D gas), and restriction of a 32 x 32 fine patch. Reports
//! throughput in fine cells per second.

use amr::component::ComponentInfo;
use amr::interpolate::{prolong, restrict};
use amr::patch::Patch;
use amr::IndexBox;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn components() -> Vec<ComponentInfo> {
    ["density", "x_momentum", "y_momentum", "energy"]
        .iter()
        .map(|n| ComponentInfo::conserved_scalar(n))
        .collect()
}

/// A patch with smooth data and a jump, so that the limiter takes both branches.
fn filled(valid: IndexBox, ghost: [i64; 3], ncomp: usize) -> Patch {
    let mut p = Patch::new(valid, ghost, ncomp);
    for c in 0..ncomp {
        for q in p.grown().cells() {
            let x = q[0] as f64 * 0.1 + q[1] as f64 * 0.07;
            let v = x.sin() + c as f64 + if q[0] > 20 { 1.0 } else { 0.0 };
            p.set(c, q, v);
        }
    }
    p
}

fn bench(c: &mut Criterion) {
    let comps = components();
    let mut group = c.benchmark_group("transfer");

    // The ghost shell of fine patch [32, 47] x [32, 63], as four slabs.
    let fine_box = IndexBox::new([32, 32, 0], [47, 63, 0]);
    let shell = [
        IndexBox::new([29, 29, 0], [50, 31, 0]),
        IndexBox::new([29, 64, 0], [50, 66, 0]),
        IndexBox::new([29, 32, 0], [31, 63, 0]),
        IndexBox::new([48, 32, 0], [50, 63, 0]),
    ];
    let coarse = filled(IndexBox::new([8, 8, 0], [31, 39, 0]), [3, 3, 0], comps.len());
    let mut fine = Patch::new(fine_box, [3, 3, 0], comps.len());
    let cells: u64 = shell.iter().map(|b| b.num_cells()).sum();
    group.throughput(Throughput::Elements(cells));
    group.bench_function("prolong_ghost_shell_16x32_r2", |b| {
        b.iter(|| {
            for region in &shell {
                prolong(&coarse, &mut fine, region, 2, 2, &comps);
            }
        })
    });

    let fine = filled(IndexBox::new([0, 0, 0], [31, 31, 0]), [3, 3, 0], comps.len());
    let mut coarse = Patch::new(IndexBox::new([0, 0, 0], [15, 15, 0]), [0; 3], comps.len());
    let region = coarse.valid;
    group.throughput(Throughput::Elements(fine.valid.num_cells()));
    group.bench_function("restrict_32x32_r2", |b| {
        b.iter(|| restrict(&fine, &mut coarse, &region, 2, 2))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
