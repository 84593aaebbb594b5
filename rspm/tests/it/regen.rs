//! The generation step through `rspm regen`: deterministic, and the committed graphs are
//! exactly what it produces (needs the project's CasADi environment: scripts/setup-python.sh,
//! which the README's test command runs).

use rsp_test_support as common;

use std::path::Path;
use std::process::Command;

fn regen(model: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rspm"))
        .args(["regen", model, "--out"])
        .arg(out)
        .args(extra)
        .current_dir(common::root())
        .output()
        .unwrap()
}

/// The interpreter with the pinned CasADi: `$RSPM_PYTHON`, else the checkout's `.venv`.
fn pinned_python() -> std::path::PathBuf {
    std::env::var_os("RSPM_PYTHON")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| common::root().join(".venv/bin/python"))
}

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("rspm-regen-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn regeneration_reproduces_every_committed_graph_byte_for_byte() {
    // As scripts/regen.sh makes them: the default robot with CasADi's C (the benchmarks'
    // baseline) and the baked graph's emitted Rust, the fixture with neither.
    for (model, committed, extra, expected) in [
        ("models/ankle-3rcc.toml", "generated", &[][..], 5),
        (
            "tests/fixtures/geometry-change/ankle-3rcc-changed.toml",
            "tests/fixtures/geometry-change",
            &["--no-casadi-c", "--no-rust"][..],
            2,
        ),
    ] {
        let out = temp("committed");
        let result = regen(model, &out, extra);
        assert!(
            result.status.success(),
            "{}",
            String::from_utf8_lossy(&result.stderr)
        );
        let mut files = 0;
        for entry in std::fs::read_dir(&out).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap();
            let fresh = std::fs::read_to_string(&path).unwrap();
            let kept = std::fs::read_to_string(common::root().join(committed).join(name)).unwrap();
            common::assert_same_text(
                &format!(
                    "{committed}/{} differs from a fresh regeneration: run scripts/regen.sh",
                    name.to_string_lossy()
                ),
                &kept,
                &fresh,
            );
            files += 1;
        }
        assert_eq!(
            files, expected,
            "{committed}: a baked and a parametric graph (and their CasADi C, and the baked one's Rust)"
        );
    }
}

#[test]
fn a_missing_interpreter_is_a_clear_error() {
    let out = Command::new(env!("CARGO_BIN_EXE_rspm"))
        .args(["regen", "models/ankle-3rcc.toml", "--out"])
        .arg(temp("nopython"))
        .env("RSPM_PYTHON", "/nonexistent/python")
        .current_dir(common::root())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cannot run /nonexistent/python"), "{err}");
}

#[test]
fn an_invalid_model_is_refused_before_python_runs() {
    let dir = temp("invalid");
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("bad.toml");
    let text = std::fs::read_to_string(common::root().join("models/ankle-3rcc.toml")).unwrap();
    std::fs::write(
        &model,
        text.replacen("alpha2_deg = 82.92", "alpha2_deg = 200.0", 1),
    )
    .unwrap();
    let out = regen(model.to_str().unwrap(), &dir.join("out"), &[]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("`kinematics.alpha2_deg`: an arc angle must lie in (0°, 180°)"),
        "{err}"
    );
    assert!(!dir.join("out").exists());
}

#[test]
fn an_installed_binary_regenerates_from_outside_the_checkout() {
    // As after `cargo install --path .`: the binary alone in a folder of its own, run from
    // another folder holding only a model file; the interpreter is the one thing it is
    // given (the checkout's pinned environment, or whatever RSPM_PYTHON names).
    let python = pinned_python();
    let place = temp("installed");
    let (bin, work) = (place.join("bin"), place.join("work"));
    std::fs::create_dir_all(&bin).unwrap();
    std::fs::create_dir_all(work.join("models")).unwrap();
    let rspm = bin.join("rspm");
    std::fs::copy(env!("CARGO_BIN_EXE_rspm"), &rspm).unwrap();
    std::fs::copy(
        common::root().join("models/ankle-3rcc.toml"),
        work.join("models/ankle-3rcc.toml"),
    )
    .unwrap();
    let out = Command::new(&rspm)
        .args([
            "regen",
            "models/ankle-3rcc.toml",
            "--out",
            "graphs",
            "--no-casadi-c",
        ])
        .env("RSPM_PYTHON", &python)
        .current_dir(&work)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for graph in [
        "ankle-3rcc.json",
        "ankle-3rcc.parametric.json",
        "ankle-3rcc.rs",
    ] {
        let fresh = std::fs::read_to_string(work.join("graphs").join(graph)).unwrap();
        let kept = std::fs::read_to_string(common::root().join("generated").join(graph)).unwrap();
        common::assert_same_text(
            &format!("{graph} from the installed binary differs from generated/"),
            &kept,
            &fresh,
        );
    }
    // Without RSPM_PYTHON and with no environment above either folder, `python3` on PATH
    // is tried; a PATH without one is a clear error that says where it looked.
    let empty = place.join("empty-path");
    std::fs::create_dir_all(&empty).unwrap();
    let out = Command::new(&rspm)
        .args(["regen", "models/ankle-3rcc.toml", "--out", "graphs"])
        .env_remove("RSPM_PYTHON")
        .env("PATH", &empty)
        .current_dir(&work)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no Python interpreter found") && err.contains("python3 on PATH"),
        "{err}"
    );
    std::fs::remove_dir_all(&place).unwrap();
}

#[test]
fn an_interpreter_without_the_pinned_casadi_is_refused() {
    // The pinned environment with a stand-in casadi of another version ahead of it on
    // PYTHONPATH: refused before anything is written.
    let python = pinned_python();
    let fake = temp("fake-casadi");
    std::fs::create_dir_all(fake.join("casadi")).unwrap();
    std::fs::write(fake.join("casadi/__init__.py"), "__version__ = '0.0.1'\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_rspm"))
        .args(["regen", "models/ankle-3rcc.toml", "--out"])
        .arg(fake.join("out"))
        .env("RSPM_PYTHON", &python)
        .env("PYTHONPATH", &fake)
        .current_dir(common::root())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("has casadi 0.0.1, the generation step is pinned to 3.7.2"),
        "{err}"
    );
    assert!(!fake.join("out").exists());
    std::fs::remove_dir_all(&fake).unwrap();
}

#[test]
fn every_script_of_the_generation_step_is_built_in() {
    let built_in: Vec<&str> = rsp_model::regen::GENERATION_STEP
        .iter()
        .map(|(p, _)| *p)
        .collect();
    for entry in std::fs::read_dir(common::root().join("codegen/python")).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if name.ends_with(".py") || name == "requirements.txt" {
            let path = format!("codegen/python/{name}");
            assert!(
                built_in.contains(&path.as_str()),
                "{path} is not in GENERATION_STEP"
            );
        }
    }
    assert!(built_in.contains(&"codegen/contract.json"));
}
