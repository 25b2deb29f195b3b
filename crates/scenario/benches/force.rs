//! Benchmarks of the hot path on the shipped TZ1 scenario: one force
//! evaluation in mid-collision, and one whole run (metrics only).
//! `cargo bench -p broadside-scenario --bench force`

use broadside_core::{Derived, Memories, Model, RunOptions, eval, simulate};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;

fn tz1() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/scenarios/tz1.toml");
    broadside_scenario::load(&path, &[])
        .and_then(|s| s.model())
        .expect("shipped TZ1 scenario")
}

fn force(c: &mut Criterion) {
    let m = tz1();
    // A state 20 ms into the collision: the initial state advanced rigidly,
    // so several zone pairs overlap.
    let y = broadside_core::test_models::advanced_rigidly(&m, 0.02);
    let mem = Memories::new(&m);
    let mut d = Derived::new(&m);
    let mut dy = vec![0.0; y.len()];
    eval(&m, &y, &mem, false, &mut d, &mut dy);
    let active = d.el.iter().filter(|o| o.force > 0.0).count();
    c.bench_function(
        &format!("force evaluation, TZ1 at 20 ms ({active} active elements)"),
        |b| b.iter(|| eval(&m, black_box(&y), &mem, false, &mut d, &mut dy)),
    );
}

fn run(c: &mut Criterion) {
    let m = tz1();
    c.bench_function("TZ1 run, metrics only", |b| {
        b.iter(|| simulate(black_box(&m), RunOptions::default()).unwrap())
    });
}

criterion_group!(benches, force, run);
criterion_main!(benches);
