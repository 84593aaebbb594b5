//! The validation's report and its JSON: every number from the study's runs.

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::ankle::{self, AnkleCase};
use super::{
    ANKLE_FIGURE, Case, Inputs, NOISE_LEVELS, QUANTUM_DEG, TRACKING, Validation, noisiest,
};

/// The largest of a joint triple.
fn top(v: &[f64; 3]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

/// A noise level in percent, as the tables write it.
fn percent(noise: f64) -> String {
    format!("{} %", 100.0 * noise)
}

/// `case`'s base parameters, in the order of their leads: formula, unit, true, nominal,
/// estimate, σ, consistent.
fn base_rows(case: &Case) -> Vec<(String, &'static str, [f64; 5])> {
    case.identification
        .rows()
        .into_iter()
        .map(|r| {
            let truth = case.truth[r.index];
            (
                r.formula,
                r.unit,
                [truth, r.nominal, r.estimate, r.sigma, r.consistent],
            )
        })
        .collect()
}

/// `report.md` of `v`, the study of `inputs`.
pub fn markdown(v: &Validation, inputs: &Inputs) -> String {
    let mut md = String::new();
    let plants: Vec<&str> = noisiest(&v.cases)
        .iter()
        .map(|c| c.plant.as_str())
        .collect();
    let _ = writeln!(md, "# Identification against a truth the fit never sees\n");
    let _ = writeln!(
        md,
        "The real robot is `{}` (docs/identification.md). It tracks the designed excitation \
         `excite.toml` and the held-out motion `held-out.toml` under CTC believing the nominal \
         model, on each plant ({}). On rsp-sim the uniform measurement noise is {} of each \
         signal's peak and, wherever there is noise, the measured task-space angles are \
         quantised to {:.4}° (a 16-bit count per turn); another plant's levels are its \
         manifest's. Each log holds what the controller measured and the torques it sent; \
         the true state never enters the fit.\n",
        inputs.dir.join("robot.toml").display(),
        plants.join(", "),
        NOISE_LEVELS
            .iter()
            .map(|n| percent(*n))
            .collect::<Vec<_>>()
            .join(", "),
        QUANTUM_DEG
    );
    let _ = writeln!(md, "## Identification, by noise level and plant\n");
    let _ = writeln!(
        md,
        "The worst base parameter's error is relative to the largest true base parameter; in \
         σ, relative to its own standard error. The held-out torque NRMSE is the largest of \
         the three joints'.\n"
    );
    let _ = writeln!(
        md,
        "| plant | noise | samples fitted | condition number | worst base error | worst error in σ | held-out NRMSE: nominal | identified | true |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for c in &v.cases {
        let e = &c.identification.estimate;
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.1} | {:.2e} | {:.1} | {:.3e} | {:.3e} | {:.3e} |",
            c.plant,
            percent(c.noise),
            e.samples,
            e.condition,
            c.worst_error(),
            c.worst_in_sigma(),
            top(&c.held_out[0]),
            top(&c.held_out[1]),
            top(&c.held_out[2]),
        );
    }
    for c in noisiest(&v.cases) {
        let _ = writeln!(
            md,
            "\n## True against identified base parameters: {}, noise {}\n",
            c.plant,
            percent(c.noise)
        );
        let _ = writeln!(
            md,
            "| base parameter | unit | true | nominal | estimate ± σ | consistent set |\n| --- | --- | --- | --- | --- | --- |"
        );
        for (formula, unit, [t, n, e, s, k]) in base_rows(c) {
            let _ = writeln!(
                md,
                "| {formula} | {unit} | {t:.5e} | {n:.5e} | {e:.5e} ± {s:.1e} | {k:.5e} |"
            );
        }
    }
    let _ = writeln!(
        md,
        "\n## Table IV's upper-bound motion on the real robot\n\n\
         `scenarios/table4-upper.toml`'s motion, noise and gains, its plant the real robot; the \
         controllers believe each model in turn (no scales: the model error is the real \
         robot's own). Max / mean |e_x| [deg].\n"
    );
    let names: Vec<&str> = TRACKING.iter().map(|k| k.name()).collect();
    let _ = writeln!(
        md,
        "| the controllers believe | {} |\n| --- |{}",
        names.join(" | "),
        " --- |".repeat(names.len())
    );
    let mut believed: Vec<&str> = Vec::new();
    for t in &v.tracking {
        if !believed.contains(&t.believed.as_str()) {
            believed.push(&t.believed);
        }
    }
    for b in believed {
        let cells: Vec<String> = names
            .iter()
            .map(|k| {
                v.tracking
                    .iter()
                    .find(|t| t.believed == b && t.controller == *k)
                    .map_or("–".into(), |t| match (t.max_err_deg, t.mean_err_deg) {
                        (Some(max), Some(mean)) => format!("{max:.3} / {mean:.3}"),
                        _ => "unstable".into(),
                    })
            })
            .collect();
        let _ = writeln!(md, "| {b} | {} |", cells.join(" | "));
    }
    ankle_section(&mut md, &v.ankle);
    md
}

/// The patient's ankle: the clinician's summary, the fits beside the truth, the figure.
fn ankle_section(md: &mut String, cases: &[AnkleCase]) {
    let _ = writeln!(
        md,
        "\n## The patient's ankle, from the momentum observer\n\n\
         Table V's four cases: the same simulated ankle, the controllers' LPM different in \
         each. {} runs the passive exercise (the theta sine, 25° at 0.2 Hz); the observer's \
         estimate of the external torque, mapped back to the platform's moment, is the \
         ankle's resistance, and the LPM (docs/model.md §7) is fitted to it by least \
         squares over the whole periods after the exercise's start. The same fit of the plant's true \
         resistance shows what the LPM's two lines can hold of the ankle (its blend, \
         damping and hysteresis they cannot).\n",
        ankle::CONTROLLER.name()
    );
    let _ = writeln!(
        md,
        "**For the clinician** (from the observer, case by case): dorsiflexion and \
         plantarflexion stiffness [N·m/deg], the resistance at neutral [N·m], and the energy \
         the ankle absorbs per cycle [J].\n"
    );
    let _ = writeln!(
        md,
        "| case | dorsiflexion | plantarflexion | at neutral | per cycle |\n| --- | --- | --- | --- | --- |"
    );
    for c in cases {
        let e = &c.estimated;
        let _ = writeln!(
            md,
            "| {} | {:.3} N·m/deg | {:.3} N·m/deg | {:.2} N·m | {:.3} J |",
            c.case, e.k_df_nm_per_deg, e.k_pf_nm_per_deg, e.f_r0_nm, c.loop_area_j[0]
        );
    }
    let _ = writeln!(
        md,
        "\n| case | the controllers' LPM (F_r0, K_df, K_pf) | the simulated ankle's spring | LPM of the true resistance | LPM of the observer's estimate | estimate's RMS error | loop area: estimate / true |\n\
         | --- | --- | --- | --- | --- | --- | --- |"
    );
    let triple = |v: [f64; 3]| format!("{:.2}, {:.3}, {:.3}", v[0], v[1], v[2]);
    let fit = |f: &ankle::Fit| triple([f.f_r0_nm, f.k_df_nm_per_deg, f.k_pf_nm_per_deg]);
    for c in cases {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} (RMS residual {:.3}) | {} (RMS residual {:.3}) | {:.3} N·m | {:.3} / {:.3} J |",
            c.case,
            triple(c.believed),
            triple(c.ankle),
            fit(&c.true_fit),
            c.true_fit.rms_residual_nm,
            fit(&c.estimated),
            c.estimated.rms_residual_nm,
            c.estimate_rms_error_nm,
            c.loop_area_j[0],
            c.loop_area_j[1],
        );
    }
    let _ = writeln!(md, "\n![The ankle's torque-angle loops]({ANKLE_FIGURE})");
}

/// The study's numbers as one JSON object.
pub fn json(v: &Validation) -> Value {
    json!({
        "cases": v.cases.iter().map(|c| {
            let e = &c.identification.estimate;
            json!({
                "plant": c.plant,
                "noise": c.noise,
                "quantum_deg": c.quantum_deg,
                "samples": e.samples,
                "condition": e.condition,
                "worst_error": c.worst_error(),
                "worst_in_sigma": c.worst_in_sigma(),
                "held_out_nrmse": {
                    "nominal": c.held_out[0],
                    "identified": c.held_out[1],
                    "true": c.held_out[2],
                },
                "base_parameters": base_rows(c).into_iter().map(|(formula, unit, [t, n, e, s, k])| json!({
                    "formula": formula, "units": unit, "true": t, "nominal": n,
                    "estimate": e, "sigma": s, "consistent": k,
                })).collect::<Vec<_>>(),
            })
        }).collect::<Vec<_>>(),
        "tracking": v.tracking,
        "ankle": v.ankle,
    })
}
