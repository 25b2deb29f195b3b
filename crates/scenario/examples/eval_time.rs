//! Wall-clock time of one force evaluation at a fixed state, for comparing
//! parts of the right-hand side (e.g. with and without tyres, `road.mu=0`):
//! `cargo run --release -p broadside-scenario --example eval_time -- SCENARIO DT_S [KEY=VALUE...]`
//!
//! The state is the initial one advanced rigidly by `DT_S` seconds (0.02:
//! TZ1 in mid-collision; a negative value: the cars apart). Prints the best
//! of seven rounds of 100,000 evaluations.

use broadside_core::Evaluator;

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .unwrap_or_else(|| "data/scenarios/tz1.toml".into());
    let dt: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(0.02);
    let sets: Vec<String> = args.collect();
    let m = broadside_scenario::load(std::path::Path::new(&path), &sets)
        .and_then(|s| s.model())
        .unwrap_or_else(|e| panic!("{e}"));
    let y = broadside_core::test_models::advanced_rigidly(&m, dt);
    let mut ev = Evaluator::new(&m);
    let mut dy = vec![0.0; y.len()];
    let n = 100_000;
    let mut best = f64::INFINITY;
    for _ in 0..7 {
        let t0 = std::time::Instant::now();
        for _ in 0..n {
            ev.eval(std::hint::black_box(&y), false, &mut dy);
        }
        best = best.min(t0.elapsed().as_secs_f64() / n as f64);
    }
    let loaded = ev.loaded_units();
    println!(
        "{path} at {dt} s: {:.3} us per evaluation (best of 7 rounds of {n}), {loaded} loaded units",
        best * 1e6
    );
}
