//! The replay page's data, without a browser
//! (`rspm/tests/it/replay_browser.rs` opens the page in one): frames are the run's own samples at
//! the display rate, the drawn geometry is the model's inverse kinematics, memory and size
//! stay bounded, `rspm reproduce`'s replays come from the runs' traces, and every bad
//! input is an error that names the file, line, column or time.

use rsp_test_support as common;
use rsp_test_support::replay_page::{data, f32s, f64s, frames, sample};

use approx::assert_relative_eq;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rsp_experiment::run::{self, Job};
use rsp_model::{ModelParams, model_file, numeric};
use rsp_runtime::Vec3;
use rsp_sim::Sample;
use rsp_studies::replay::{self, MAX_FRAMES, MAX_HISTORY, Meta};

fn default_params() -> ModelParams {
    model_file::load(common::root().join("models/ankle-3rcc.toml")).unwrap()
}

fn meta() -> Meta {
    Meta {
        title: "test / stbc".into(),
        source: "rsp-studies/tests/it/replay.rs".into(),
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
fn the_recorder_says_the_display_rate_it_lowered_to() {
    // 1,100 s at 100 Hz asked for at 30 frames/s: 33,001 frames, 16,501 at 15, and at
    // 7.5 they fit (8,251); the rate is exactly the one asked for, halved twice.
    let mut rec = replay::Recorder::new(30.0);
    for k in 0..110_001 {
        rec.push(&sample(k as f64 * 0.01)).unwrap();
        // Up to 499.99 s, 15,000 frames at 30 frames/s; at 500 s, one too many.
        match k {
            49_999 => assert_eq!(rec.fps(), 30.0),
            50_000 => assert_eq!(rec.fps(), 15.0),
            _ => {}
        }
    }
    assert_eq!(rec.fps(), 7.5);
    let d = data(&replay::html_of(&default_params(), rec, &meta()).unwrap());
    assert_eq!(d["fps"], 7.5);
    assert_eq!(frames(&d).len(), 8_251);
    // A run that fits keeps its rate.
    let mut short = replay::Recorder::new(30.0);
    for k in 0..1_000 {
        short.push(&sample(k as f64 * 0.01)).unwrap();
    }
    assert_eq!(short.fps(), 30.0);
}

#[test]
fn a_pose_the_model_rejects_is_an_error_naming_its_time() {
    let mut samples: Vec<Sample> = (0..100).map(|k| sample(k as f64 * 0.02)).collect();
    // docs/model.md's unreachable pose (phi, theta, psi) = (35°, 50°, 30°).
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

#[test]
fn reproduce_replays_table_iv_and_table_v_case_3_from_the_runs_traces() {
    let plan = rsp_studies::reproduce::plan::plan().unwrap();
    let runs: Vec<_> = rsp_studies::reproduce::REPLAYED
        .iter()
        .map(|(s, k)| run::run(Job::new(plan.scenario(s).unwrap(), *k)).unwrap())
        .collect();
    let dir = rsp_test_support::scratch!("replay-reproduce");
    let mut out =
        rsp_experiment::output::Staged::new(&dir, &rsp_experiment::output::Inputs::none()).unwrap();
    let md = rsp_studies::reproduce::write_replays(&mut out, &plan, &runs).unwrap();
    out.commit().unwrap();
    assert!(md.starts_with("## Replays\n"));
    for (run, (scenario, kind)) in runs.iter().zip(rsp_studies::reproduce::REPLAYED) {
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
