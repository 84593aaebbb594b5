//! Every rejection of a model file names the file, the field and the reason; 12,000
//! seeded mutations of the shipped files are each accepted or refused so, never a panic.

use rsp_test_support as common;

use std::collections::BTreeSet;

use common::toml_mutation::{self, Verdict};
use rsp_model::model_file::{self, BodySpec, ModelFile, ModelFileError, bounds};
use rsp_runtime::{Model, Vec3};

fn default_text() -> String {
    std::fs::read_to_string(common::root().join("models/ankle-3rcc.toml")).unwrap()
}

fn aras_text() -> String {
    std::fs::read_to_string(common::root().join("models/aras-3rrr.toml")).unwrap()
}

/// Loads `text` with `from` replaced by `to` (which must occur) and returns the error.
fn error_of(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "fixture lacks {from:?}");
    let edited = text.replacen(from, to, 1);
    match model_file::parse(&edited, "edited.toml").and_then(|f| {
        f.resolve().map_err(|problems| ModelFileError::Invalid {
            origin: "edited.toml".into(),
            problems,
        })
    }) {
        Ok(_) => panic!("accepted an invalid model ({from:?} -> {to:?})"),
        Err(e) => e.to_string(),
    }
}

fn assert_mentions(message: &str, parts: &[&str]) {
    assert!(message.starts_with("edited.toml:"), "{message}");
    for part in parts {
        assert!(message.contains(part), "{message:?} lacks {part:?}");
    }
}

#[test]
fn both_shipped_models_load() {
    common::default_model();
    common::model("aras-3rrr.toml");
}

#[test]
fn non_positive_mass() {
    let m = error_of(&default_text(), "mass_kg = 0.37098", "mass_kg = -0.37098");
    assert_mentions(
        &m,
        &[
            "`bodies.distal.mass_kg`",
            "must be positive, got -0.37098 kg",
        ],
    );
    let m = error_of(&default_text(), "mass_kg = 0.52241", "mass_kg = 0.0");
    assert_mentions(&m, &["`bodies.platform.mass_kg`", "must be positive"]);
}

#[test]
fn non_symmetric_inertia() {
    let m = error_of(
        &default_text(),
        "[-1.36e-9, 6.88452226e-3, 0.76e-9]",
        "[-1.36e-6, 6.88452226e-3, 0.76e-9]",
    );
    assert_mentions(
        &m,
        &["`bodies.proximal.inertia_kg_m2`", "must be symmetric"],
    );
}

#[test]
fn non_positive_definite_inertia() {
    let m = error_of(
        &default_text(),
        "[0.0, 0.0, 3.16148711e-3],",
        "[0.0, 0.0, -3.16148711e-3],",
    );
    assert_mentions(
        &m,
        &[
            "`bodies.platform.inertia_kg_m2`",
            "must be positive definite",
            "-3.161487e-3",
        ],
    );
}

#[test]
fn principal_moments_that_break_the_triangle_inequality() {
    // Scaling a single entry of Table I's tensor (docs/model.md §8 warns of exactly this).
    let m = error_of(
        &default_text(),
        "[0.0, 0.0, 3.16148711e-3],",
        "[0.0, 0.0, 3.36148711e-3],",
    );
    assert_mentions(
        &m,
        &[
            "`bodies.platform.inertia_kg_m2`",
            "triangle inequality",
            "no rigid body",
        ],
    );
}

#[test]
fn arc_angles_outside_the_open_interval() {
    let m = error_of(&default_text(), "alpha1_deg = 82.92", "alpha1_deg = 180.0");
    assert_mentions(
        &m,
        &[
            "`kinematics.alpha1_deg`",
            "must lie in (0°, 180°), got 180°",
        ],
    );
    let m = error_of(&default_text(), "alpha2_deg = 82.92", "alpha2_deg = -5.0");
    assert_mentions(&m, &["`kinematics.alpha2_deg`", "got -5°"]);
}

#[test]
fn axes_that_are_not_unit_vectors() {
    let m = error_of(
        &aras_text(),
        "v0 = [[0.0, 0.816496580927726,",
        "v0 = [[0.0, 0.826496580927726,",
    );
    assert_mentions(&m, &["`kinematics.axes.v0[0]`", "must be a unit vector"]);
}

#[test]
fn axes_that_do_not_close_the_proximal_arc() {
    // alpha1 no longer matches u·w0.
    let m = error_of(&aras_text(), "alpha1_deg = 80.0", "alpha1_deg = 81.0");
    assert_mentions(
        &m,
        &["`kinematics.axes.w0[0]`", "proximal arc does not close"],
    );
}

#[test]
fn axes_that_cannot_reach_home() {
    // A distal arc too short to close any loop at home.
    let m = error_of(&default_text(), "alpha2_deg = 82.92", "alpha2_deg = 10.0");
    assert_mentions(
        &m,
        &[
            "`kinematics`",
            "do not close the loops at home",
            "unreachable by limb 1",
        ],
    );
}

#[test]
fn non_finite_numbers() {
    let m = error_of(
        &default_text(),
        "com_m = [0.22, 0.0, 0.0]",
        "com_m = [0.22, nan, 0.0]",
    );
    assert_mentions(
        &m,
        &[
            "`bodies.distal.com_m[1]`",
            "must be a finite number, got NaN",
        ],
    );
    let m = error_of(
        &default_text(),
        "gravity_m_s2 = [0.0, 0.0, -9.81]",
        "gravity_m_s2 = [0.0, 0.0, -inf]",
    );
    assert_mentions(&m, &["`gravity_m_s2[2]`", "finite"]);
    let m = error_of(&default_text(), "gamma_deg = 60.0", "gamma_deg = inf");
    assert_mentions(&m, &["`kinematics.axes.gamma_deg`", "finite"]);
}

#[test]
fn unknown_fields() {
    let m = error_of(
        &default_text(),
        "mass_kg = 0.51131",
        "mass_kg = 0.51131\nmass_g = 511.31",
    );
    assert_mentions(&m, &["unknown field `mass_g`", "mass_kg"]);
    let m = error_of(&default_text(), "[kinematics]", "[kinematic]");
    assert_mentions(&m, &["unknown field `kinematic`"]);
}

#[test]
fn arrays_of_any_other_length_are_refused_at_their_line() {
    // The TOML reader would drop a fourth gravity component unseen.
    let m = error_of(
        &default_text(),
        "gravity_m_s2 = [0.0, 0.0, -9.81]",
        "gravity_m_s2 = [0.0, 0.0, -9.81, 100.0]",
    );
    assert_mentions(
        &m,
        &[
            "at line 10",
            "invalid length 4, expected an array of length 3",
        ],
    );
    let m = error_of(
        &default_text(),
        "    [0.0, 0.0, 3.16148711e-3],",
        "    [0.0, 0.0, 3.16148711e-3],\n    [1.0, 1.0, 1.0],",
    );
    assert_mentions(
        &m,
        &[
            "at line 54",
            "invalid length 4, expected an array of length 3",
        ],
    );
    let m = error_of(
        &default_text(),
        "com_m = [0.0, 0.0, -0.08]",
        "com_m = [0.0, -0.08]",
    );
    assert_mentions(&m, &["invalid length 2, expected an array of length 3"]);
    let m = error_of(
        &aras_text(),
        "u = [[0.0, 0.816496580927726, -0.5773502691896257],",
        "u = [[0.0, 0.816496580927726, -0.5773502691896257, 0.0],",
    );
    assert_mentions(&m, &["invalid length 4, expected an array of length 3"]);
}

#[test]
fn every_problem_is_listed_at_once() {
    let text = default_text()
        .replacen("mass_kg = 0.51131", "mass_kg = -1.0", 1)
        .replacen("alpha1_deg = 82.92", "alpha1_deg = 0.0", 1);
    let m = error_of(&text, "mass_kg = 0.37098", "mass_kg = 0.0");
    assert_mentions(
        &m,
        &[
            "bodies.proximal.mass_kg",
            "bodies.distal.mass_kg",
            "kinematics.alpha1_deg",
        ],
    );
}

#[test]
fn wrong_version_permutation_mode_and_syntax() {
    let m = error_of(&default_text(), "schema = 1", "schema = 2");
    assert_mentions(&m, &["`schema`", "unsupported model-file version 2"]);
    let m = error_of(
        &default_text(),
        "platform_axis_of_limb = [3, 1, 2]",
        "platform_axis_of_limb = [3, 1, 1]",
    );
    assert_mentions(
        &m,
        &["`kinematics.axes.platform_axis_of_limb`", "permutation"],
    );
    let m = error_of(
        &default_text(),
        "working_mode = \"plus\"",
        "working_mode = \"up\"",
    );
    assert_mentions(&m, &["unknown variant `up`", "plus", "minus"]);
    let m = error_of(&default_text(), "schema = 1", "schema = [");
    assert_mentions(&m, &["TOML parse error at line 5"]);
    let m = error_of(&default_text(), "[bodies.platform]", "[bodies.plate]");
    assert_mentions(&m, &["bodies"]);
}

/// The error with its chain of causes, as `rspm` prints it.
fn chain(e: ModelFileError) -> String {
    format!("{:#}", anyhow::Error::from(e))
}

#[test]
fn missing_file_names_the_path_and_its_cause_once() {
    let e = model_file::load("models/no-such-robot.toml").unwrap_err();
    let m = chain(e);
    assert!(
        m.starts_with("models/no-such-robot.toml: cannot read the model file: "),
        "{m}"
    );
    assert_eq!(m.matches("(os error 2)").count(), 1, "{m}");
}

fn temp_file(name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!("rspm-{name}-{}.toml", std::process::id()));
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn a_file_that_is_not_utf8_says_where() {
    let text = default_text();
    // Column 3 of line 4 (`schema = 1`).
    let at = text.find("schema = 1").unwrap() + 2;
    let mut bytes = text.into_bytes();
    bytes.insert(at, 0xff);
    let path = temp_file("not-utf8", &bytes);
    let m = chain(model_file::load(&path).unwrap_err());
    assert!(
        m.ends_with("toml: not UTF-8 text: byte 0xff at line 4, column 3"),
        "{m}"
    );
}

#[test]
fn a_file_larger_than_any_model_file_is_refused_unread() {
    let mut bytes = default_text().into_bytes();
    bytes.resize(model_file::MAX_FILE_BYTES as usize + 1, b'\n');
    let path = temp_file("large", &bytes);
    let m = chain(model_file::load(&path).unwrap_err());
    assert!(
        m.ends_with("toml: larger than 1048576 bytes, so not a model file"),
        "{m}"
    );
    // One byte less is read (and parsed: trailing newlines are fine).
    bytes.pop();
    let path = temp_file("large", &bytes);
    model_file::load(&path).unwrap();
}

#[test]
fn degenerate_cones_name_their_fields() {
    for (from, to, parts) in [
        (
            "eta_deg = [0.0, 120.0, 240.0]",
            "eta_deg = [0.0, 0.0, 0.0]",
            &[
                "`kinematics.axes.eta_deg`",
                "eta_1 = 0° and eta_2 = 0° are the same azimuth: limbs 1 and 2 would share their actuated axis",
                "eta_2 = 0° and eta_3 = 0°",
            ][..],
        ),
        (
            "eta_deg = [0.0, 120.0, 240.0]",
            "eta_deg = [0.0, 360.0, 240.0]",
            &[
                "`kinematics.axes.eta_deg`",
                "eta_1 = 0° and eta_2 = 360° are the same azimuth",
            ],
        ),
        (
            "eta_deg = [0.0, 120.0, 240.0]",
            "eta_deg = [0.0, 1e300, 240.0]",
            &["`kinematics.axes.eta_deg[1]`", "within ±360°, got 1e300°"],
        ),
        (
            "gamma_deg = 60.0",
            "gamma_deg = 0.0",
            &[
                "`kinematics.axes.gamma_deg`",
                "a cone half-angle must lie in (0°, 180°), got 0°",
            ],
        ),
        (
            "gamma_deg = 60.0",
            "gamma_deg = 1e300",
            &["`kinematics.axes.gamma_deg`", "got 1e300°"],
        ),
        (
            "gamma_deg = 60.0",
            "gamma_deg = 1e-9",
            &[
                "`kinematics.axes`",
                "gamma_deg = 1e-9° and eta_deg = [0°, 120°, 240°] make u_1 and u_3 parallel, and v_10 = u_3",
                "limb 1's loop closure would fix no Theta_1",
            ],
        ),
        (
            "platform_axis_of_limb = [3, 1, 2]",
            "platform_axis_of_limb = [1, 3, 2]",
            &[
                "`kinematics.axes.platform_axis_of_limb`",
                "limb 1 takes its own actuated axis as its platform axis (v_10 = u_1)",
            ],
        ),
    ] {
        let m = error_of(&default_text(), from, to);
        assert_mentions(&m, parts);
        assert!(!m.contains("NaN"), "{m}");
    }
}

#[test]
fn degenerate_explicit_axes_name_their_fields() {
    let aras = aras_text();
    let line = |key: &str| {
        aras.lines()
            .find(|l| l.starts_with(&format!("{key} = ")))
            .unwrap()
            .to_owned()
    };
    let rows = |key: &str| -> Vec<String> {
        let l = line(key);
        let inner = &l[l.find("[[").unwrap() + 2..l.rfind("]]").unwrap()];
        inner.split("], [").map(|r| format!("[{r}]")).collect()
    };
    // Limb 1's platform axis along its actuated axis.
    let (u, v0) = (rows("u"), rows("v0"));
    let m = error_of(
        &aras,
        &line("v0"),
        &format!("v0 = [{}, {}, {}]", u[0], v0[1], v0[2]),
    );
    assert_mentions(
        &m,
        &[
            "`kinematics.axes.v0[0]`",
            "is parallel to u[0]: limb 1's loop closure would fix no Theta_1",
        ],
    );
    // Three copies of limb 1: J_x is singular everywhere.
    let mut text = aras.clone();
    for key in ["u", "v0", "w0"] {
        let first = rows(key)[0].clone();
        text = text.replacen(
            &line(key),
            &format!("{key} = [{first}, {first}, {first}]"),
            1,
        );
    }
    let m = error_of(&text, "name = \"aras-3rrr\"", "name = \"aras-copies\"");
    assert_mentions(
        &m,
        &[
            "`kinematics.axes`",
            "the axes are degenerate: at the home pose x = 0",
            "Frobenius condition number of J_x = inf",
        ],
    );
}

#[test]
fn thresholds_that_refuse_even_the_home_pose_say_so_with_the_value_there() {
    for (from, to, parts) in [
        (
            "max_cond_j_x = 20.0",
            "max_cond_j_x = 1.0",
            &[
                "`singularity.max_cond_j_x`",
                "1 refuses even the home pose x = 0, where Frobenius condition number of J_x = 3.110126",
            ][..],
        ),
        (
            "min_abs_j_theta = 0.1",
            "min_abs_j_theta = 1.5",
            &[
                "`singularity.min_abs_j_theta`",
                "1.5 refuses even the home pose x = 0, where min |J_theta,ii| = 0.974779",
            ],
        ),
        (
            "min_abs_cos_theta = 0.1",
            "min_abs_cos_theta = 2.0",
            &[
                "`singularity.min_abs_cos_theta`",
                "2 refuses even the home pose x = 0, where |det E(x)| = |cos theta| = 1.000000",
            ],
        ),
        // Azimuths 1° apart: the home pose is nearly singular.
        (
            "eta_deg = [0.0, 120.0, 240.0]",
            "eta_deg = [0.0, 1.0, 240.0]",
            &[
                "`singularity.min_abs_j_theta`",
                "0.1 refuses even the home pose x = 0, where min |J_theta,ii| = 0.014999",
                "or the axes are nearly singular at home",
            ],
        ),
    ] {
        let m = error_of(&default_text(), from, to);
        assert_mentions(&m, parts);
        assert!(!m.contains("do not close the loops"), "{m}");
    }
}

#[test]
fn thresholds_beyond_their_bounds() {
    for (from, to, parts) in [
        (
            "min_abs_j_theta = 0.1",
            "min_abs_j_theta = 1e-300",
            &[
                "`singularity.min_abs_j_theta`",
                "must be at least 1e-6, got 1e-300",
            ][..],
        ),
        (
            "min_abs_cos_theta = 0.1",
            "min_abs_cos_theta = 0.0",
            &[
                "`singularity.min_abs_cos_theta`",
                "must be at least 1e-6, got 0",
            ],
        ),
        (
            "max_cond_j_x = 20.0",
            "max_cond_j_x = 1e7",
            &[
                "`singularity.max_cond_j_x`",
                "must be at most 1e6, got 10000000",
            ],
        ),
    ] {
        assert_mentions(&error_of(&default_text(), from, to), parts);
    }
}

/// The default model file with a `[friction]` table of `body`.
fn with_friction(body: &str) -> String {
    format!("{}\n[friction]\n{body}\n", default_text())
}

#[test]
fn friction_is_read_and_defaults_to_none() {
    let none = model_file::load_str(&default_text(), "default").unwrap();
    assert_eq!(none.friction, rsp_model::params::JointFriction::NONE);
    let text = with_friction(
        "viscous_n_m_s_rad = [0.01, 0.02, 0.03]\ncoulomb_n_m = [0.1, 0.2, 0.3]\ncoulomb_rate_rad_s = 0.05",
    );
    let f = model_file::load_str(&text, "friction").unwrap().friction;
    assert_eq!(f.viscous, rsp_runtime::Vec3::new(0.01, 0.02, 0.03));
    assert_eq!(f.coulomb, rsp_runtime::Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(f.coulomb_rate, 0.05);
    // A table that gives only some fields keeps the others' defaults.
    let f = model_file::load_str(&with_friction("coulomb_n_m = [0.1, 0.2, 0.3]"), "partial")
        .unwrap()
        .friction;
    assert_eq!(f.viscous, rsp_runtime::Vec3::zeros());
    assert_eq!(
        f.coulomb_rate,
        rsp_model::params::JointFriction::DEFAULT_COULOMB_RATE
    );
}

#[test]
fn friction_beyond_its_bounds_names_the_field() {
    for (body, parts) in [
        (
            "viscous_n_m_s_rad = [0.01, -0.02, 0.03]",
            &[
                "`friction.viscous_n_m_s_rad[1]`",
                "-0.02 N·m·s/rad",
                "friction takes energy out",
            ][..],
        ),
        (
            "coulomb_n_m = [0.1, 0.2, 300.0]",
            &["`friction.coulomb_n_m[2]`", "300 N·m"],
        ),
        (
            "coulomb_rate_rad_s = 0.0",
            &["`friction.coulomb_rate_rad_s`", "0 rad/s", "(0, 1]"],
        ),
        (
            "coulomb_rate_rad_s = nan",
            &["`friction.coulomb_rate_rad_s`"],
        ),
        ("viscous = [0.0, 0.0, 0.0]", &["unknown field `viscous`"]),
        ("coulomb_n_m = [0.1, 0.2]", &["coulomb_n_m"]),
    ] {
        let text = with_friction(body);
        let message = match model_file::load_str(&text, "edited.toml") {
            Ok(_) => panic!("accepted {body:?}"),
            Err(e) => e.to_string(),
        };
        assert_mentions(&message, parts);
    }
}

#[test]
fn implausible_magnitudes_name_the_likely_unit_slip() {
    for (from, to, parts) in [
        (
            "mass_kg = 0.51131",
            "mass_kg = 511.31",
            &[
                "`bodies.proximal.mass_kg`: 511.31 kg is above 100 kg: is it in grams? the file takes kg",
            ][..],
        ),
        (
            "mass_kg = 0.52241",
            "mass_kg = 1e308",
            &["`bodies.platform.mass_kg`: 1e308 kg is above 100 kg"],
        ),
        (
            "mass_kg = 0.37098",
            "mass_kg = 1e-9",
            &["`bodies.distal.mass_kg`: 1e-9 kg is below 1e-6 kg"],
        ),
        (
            "com_m = [0.22, 0.0, 0.0]",
            "com_m = [220.0, 0.0, 0.0]",
            &[
                "`bodies.distal.com_m`: lies 220 m from O, beyond 2 m: is it in mm? the file takes m",
            ],
        ),
        (
            "gravity_m_s2 = [0.0, 0.0, -9.81]",
            "gravity_m_s2 = [0.0, 0.0, -9810.0]",
            &["`gravity_m_s2`: |g| = 9810 m/s² is above 100 m/s²: is it in mm/s²?"],
        ),
    ] {
        assert_mentions(&error_of(&default_text(), from, to), parts);
    }
    // The platform's tensor in g·mm² (Table I's unit).
    let text = default_text()
        .replace("1.63409577e-3", "1.63409577e6")
        .replace("3.16148711e-3", "3.16148711e6");
    assert_mentions(
        &error_of(&text, "[bodies.platform]", "[bodies.platform]"),
        &[
            "`bodies.platform.inertia_kg_m2`: its largest principal moment 3.161487e6 kg·m² is \
             above 100 kg·m²: is it in g·mm² or kg·mm²? the file takes kg·m²",
        ],
    );
}

/// The shipped robots and the geometry-change fixture.
fn shipped() -> Vec<(&'static str, String)> {
    [
        "models/ankle-3rcc.toml",
        "models/aras-3rrr.toml",
        "tests/fixtures/geometry-change/ankle-3rcc-changed.toml",
    ]
    .map(|path| {
        (
            path,
            std::fs::read_to_string(common::root().join(path)).unwrap(),
        )
    })
    .into()
}

fn bodies(file: &mut ModelFile) -> [(&'static str, &mut BodySpec); 3] {
    let b = &mut file.bodies;
    [
        ("proximal", &mut b.proximal),
        ("distal", &mut b.distal),
        ("platform", &mut b.platform),
    ]
}

#[test]
fn shipped_models_lie_well_inside_the_plausibility_bounds() {
    for (path, text) in shipped() {
        let params = model_file::load_str(&text, path).unwrap();
        assert!(
            params.gravity.norm() * 10.0 <= bounds::MAX_GRAVITY_M_S2,
            "{path}"
        );
        for body in [params.proximal, params.distal, params.platform] {
            let moments = body.inertia.symmetric_eigenvalues();
            let largest = moments.max();
            let gyration = (largest / body.mass).sqrt();
            eprintln!(
                "{path}: mass {:.4} kg, |com| {:.4} m, largest moment {largest:.3e} kg·m², gyration {gyration:.4} m",
                body.mass,
                body.com.norm()
            );
            assert!(body.mass >= 1e4 * bounds::MIN_MASS_KG, "{path}");
            assert!(body.mass * 100.0 <= bounds::MAX_MASS_KG, "{path}");
            assert!(body.com.norm() * 5.0 <= bounds::MAX_COM_M, "{path}");
            assert!(largest * 1e4 <= bounds::MAX_INERTIA_KG_M2, "{path}");
            assert!(gyration * 10.0 <= bounds::MAX_GYRATION_M, "{path}");
        }
    }
}

#[test]
fn shipped_bodies_in_the_wrong_units_are_refused_naming_the_slip() {
    // (what is slipped, the factor from SI, the hint expected)
    type Slip = (&'static str, f64, &'static str);
    let slips: [Slip; 5] = [
        ("mass_kg", 1e3, "is it in grams?"),
        ("com_m", 1e3, "is it in mm?"),
        ("inertia_kg_m2", 1e9, "is it in g·mm² or kg·mm²?"),
        ("inertia_kg_m2", 1e6, "is it in g·mm² or kg·mm²?"),
        ("inertia_kg_m2", 1e4, "is it in g·m²?"),
    ];
    for (path, text) in shipped() {
        let file = model_file::parse(&text, path).unwrap();
        for (quantity, factor, hint) in slips {
            for i in 0..3 {
                let mut slipped = file.clone();
                let (body, spec) = bodies(&mut slipped).into_iter().nth(i).unwrap();
                match quantity {
                    "mass_kg" => spec.mass_kg *= factor,
                    "com_m" => spec.com_m = spec.com_m.map(|c| c * factor),
                    _ => spec.inertia_kg_m2 = spec.inertia_kg_m2.map(|r| r.map(|v| v * factor)),
                }
                let problems = slipped.resolve().unwrap_err();
                let field = format!("bodies.{body}.{quantity}");
                assert!(
                    problems
                        .iter()
                        .any(|p| p.field == field && p.reason.contains(hint)),
                    "{path}: {field} ×{factor}: {problems:?}"
                );
            }
        }
    }
}

#[test]
fn names_that_could_escape_the_output_directory_are_refused() {
    for name in [
        "../../evil",
        "/tmp/evil",
        "",
        "Ankle",
        "3rrr",
        "ankle 3rcc",
        "ankle.3rcc",
    ] {
        let m = error_of(
            &default_text(),
            "name = \"ankle-3rcc\"",
            &format!("name = {name:?}"),
        );
        assert_mentions(
            &m,
            &[
                "`name`: must be a lowercase ASCII letter",
                &format!("got {name:?}"),
            ],
        );
    }
    let long = format!("name = \"{}\"", "a".repeat(65));
    assert_mentions(
        &error_of(&default_text(), "name = \"ankle-3rcc\"", &long),
        &["`name`"],
    );
    let text = default_text().replacen("name = \"ankle-3rcc\"", "name = \"ankle_3rcc-v2\"", 1);
    model_file::load_str(&text, "edited.toml").unwrap();
}

/// Every table and key of the schema, as dotted paths: those of the shipped files, which
/// between them use every field.
fn schema_fields() -> BTreeSet<String> {
    shipped()
        .iter()
        .flat_map(|(_, text)| toml_mutation::key_paths(text))
        .collect()
}

/// `field` without its array indices: `bodies.distal.com_m[1]` → `bodies.distal.com_m`.
fn without_indices(field: &str) -> String {
    let mut out = String::new();
    let mut depth = 0;
    for c in field.chars() {
        match c {
            '[' => depth += 1,
            ']' => depth -= 1,
            _ if depth == 0 => out.push(c),
            _ => {}
        }
    }
    out
}

/// The bound on the relative difference of an accepted model's numeric and generated
/// dynamics at home (each term normwise, to at least 1e-9): a few times the largest
/// measured over the seeded mutations, 1.4e-12.
const AGREEMENT: f64 = 1e-11;

/// The largest such difference seen, as `f64` bits (non-negative, so they order as the
/// numbers do).
static WORST_AGREEMENT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// An accepted model evaluates at home, finite, and its numeric and generated forms agree.
fn evaluates_soundly(params: &rsp_model::ModelParams) -> Result<(), String> {
    let (x, xdot) = (Vec3::zeros(), Vec3::new(0.3, -0.2, 0.1));
    let numeric = rsp_model::NumericModel::new(params.clone())
        .dynamics(&x, &xdot)
        .map_err(|e| format!("the numeric model refuses its home pose: {e}"))?;
    let generated = rsp_model::shipped::parametric(params)
        .dynamics(&x, &xdot)
        .map_err(|e| format!("the generated model refuses its home pose: {e}"))?;
    for (name, n, g) in [
        ("h", numeric.h, generated.h),
        ("c", numeric.c, generated.c),
        ("hdot", numeric.hdot, generated.hdot),
    ] {
        let e = common::rel_err(&g, &n, 1e-9);
        WORST_AGREEMENT.fetch_max(e.to_bits(), std::sync::atomic::Ordering::Relaxed);
        if e.is_nan() || e > AGREEMENT {
            return Err(format!("{name}: numeric {n} vs generated {g}"));
        }
    }
    let e = common::rel_err(&generated.g, &numeric.g, 1e-9);
    WORST_AGREEMENT.fetch_max(e.to_bits(), std::sync::atomic::Ordering::Relaxed);
    if e.is_nan() || e > AGREEMENT {
        return Err(format!(
            "g: numeric {} vs generated {}",
            numeric.g, generated.g
        ));
    }
    Ok(())
}

fn judge(text: &str, fields: &BTreeSet<String>) -> Result<Verdict, String> {
    match model_file::load_str(text, "mutated.toml") {
        Ok(params) => evaluates_soundly(&params).map(|()| Verdict::Accepted),
        Err(ModelFileError::Parse { message, .. }) => {
            let at_position = message.contains(" at line ") && message.contains(", column ");
            if at_position || message.contains('`') {
                Ok(Verdict::Parse)
            } else {
                Err(format!("a parse error without a place: {message}"))
            }
        }
        Err(ModelFileError::Invalid { problems, .. }) => {
            match problems
                .iter()
                .find(|p| !fields.contains(&without_indices(&p.field)) || p.reason.is_empty())
            {
                Some(p) => Err(format!("a problem that names no field of the schema: {p}")),
                None => Ok(Verdict::Invalid),
            }
        }
        Err(e) => Err(format!("an unexpected error: {e}")),
    }
}

#[test]
fn mutated_model_files_are_accepted_or_refused_naming_a_field_and_never_panic() {
    let fields = schema_fields();
    toml_mutation::check_loader("model files", &shipped(), 12_000, |text| {
        judge(text, &fields)
    });
    let worst = f64::from_bits(WORST_AGREEMENT.load(std::sync::atomic::Ordering::Relaxed));
    eprintln!("accepted models: numeric and generated dynamics at home differ by {worst:.2e}");
}
