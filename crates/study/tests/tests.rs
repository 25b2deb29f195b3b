//! Integration tests of broadside-study: one binary, a module per topic.

mod constraints;
mod designs;
mod report_table;
mod sensitivity;
mod widths;

/// The text of a study file `name` of 4 samples on TZ1, its factors and
/// sections `body`, and the path it is read from (`/studies/NAME.toml`).
fn tz1_study(name: &str, body: &str) -> (std::path::PathBuf, String) {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = format!(
        "name = \"{name}\"\nscenario = \"{}\"\nsamples = 4\n\n{body}\n",
        root.join("data/scenarios/tz1.toml").display()
    );
    (
        std::path::PathBuf::from(format!("/studies/{name}.toml")),
        text,
    )
}
