//! The experiment suite: `rspm reproduce`'s code path ([`rsp_studies::reproduce::reproduce`]) on the
//! shipped plan with every run cut to a few ticks, and the report's markdown and figures
//! on a few computed runs. Truths: a run made again on its own (the suite's numbers must be
//! its, bit for bit), the paper's table, the files' own formats (JSON, CSV, PNG).

use std::collections::BTreeSet;
use std::path::Path;

use rsp_experiment::results;
use rsp_experiment::run::{self, Job, Precision, RunResult};
use rsp_experiment::scenario::{ControllerKind, Scenario};
use rsp_studies::plot;
use rsp_studies::reproduce;
use rsp_studies::reproduce::plan::{self, Plan, TABLE4};
use rsp_studies::reproduce::{figures, paper, tables};

/// Ticks every run of the cut plan makes.
const TICKS: usize = 30;

/// The shipped plan (Tables IV and V, robustness, every variant), every run cut to
/// [`TICKS`] control periods.
fn short_plan() -> Plan {
    let mut plan = plan::plan().unwrap();
    for (s, _) in &mut plan.jobs {
        s.settings.duration = TICKS as f64 * s.settings.period;
    }
    // The fault study for one controller and its first three cases (its runs are its own,
    // `faults.rs` checks the whole of it).
    plan.faults.controllers = vec![ControllerKind::Stbc];
    plan.faults.cases.truncate(3);
    plan
}

fn number(v: &serde_json::Value, field: &str) -> Option<f64> {
    v.get(field).and_then(serde_json::Value::as_f64)
}

/// Asserts results.json's `field` of `entry` is `value`. The file holds the shortest
/// representation that reads back exactly; serde_json's default parser (no
/// `float_roundtrip`) may land an ulp or two off it, so 4 ulps are allowed here
/// (summary.csv's figures are checked exactly).
fn same(entry: &serde_json::Value, field: &str, value: f64) {
    let read = number(entry, field).unwrap_or_else(|| panic!("no `{field}` in {entry}"));
    assert!(
        (read - value).abs() <= 4.0 * f64::EPSILON * value.abs(),
        "{field}: {read} in results.json, {value} in the run"
    );
}

/// A decoded figure: 8-bit RGB, row by row.
struct Image {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

/// The PNG at `path`, decoded (it must be 8-bit RGB).
fn png(path: &Path) -> Image {
    let fail =
        |e: &dyn std::fmt::Display| -> ! { panic!("{} does not decode: {e}", path.display()) };
    let file = std::fs::File::open(path).unwrap_or_else(|e| fail(&e));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap_or_else(|e| fail(&e));
    let mut rgb = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut rgb).unwrap_or_else(|e| fail(&e));
    assert_eq!(
        (frame.color_type, frame.bit_depth),
        (png::ColorType::Rgb, png::BitDepth::Eight),
        "{}",
        path.display()
    );
    rgb.truncate(frame.buffer_size());
    Image {
        width: frame.width,
        height: frame.height,
        rgb,
    }
}

/// How many pixels of `img` are exactly `color`.
fn pixels_of(img: &Image, color: plotters::style::RGBColor) -> usize {
    let c = [color.0, color.1, color.2];
    img.rgb.chunks_exact(3).filter(|p| *p == c).count()
}

#[test]
fn reproduce_writes_the_runs_it_made() {
    let plan = short_plan();
    let dir = rsp_test_support::scratch!("suite-reproduce");
    let done = reproduce::run(&plan, &dir, |_| {}).unwrap();
    let jobs = reproduce::jobs(&plan);
    assert_eq!(done.runs.len(), plan.runs());
    assert!(done.runs.iter().all(|r| r.precision == Precision::F64));
    assert_eq!(done.report, dir.join("report.md"));

    // results.json: one entry per job, in the plan's order, each with the run's figures.
    let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let entries = json.as_array().unwrap();
    assert_eq!(entries.len(), jobs.len());
    for ((entry, job), run) in entries.iter().zip(&jobs).zip(&done.runs) {
        let (scenario, kind) = (job.scenario, &job.controller);
        let name = &scenario.name;
        assert_eq!(entry["scenario"], name.as_str());
        assert_eq!(entry["controller"], kind.name());
        assert_eq!(
            (run.scenario.as_str(), run.controller),
            (name.as_str(), *kind)
        );
        let stable = entry["stable"].as_bool().unwrap();
        assert_eq!(stable, run.stable(), "{name} / {}", kind.name());
        assert_eq!(stable, entry["unstable_at_s"].is_null());
        assert_eq!(stable, entry["unstable_reason"].is_null());
        let m = run.metrics.unwrap();
        if stable {
            assert_eq!(entry["ticks"], TICKS);
        }
        assert_eq!(entry["ticks"], m.ticks);
        same(entry, "max_err_deg", m.max_err_deg);
        same(entry, "mean_err_deg", m.mean_err_deg);
        same(entry, "max_err_at_s", m.max_err_at_s);
        same(entry, "peak_tau_nm", m.peak_tau_nm);
        same(entry, "roughness_nm", m.roughness_nm);
        assert!(m.max_err_deg >= m.mean_err_deg && m.mean_err_deg >= 0.0);
        // The paper's figures beside ours exactly where the paper ran the case.
        match paper::table_iv(name, *kind) {
            Some((max, mean)) => {
                same(entry, "paper_max_err_deg", max);
                same(entry, "paper_mean_err_deg", mean);
            }
            None => assert!(entry.get("paper_max_err_deg").is_none()),
        }
    }
    // Every Table IV case the paper ran is in it once (11 of the 12: one it did not run).
    let with_paper = entries
        .iter()
        .filter(|e| e.get("paper_max_err_deg").is_some())
        .count();
    assert_eq!(with_paper, paper::TABLE_IV.len());

    // The suite's numbers are the runs', made again one at a time (bit for bit: seeded).
    for (scenario, kind) in [
        (plan.scenario("table4-upper").unwrap(), ControllerKind::Stbc),
        (
            plan.scenario("table5-case3").unwrap(),
            ControllerKind::StbcRlpm,
        ),
        (
            plan.scenario("table4-disturbance.pose-only").unwrap(),
            ControllerKind::SmcTde,
        ),
    ] {
        let alone = run::run(Job::new(scenario, kind)).unwrap();
        let ours = run::find(&done.runs, &scenario.name, kind).unwrap();
        assert_eq!(
            ours.metrics,
            alone.metrics,
            "{} / {}",
            scenario.name,
            kind.name()
        );
        assert_eq!(ours.outcome, alone.outcome);
    }

    // summary.csv: the header and one row per run, the same figures.
    let csv = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.first(), Some(&results::SUMMARY_HEADER));
    assert_eq!(lines.len(), 1 + jobs.len());
    let columns = results::SUMMARY_HEADER.split(',').count();
    for (line, run) in lines.iter().skip(1).zip(&done.runs) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), columns, "{line}");
        let m = run.metrics.unwrap();
        let figures = [m.max_err_deg, m.max_err_at_s, m.mean_err_deg, m.peak_tau_nm];
        for (cell, value) in cells[3..7].iter().zip(figures) {
            assert_eq!(cell.parse::<f64>().unwrap(), value, "{line}");
        }
        assert_eq!(cells[7].parse::<f64>().unwrap(), m.roughness_nm, "{line}");
    }

    // report.md: its sections in order, and every figure and replay it links written.
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    let mut at = 0;
    for heading in [
        "# rspm reproduce: Tables IV and V beside the paper's",
        "## Table IV, ours beside the paper's",
        "## The paper's claims, checked on these runs",
        "## The element-wise reading and the integral-action STBC",
        "## What the paper leaves open: a sensitivity study",
        "## The gains, and the curves that chose them",
        "## The ideal case",
        "## Robustness beyond Table IV",
        "## Table V: the ankle's resistance",
        "## Table IV on the single-precision controller model",
        "## Figures",
        "## Timing",
        "## Replays",
    ] {
        let found = md[at..]
            .find(&format!("{heading}\n"))
            .unwrap_or_else(|| panic!("report.md has no `{heading}` after byte {at}"));
        at += found + heading.len();
    }
    assert!(md.contains(&tables::table_iv_vs_paper(&done.runs, &TABLE4)));
    assert!(md.contains(&tables::table_iv_f32(&done.runs, &done.f32_runs, &TABLE4)));
    let linked: BTreeSet<String> = md
        .split("](")
        .skip(1)
        .filter_map(|rest| rest.split(')').next())
        .filter(|target| target.starts_with("figures/") || target.starts_with("replays/"))
        .map(str::to_owned)
        .collect();
    for target in &linked {
        assert!(
            dir.join(target).is_file(),
            "report.md links {target}, not written"
        );
    }
    // Every figure drawn is written and linked, decodes, has the size its panel count
    // gives, and is not blank.
    assert_eq!(done.figures.len(), 36, "the report's figures");
    for (file, caption) in &done.figures {
        let target = format!("figures/{file}");
        assert!(
            linked.contains(&target),
            "{target} ({caption}) not in report.md"
        );
        let img = png(&dir.join(&target));
        assert_eq!(img.width, 1100, "{file}");
        assert_eq!((img.height - 60) % 300, 0, "{file}: {}", img.height);
        let white = pixels_of(&img, plotters::style::WHITE);
        let total = (img.width * img.height) as usize;
        assert!(total - white > total / 50, "{file} is nearly blank");
    }
    let replays = linked.iter().filter(|t| t.starts_with("replays/")).count();
    assert_eq!(replays, rsp_studies::reproduce::REPLAYED.len());

    // The single-precision runs: every Table IV job once more, its model in f32, written
    // to results-f32.json and summary-f32.csv with its f64 run's figures beside it.
    let f32_jobs = reproduce::f32_jobs(&plan);
    assert_eq!(f32_jobs.len(), 3 * 6);
    assert_eq!(done.f32_runs.len(), f32_jobs.len());
    assert_eq!(reproduce::run_count(&plan), jobs.len() + f32_jobs.len());
    let text = std::fs::read_to_string(dir.join("results-f32.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let entries = json.as_array().unwrap();
    assert_eq!(entries.len(), f32_jobs.len());
    let mut differ = 0;
    for ((entry, job), run) in entries.iter().zip(&f32_jobs).zip(&done.f32_runs) {
        let (scenario, kind) = (job.scenario, &job.controller);
        assert_eq!(entry["scenario"], scenario.name.as_str());
        assert_eq!(entry["controller"], kind.name());
        assert_eq!(entry["controller_model_precision"], "f32");
        assert_eq!(run.precision, Precision::F32);
        assert!(TABLE4.contains(&scenario.name.as_str()));
        let m = run.metrics.unwrap();
        same(entry, "max_err_deg", m.max_err_deg);
        same(entry, "roughness_nm", m.roughness_nm);
        let double = run::find(&done.runs, &scenario.name, *kind)
            .unwrap()
            .metrics
            .unwrap();
        same(entry, "f64_max_err_deg", double.max_err_deg);
        same(entry, "f64_roughness_nm", double.roughness_nm);
        same(
            entry,
            "max_err_rel_diff",
            m.max_err_deg / double.max_err_deg - 1.0,
        );
        differ += usize::from(m != double);
    }
    // The f32 model is another model: its runs are not the f64 runs' bits.
    assert!(differ > 0, "every f32 run equals its f64 run");
    // Made again on its own, an f32 run is the suite's, bit for bit.
    let s = plan.scenario("table4-lower").unwrap();
    let alone = run::run(Job::new(s, ControllerKind::SmcTde).in_precision(Precision::F32)).unwrap();
    let index = f32_jobs
        .iter()
        .position(|j| j.scenario.name == s.name && j.controller == ControllerKind::SmcTde)
        .unwrap();
    assert_eq!(done.f32_runs[index].metrics, alone.metrics);
    assert_eq!(done.f32_runs[index].outcome, alone.outcome);
    // The report's f32 table: one row per f32 run, each cell the runs' figure as printed.
    let table = tables::table_iv_f32(&done.runs, &done.f32_runs, &TABLE4);
    let rows = well_formed(&table);
    assert_eq!(rows.len(), done.f32_runs.len());
    for (row, single) in rows.iter().zip(&done.f32_runs) {
        assert_eq!(
            (row[0], row[1]),
            (single.scenario.as_str(), single.controller.name())
        );
        let double = run::find(&done.runs, &single.scenario, single.controller).unwrap();
        match (double.stable_metrics(), single.stable_metrics()) {
            (Some(b), Some(a)) => {
                assert_eq!(row[2], format!("{:.6}", b.max_err_deg));
                assert_eq!(row[3], format!("{:.6}", a.max_err_deg));
                let d: f64 = row[4].trim_end_matches(" %").parse().unwrap();
                let want = 100.0 * (a.max_err_deg / b.max_err_deg - 1.0);
                assert!((d - want).abs() <= 5e-3 * want.abs() + 1e-300, "{row:?}");
                assert_eq!(row[5], format!("{:.6}", b.roughness_nm));
                assert_eq!(row[6], format!("{:.6}", a.roughness_nm));
            }
            _ => assert!(row[2].starts_with("unstable") || row[3].starts_with("unstable")),
        }
    }
    let csv = std::fs::read_to_string(dir.join("summary-f32.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + f32_jobs.len());
    assert_eq!(
        csv,
        results::summary_csv(&done.f32_runs.iter().collect::<Vec<_>>())
    );
}

/// `table4-upper` with the paper's four controllers, [`TICKS`] ticks each.
fn four_runs() -> (Scenario, Vec<RunResult>) {
    let mut s = plan::shipped("table4-upper").unwrap();
    s.settings.duration = TICKS as f64 * s.settings.period;
    let runs = ControllerKind::ALL
        .iter()
        .map(|k| run::run(Job::new(&s, *k)).unwrap())
        .collect();
    (s, runs)
}

/// The cells of a markdown table's row (`| a | b |` gives `["a", "b"]`).
fn cells(row: &str) -> Vec<&str> {
    let inner = row
        .strip_prefix('|')
        .and_then(|r| r.strip_suffix('|'))
        .unwrap_or_else(|| panic!("not a table row: {row}"));
    // `\|` is an escaped bar inside a cell.
    let mut out = Vec::new();
    let mut start = 0;
    let bytes = inner.as_bytes();
    for (i, b) in bytes.iter().enumerate() {
        if *b == b'|' && (i == 0 || bytes[i - 1] != b'\\') {
            out.push(inner[start..i].trim());
            start = i + 1;
        }
    }
    out.push(inner[start..].trim());
    out
}

/// Asserts `table` is a well-formed markdown table (a header, its separator, rows with as
/// many cells as the header) and returns its rows' cells.
fn well_formed(table: &str) -> Vec<Vec<&str>> {
    let lines: Vec<&str> = table.lines().collect();
    assert!(lines.len() >= 3, "{table}");
    let header = cells(lines[0]);
    let separator = cells(lines[1]);
    assert_eq!(separator.len(), header.len(), "{table}");
    assert!(separator.iter().all(|c| c.trim_end_matches(':') == "---"));
    lines[2..]
        .iter()
        .map(|l| {
            let row = cells(l);
            assert_eq!(row.len(), header.len(), "{l}");
            row
        })
        .collect()
}

#[test]
fn the_markdown_tables_hold_the_runs_numbers() {
    let (s, runs) = four_runs();
    let kinds = ControllerKind::ALL;
    let table = tables::table_of(&runs, &[s.name.as_str()], &kinds);
    let rows = well_formed(&table);
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0][0], "table4-upper");
    for (cell, run) in rows[0][1..].iter().zip(&runs) {
        let m = run.metrics.unwrap();
        let figures: Vec<f64> = cell.split(" / ").map(|v| v.parse().unwrap()).collect();
        // Each printed figure is the run's, rounded as printed.
        let printed = [m.max_err_deg, m.mean_err_deg, m.peak_tau_nm, m.roughness_nm];
        let digits = [4, 4, 3, 4];
        assert_eq!(figures.len(), 4, "{cell}");
        for ((shown, value), d) in figures.iter().zip(printed).zip(digits) {
            assert!(
                (shown - value).abs() <= 0.5 * 10f64.powi(-d) * (1.0 + 1e-9),
                "{cell}: {value}"
            );
        }
        assert!(m.max_err_deg > 0.0);
    }

    // Beside the paper's: one row per controller, the paper's figures as the paper prints
    // them, and the ratios ours/paper of the printed runs.
    let table = tables::table_iv_vs_paper(&runs, &[s.name.as_str()]);
    let rows = well_formed(&table);
    assert_eq!(rows.len(), kinds.len());
    for ((row, run), kind) in rows.iter().zip(&runs).zip(kinds) {
        assert_eq!(row[1], kind.name());
        let m = run.metrics.unwrap();
        assert_eq!(
            row[2],
            format!("{:.4} / {:.4}", m.max_err_deg, m.mean_err_deg)
        );
        let (max, mean) = paper::table_iv("table4-upper", kind).unwrap();
        assert_eq!(row[3], format!("{max} / {mean}"));
        assert_eq!(row[4], format!("{:.3}", m.max_err_deg / max));
        assert_eq!(row[5], format!("{:.3}", m.mean_err_deg / mean));
    }

    // A run that went unstable says so, with its time, in place of figures.
    let mut unstable = runs[0].clone();
    unstable.outcome = rsp_sim::Outcome::Unstable {
        tick: 12,
        t: 0.012,
        reason: rsp_sim::Instability::Plant(rsp_runtime::ModelError::NonFiniteOutput {
            output: "state",
        }),
    };
    let table = tables::table_of(&[unstable], &["table4-upper"], &[ControllerKind::Stbc]);
    assert_eq!(well_formed(&table)[0][1], "unstable at 0.012 s");
}

#[test]
fn a_figure_is_a_png_of_its_size_with_every_curve_drawn() {
    let (_, runs) = four_runs();
    let refs: Vec<&RunResult> = runs.iter().collect();
    let dir = rsp_test_support::scratch!("suite-figures");
    // One panel, then the torques' one panel per controller.
    let cases = [
        ("error-norm.png", vec![figures::error_norms(&refs)]),
        ("torques.png", figures::torques(&refs)),
    ];
    for (file, panels) in cases {
        let path = dir.join(file);
        plot::draw(&path, "a test figure", &panels).unwrap();
        let img = png(&path);
        assert_eq!(
            (img.width, img.height),
            (1100, 60 + 300 * panels.len() as u32),
            "{file}"
        );
        // Every series' colour is on the canvas (its curve and its legend entry), and
        // the canvas is more than its white background.
        for panel in &panels {
            for series in &panel.series {
                assert!(
                    pixels_of(&img, series.color) > 40,
                    "{file}: no curve of {} ({:?})",
                    series.label,
                    series.color
                );
            }
        }
        let white = pixels_of(&img, plotters::style::WHITE);
        assert!(white < (img.width * img.height) as usize);
    }
    // The error-norm figure's curves are the runs': one per controller, in its colour.
    let panel = figures::error_norms(&refs);
    assert_eq!(panel.series.len(), runs.len());
    for (series, run) in panel.series.iter().zip(&runs) {
        assert_eq!(series.color, plot::controller_color(run.controller));
        let last = run.trace.last().unwrap();
        let drawn = series.points.last().unwrap();
        assert_eq!(*drawn, (last.t, last.e.norm().to_degrees()));
    }
}
