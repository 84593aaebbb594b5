//! The paper's published figures (docs/model.md §10) and its claims, checked on our runs.
//!
//! The numbers here are the paper's (Ahmadi et al., Robotica 2024, Table IV and Section 8),
//! printed beside ours; nothing of ours is written here. Each claim is a function of the
//! runs that returns whether it holds and the numbers it was judged on.

use rsp_experiment::run::RunResult;
pub use rsp_experiment::run::find;
use rsp_experiment::scenario::ControllerKind;

/// The paper's Table IV: `(scenario, controller, max |e_x| [deg], mean |e_x| [deg])` for
/// every cell it has (SMC + TDE was not run under disturbance).
pub const TABLE_IV: [(&str, ControllerKind, f64, f64); 11] = [
    ("table4-upper", ControllerKind::Ctc, 0.845, 0.324),
    ("table4-upper", ControllerKind::Smc, 0.736, 0.304),
    ("table4-upper", ControllerKind::SmcTde, 0.863, 0.406),
    ("table4-upper", ControllerKind::Stbc, 0.558, 0.209),
    ("table4-lower", ControllerKind::Ctc, 0.445, 0.273),
    ("table4-lower", ControllerKind::Smc, 0.3942, 0.228),
    ("table4-lower", ControllerKind::SmcTde, 0.446, 0.293),
    ("table4-lower", ControllerKind::Stbc, 0.371, 0.271),
    ("table4-disturbance", ControllerKind::Ctc, 2.166, 0.963),
    ("table4-disturbance", ControllerKind::Smc, 1.92, 0.862),
    ("table4-disturbance", ControllerKind::Stbc, 1.261, 0.605),
];

/// The paper's `(max, mean)` |e_x| [deg] for a Table IV cell, if it has one.
pub fn table_iv(scenario: &str, controller: ControllerKind) -> Option<(f64, f64)> {
    TABLE_IV
        .iter()
        .find(|(s, k, ..)| *s == scenario && *k == controller)
        .map(|&(_, _, max, mean)| (max, mean))
}

/// The paper's claimed reductions of the PC's max |e_x| (Section 8):
/// `(scenario, against, fraction below)`.
pub const REDUCTIONS: [(&str, ControllerKind, f64); 4] = [
    ("table4-upper", ControllerKind::Ctc, 0.34),
    ("table4-upper", ControllerKind::Smc, 0.12),
    ("table4-disturbance", ControllerKind::Ctc, 0.42),
    ("table4-disturbance", ControllerKind::Smc, 0.12),
];

/// What "alike" means for the ideal-case claim: every controller's max |e_x| within this
/// spread [deg] (a hundredth of a degree, below what the paper's figures resolve).
pub const ALIKE_SPREAD_DEG: f64 = 0.01;

/// The paper's bound on the RLPM's max |e_x| in Table V's cases 3 and 4 [deg].
pub const RLPM_BOUND_DEG: f64 = 0.6;

/// What "follows" means for the observer claim: RMS error at most this fraction of the
/// residual's peak.
pub const OBSERVER_FOLLOWS: f64 = 0.1;

/// A claim checked on our runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// The claim in the paper's words, made concrete.
    pub claim: String,
    /// Whether our runs bear it out; `None` where a run it needs is missing or unstable.
    pub holds: Option<bool>,
    /// The numbers it was judged on.
    pub evidence: String,
}

impl Verdict {
    /// "holds", "does not hold" or "cannot be judged".
    pub fn word(&self) -> &'static str {
        match self.holds {
            Some(true) => "holds",
            Some(false) => "does not hold",
            None => "cannot be judged",
        }
    }
}

fn max_err_at(runs: &[RunResult], scenario: &str, k: ControllerKind) -> Option<f64> {
    find(runs, scenario, k)
        .and_then(RunResult::stable_metrics)
        .map(|m| m.max_err_at_s)
}

fn max_err(runs: &[RunResult], scenario: &str, k: ControllerKind) -> Option<f64> {
    find(runs, scenario, k)
        .and_then(RunResult::stable_metrics)
        .map(|m| m.max_err_deg)
}

/// The claimed reductions, on our runs: holds if the STBC's max |e_x| is at least the
/// claimed fraction below the other's.
pub fn reductions(runs: &[RunResult]) -> Vec<Verdict> {
    REDUCTIONS
        .iter()
        .map(|&(scenario, other, claimed)| {
            let claim = format!(
                "{scenario}: the PC's max |e_x| is {:.0} % below {}'s (read: at least that much below)",
                100.0 * claimed,
                other.name()
            );
            match (
                max_err(runs, scenario, ControllerKind::Stbc),
                max_err(runs, scenario, other),
            ) {
                (Some(pc), Some(o)) => {
                    let below = 1.0 - pc / o;
                    Verdict {
                        claim,
                        holds: Some(below >= claimed),
                        evidence: format!(
                            "ours: stbc {pc:.4}° against {} {o:.4}°, {:.0} % {} (the paper: {:.0} % below)",
                            other.name(),
                            100.0 * below.abs(),
                            if below >= 0.0 { "below" } else { "above" },
                            100.0 * claimed
                        ),
                    }
                }
                _ => Verdict {
                    claim,
                    holds: None,
                    evidence: "a run is missing or unstable".into(),
                },
            }
        })
        .collect()
}

/// In the ideal case the controllers perform alike.
pub fn ideal_alike(runs: &[RunResult], scenario: &str) -> Verdict {
    let errs: Vec<(ControllerKind, Option<f64>)> = ControllerKind::ALL
        .iter()
        .map(|k| (*k, max_err(runs, scenario, *k)))
        .collect();
    let claim = format!(
        "{scenario}: in the ideal case all controllers perform alike (max |e_x| within {ALIKE_SPREAD_DEG}°)"
    );
    let values: Option<Vec<f64>> = errs.iter().map(|(_, e)| *e).collect();
    match values {
        Some(v) if !v.is_empty() => {
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), e| {
                    (a.min(*e), b.max(*e))
                });
            Verdict {
                claim,
                holds: Some(hi - lo <= ALIKE_SPREAD_DEG),
                evidence: format!(
                    "max |e_x| {}: spread {:.4}°",
                    errs.iter()
                        .map(|(k, e)| format!(
                            "{} {:.4}° (at t = {:.3} s)",
                            k.name(),
                            e.unwrap_or(f64::NAN),
                            max_err_at(runs, scenario, *k).unwrap_or(f64::NAN)
                        ))
                        .collect::<Vec<_>>()
                        .join(", "),
                    hi - lo
                ),
            }
        }
        _ => Verdict {
            claim,
            holds: None,
            evidence: "a run is missing or unstable".into(),
        },
    }
}

/// SMC + TDE's torques are the most oscillatory: its roughness is the largest of the
/// four controllers' in `scenario`.
pub fn tde_roughest(runs: &[RunResult], scenario: &str, setting: &str) -> Verdict {
    let claim = format!(
        "{scenario}{setting}: SMC + TDE's torques are the most oscillatory (largest torque roughness of the four)"
    );
    let rough = |k| {
        find(runs, scenario, k)
            .and_then(|r| r.metrics.as_ref())
            .map(|m| m.roughness_nm)
    };
    let others: Vec<(ControllerKind, Option<f64>)> = [
        ControllerKind::Stbc,
        ControllerKind::Ctc,
        ControllerKind::Smc,
    ]
    .iter()
    .map(|k| (*k, rough(*k)))
    .collect();
    match (
        rough(ControllerKind::SmcTde),
        others.iter().map(|(_, r)| *r).collect::<Option<Vec<f64>>>(),
    ) {
        (Some(tde), Some(v)) => {
            let next = v.iter().copied().fold(0.0, f64::max);
            Verdict {
                claim,
                holds: Some(tde > next),
                evidence: format!(
                    "roughness smc-tde {tde:.4} N·m against {} ({:.1}× the roughest of the others)",
                    others
                        .iter()
                        .map(|(k, r)| format!("{} {:.4}", k.name(), r.unwrap_or(f64::NAN)))
                        .collect::<Vec<_>>()
                        .join(", "),
                    tde / next
                ),
            }
        }
        _ => Verdict {
            claim,
            holds: None,
            evidence: "a run is missing or completed no tick".into(),
        },
    }
}

/// Table V's claims on our runs, for the four cases in order.
pub fn table_v(runs: &[RunResult], cases: &[&str]) -> Vec<Verdict> {
    let run = |case: &str, k| find(runs, case, k);
    let mut v = Vec::new();
    let describe = |r: Option<&RunResult>| match r {
        Some(r) => match (r.unstable_at(), &r.metrics) {
            (None, Some(m)) => format!(
                "stable, max |e_x| {:.4}°, peak |tau| {:.2} N·m, roughness {:.4} N·m",
                m.max_err_deg, m.peak_tau_nm, m.roughness_nm
            ),
            (Some(t), _) => format!("unstable at {t:.3} s"),
            (None, None) => "no tick".into(),
        },
        None => "not run".into(),
    };
    // The LPM's and the RLPM's max |e_x| in a case, and both runs in words.
    let pair = |case: &str| {
        let errs = max_err(runs, case, ControllerKind::StbcLpm).zip(max_err(
            runs,
            case,
            ControllerKind::StbcRlpm,
        ));
        let words = format!(
            "stbc+lpm {}; stbc+rlpm {}",
            describe(run(case, ControllerKind::StbcLpm)),
            describe(run(case, ControllerKind::StbcRlpm))
        );
        (errs, words)
    };
    if let [c1, c2, c3, c4] = cases {
        let (errs, evidence) = pair(c1);
        v.push(Verdict {
            claim: format!(
                "{c1}: the LPM and the RLPM perform alike (max |e_x| within a factor 2)"
            ),
            holds: errs.map(|(a, b)| a.max(b) <= 2.0 * a.min(b)),
            evidence,
        });
        let (errs, evidence) = pair(c2);
        v.push(Verdict {
            claim: format!(
                "{c2}: the LPM alone stays stable with a non-negligible error (more than twice the RLPM's)"
            ),
            holds: errs.map(|(a, b)| a > 2.0 * b),
            evidence,
        });
        for c in [c3, c4] {
            let lpm = run(c, ControllerKind::StbcLpm);
            v.push(Verdict {
                claim: format!("{c}: the LPM alone is unstable"),
                holds: lpm.map(|r| !r.stable()),
                evidence: format!("stbc+lpm {}", describe(lpm)),
            });
            let rlpm = max_err(runs, c, ControllerKind::StbcRlpm);
            v.push(Verdict {
                claim: format!("{c}: with the RLPM the max |e_x| stays below {RLPM_BOUND_DEG}°"),
                holds: rlpm.map(|e| e < RLPM_BOUND_DEG),
                evidence: format!("stbc+rlpm {}", describe(run(c, ControllerKind::StbcRlpm))),
            });
        }
    }
    for c in cases {
        let tracking = run(c, ControllerKind::StbcRlpm).and_then(|r| r.observer);
        v.push(Verdict {
            claim: format!(
                "{c}: the observer's estimate follows the actual resistance (RMS error ≤ {:.0} % of the residual's peak after 1 s)",
                100.0 * OBSERVER_FOLLOWS
            ),
            holds: tracking.map(|t| t.rms_nm <= OBSERVER_FOLLOWS * t.peak_residual_nm),
            evidence: tracking.map_or("no observer run".into(), |t| {
                format!(
                    "RMS {:.4} N·m of a {:.3} N·m peak ({:.1} %)",
                    t.rms_nm,
                    t.peak_residual_nm,
                    100.0 * t.rms_nm / t.peak_residual_nm
                )
            }),
        });
    }
    v
}

/// A markdown list of verdicts.
pub fn verdicts_md(verdicts: &[Verdict]) -> String {
    verdicts
        .iter()
        .map(|v| format!("- {} — **{}**: {}.\n", v.claim, v.word(), v.evidence))
        .collect()
}

/// Runs ordered by max |e_x|, unstable ones last.
pub(super) fn ranking(runs: &[Option<&RunResult>]) -> Vec<ControllerKind> {
    let mut ranked: Vec<(ControllerKind, f64)> = runs
        .iter()
        .flatten()
        .map(|r| {
            let e = r.stable_metrics().map_or(f64::INFINITY, |m| m.max_err_deg);
            (r.controller, e)
        })
        .collect();
    ranked.sort_by(|a, b| a.1.total_cmp(&b.1));
    ranked.into_iter().map(|(k, _)| k).collect()
}
/// The paper's ranking by max |e_x| of the controllers it ran in `scenario`.
pub(super) fn paper_ranking(scenario: &str) -> Vec<ControllerKind> {
    let mut cells: Vec<(ControllerKind, f64)> = TABLE_IV
        .iter()
        .filter(|(s, ..)| *s == scenario)
        .map(|&(_, k, max, _)| (k, max))
        .collect();
    cells.sort_by(|a, b| a.1.total_cmp(&b.1));
    cells.into_iter().map(|(k, _)| k).collect()
}
/// The paper's Table IV claims (Section 8) checked on the runs: the reductions, the ideal
/// case, and TDE's oscillatory torques as measured and with only x measured.
pub fn table_iv_claims(runs: &[RunResult]) -> Vec<Verdict> {
    use crate::reproduce::plan::{IDEAL, TABLE4};
    let mut claims = reductions(runs);
    claims.push(ideal_alike(runs, IDEAL));
    for s in TABLE4 {
        claims.push(tde_roughest(runs, s, ""));
    }
    for s in TABLE4 {
        claims.push(tde_roughest(
            runs,
            &format!("{s}.pose-only"),
            " (only x measured)",
        ));
    }
    claims
}
/// Verdicts as plain text for the terminal.
pub fn verdicts_text(verdicts: &[Verdict]) -> String {
    verdicts
        .iter()
        .map(|v| format!("  {}: {} ({})\n", v.word(), v.claim, v.evidence))
        .collect()
}
