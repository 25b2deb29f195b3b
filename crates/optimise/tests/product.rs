//! `broadside optimise` on the product: bad input named by file, key and
//! value; the same front on 1 and 2 threads and after an interrupted and
//! resumed run, byte for byte; failed layouts recorded as failed.

use std::path::{Path, PathBuf};

use broadside_optimise::{OptimiseConfig, OptimiseFile, checkpoint_path, optimise};
use broadside_study::Progress;

fn scenario() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/scenarios/tz1.toml")
}

/// A small optimisation: three stiffness scales and the widths of three
/// zones, 8 layouts a generation, 3 generations.
fn small(extra: &str) -> String {
    format!(
        r#"name = "small"
scenario = "{}"
seed = 7
set = ["car_a.speed_kmh=50.0"]

[[factor]]
stiffness_zones = [1, 2, 3]
range = [0.5, 2.0]
scale = "log"

[widths]
zones = [1, 2, 3]
lower_ratio = 0.7
upper_ratio = 1.3

[constraints]
max_peak_station_intrusion_m = 0.45
{extra}"#,
        scenario().display()
    )
}

const OPTIMISE: &str = r#"
[optimise]
objectives = ["hip_impact_velocity_mps", "cost"]
population = 8
max_evaluations = 24
"#;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("broadside-optimise-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn load(dir: &Path, text: &str) -> Result<OptimiseFile, broadside_optimise::OptimiseError> {
    let path = dir.join("opt.toml");
    std::fs::write(&path, text).unwrap();
    OptimiseFile::load(&path)
}

fn error_of(text: &str) -> String {
    let d = tmp("bad");
    let e = load(&d, text).expect_err("refused");
    let mut s = e.to_string();
    let mut src = std::error::Error::source(&e);
    while let Some(c) = src {
        s.push_str(&format!(": {c}"));
        src = c.source();
    }
    s
}

#[test]
fn bad_input_names_the_file_key_and_value() {
    let unknown = error_of(&small(&OPTIMISE.replace("\"cost\"]", "\"hip_speed\"]")));
    assert!(
        unknown.contains(
            "opt.toml: optimise.objectives = hip_speed: expected `cost` or a float metric"
        ),
        "{unknown}"
    );
    let one = error_of(&small(&OPTIMISE.replace(", \"cost\"]", "]")));
    assert!(
        one.contains(
            "optimise.objectives = [hip_impact_velocity_mps]: expected two or more objectives"
        ),
        "{one}"
    );
    let budget = error_of(&small(
        &OPTIMISE.replace("max_evaluations = 24", "max_evaluations = 7"),
    ));
    assert!(
        budget
            .contains("optimise.max_evaluations = 7: expected at least one generation (8 layouts"),
        "{budget}"
    );
    let reversed = error_of(&small(OPTIMISE).replace("range = [0.5, 2.0]", "range = [2.0, 0.5]"));
    assert!(
        reversed
            .contains("opt.toml: factor[0].range = [2, 0.5]: expected [low, high] with low < high"),
        "{reversed}"
    );
    let empty = error_of(&small(OPTIMISE).replace("range = [0.5, 2.0]", "range = [1.0, 1.0]"));
    assert!(empty.contains("factor[0].range = [1, 1]: expected [low, high] with low < high (an empty or inverted range)"), "{empty}");
    let samples = error_of(&format!("samples = 10\n{}", small(OPTIMISE)));
    assert!(
        samples.contains("samples = 10: expected no `samples` in an optimise file"),
        "{samples}"
    );
    let missing = error_of(&small(""));
    assert!(missing.contains("optimise = (missing)"), "{missing}");
    // The constraints are the study file's, checked as a study's are.
    let limit = error_of(&small(OPTIMISE).replace("intrusion_m = 0.45", "intrusion_m = -0.45"));
    assert!(
        limit.contains("opt.toml: constraints.max_peak_station_intrusion_m = -0.45: expected a positive, finite limit in m"),
        "{limit}"
    );
}

fn run(
    file: &OptimiseFile,
    out: &Path,
    threads: usize,
    interrupt_after: Option<usize>,
) -> broadside_optimise::OptimiseReport {
    let cfg = OptimiseConfig {
        out: out.to_path_buf(),
        threads: Some(threads),
        fresh: false,
        progress: Progress::Quiet,
        interrupt_after,
    };
    optimise(file, &cfg).expect("runs")
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn the_front_is_the_same_on_one_and_two_threads_and_after_a_resume() {
    let d = tmp("det");
    let file = load(&d, &small(OPTIMISE)).unwrap();
    let (one, two, resumed) = (d.join("one"), d.join("two"), d.join("resumed"));
    let r1 = run(&file, &one, 1, None);
    assert_eq!((r1.evaluations, r1.generations), (24, 3));
    assert!(
        r1.front_size >= 1 && r1.hypervolume.is_some_and(|h| h > 0.0),
        "{r1:?}"
    );
    run(&file, &two, 2, None);
    // Interrupted after generation 0 and again after generation 1, then finished.
    let a = run(&file, &resumed, 2, Some(1));
    assert!(a.stop.is_none() && a.generations == 1);
    let b = run(&file, &resumed, 1, Some(1));
    assert_eq!((b.replayed, b.generations), (1, 2));
    let c = run(&file, &resumed, 2, None);
    assert_eq!(c.replayed, 2);
    for name in ["pareto.parquet", "evaluations.parquet"] {
        assert_eq!(
            bytes(&one.join(name)),
            bytes(&two.join(name)),
            "{name}: 1 vs 2 threads"
        );
        assert_eq!(
            bytes(&one.join(name)),
            bytes(&resumed.join(name)),
            "{name}: resumed"
        );
    }
    let json: serde_json::Value =
        serde_json::from_slice(&bytes(&one.join("optimise.json"))).unwrap();
    assert_eq!(json["hypervolume"].as_array().unwrap().len(), 3);
    assert_eq!(json["reference"].as_array().unwrap().len(), 2);
}

#[test]
fn a_damaged_checkpoint_is_set_aside_and_its_generation_runs_again() {
    let d = tmp("damaged");
    let file = load(&d, &small(OPTIMISE)).unwrap();
    let (clean, hurt) = (d.join("clean"), d.join("hurt"));
    run(&file, &clean, 2, None);
    run(&file, &hurt, 2, None);
    let g1 = checkpoint_path(&hurt, 1);
    let mut b = bytes(&g1);
    let mid = b.len() / 2;
    b[mid] ^= 0xFF;
    std::fs::write(&g1, b).unwrap();
    let r = run(&file, &hurt, 2, None);
    assert_eq!(r.replayed, 2, "generations 0 and 2 replayed, 1 run again");
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("gen-00001.parquet") && w.contains("set aside")),
        "{:?}",
        r.warnings
    );
    assert_eq!(
        bytes(&clean.join("pareto.parquet")),
        bytes(&hurt.join("pareto.parquet"))
    );
}

#[test]
fn a_changed_file_is_refused_unless_fresh() {
    let d = tmp("changed");
    let file = load(&d, &small(OPTIMISE)).unwrap();
    let out = d.join("out");
    run(&file, &out, 2, Some(1));
    let changed = load(&d, &small(OPTIMISE).replace("seed = 7", "seed = 8")).unwrap();
    let cfg = OptimiseConfig {
        out: out.clone(),
        threads: Some(2),
        fresh: false,
        progress: Progress::Quiet,
        interrupt_after: None,
    };
    let e = optimise(&changed, &cfg).unwrap_err().to_string();
    assert!(e.contains("rerun with --fresh"), "{e}");
    let r = optimise(&changed, &OptimiseConfig { fresh: true, ..cfg }).unwrap();
    assert_eq!(r.replayed, 0);
}

#[test]
fn a_layout_whose_run_fails_is_recorded_as_failed() {
    use broadside_frames::study::{Table, Values};
    // A step budget between the layouts' needs: the initial design's
    // layouts take different numbers of steps (stiffer zones, more steps);
    // with solver.max_steps just below the median, the upper half stops
    // early (too many steps) and the lower half runs.
    let d = tmp("failed");
    let file = load(&d, &small(OPTIMISE)).unwrap();
    let init =
        broadside_study::space_filling_lhs(8, file.dimensions, 7, &Default::default()).unwrap();
    let genes: Vec<Vec<f64>> = init.rows().map(<[f64]>::to_vec).collect();
    let s = file.study_of(&genes).unwrap();
    let mut counts: Vec<u64> = (0..8)
        .map(|i| {
            let m = broadside_study::run_sample(&s, i).expect("runs without a step limit");
            m.steps + m.rejected_steps
        })
        .collect();
    counts.sort_unstable();
    assert!(
        counts[0] < counts[4],
        "the layouts need different step counts: {counts:?}"
    );
    let limit = counts[4] - 1;
    let text = small(OPTIMISE).replace(
        "set = [\"car_a.speed_kmh=50.0\"]",
        &format!("set = [\"car_a.speed_kmh=50.0\", \"solver.max_steps={limit}\"]"),
    );
    let limited = load(&d, &text).unwrap();
    let out = d.join("out");
    let r = run(&limited, &out, 2, None);
    let t = Table::read_parquet(&out.join("evaluations.parquet")).unwrap();
    let Some(Values::Str(status)) = t.get("status") else {
        panic!("status")
    };
    let Some(Values::Str(kind)) = t.get("failure_kind") else {
        panic!("failure_kind")
    };
    let hip = t.get("hip_impact_velocity_mps").unwrap();
    let Values::F64(hip) = hip else { panic!("hip") };
    let failed: Vec<usize> = (0..t.height()).filter(|&i| status[i] == "failed").collect();
    assert!(failed.iter().filter(|&&i| i < 8).count() >= 4, "{status:?}");
    assert_eq!(r.failed, failed.len());
    for &i in &failed {
        assert_eq!(kind[i], "too_many_steps");
        assert_eq!(hip[i], None, "a failed layout has no score");
    }
    let p = Table::read_parquet(&out.join("pareto.parquet")).unwrap();
    let ids: Vec<u64> = p.u64s("evaluation_id").unwrap();
    assert!(!ids.is_empty());
    assert!(ids.iter().all(|&i| status[i as usize] == "ok"));
}
