//! The C11 and C++17 examples, built against `librspm.a` and run: their seeded closed loops
//! print the same bits as the same loops through the Rust API; the C example runs clean
//! under valgrind's memcheck.

use std::path::{Path, PathBuf};
use std::process::Command;

use rsp_experiment::run::boxed_controller;
use rsp_experiment::scenario::{self, ControllerKind, profile};
use rsp_model::shipped;
use rsp_runtime::control::{Measurement, Reference};
use rsp_runtime::integrate::rk4;
use rsp_runtime::nalgebra::SVector;
use rsp_runtime::safety::{Settings, Supervisor};
use rsp_runtime::{Model, Vec3};

const SCENARIO: &str = "scenarios/table4-upper.toml";
const PROFILE: &str = "scenarios/patients/example.toml";
const TICKS: usize = 1000;
const SEED: u64 = 7;
/// The examples' noise amplitudes: [rad] on the pose, [rad/s] on the rate.
const POSE_NOISE: f64 = 1e-5;
const RATE_NOISE: f64 = 1e-4;

/// The libraries the static `librspm.a` needs from the system (`rustc --print
/// native-static-libs`).
const SYSTEM_LIBS: [&str; 6] = ["-lgcc_s", "-lutil", "-lrt", "-lpthread", "-lm", "-ldl"];

fn root() -> PathBuf {
    rsp_test_support::root()
}

/// The target folder this test runs from (`…/target/debug/deps/examples-…`).
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test's path");
    exe.parent()
        .and_then(Path::parent)
        .expect("target/<profile>")
        .to_path_buf()
}

/// `librspm.a`: from `$RSPM_C_LIBRARY_DIR` where the caller built it (scripts/test.sh,
/// with the tests' features), else built here in the test profile (cargo's test build
/// makes only the rlib).
fn static_library() -> PathBuf {
    if let Some(dir) = std::env::var_os("RSPM_C_LIBRARY_DIR") {
        let library = PathBuf::from(dir).join("librspm.a");
        assert!(
            library.is_file(),
            "RSPM_C_LIBRARY_DIR holds no {}",
            library.display()
        );
        return library;
    }
    let profile = profile_dir();
    let target = profile.parent().expect("the target folder");
    let out = Command::new(env!("CARGO"))
        .args([
            "build",
            "--quiet",
            "-p",
            "rspm-c",
            "--lib",
            "--profile",
            "test",
        ])
        .arg("--target-dir")
        .arg(target)
        .current_dir(root())
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo build -p rspm-c: {}",
        rsp_test_support::stderr(&out)
    );
    profile.join("librspm.a")
}

/// Compiles `source` with `compiler` and `flags` against the library.
fn compile(compiler: &str, flags: &[&str], source: &str, name: &str) -> PathBuf {
    let library = static_library();
    let exe = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(compiler)
        .args(flags)
        .args(["-Wall", "-Wextra", "-Werror", "-pedantic", "-g", "-I"])
        .arg(crate_dir.join("include"))
        .arg(crate_dir.join(source))
        .arg(&library)
        .args(SYSTEM_LIBS)
        .arg("-o")
        .arg(&exe)
        .output()
        .unwrap_or_else(|e| panic!("{compiler} runs: {e}"));
    assert!(
        out.status.success(),
        "{compiler} {source}: {}",
        rsp_test_support::stderr(&out)
    );
    exe
}

/// The examples' noise: splitmix64, uniform in [-1, 1).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 * 2f64.powi(-53) * 2.0 - 1.0
    }

    fn measure(&mut self, t: f64, y: &SVector<f64, 6>) -> Measurement {
        let mut x = [0.0; 3];
        let mut xdot = [0.0; 3];
        for i in 0..3 {
            x[i] = y[i] + POSE_NOISE * self.uniform();
            xdot[i] = y[3 + i] + RATE_NOISE * self.uniform();
        }
        Measurement {
            t,
            x: Vec3::from(x),
            xdot: Vec3::from(xdot),
        }
    }
}

fn hex(v: f64) -> String {
    format!("{:016x}", v.to_bits())
}

/// The examples' loop through the Rust API: `law` gives the torques sent at a tick, and the
/// line's suffix.
fn rust_loop(
    controller: &str,
    ticks: usize,
    mut law: impl FnMut(
        &dyn Model,
        &mut dyn rsp_runtime::control::Controller,
        &Measurement,
        &Reference,
    ) -> (Vec3, String),
) -> String {
    let scenario = scenario::load(root().join(SCENARIO)).expect("the scenario");
    let kind = ControllerKind::from_name(controller).expect("a controller");
    let mut control = boxed_controller(&scenario, kind).expect("the controller");
    let believed = shipped::parametric(&scenario.controller_model);
    let plant = shipped::parametric(&scenario.plant);
    let s = &scenario.settings;
    let dt = s.period / s.substeps as f64;
    let mut noise = Noise(SEED);
    let mut y = SVector::<f64, 6>::zeros();
    let mut text = String::new();
    for k in 0..ticks {
        let t = k as f64 * s.period;
        let measured = noise.measure(t, &y);
        let reference = scenario.trajectory.at(t);
        let (tau, suffix) = law(&believed, &mut *control, &measured, &reference);
        let applied = tau + scenario.disturbance.at(t);
        for _ in 0..s.substeps {
            y = rk4(0.0, &y, dt, |_, y| {
                let (x, xdot) = (y.fixed_rows::<3>(0).into(), y.fixed_rows::<3>(3).into());
                let a = plant.forward_dynamics(&x, &xdot, &applied, &Vec3::zeros())?;
                Ok::<_, rsp_runtime::ModelError>(SVector::<f64, 6>::from_iterator(
                    xdot.iter().chain(a.xddot.iter()).copied(),
                ))
            })
            .expect("the plant stays in its workspace");
        }
        let fields: Vec<String> = (0..3)
            .map(|i| hex(y[i]))
            .chain(tau.iter().map(|v| hex(*v)))
            .collect();
        text.push_str(&format!("{k} {}{suffix}\n", fields.join(" ")));
    }
    text
}

fn run(exe: &Path, args: &[&str]) -> String {
    run_with(Command::new(exe).args(args))
}

fn run_with(command: &mut Command) -> String {
    let out = command
        .current_dir(root())
        .output()
        .expect("the example runs");
    let exe = command.get_program().to_string_lossy().into_owned();
    assert!(
        out.status.success(),
        "{exe}: {}",
        rsp_test_support::stderr(&out)
    );
    String::from_utf8(out.stdout).expect("UTF-8")
}

#[test]
fn the_c_example_is_the_rust_api_bit_for_bit_and_clean_under_valgrind() {
    let exe = compile("cc", &["-std=c11"], "examples/closed_loop.c", "closed_loop");
    let (ticks, seed) = (TICKS.to_string(), SEED.to_string());
    for controller in ["stbc", "smc-tde"] {
        let expected = unsupervised(controller, TICKS);
        let printed = run(&exe, &[SCENARIO, controller, &ticks, &seed]);
        assert_eq!(printed.lines().count(), TICKS);
        rsp_test_support::assert_same_text(
            &format!("closed_loop.c with {controller}"),
            &expected,
            &printed,
        );
    }

    // memcheck: no invalid access, no use of an undefined value, nothing leaked.
    let out = Command::new("valgrind")
        .args([
            "--error-exitcode=99",
            "--leak-check=full",
            "--errors-for-leak-kinds=definite,indirect",
            "-q",
        ])
        .arg(&exe)
        .args([SCENARIO, "stbc", "200", "7"])
        .current_dir(root())
        .output()
        .expect("valgrind runs (Debian's valgrind package)");
    assert!(
        out.status.success(),
        "valgrind found errors: {}",
        rsp_test_support::stderr(&out)
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 200);
}

#[test]
fn the_cpp_example_is_the_supervised_rust_api_bit_for_bit() {
    let exe = compile(
        "c++",
        &["-std=c++17"],
        "examples/supervised_loop.cpp",
        "supervised_loop",
    );
    let scenario = scenario::load(root().join(SCENARIO)).expect("the scenario");
    let workspace = rsp_model::workspace_box::half_widths();
    let patient = profile::load(&root().join(PROFILE), PROFILE, &workspace).expect("the profile");
    let mut supervisor = Supervisor::new(patient, Settings::at_period(scenario.settings.period));
    let expected = rust_loop("stbc", TICKS, |model, control, m, r| {
        let d = supervisor.tick(model, control, m, r);
        let state = rsp_runtime::safety::State::EVERY
            .iter()
            .position(|s| *s == d.state)
            .expect("a state");
        let fault = d.fault.map_or(0, |f| {
            1 + rsp_runtime::safety::Fault::NAMES
                .iter()
                .position(|n| *n == f.name())
                .expect("a fault")
        });
        (d.tau, format!(" {state} {fault}"))
    });
    let printed = run(
        &exe,
        &[
            SCENARIO,
            "stbc",
            PROFILE,
            &TICKS.to_string(),
            &SEED.to_string(),
        ],
    );
    rsp_test_support::assert_same_text("supervised_loop.cpp", &expected, &printed);
    // The reference ramps the pose up inside the soft range: the supervisor passes the
    // controller's torques on, shaping some of them.
    assert!(
        printed
            .lines()
            .all(|l| l.ends_with(" 0 0") || l.ends_with(" 1 0")),
        "a fault or stop in the nominal run"
    );
}

/// The unsupervised loop of `controller` through the Rust API.
fn unsupervised(controller: &str, ticks: usize) -> String {
    rust_loop(controller, ticks, |model, control, m, r| {
        let terms = model.terms(&m.x, &m.xdot).expect("the controller's model");
        (control.step(m, r, &terms).expect("a torque"), String::new())
    })
}

#[test]
fn the_examples_build_against_the_installed_library_with_cmake_and_pkg_config() {
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let prefix = rsp_test_support::fresh_dir(&tmp.join("rspm-prefix"));
    let target = profile_dir()
        .parent()
        .expect("the target folder")
        .to_path_buf();
    let out = Command::new(root().join("scripts/install-c.sh"))
        .arg(&prefix)
        .args(["--profile", "test"])
        .env("CARGO_TARGET_DIR", &target)
        .env("CARGO", env!("CARGO"))
        .output()
        .expect("install-c.sh runs");
    assert!(
        out.status.success(),
        "install-c.sh: {}",
        rsp_test_support::stderr(&out)
    );

    let build = rsp_test_support::fresh_dir(&tmp.join("cmake-build"));
    let cmake = |args: &[&std::ffi::OsStr]| {
        let out = Command::new("cmake")
            .args(args)
            .output()
            .expect("cmake runs (Debian's cmake)");
        assert!(
            out.status.success(),
            "cmake: {}",
            rsp_test_support::stderr(&out)
        );
    };
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/cmake");
    let prefix_path = format!("-DCMAKE_PREFIX_PATH={}", prefix.display());
    cmake(&[
        "-S".as_ref(),
        source.as_os_str(),
        "-B".as_ref(),
        build.as_os_str(),
        prefix_path.as_ref(),
    ]);
    cmake(&["--build".as_ref(), build.as_os_str()]);
    let ticks = 50;
    let expected = unsupervised("stbc", ticks);
    let args = [SCENARIO, "stbc", &ticks.to_string(), "7"];
    assert_eq!(
        run(&build.join("closed_loop"), &args),
        expected,
        "the CMake build, on librspm.so"
    );

    // pkg-config, on the shared library.
    let pc = Command::new("pkg-config")
        .args(["--cflags", "--libs", "rspm"])
        .env("PKG_CONFIG_PATH", prefix.join("lib/pkgconfig"))
        .output()
        .expect("pkg-config runs");
    assert!(
        pc.status.success(),
        "pkg-config rspm: {}",
        rsp_test_support::stderr(&pc)
    );
    let flags = String::from_utf8(pc.stdout).expect("UTF-8");
    let exe = tmp.join("closed_loop_pkg_config");
    let out = Command::new("cc")
        .arg("-std=c11")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/closed_loop.c"))
        .args(flags.split_whitespace())
        .arg("-o")
        .arg(&exe)
        .output()
        .expect("cc runs");
    assert!(
        out.status.success(),
        "cc with pkg-config's flags: {}",
        rsp_test_support::stderr(&out)
    );
    let printed = run_with(
        Command::new(&exe)
            .args(args)
            .env("LD_LIBRARY_PATH", prefix.join("lib")),
    );
    assert_eq!(printed, expected, "the pkg-config build, on librspm.so");
}
