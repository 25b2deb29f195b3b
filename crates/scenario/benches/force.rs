//! Benchmarks of the hot path on the shipped TZ1 scenario, for both contact
//! models: one force evaluation in mid-collision, and one whole run
//! (metrics only). `cargo bench -p broadside-scenario --bench force`

use broadside_core::{Evaluator, Model, RunOptions, simulate};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;

const MODELS: [&str; 2] = ["profile", "zone_pairs"];

fn tz1(contact: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/scenarios/tz1.toml");
    broadside_scenario::load(&path, &[format!("contact.model={contact}")])
        .and_then(|s| s.model())
        .expect("shipped TZ1 scenario")
}

fn force(c: &mut Criterion) {
    for contact in MODELS {
        let m = tz1(contact);
        // A state 20 ms into the collision: the initial state advanced rigidly,
        // so the faces overlap.
        let y = broadside_core::test_models::advanced_rigidly(&m, 0.02);
        let mut ev = Evaluator::new(&m);
        let mut dy = vec![0.0; y.len()];
        ev.eval(&y, false, &mut dy);
        let active = ev.loaded_units();
        c.bench_function(
            &format!("force evaluation, {contact}, TZ1 at 20 ms ({active} loaded units)"),
            |b| b.iter(|| ev.eval(black_box(&y), false, &mut dy)),
        );
    }
}

fn run(c: &mut Criterion) {
    for contact in MODELS {
        let m = tz1(contact);
        c.bench_function(&format!("TZ1 run, {contact}, metrics only"), |b| {
            b.iter(|| simulate(black_box(&m), RunOptions::default()).unwrap())
        });
    }
}

criterion_group!(benches, force, run);
criterion_main!(benches);
