//! `[constraints]` of a study file: each limit is positive and finite, a
//! misspelt key is answered with the nearest, and an error names the file,
//! the key and the value.

use broadside_study::{RunError, Study};
use std::path::PathBuf;

fn study_text(constraints: &str) -> (PathBuf, String) {
    crate::tz1_study(
        "limits",
        &format!(
            "[[factor]]\nstiffness_zones = [2, 3]\nrange = [0.5, 2.0]\n\n[constraints]\n{constraints}"
        ),
    )
}

/// The key, the value and the message of the error `constraints` makes.
fn invalid(constraints: &str) -> (String, String, String) {
    let (p, t) = study_text(constraints);
    let e = match Study::from_text(&p, &t) {
        Err(e) => e,
        Ok(_) => panic!("accepted {constraints}"),
    };
    let msg = e.to_string();
    match e {
        RunError::Invalid {
            file, key, value, ..
        } => {
            assert_eq!(file, p);
            (key, value, msg)
        }
        e => panic!("expected an invalid value, got {e}"),
    }
}

#[test]
fn limits_as_the_shipped_studies_give_them_are_read() {
    let (p, t) = study_text(
        "max_peak_station_intrusion_m = 0.45\nmax_peak_contact_force_n = 4.0e5\nforbid_depth_reached = true",
    );
    let c = Study::from_text(&p, &t).unwrap().file.constraints;
    assert_eq!(c.max_peak_station_intrusion_m, Some(0.45));
    assert_eq!(c.max_peak_contact_force_n, Some(4.0e5));
    assert!(c.forbid_depth_reached);
    // An integer limit is a number too.
    let (p, t) = study_text("max_peak_contact_force_n = 400000");
    let c = Study::from_text(&p, &t).unwrap().file.constraints;
    assert_eq!(c.max_peak_contact_force_n, Some(4.0e5));
}

#[test]
fn a_limit_that_is_not_positive_and_finite_is_refused_by_key_and_value() {
    for (line, key, value, unit) in [
        (
            "max_peak_station_intrusion_m = -0.45",
            "constraints.max_peak_station_intrusion_m",
            "-0.45",
            "in m",
        ),
        (
            "max_peak_station_intrusion_m = 0.0",
            "constraints.max_peak_station_intrusion_m",
            "0",
            "in m",
        ),
        (
            "max_peak_contact_force_n = 0",
            "constraints.max_peak_contact_force_n",
            "0",
            "in N",
        ),
        (
            "max_peak_contact_force_n = inf",
            "constraints.max_peak_contact_force_n",
            "inf",
            "in N",
        ),
        (
            "max_peak_contact_force_n = nan",
            "constraints.max_peak_contact_force_n",
            "NaN",
            "in N",
        ),
    ] {
        let (k, v, msg) = invalid(line);
        assert_eq!((k.as_str(), v.as_str()), (key, value), "{line}");
        assert_eq!(
            msg,
            format!(
                "/studies/limits.toml: {key} = {value}: expected a positive, finite limit {unit}"
            ),
            "{line}"
        );
    }
}

#[test]
fn a_misspelt_or_mistyped_constraint_names_the_file_and_key() {
    let (p, t) = study_text("max_peak_intrusion_m = 0.45");
    match Study::from_text(&p, &t) {
        Err(RunError::UnknownKey { file, key, hint }) => {
            assert_eq!(file, p);
            assert_eq!(key, "constraints.max_peak_intrusion_m");
            assert_eq!(hint, "; did you mean `max_peak_station_intrusion_m`?");
        }
        other => panic!("expected an unknown key, got {other:?}"),
    }
    let (p, t) = study_text("forbid_depth_reachd = true");
    let e = Study::from_text(&p, &t).unwrap_err().to_string();
    assert_eq!(
        e,
        "/studies/limits.toml: unknown key `constraints.forbid_depth_reachd`; did you mean `forbid_depth_reached`?"
    );
    let (p, t) = study_text("max_peak_station_intrusion_m = \"0.45\"");
    let e = Study::from_text(&p, &t).unwrap_err().to_string();
    assert!(
        e.starts_with("/studies/limits.toml: constraints.max_peak_station_intrusion_m")
            && e.contains("\"0.45\""),
        "{e}"
    );
}
