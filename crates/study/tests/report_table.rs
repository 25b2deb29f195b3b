//! `[report]` of a study file: the hazard axes are two distinct factor keys,
//! and an error names the file, the key and the value.

use broadside_study::{RunError, Study};
use std::path::PathBuf;

fn study_text(report: &str) -> (PathBuf, String) {
    crate::tz1_study(
        "axes",
        &format!(
            r#"[[factor]]
key = "car_a.speed_kmh"
range = [40.0, 60.0]

[[factor]]
stiffness_zones = [2, 3]
range = [0.5, 2.0]

{report}"#
        ),
    )
}

fn error(report: &str) -> (String, String, String) {
    let (p, t) = study_text(report);
    match Study::from_text(&p, &t) {
        Err(RunError::Invalid {
            file, key, value, ..
        }) => {
            assert_eq!(file, p);
            (
                key,
                value,
                Study::from_text(&p, &t).unwrap_err().to_string(),
            )
        }
        Err(e) => panic!("expected an invalid key, got {e}"),
        Ok(_) => panic!("accepted {report}"),
    }
}

#[test]
fn named_hazard_axes_are_read_and_kept_in_the_study() {
    let (p, t) = study_text(
        "[report]\nhazard_axes = [\"car_b.zones.zone.3.stiffness_scale\", \"car_a.speed_kmh\"]",
    );
    let s = Study::from_text(&p, &t).unwrap();
    assert_eq!(
        s.file.report.hazard_axes.as_deref(),
        Some(
            &[
                "car_b.zones.zone.3.stiffness_scale".to_string(),
                "car_a.speed_kmh".to_string()
            ][..]
        )
    );
    // What study.json stores, where the report crate reads it.
    let j = serde_json::to_value(&s.file).unwrap();
    assert_eq!(
        j["report"]["hazard_axes"][0],
        "car_b.zones.zone.3.stiffness_scale"
    );
    let (p, t) = study_text("");
    assert_eq!(
        Study::from_text(&p, &t).unwrap().file.report.hazard_axes,
        None
    );
}

#[test]
fn hazard_axes_that_are_not_two_distinct_factors_are_refused() {
    let (key, value, msg) = error("[report]\nhazard_axes = [\"car_a.speed_kmh\", \"road.mu\"]");
    assert_eq!(
        (key.as_str(), value.as_str()),
        ("report.hazard_axes", "road.mu")
    );
    assert!(
        msg.contains("axes.toml") && msg.contains("car_b.zones.zone.2.stiffness_scale"),
        "the error lists the factors: {msg}"
    );
    let (key, value, _) = error("[report]\nhazard_axes = [\"car_a.speed_kmh\"]");
    assert_eq!(
        (key.as_str(), value.as_str()),
        ("report.hazard_axes", "[car_a.speed_kmh]")
    );
    let (_, value, _) = error("[report]\nhazard_axes = [\"car_a.speed_kmh\", \"car_a.speed_kmh\"]");
    assert_eq!(value, "[car_a.speed_kmh, car_a.speed_kmh]");
    // An unknown key of [report] is refused by name.
    let (p, t) = study_text("[report]\nhazard_axis = [\"car_a.speed_kmh\", \"road.mu\"]");
    let e = Study::from_text(&p, &t).unwrap_err().to_string();
    assert!(e.contains("axes.toml") && e.contains("hazard_axis"), "{e}");
}
