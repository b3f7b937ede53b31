//! Parameter sets: presets as data, geometric scaling (Table 2.2), and validation errors
//! that name the field and the allowed range.

use approx::assert_relative_eq;

use muscle::chain::{Chain, EndCondition, Motion};
use muscle::params::{MuscleParams, OscillatorParams, PRESETS};

#[test]
fn presets_load_and_match_the_thesis_tables() {
    for name in PRESETS {
        MuscleParams::preset(name).unwrap();
    }
    // Table 2.1 root bundle.
    let fast = MuscleParams::preset("fibre_bundle_fast").unwrap();
    let d = fast.derived();
    assert_relative_eq!(d.area, 3.1416e-8, max_relative = 1e-4);
    assert_relative_eq!(d.f0, 7.069e-3, max_relative = 1e-3);
    assert_relative_eq!(d.mass, 6.66e-7, max_relative = 1e-3);
    assert_eq!(
        fast,
        MuscleParams::default(),
        "Default must equal the fast preset"
    );
    let slow = MuscleParams::preset("fibre_bundle_slow").unwrap();
    assert_eq!((slow.max_strain_rate, slow.tau_act), (5.0, 0.045));
    // Table 4.1 rat plantaris.
    let rat = MuscleParams::preset("rat_plantaris").unwrap();
    let d = rat.derived();
    assert_relative_eq!(d.mass, 5.71e-4, max_relative = 1e-9);
    assert_relative_eq!(d.f0, 4.89, max_relative = 1e-9);
    assert_eq!(
        (rat.tau_act, rat.beta, rat.max_strain_rate, rat.n_masses),
        (0.033, 0.6, 5.0, 16)
    );
}

#[test]
fn geometric_scaling_follows_table_2_2() {
    let mut p = MuscleParams::default();
    let d1 = p.derived();
    let l1 = OscillatorParams::default().load(&p);
    p.scale = 7.0;
    let d7 = p.derived();
    let l7 = OscillatorParams::default().load(&p);
    assert_relative_eq!(d7.l0 / d1.l0, 7.0, max_relative = 1e-14);
    assert_relative_eq!(d7.f0 / d1.f0, 49.0, max_relative = 1e-14);
    assert_relative_eq!(d7.mass / d1.mass, 343.0, max_relative = 1e-14);
    // Oscillator m, k, b ~ s and x0 ~ s (spec section 4), critically damped.
    assert_relative_eq!(l7.mass / l1.mass, 7.0, max_relative = 1e-14);
    assert_relative_eq!(l7.stiffness / l1.stiffness, 7.0, max_relative = 1e-14);
    assert_relative_eq!(l7.damping / l1.damping, 7.0, max_relative = 1e-14);
    assert_relative_eq!(l7.rest_length / l1.rest_length, 7.0, max_relative = 1e-14);
    assert_relative_eq!(
        l1.damping,
        2.0 * (l1.mass * l1.stiffness).sqrt(),
        max_relative = 1e-14
    );
    // Table 2.3 values at the root: m = c2 F0, x0 = c3 l0.
    assert_relative_eq!(
        l1.mass,
        thesis("table_2_3.c2") * d1.f0,
        max_relative = 1e-14
    );
    assert_relative_eq!(
        l1.rest_length,
        thesis("table_2_3.c3") * 0.02,
        max_relative = 1e-14
    );
}

/// A value the thesis reports, from `data/thesis.toml` (`group.name`).
fn thesis(key: &str) -> f64 {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/thesis.toml");
    let text = std::fs::read_to_string(&path).expect("data/thesis.toml");
    let root: toml::Table = toml::from_str(&text).expect("data/thesis.toml parses");
    let (group, name) = key.split_once('.').expect("group.name");
    root[group][name]["value"]
        .as_float()
        .unwrap_or_else(|| panic!("no value for {key}"))
}

#[test]
fn the_oscillator_defaults_and_duty_are_table_2_3() {
    let o = OscillatorParams::default();
    assert_eq!(o.c1, thesis("table_2_3.c1"));
    assert_eq!(o.c2, thesis("table_2_3.c2"));
    assert_eq!(o.c3, thesis("table_2_3.c3"));
    assert_eq!(o.f_d, thesis("table_2_3.f_d"));
    assert_eq!(muscle::params::TABLE_2_3_DUTY, thesis("table_2_3.duty"));
}

fn expect_err(p: &MuscleParams, field: &str, words: &str) {
    let e = p.validate().unwrap_err().to_string();
    assert!(
        e.contains(&format!("`{field}`")) && e.contains(words),
        "{field}: {e}"
    );
}

#[test]
fn invalid_values_are_rejected_naming_the_field() {
    let ok = MuscleParams::default();
    expect_err(
        &MuscleParams {
            optimal_length: -0.02,
            ..ok.clone()
        },
        "optimal_length",
        "> 0",
    );
    expect_err(
        &MuscleParams {
            tau_act: 0.0,
            ..ok.clone()
        },
        "tau_act",
        "> 0",
    );
    expect_err(
        &MuscleParams {
            max_isometric_stress: f64::NAN,
            ..ok.clone()
        },
        "max_isometric_stress",
        "> 0",
    );
    expect_err(
        &MuscleParams {
            beta: 1.5,
            ..ok.clone()
        },
        "beta",
        "(0, 1]",
    );
    expect_err(
        &MuscleParams {
            damping: -0.1,
            ..ok.clone()
        },
        "damping",
        ">= 0",
    );
    expect_err(
        &MuscleParams {
            scale: f64::INFINITY,
            ..ok.clone()
        },
        "scale",
        "> 0",
    );
    expect_err(
        &MuscleParams {
            added_mass: 1e-6,
            n_masses: 0,
            ..ok.clone()
        },
        "n_masses",
        "added_mass",
    );
    expect_err(
        &MuscleParams {
            added_mass: 1e-6,
            n_masses: 8,
            added_mass_index: 9,
            ..ok.clone()
        },
        "added_mass_index",
        "1..=8",
    );
    expect_err(
        &MuscleParams {
            n_masses: 1000,
            ..ok.clone()
        },
        "n_masses",
        "0..=256",
    );
    expect_err(
        &MuscleParams {
            tendon_slack_length: 0.0,
            ..ok.clone()
        },
        "tendon_slack_length",
        "> 0",
    );
    expect_err(
        &MuscleParams {
            tendon_stiffness_factor: -1.0,
            ..ok.clone()
        },
        "tendon_stiffness_factor",
        "> 0",
    );
    // Construction validates too.
    let bad = MuscleParams {
        tau_act: -1.0,
        ..ok
    };
    let e = Chain::new(bad, EndCondition::Prescribed(Motion::Constant(0.02)), None).unwrap_err();
    assert!(e.to_string().contains("tau_act"));
}

#[test]
fn toml_errors_are_clear() {
    let e = MuscleParams::preset("rat_plantaris_x")
        .unwrap_err()
        .to_string();
    assert!(e.contains("preset") && e.contains("rat_plantaris"), "{e}");
    let e = MuscleParams::from_toml("optimal_lenght = 0.1")
        .unwrap_err()
        .to_string();
    assert!(e.contains("optimal_lenght"), "{e}");
    let e = MuscleParams::from_toml("fibre_type = \"medium\"")
        .unwrap_err()
        .to_string();
    assert!(e.contains("medium") || e.contains("fibre_type"), "{e}");
    let p = MuscleParams::from_toml("n_masses = 16\nscale = 100.0").unwrap();
    assert_eq!((p.n_masses, p.scale), (16, 100.0));
    let e = MuscleParams::from_toml("scale = -2.0")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`scale`"), "{e}");
}

#[test]
fn excitation_input_is_validated() {
    let mut c = Chain::new(
        MuscleParams::default(),
        EndCondition::Prescribed(Motion::Constant(0.02)),
        None,
    )
    .unwrap();
    assert!(c.set_excitation(f64::NAN).is_err());
    assert!(c
        .set_excitation(1.2)
        .unwrap_err()
        .to_string()
        .contains("excitation"));
    assert!(c.set_excitation(0.5).is_ok());
}
