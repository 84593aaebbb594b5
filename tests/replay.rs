//! The replay page's data and the `rspm replay` command (issue 16), without a browser
//! (`tests/replay_browser.rs` opens the page in one): frames are the run's own samples at
//! the display rate, the drawn geometry is the model's inverse kinematics, memory and size
//! stay bounded, `rspm reproduce`'s replays come from the runs' traces, and every bad
//! input is an error that names the file, line, column or time.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{rspm, stderr};

use approx::assert_relative_eq;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rspm::replay::{self, MAX_FRAMES, MAX_HISTORY, Meta};
use rspm::rsp_runtime::Vec3;
use rspm::rsp_sim::Sample;
use rspm::{ModelParams, model_file, numeric};

/// The page's data object.
fn data(html: &str) -> serde_json::Value {
    let start = html
        .find(r#"<script type="application/json" id="replay-data">"#)
        .expect("the data element")
        + r#"<script type="application/json" id="replay-data">"#.len();
    let end = start + html[start..].find("</script>").expect("its end");
    serde_json::from_str(&html[start..end]).expect("JSON")
}

/// Standard base64, decoded (an independent decoder, not the encoder's inverse).
fn base64(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let mut out = Vec::new();
    for chunk in text.as_bytes().chunks(4) {
        let n = chunk
            .iter()
            .take_while(|&&c| c != b'=')
            .fold((0u32, 0), |(acc, k), &c| {
                (acc | (u32::from(value(c)) << (18 - 6 * k)), k + 1)
            });
        out.extend(&n.0.to_be_bytes()[1..n.1]);
    }
    out
}

fn f64s(v: &serde_json::Value) -> Vec<f64> {
    base64(v.as_str().unwrap())
        .chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

fn f32s(v: &serde_json::Value) -> Vec<f32> {
    base64(v.as_str().unwrap())
        .chunks(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// Per frame: `[t, x(3), x_d(3), |e|, tau(3)]`.
fn frames(d: &serde_json::Value) -> Vec<Vec<f64>> {
    let s = d["frames"]["scalars"].as_u64().unwrap() as usize;
    f64s(&d["frames"]["scalars_f64"])
        .chunks(s)
        .map(<[f64]>::to_vec)
        .collect()
}

fn default_params() -> ModelParams {
    model_file::load(common::root().join("models/ankle-3rcc.toml")).unwrap()
}

/// A smooth motion in the workspace at time `t` [s], with an error `e` and torques.
fn sample(t: f64) -> Sample {
    let x_d = Vec3::new(0.1 * (0.7 * t).sin(), 0.4 * (1.3 * t).sin(), 0.05 * t.cos());
    let e = Vec3::new(0.01 * t.cos(), -0.02 * (2.0 * t).sin(), 0.003);
    Sample {
        t,
        x_d,
        x: x_d - e,
        e,
        tau: Vec3::new(t, -t, 0.5),
        ..Sample::default()
    }
}

fn meta() -> Meta {
    Meta {
        title: "test / stbc".into(),
        source: "tests/replay.rs".into(),
    }
}

fn page(samples: &[Sample], fps: f64) -> serde_json::Value {
    data(&replay::html(&default_params(), samples, &meta(), fps).unwrap())
}

#[test]
fn frames_are_the_runs_own_samples_at_the_display_rate() {
    // 10 s at 1 kHz, as a run of the shipped scenarios: every 20th sample at 50 frames/s,
    // and the last sample.
    let samples: Vec<Sample> = (0..10_000).map(|k| sample(k as f64 * 1e-3)).collect();
    let d = page(&samples, 50.0);
    let f = frames(&d);
    assert_eq!(f.len(), 501);
    assert_eq!(d["frames"]["count"], 501);
    assert_eq!(d["samples"], 10_000);
    for (i, frame) in f.iter().enumerate() {
        let k = if i == 500 { 9_999 } else { 20 * i };
        let s = &samples[k];
        assert_eq!(frame[0], s.t, "frame {i}");
        assert_eq!(&frame[1..4], s.x.as_slice(), "x of frame {i}");
        assert_eq!(&frame[4..7], s.x_d.as_slice(), "x_d of frame {i}");
        assert_eq!(frame[7], s.e.norm());
        assert_eq!(&frame[8..11], s.tau.as_slice());
    }
}

#[test]
fn each_display_instant_gets_its_nearest_sample_and_no_sample_is_made_up() {
    // Irregular samples, some denser and some sparser than the display rate.
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let mut t = 0.25;
    let mut samples = Vec::new();
    for _ in 0..3_000 {
        samples.push(sample(t));
        t += if rng.random_bool(0.1) {
            rng.random_range(0.02..0.2)
        } else {
            rng.random_range(1e-4..4e-3)
        };
    }
    let fps = 30.0;
    let f = frames(&page(&samples, fps));
    let times: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let picked: Vec<f64> = f.iter().map(|fr| fr[0]).collect();
    assert!(
        picked.windows(2).all(|w| w[0] < w[1]),
        "frames out of order"
    );
    for (frame, t) in f.iter().zip(&picked) {
        let k = times
            .iter()
            .position(|s| s == t)
            .expect("a frame that is no sample");
        assert_eq!(&frame[1..4], samples[k].x.as_slice());
    }
    let (first, last) = (times[0], *times.last().unwrap());
    assert_eq!(picked[0], first);
    assert_eq!(*picked.last().unwrap(), last);
    let mut k = 0.0;
    while first + k / fps <= last {
        let instant = first + k / fps;
        let nearest = times
            .iter()
            .copied()
            .min_by(|a, b| (a - instant).abs().total_cmp(&(b - instant).abs()))
            .unwrap();
        assert!(
            picked.contains(&nearest),
            "the sample at {nearest} s, nearest to the instant {instant} s, is no frame"
        );
        k += 1.0;
    }
    // Nothing but those: every frame is the nearest sample to an instant, or the last.
    assert!(f.len() <= (k as usize) + 1);
}

#[test]
fn samples_sparser_than_the_display_rate_all_become_frames() {
    let samples: Vec<Sample> = (0..40).map(|k| sample(k as f64 * 0.1)).collect();
    let f = frames(&page(&samples, 50.0));
    assert_eq!(f.len(), 40);
}

#[test]
fn a_long_run_stays_bounded_and_its_history_keeps_the_peak_error() {
    // 1,000 s at 1 kHz: 50,001 frames at 50 frames/s would be too many; the rate halves
    // until the frames fit.
    let mut samples: Vec<Sample> = (0..1_000_000).map(|k| sample(k as f64 * 1e-3)).collect();
    samples[654_321].e = Vec3::new(0.0, 0.3, 0.0);
    let d = page(&samples, 50.0);
    let f = frames(&d);
    assert!(f.len() <= MAX_FRAMES + 1, "{} frames", f.len());
    assert_eq!(d["fps"], 12.5);
    assert_eq!(f.len(), 12_501);
    assert!(
        f.windows(2)
            .all(|w| (w[1][0] - w[0][0] - 0.08).abs() < 1e-6 || w[1][0] == 999.999)
    );
    let history_t = f64s(&d["history"]["t_f64"]);
    let history_e = f64s(&d["history"]["e_norm_f64"]);
    assert!(history_t.len() <= MAX_HISTORY && history_t.len() > MAX_HISTORY / 2);
    assert_eq!(history_t.len(), history_e.len());
    let peak = history_e.iter().copied().fold(0.0, f64::max);
    assert_eq!(peak, 0.3);
    let at = history_e.iter().position(|&e| e == peak).unwrap();
    assert_eq!(history_t[at], samples[654_321].t);
    for (t, e) in history_t.iter().zip(&history_e) {
        let s = &samples[(t * 1e3).round() as usize];
        assert_eq!(
            (s.t, s.e.norm()),
            (*t, *e),
            "a history point that is no sample"
        );
    }
}

#[test]
fn the_drawn_geometry_is_the_models_inverse_kinematics() {
    for model in [
        "models/ankle-3rcc.toml",
        "tests/fixtures/geometry-change/ankle-3rcc-changed.toml",
    ] {
        let params = model_file::load(common::root().join(model)).unwrap();
        let samples: Vec<Sample> = (0..2_000).map(|k| sample(k as f64 * 2e-3)).collect();
        let d = data(&replay::html(&params, &samples, &meta(), 50.0).unwrap());
        assert_eq!(d["model"]["name"], params.name.as_str());
        assert_eq!(d["model"]["alpha1_rad"], params.alpha1);
        assert_eq!(d["model"]["alpha2_rad"], params.alpha2);
        for (i, limb) in params.limbs.iter().enumerate() {
            let u: Vec<f64> = serde_json::from_value(d["model"]["u"][i].clone()).unwrap();
            assert_eq!(u, limb.u.as_slice());
            let v0: Vec<f64> = serde_json::from_value(d["model"]["v0"][i].clone()).unwrap();
            assert_eq!(v0, limb.v0.as_slice());
        }
        let g = d["frames"]["geometry"].as_u64().unwrap() as usize;
        let geometry = f32s(&d["frames"]["geometry_f32"]);
        for (frame, geo) in frames(&d).iter().zip(geometry.chunks(g)) {
            let x = Vec3::new(frame[1], frame[2], frame[3]);
            let pose = numeric::pose(&params, &x).unwrap();
            let v3 = |o: usize| Vec3::new(geo[o] as f64, geo[o + 1] as f64, geo[o + 2] as f64);
            let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                geo[3] as f64,
                geo[0] as f64,
                geo[1] as f64,
                geo[2] as f64,
            ));
            let q_d = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                geo[7] as f64,
                geo[4] as f64,
                geo[5] as f64,
                geo[6] as f64,
            ));
            let x_d = Vec3::new(frame[4], frame[5], frame[6]);
            assert_relative_eq!(q.to_rotation_matrix().into_inner(), pose.q, epsilon = 1e-6);
            assert_relative_eq!(
                q_d.to_rotation_matrix().into_inner(),
                numeric::frames(&x_d).0,
                epsilon = 1e-6
            );
            for (i, (limb, lp)) in params.limbs.iter().zip(&pose.limbs).enumerate() {
                let (w, v) = (v3(8 + 3 * i), v3(17 + 3 * i));
                assert_relative_eq!(w, lp.w, epsilon = 1e-6);
                assert_relative_eq!(v, lp.v, epsilon = 1e-6);
                // The arcs the page draws: u·w = cos(alpha1), w·v = cos(alpha2), and the
                // platform's rotation carries v_i0 to v_i.
                assert_relative_eq!(limb.u.dot(&w), params.alpha1.cos(), epsilon = 1e-6);
                assert_relative_eq!(w.dot(&v), params.alpha2.cos(), epsilon = 1e-6);
                assert_relative_eq!(q * limb.v0, v, epsilon = 1e-6);
            }
        }
    }
}

#[test]
fn a_geometry_change_draws_the_new_robot() {
    let changed = model_file::load(
        common::root().join("tests/fixtures/geometry-change/ankle-3rcc-changed.toml"),
    )
    .unwrap();
    let samples = [sample(1.0)];
    let a = page(&samples, 50.0);
    let b = data(&replay::html(&changed, &samples, &meta(), 50.0).unwrap());
    assert_relative_eq!(
        b["model"]["alpha1_rad"].as_f64().unwrap(),
        78f64.to_radians()
    );
    assert_relative_eq!(
        b["model"]["u"][0][2].as_f64().unwrap(),
        55f64.to_radians().cos(),
        epsilon = 1e-12
    );
    assert_ne!(a["model"]["u"], b["model"]["u"]);
    assert_ne!(a["frames"]["geometry_f32"], b["frames"]["geometry_f32"]);
}

#[test]
fn a_pose_the_model_rejects_is_an_error_naming_its_time() {
    let mut samples: Vec<Sample> = (0..100).map(|k| sample(k as f64 * 0.02)).collect();
    // The spec's unreachable pose (phi, theta, psi) = (35°, 50°, 30°).
    samples[60].x = Vec3::new(35f64, 50.0, 30.0).map(f64::to_radians);
    let e = replay::html(&default_params(), &samples, &meta(), 50.0).unwrap_err();
    let text = e.to_string();
    assert!(text.contains("rejects the pose at t = 1.2 s"), "{text}");
    assert!(text.contains("35.0000°, 50.0000°, 30.0000°"), "{text}");
    assert!(text.contains("unreachable"), "{text}");
}

#[test]
fn a_trace_that_is_no_run_is_refused() {
    let params = default_params();
    let none = replay::html(&params, &[], &meta(), 50.0).unwrap_err();
    assert!(none.to_string().contains("no samples"), "{none}");
    let mut back = vec![sample(0.0), sample(0.1), sample(0.05)];
    let e = replay::html(&params, &back, &meta(), 50.0).unwrap_err();
    assert!(
        e.to_string()
            .contains("sample 2 (t = 0.05 s): t = 0.05 s is not after the previous sample's 0.1 s"),
        "{e}"
    );
    back[2].t = 0.2;
    back[2].tau.y = f64::NAN;
    let e = replay::html(&params, &back, &meta(), 50.0).unwrap_err();
    assert!(e.to_string().contains("tau[1] is not finite"), "{e}");
}

#[test]
fn the_page_is_one_file_with_nothing_to_fetch() {
    let samples: Vec<Sample> = (0..10_000).map(|k| sample(k as f64 * 1e-3)).collect();
    let mut meta = meta();
    meta.title = "</script><b>x</b>".into();
    let html = replay::html(&default_params(), &samples, &meta, 50.0).unwrap();
    // The title cannot close the data element or add markup.
    assert_eq!(html.matches("</script>").count(), 3);
    assert!(html.contains("<title>rspm replay: &lt;/script&gt;&lt;b&gt;x&lt;/b&gt;</title>"));
    assert_eq!(data(&html)["title"], "</script><b>x</b>");
    // The markup outside the three inlined scripts loads nothing: no src or href
    // attribute, no stylesheet import or url() (the browser test checks that the page
    // asks for nothing at all).
    let mut markup = String::new();
    let mut rest = html.as_str();
    while let Some(open) = rest.find("<script") {
        markup.push_str(&rest[..open]);
        rest = &rest[open + rest[open..].find("</script>").unwrap()..];
    }
    markup.push_str(rest);
    assert!(markup.len() < 10_000, "{} bytes of markup", markup.len());
    for needle in [
        "src=", "href=", "url(", "@import", "<link", "<iframe", "<img",
    ] {
        assert!(!markup.contains(needle), "{needle}");
    }
    // three.js's licence travels with it.
    assert!(html.contains("The MIT License") && html.contains("three.js authors"));
    // A 10 s run at 50 frames/s: under 1 MB, three.js (about 567 kB) included.
    assert!(html.len() < 1_000_000, "{} bytes", html.len());
}

// ---------- rspm replay, the command ----------

fn scratch(name: &str) -> PathBuf {
    common::scratch(&format!("replay-{name}"))
}

/// A run CSV as `rspm simulate` writes it.
fn csv(samples: &[Sample]) -> String {
    let mut text = format!("{}\n", rspm::report::CSV_HEADER);
    for s in samples {
        text.push_str(&s.t.to_string());
        for v in [&s.x_d, &s.x, &s.e, &s.xdot, &s.tau, &s.disturbance] {
            for c in v.iter() {
                text.push_str(&format!(",{c}"));
            }
        }
        text.push('\n');
    }
    text
}

fn run_csv(n: usize) -> String {
    csv(&(0..n).map(|k| sample(k as f64 * 1e-3)).collect::<Vec<_>>())
}

fn replay_of(input: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "replay",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    rspm(&args)
}

/// An error exit that names `needles` and leaves no file and no staging folder.
fn refused(o: &Output, out: &Path, needles: &[&str]) {
    let text = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{text}");
    assert!(!text.contains("panicked"), "{text}");
    for n in needles {
        assert!(text.contains(n), "`{n}` not in: {text}");
    }
    assert!(!out.exists(), "{} was written", out.display());
    let parent = out.parent().unwrap();
    let staging = std::fs::read_dir(parent)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with(".rspm-staging")
        })
        .count();
    assert_eq!(staging, 0, "a staging folder was left");
}

#[test]
fn a_run_folder_with_several_runs_is_refused_listing_them_and_picked_by_controller() {
    let dir = scratch("folder");
    let runs = dir.join("run");
    std::fs::create_dir_all(&runs).unwrap();
    for name in ["s-stbc", "s-smc-tde", "s-smc"] {
        std::fs::write(runs.join(format!("{name}.csv")), run_csv(300)).unwrap();
    }
    std::fs::write(runs.join("summary.csv"), "scenario,controller\n").unwrap();
    let out = dir.join("r.html");
    refused(
        &replay_of(&runs, &out, &[]),
        &out,
        &[
            "several runs; pick one with --controller NAME",
            "s-smc-tde.csv (--controller smc-tde)",
            "s-smc.csv (--controller smc)",
            "s-stbc.csv (--controller stbc)",
        ],
    );
    refused(
        &replay_of(&runs, &out, &["--controller", "ctc"]),
        &out,
        &["no run of `ctc`", "s-stbc.csv (--controller stbc)"],
    );
    let done = replay_of(&runs, &out, &["--controller", "smc-tde"]);
    assert!(done.status.success(), "{}", stderr(&done));
    let d = data(&std::fs::read_to_string(&out).unwrap());
    assert_eq!(d["title"], "s / smc-tde");
    assert!(d["source"].as_str().unwrap().ends_with("s-smc-tde.csv"));
    assert_eq!(d["samples"], 300);
    // A file's controller must agree with --controller.
    let other = dir.join("other.html");
    refused(
        &replay_of(&runs.join("s-smc.csv"), &other, &["--controller", "stbc"]),
        &other,
        &["is a run of `smc`, not of `stbc`"],
    );
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    refused(&replay_of(&empty, &other, &[]), &other, &["no run CSV"]);
}

#[test]
fn a_missing_or_malformed_csv_is_an_error_naming_the_file_line_and_column() {
    let dir = scratch("malformed");
    let out = dir.join("r.html");
    let good = run_csv(5);
    let lines: Vec<&str> = good.lines().collect();
    let edit = |line: usize, f: &dyn Fn(&str) -> String| -> String {
        let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        l[line - 1] = f(&l[line - 1]);
        l.join("\n") + "\n"
    };
    let field = |line: usize, column: usize, value: &str| {
        edit(line, &|l: &str| {
            let mut f: Vec<&str> = l.split(',').collect();
            f[column - 1] = value;
            f.join(",")
        })
    };
    let missing = dir.join("nothing.csv");
    refused(
        &replay_of(&missing, &out, &[]),
        &out,
        &["nothing.csv: cannot read"],
    );
    for (name, text, needles) in [
        (
            "number",
            field(3, 5, "0.1x"),
            vec!["bad.csv, line 3, column 5 (x_phi_rad): `0.1x` is not a number"],
        ),
        (
            "infinite",
            field(4, 14, "inf"),
            vec!["line 4, column 14 (tau1_nm): `inf` is not finite"],
        ),
        (
            "header",
            field(1, 2, "xd_phi_deg"),
            vec![
                "line 1, column 2 (xd_phi_rad): the header must be rspm's run CSV header",
                "found `xd_phi_deg`",
            ],
        ),
        (
            "short header",
            edit(1, &|l: &str| l.rsplit_once(',').unwrap().0.to_owned()),
            vec!["line 1, column 19 (d3_nm)", "found `(missing)`"],
        ),
        (
            "columns",
            edit(5, &|l: &str| format!("{l},1")),
            vec!["line 5: 20 columns, the header has 19"],
        ),
        (
            "time",
            field(4, 1, "0"),
            vec!["line 4, column 1 (t_s): t = 0 s is not after the previous sample's 0.001 s"],
        ),
        ("empty", String::new(), vec!["line 1: empty file"]),
        ("header only", format!("{}\n", lines[0]), vec!["no samples"]),
        (
            "long",
            format!("{}\n{}\n", lines[0], "1".repeat(10_000)),
            vec!["line 2: longer than 4096 bytes"],
        ),
    ] {
        let path = dir.join("bad.csv");
        std::fs::write(&path, &text).unwrap();
        let o = replay_of(&path, &out, &[]);
        assert!(stderr(&o).contains("bad.csv"), "{name}: {}", stderr(&o));
        refused(&o, &out, &needles);
    }
    let path = dir.join("bad.csv");
    std::fs::write(&path, b"t_s,\xff\n").unwrap();
    refused(
        &replay_of(&path, &out, &[]),
        &out,
        &["line 1: not UTF-8 text"],
    );
}

#[test]
fn a_pose_the_model_rejects_names_its_time_and_writes_nothing() {
    let dir = scratch("rejected");
    let mut samples: Vec<Sample> = (0..50).map(|k| sample(k as f64 * 0.02)).collect();
    samples[30].x = Vec3::new(35f64, 50.0, 30.0).map(f64::to_radians);
    let path = dir.join("run-stbc.csv");
    std::fs::write(&path, csv(&samples)).unwrap();
    let out = dir.join("r.html");
    refused(
        &replay_of(&path, &out, &[]),
        &out,
        &[
            "the model `ankle-3rcc` rejects the pose at t = 0.6 s",
            "unreachable by limb",
        ],
    );
    refused(
        &replay_of(&path, &out, &["--fps", "0"]),
        &out,
        &["`0` is not a rate from 1 to 1000 frames/s"],
    );
}

#[test]
fn the_command_draws_the_model_it_is_given() {
    let dir = scratch("model");
    let path = dir.join("table-ctc.csv");
    std::fs::write(&path, run_csv(1_000)).unwrap();
    for (model, name) in [
        (None, "ankle-3rcc"),
        (
            Some("tests/fixtures/geometry-change/ankle-3rcc-changed.toml"),
            "ankle-3rcc-changed",
        ),
    ] {
        let out = dir.join(format!("{name}.html"));
        let extra: Vec<&str> = model.map(|m| vec!["--model", m]).unwrap_or_default();
        let o = replay_of(&path, &out, &extra);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("table / ctc on {name}")),
            "{}",
            stderr(&o)
        );
        let d = data(&std::fs::read_to_string(&out).unwrap());
        assert_eq!(d["model"]["name"], name);
        assert_eq!(frames(&d).len(), 51);
    }
}

// ---------- rspm reproduce's replays ----------

#[test]
fn reproduce_replays_table_iv_and_table_v_case_3_from_the_runs_traces() {
    let plan = rspm::study::plan().unwrap();
    let runs: Vec<_> = replay::REPRODUCE_RUNS
        .iter()
        .map(|(s, k)| rspm::experiment::run(plan.scenario(s).unwrap(), *k).unwrap())
        .collect();
    let dir = scratch("reproduce");
    let mut out = rspm::output::Staged::new(&dir).unwrap();
    let md = replay::write_reproduce(&mut out, &plan, &runs).unwrap();
    out.commit().unwrap();
    assert!(md.starts_with("## Replays\n"));
    for (run, (scenario, kind)) in runs.iter().zip(replay::REPRODUCE_RUNS) {
        let file = format!("replays/{scenario}-{}.html", kind.name());
        assert!(
            md.contains(&format!("- [{scenario}, {}]({file}) (", kind.name())),
            "{md}"
        );
        let html = std::fs::read_to_string(dir.join(&file)).unwrap();
        let d = data(&html);
        assert_eq!(d["title"], format!("{scenario} / {}", kind.name()));
        // Every tick of a 10 s run is in the trace; the frames are every 20th and the last.
        assert_eq!(run.trace_stride, 1);
        assert_eq!(d["samples"], run.trace.len());
        let f = frames(&d);
        assert_eq!(f.len(), 501, "{file}");
        for (i, frame) in f.iter().enumerate() {
            let s = &run.trace[if i == 500 {
                run.trace.len() - 1
            } else {
                20 * i
            }];
            assert_eq!(frame[0], s.t);
            assert_eq!(&frame[1..4], s.x.as_slice());
        }
        eprintln!("{file}: {} bytes", html.len());
        assert!(html.len() < 1_000_000);
    }
    assert_eq!(md.matches("](replays/").count(), 13);
}
