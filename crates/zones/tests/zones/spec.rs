//! Zone TOML as written in the data files, and the viscous term.

use broadside_zones::{
    CharacteristicSpec, CheckedCharacteristic, ElasticShare, Hysteresis, ModelSpec, Zone,
};

fn parse(s: &str) -> Result<CharacteristicSpec, toml::de::Error> {
    toml::from_str(s)
}

#[test]
fn paper_spec_parses_with_defaults() {
    let spec = parse(
        r#"
        model = "paper"
        k1_npm6 = 3.478e6
        k3_npm2 = 288000      # an integer is a number too
        elastic_share = { ratio = 0.1 }
        "#,
    )
    .unwrap();
    assert_eq!(
        spec,
        CharacteristicSpec::paper(3.478e6, 0.0, 2.88e5, ElasticShare::Ratio(0.1))
    );
    assert_eq!(spec.damping_nspm, 0.0);
    let zone = spec.build("B3").unwrap();
    assert_eq!(zone.name, "B3");
}

#[test]
fn table_and_bilinear_specs_parse() {
    let spec = parse(
        r#"
        model = "table"
        points = [[0.02, 15e3], [0.05, 60e3], [0.10, 90e3]]
        elastic_share = { table = [[0.05, 0.004], [0.2, 0.02]] }
        damping_nspm = 1500.0
        "#,
    )
    .unwrap();
    let ModelSpec::Table {
        points,
        elastic_share,
    } = &spec.model
    else {
        panic!("{spec:?}")
    };
    assert_eq!(points.len(), 3);
    assert_eq!(
        *elastic_share,
        ElasticShare::Table(vec![[0.05, 0.004], [0.2, 0.02]])
    );
    assert_eq!(spec.damping_nspm, 1500.0);
    assert_eq!(spec.build("T").unwrap().damping_nspm, 1500.0);

    let spec = parse(
        r#"
        model = "bilinear"
        k_load_npm2 = 1e6
        yield_force_n = 5e4
        k_hard_npm2 = 1e5
        k_unload_npm2 = 5e6
        "#,
    )
    .unwrap();
    assert_eq!(spec, CharacteristicSpec::bilinear(1e6, 5e4, 1e5, 5e6));
}

#[test]
fn unknown_or_missing_keys_are_errors() {
    let e = parse(
        r#"
        model = "paper"
        k1_npm6 = 1e6
        k3_npm2 = 1e5
        k4 = 1.0
        elastic_share = { ratio = 0.1 }
        "#,
    )
    .unwrap_err();
    assert!(e.to_string().contains("unknown field `k4`"), "{e}");
    let e = parse("model = \"paper\"\nk1_npm6 = 1e6\nk3_npm2 = 1e5\n").unwrap_err();
    assert!(e.to_string().contains("elastic_share"), "{e}");
    let e = parse("model = \"cubic\"\n").unwrap_err();
    assert!(e.to_string().contains("cubic"), "{e}");
    let e = parse(
        "model = \"paper\"\nk1_npm6 = 1e6\nk3_npm2 = 1e5\nelastic_share = { fraction = 0.1 }\n",
    )
    .unwrap_err();
    assert!(e.to_string().contains("fraction"), "{e}");
}

#[test]
fn specs_round_trip_through_toml() {
    let mut damped = CharacteristicSpec::paper(1e6, 2e4, 1e5, ElasticShare::Ratio(0.15));
    damped.damping_nspm = 800.0;
    for spec in [
        damped,
        CharacteristicSpec::table(vec![[0.1, 1e4], [0.2, 3e4]], ElasticShare::Ratio(0.1)),
        CharacteristicSpec::bilinear(1e6, 5e4, 0.0, 2e6),
    ] {
        let text = toml::to_string(&spec).unwrap();
        let back: CharacteristicSpec = toml::from_str(&text).unwrap();
        assert_eq!(back, spec, "through:\n{text}");
    }
}

#[test]
fn scaled_multiplies_forces_keeps_deformations() {
    let specs = [
        CharacteristicSpec::paper(3.478e6, 1e4, 2.88e5, ElasticShare::Ratio(0.1)),
        CharacteristicSpec::table(
            vec![[0.1, 1e4], [0.2, 3e4], [0.4, 5e4]],
            ElasticShare::Ratio(0.05),
        ),
        CharacteristicSpec::bilinear(1e6, 5e4, 1e5, 5e6),
    ];
    for spec in specs {
        let base = spec.build("z").unwrap().model;
        let stiff = spec.scaled(1.7).build("z").unwrap().model;
        for p in [0.03, 0.15, 0.5] {
            let (f0, f1) = (base.loading(p), stiff.loading(p));
            assert!(
                (f1 - 1.7 * f0).abs() < 1e-12 * f1,
                "p {p}: {f1} vs 1.7 x {f0}"
            );
            let (m0, m1) = (base.memory_at(p), stiff.memory_at(p));
            assert!(
                (m0.p_r - m1.p_r).abs() < 1e-15,
                "p_r {} vs {}",
                m0.p_r,
                m1.p_r
            );
            let q = 0.5 * (m0.p_r + p);
            assert!((stiff.force(q, &m1) - 1.7 * base.force(q, &m0)).abs() < 1e-9 * f1);
        }
    }
    assert!(
        CharacteristicSpec::bilinear(1e6, 5e4, 1e5, 5e6)
            .scaled(f64::NAN)
            .build("z")
            .is_err()
    );
}

/// A checked characteristic builds its scaled copies exactly as the scaled
/// spec builds (bit for bit), skipping only the passivity check; an active
/// characteristic cannot become a checked one, and the other checks still
/// refuse a bad scale.
#[test]
fn a_checked_characteristic_builds_scaled_copies_as_the_scaled_spec() {
    let specs = [
        CharacteristicSpec::paper(3.478e6, 1e4, 2.88e5, ElasticShare::Ratio(0.1)),
        CharacteristicSpec::paper(
            0.0,
            0.0,
            1e5,
            ElasticShare::Table(vec![[0.05, 0.004], [0.3, 0.05]]),
        ),
        CharacteristicSpec::table(
            vec![[0.1, 1e4], [0.2, 3e4], [0.4, 5e4]],
            ElasticShare::Ratio(0.05),
        ),
        CharacteristicSpec::bilinear(1e6, 5e4, 1e5, 5e6),
    ];
    for spec in &specs {
        let checked = CheckedCharacteristic::new(spec, "z").unwrap();
        assert_eq!(checked.spec(), spec);
        for s in [0.37, 1.0, 1.7, 12.5] {
            assert_eq!(
                checked.build_scaled("z", s).unwrap(),
                spec.scaled(s).build("z").unwrap(),
                "{spec:?} at scale {s}"
            );
        }
        for s in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(checked.build_scaled("z", s).is_err(), "scale {s}");
        }
    }
    // Active (the pure cubic unloads above its envelope at p_sp/p_k = 0.6).
    let active = CharacteristicSpec::paper(1e6, 0.0, 0.0, ElasticShare::Ratio(0.6));
    let e = CheckedCharacteristic::new(&active, "B3").unwrap_err();
    assert!(e.to_string().contains("above the loading envelope"), "{e}");
}

#[test]
fn viscous_term_adds_and_never_pulls() {
    assert_eq!(Zone::normal_force(1000.0, 0.0, 5.0), 1000.0);
    assert_eq!(Zone::normal_force(1000.0, 200.0, 2.0), 1400.0);
    assert_eq!(
        Zone::normal_force(1000.0, 200.0, -2.0),
        600.0,
        "separating: less force"
    );
    assert_eq!(
        Zone::normal_force(1000.0, 200.0, -10.0),
        0.0,
        "never pulling"
    );
    assert_eq!(
        Zone::normal_force(0.0, 200.0, 3.0),
        0.0,
        "no spring contact, no damper"
    );
    assert!(
        Zone::normal_force(f64::NAN, 200.0, 3.0).is_nan(),
        "NaN shows"
    );
}
