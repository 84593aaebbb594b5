//! What `rspm reproduce` runs: the shipped scenarios (Tables IV and V, the ideal case, the
//! robustness runs), the sensitivity rows for what the paper leaves open (docs/model.md §8, §9),
//! and the gain curves that chose the project's gains. Each variant is a shipped
//! scenario with its file edited and validated again, named `<scenario>.<variant>`.

use rsp_sim::MeasurementModel;

use rsp_experiment::scenario::schema::{Measurement, SmcGainsSpec, SmcTdeGainsSpec, StbcGainsSpec};
use rsp_experiment::scenario::{self, ControllerKind, Scenario, ScenarioError, ScenarioFile};
use rsp_model::model_file::{ETA_SPACING_DEG, InertiaReading, KinematicReading};

/// The higher noise amplitude of the sensitivity study (docs/model.md §8: "0.02 %" once).
pub const HIGHER_NOISE: f64 = 2e-4;

/// Table IV's scenarios.
pub const TABLE4: [&str; 3] = ["table4-upper", "table4-lower", "table4-disturbance"];
/// The ideal case.
pub const IDEAL: &str = "ideal-dfpf";
/// The robustness runs beyond Table IV.
pub const ROBUSTNESS: [&str; 4] = [
    "robust-inev-upper",
    "robust-inev-lower",
    "robust-circumduction-upper",
    "robust-circumduction-lower",
];
/// Table V's cases.
pub const TABLE5: [&str; 4] = [
    "table5-case1",
    "table5-case2",
    "table5-case3",
    "table5-case4",
];

/// The shipped scenario files, compiled in so that the command runs from any directory.
const FILES: [(&str, &str); 12] = [
    (
        "table4-upper",
        include_str!("../../../scenarios/table4-upper.toml"),
    ),
    (
        "table4-lower",
        include_str!("../../../scenarios/table4-lower.toml"),
    ),
    (
        "table4-disturbance",
        include_str!("../../../scenarios/table4-disturbance.toml"),
    ),
    (
        "ideal-dfpf",
        include_str!("../../../scenarios/ideal-dfpf.toml"),
    ),
    (
        "robust-inev-upper",
        include_str!("../../../scenarios/robust-inev-upper.toml"),
    ),
    (
        "robust-inev-lower",
        include_str!("../../../scenarios/robust-inev-lower.toml"),
    ),
    (
        "robust-circumduction-upper",
        include_str!("../../../scenarios/robust-circumduction-upper.toml"),
    ),
    (
        "robust-circumduction-lower",
        include_str!("../../../scenarios/robust-circumduction-lower.toml"),
    ),
    (
        "table5-case1",
        include_str!("../../../scenarios/table5-case1.toml"),
    ),
    (
        "table5-case2",
        include_str!("../../../scenarios/table5-case2.toml"),
    ),
    (
        "table5-case3",
        include_str!("../../../scenarios/table5-case3.toml"),
    ),
    (
        "table5-case4",
        include_str!("../../../scenarios/table5-case4.toml"),
    ),
];

/// A set of runs that differ from Table IV's in one documented setting.
#[derive(Debug, Clone)]
pub struct Row {
    /// What changed, for the table.
    pub label: String,
    /// The variant suffix of its scenarios' names.
    pub suffix: String,
    /// The controllers the change can move (the others are the Table IV runs').
    pub kinds: Vec<ControllerKind>,
    /// The Table IV scenarios it applies to.
    pub scenarios: Vec<&'static str>,
    /// Whether the setting is one the paper leaves open (a reading of its text), as
    /// opposed to one of the project's own gains.
    pub open_question: bool,
}

impl Row {
    /// The name of this row's variant of `scenario` (the scenario itself for the baseline).
    pub fn name(&self, scenario: &str) -> String {
        if self.suffix.is_empty() {
            scenario.to_owned()
        } else {
            format!("{scenario}.{}", self.suffix)
        }
    }

    /// The run this row has of `controller` in `scenario`: its own where the setting can
    /// move that controller, else `baseline`'s.
    pub fn run<'a>(
        &self,
        baseline: &Row,
        runs: &'a [rsp_experiment::run::RunResult],
        scenario: &str,
        controller: ControllerKind,
    ) -> Option<&'a rsp_experiment::run::RunResult> {
        let row = if self.kinds.contains(&controller) {
            self
        } else {
            baseline
        };
        rsp_experiment::run::find(runs, &row.name(scenario), controller)
    }
}

/// One gain's curve: the runs of `controller` in the Table IV scenarios at each value.
#[derive(Debug, Clone)]
pub struct Curve {
    /// The gain, as in scenario files (`gains.stbc.epsilon`).
    pub gain: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// The controller it belongs to.
    pub controller: ControllerKind,
    /// The measurement model of its runs.
    pub measurement: MeasurementModel,
    /// The project's choice.
    pub chosen: f64,
    /// How the choice is made.
    pub rule: Rule,
    /// The values, each with its variant suffix.
    pub points: Vec<(f64, String)>,
}

/// How a gain is chosen from its curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// A boundary layer: the thinnest of the grid that does not chatter, i.e. whose peak
    /// |tau| stays within [`CHATTER_MARGIN`] of the widest layer's in every Table IV
    /// scenario (as does every wider one), the run stable.
    ThinnestWithoutChatter,
    /// TDE's `Mbar`: the stability condition `|I − H⁻¹ Mbar| < 1` over the workspace for
    /// the plant and both uncertainty bounds (`rsp-experiment/tests/it/tde_stability.rs`); the curve shows
    /// what the choice costs in closed loop.
    StabilityCondition,
    /// No value of the grid stands out; the curve documents the trade-off.
    TradeOff,
    /// The gain has no measurable effect with the shipped measurement model (every value
    /// within [`NO_EFFECT_DEG`] of max |e_x|); it is chosen by what it does elsewhere
    /// (`docs/controllers.md`).
    NoEffect,
    /// A boundary layer's grid with only x measured: shown beside the rule's curve, which
    /// is run with the shipped measurement model (x and xdot measured).
    OtherMeasurement,
}

/// A boundary layer chatters when its peak |tau| exceeds the widest layer's by more than
/// this fraction.
pub const CHATTER_MARGIN: f64 = 0.05;

/// What "no measurable effect" means for [`Rule::NoEffect`]: max |e_x| over the grid
/// within this spread [deg] in every Table IV scenario.
pub const NO_EFFECT_DEG: f64 = 0.05;

impl Curve {
    /// The largest spread of max |e_x| over the grid among the Table IV scenarios [deg]
    /// (what [`Rule::NoEffect`] bounds); `None` if a run is missing or unstable.
    pub fn spread(&self, runs: &[rsp_experiment::run::RunResult]) -> Option<f64> {
        TABLE4
            .iter()
            .map(|s| {
                let errs: Option<Vec<f64>> = self
                    .points
                    .iter()
                    .map(|(_, suffix)| {
                        rsp_experiment::run::find(runs, &format!("{s}.{suffix}"), self.controller)
                            .and_then(rsp_experiment::run::RunResult::stable_metrics)
                            .map(|m| m.max_err_deg)
                    })
                    .collect();
                errs.map(|e| {
                    let (lo, hi) = e
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                            (a.min(*v), b.max(*v))
                        });
                    hi - lo
                })
            })
            .collect::<Option<Vec<f64>>>()
            .map(|spreads| spreads.into_iter().fold(0.0, f64::max))
    }

    /// The value [`Rule::ThinnestWithoutChatter`] picks from `runs` for this curve alone,
    /// if the rule applies and every run it needs is there.
    pub fn pick(&self, runs: &[rsp_experiment::run::RunResult]) -> Option<f64> {
        if self.rule != Rule::ThinnestWithoutChatter {
            return None;
        }
        let peak = |suffix: &str, scenario: &str| {
            rsp_experiment::run::find(runs, &format!("{scenario}.{suffix}"), self.controller)
                .and_then(rsp_experiment::run::RunResult::stable_metrics)
                .map(|m| m.peak_tau_nm)
        };
        let mut points = self.points.clone();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (_, widest) = points.last()?;
        let reference: Vec<f64> = TABLE4
            .iter()
            .map(|s| peak(widest, s))
            .collect::<Option<_>>()?;
        let calm = |suffix: &str| {
            TABLE4
                .iter()
                .zip(&reference)
                .all(|(s, r)| peak(suffix, s).is_some_and(|p| p <= (1.0 + CHATTER_MARGIN) * r))
        };
        let mut pick = None;
        for (value, suffix) in points.iter().rev() {
            if !calm(suffix) {
                break;
            }
            pick = Some(*value);
        }
        pick
    }
}

/// Everything `rspm reproduce` runs.
#[derive(Debug)]
pub struct Plan {
    /// Each scenario with the controllers to run on it.
    pub jobs: Vec<(Scenario, Vec<ControllerKind>)>,
    /// The sensitivity table's rows (the first is the Table IV baseline).
    pub sensitivity: Vec<Row>,
    /// The gain curves.
    pub curves: Vec<Curve>,
    /// The safety supervisor's fault study (`crate::faults`).
    pub faults: crate::faults::Study,
}

impl Plan {
    /// Number of runs.
    pub fn runs(&self) -> usize {
        self.jobs.iter().map(|(_, k)| k.len()).sum()
    }

    /// The validated scenario named `name`.
    pub fn scenario(&self, name: &str) -> Option<&Scenario> {
        self.jobs.iter().map(|(s, _)| s).find(|s| s.name == name)
    }
}

/// The shipped scenario `name`.
pub fn shipped(name: &str) -> Result<Scenario, ScenarioError> {
    let text = shipped_text(name).unwrap_or("");
    scenario::parse(
        text,
        &format!("scenarios/{name}.toml (built in)"),
        std::path::Path::new("."),
    )
}

/// The text of the shipped scenario file `name` (without `.toml`), as built in.
pub fn shipped_text(name: &str) -> Option<&'static str> {
    FILES.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

type Edit = Box<dyn Fn(&mut ScenarioFile)>;

/// A gain a curve varies, and how it edits a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Knob {
    StbcEpsilon,
    /// `B`, with `Upsilon = 2B` so that `P = I`.
    StbcB,
    SmcPhi,
    TdePhi,
    TdeMbar,
}

impl Knob {
    /// The gain's name in scenario files.
    fn name(self) -> &'static str {
        match self {
            Self::StbcEpsilon => "gains.stbc.epsilon",
            Self::StbcB => "gains.stbc.b",
            Self::SmcPhi => "gains.smc.boundary_layer",
            Self::TdePhi => "gains.smc-tde.boundary_layer",
            Self::TdeMbar => "gains.smc-tde.mbar_scale",
        }
    }

    /// Sets the gain to `value` in `f`.
    fn apply(self, f: &mut ScenarioFile, value: f64) {
        match self {
            Self::StbcEpsilon => stbc(f).epsilon = Some(value),
            Self::StbcB => {
                stbc(f).b = Some(value);
                stbc(f).upsilon = Some(2.0 * value);
            }
            Self::SmcPhi => smc(f).boundary_layer = Some(value),
            Self::TdePhi => tde(f).boundary_layer = Some(value),
            Self::TdeMbar => tde(f).mbar_scale = Some(value),
        }
    }
}

/// One gain's grid of values, before it is run.
struct Grid {
    knob: Knob,
    unit: &'static str,
    controller: ControllerKind,
    chosen: f64,
    rule: Rule,
    values: Vec<f64>,
}

fn stbc(f: &mut ScenarioFile) -> &mut StbcGainsSpec {
    f.gains.stbc.get_or_insert_with(Default::default)
}

fn smc(f: &mut ScenarioFile) -> &mut SmcGainsSpec {
    f.gains.smc.get_or_insert_with(Default::default)
}

fn tde(f: &mut ScenarioFile) -> &mut SmcTdeGainsSpec {
    f.gains.smc_tde.get_or_insert_with(Default::default)
}

/// The plan: the shipped scenarios, then the variants.
pub fn plan() -> Result<Plan, ScenarioError> {
    let mut jobs = Vec::new();
    for name in TABLE4
        .iter()
        .chain([&IDEAL])
        .chain(ROBUSTNESS.iter())
        .chain(TABLE5.iter())
    {
        let s = shipped(name)?;
        let kinds = s.controllers.clone();
        jobs.push((s, kinds));
    }
    let four = ControllerKind::ALL.to_vec();
    // The scenarios with an uncertain controller model.
    let uncertain: Vec<&'static str> = jobs
        .iter()
        .map(|(s, _)| s)
        .filter(|s| TABLE4.contains(&s.name.as_str()))
        .filter(|s| {
            let cm = &s.source.file.controller_model;
            cm.inertia_scale != 1.0 || cm.kinematic_scale != 1.0
        })
        .filter_map(|s| TABLE4.iter().copied().find(|n| *n == s.name))
        .collect();
    let noise2 = |f: &mut ScenarioFile| f.noise.relative_amplitude = HIGHER_NOISE;
    let pose_only = |f: &mut ScenarioFile| f.measurement = Measurement::PoseOnly;
    let rows: Vec<(Row, Edit)> = vec![
        (
            Row {
                label: "Table IV as shipped".into(),
                suffix: String::new(),
                kinds: four.clone(),
                scenarios: TABLE4.to_vec(),
                open_question: true,
            },
            Box::new(|_| {}),
        ),
        (
            Row {
                label: format!("noise {} %", 100.0 * HIGHER_NOISE),
                suffix: "noise-2e-4".into(),
                kinds: four.clone(),
                scenarios: TABLE4.to_vec(),
                open_question: true,
            },
            Box::new(noise2),
        ),
        (
            Row {
                label: "only x measured, xdot (and TDE's xddot) by differencing".into(),
                suffix: "pose-only".into(),
                kinds: four.clone(),
                scenarios: TABLE4.to_vec(),
                open_question: true,
            },
            Box::new(pose_only),
        ),
        (
            Row {
                label: format!("only x measured, noise {} %", 100.0 * HIGHER_NOISE),
                suffix: "pose-only.noise-2e-4".into(),
                kinds: four.clone(),
                scenarios: TABLE4.to_vec(),
                open_question: true,
            },
            Box::new(move |f| {
                pose_only(f);
                noise2(f);
            }),
        ),
        (
            Row {
                label: "inertia tensors scaled, masses exact".into(),
                suffix: "tensors-only".into(),
                kinds: four.clone(),
                scenarios: uncertain.clone(),
                open_question: true,
            },
            Box::new(|f| f.controller_model.inertia_reading = InertiaReading::TensorsOnly),
        ),
        (
            Row {
                label: format!("eta_i offset by (scale − 1)·{ETA_SPACING_DEG}° instead of scaled"),
                suffix: "eta-offset".into(),
                kinds: four.clone(),
                scenarios: uncertain.clone(),
                open_question: true,
            },
            Box::new(|f| f.controller_model.kinematic_reading = KinematicReading::EtaOffset),
        ),
    ];
    let mut sensitivity = Vec::new();
    for (row, edit) in rows {
        if !row.suffix.is_empty() {
            for name in &row.scenarios {
                let variant = base(&jobs, name)?.variant(|f| {
                    edit(f);
                    f.name = row.name(name);
                })?;
                jobs.push((variant, row.kinds.clone()));
            }
        }
        sensitivity.push(row);
    }
    let gains = rsp_experiment::scenario::Gains::defaults(1e-3);
    let mut curves = Vec::new();
    let grid = |knob, unit, controller, chosen, rule, values: &[f64]| Grid {
        knob,
        unit,
        controller,
        chosen,
        rule,
        values: values.to_vec(),
    };
    let mbar = [0.02, 0.05, 0.08, 0.2, 0.5, 1.0];
    let layers = [0.01, 0.03, 0.1, 0.3, 1.0, 3.0];
    let grids = [
        grid(
            Knob::StbcEpsilon,
            "rad/s²",
            ControllerKind::Stbc,
            gains.stbc.epsilon,
            Rule::ThinnestWithoutChatter,
            &[1e-3, 1e-2, 0.1, 0.2, 0.3, 0.5, 1.0, 3.0, 10.0],
        ),
        grid(
            Knob::StbcB,
            "1/s (Upsilon = 2B, so P = I)",
            ControllerKind::Stbc,
            gains.stbc.b.x,
            Rule::TradeOff,
            &[5.0, 10.0, 20.0, 40.0],
        ),
        grid(
            Knob::SmcPhi,
            "rad/s",
            ControllerKind::Smc,
            gains.smc.boundary_layer.x,
            Rule::ThinnestWithoutChatter,
            &layers,
        ),
        grid(
            Knob::TdePhi,
            "rad/s",
            ControllerKind::SmcTde,
            gains.smc_tde.boundary_layer.x,
            Rule::NoEffect,
            &layers,
        ),
        grid(
            Knob::TdeMbar,
            "(Mbar = c·Ĥ(home))",
            ControllerKind::SmcTde,
            gains.mbar_scale,
            Rule::StabilityCondition,
            &mbar,
        ),
    ];
    // Every grid runs with x and xdot measured (the shipped model) and with only x
    // measured; the rules take the first, the second shows what the choice does there.
    let specs = grids.into_iter().flat_map(|g| {
        let other = Grid {
            rule: match g.rule {
                Rule::ThinnestWithoutChatter | Rule::NoEffect => Rule::OtherMeasurement,
                rule => rule,
            },
            values: g.values.clone(),
            ..g
        };
        [
            (MeasurementModel::PoseAndRate, g),
            (MeasurementModel::PoseOnly, other),
        ]
    });
    for (measurement, g) in specs {
        if g.rule == Rule::TradeOff && measurement == MeasurementModel::PoseOnly {
            continue;
        }
        let Grid {
            knob,
            unit,
            controller,
            chosen,
            rule,
            values,
        } = g;
        let gain = knob.name();
        let mut points = Vec::new();
        for value in values {
            let suffix = curve_suffix(controller, gain, value, measurement);
            for name in TABLE4 {
                let variant = base(&jobs, name)?.variant(|f| {
                    knob.apply(f, value);
                    f.measurement = match measurement {
                        MeasurementModel::PoseAndRate => Measurement::PoseAndRate,
                        MeasurementModel::PoseOnly => Measurement::PoseOnly,
                    };
                    f.name = format!("{name}.{suffix}");
                })?;
                jobs.push((variant, vec![controller]));
            }
            points.push((value, suffix));
        }
        curves.push(Curve {
            gain,
            unit,
            controller,
            measurement,
            chosen,
            rule,
            points,
        });
    }
    // The gains' own rows, from the curves' runs: each choice against its alternative.
    let gain_rows = [
        (ControllerKind::Stbc, Knob::StbcEpsilon, 1.0),
        (ControllerKind::Stbc, Knob::StbcEpsilon, 0.1),
        (ControllerKind::Smc, Knob::SmcPhi, 1.0),
        (ControllerKind::SmcTde, Knob::TdeMbar, 0.5),
        (ControllerKind::SmcTde, Knob::TdeMbar, 0.2),
    ];
    for (controller, knob, value) in gain_rows {
        let gain = knob.name();
        let unit = curves
            .iter()
            .find(|c| c.gain == gain)
            .map_or("", |c| c.unit);
        sensitivity.push(Row {
            label: format!("{} {gain} = {value} {unit}", controller.name()),
            suffix: curve_suffix(controller, gain, value, MeasurementModel::PoseAndRate),
            kinds: vec![controller],
            scenarios: TABLE4.to_vec(),
            open_question: false,
        });
    }
    Ok(Plan {
        jobs,
        sensitivity,
        curves,
        faults: crate::faults::Study::full(),
    })
}

/// The variant suffix of a gain curve's runs at `value`.
fn curve_suffix(
    controller: ControllerKind,
    gain: &str,
    value: f64,
    measurement: MeasurementModel,
) -> String {
    let short = gain.rsplit('.').next().unwrap_or(gain);
    let mut suffix = format!("{}-{short}-{value}", controller.name());
    if measurement == MeasurementModel::PoseOnly {
        suffix.push_str(".pose-only");
    }
    suffix
}

fn base<'a>(
    jobs: &'a [(Scenario, Vec<ControllerKind>)],
    name: &str,
) -> Result<&'a Scenario, ScenarioError> {
    jobs.iter()
        .map(|(s, _)| s)
        .find(|s| s.name == name)
        .ok_or_else(|| ScenarioError::Invalid {
            origin: "rspm reproduce".into(),
            problems: vec![rsp_model::model_file::Problem {
                field: "name".into(),
                reason: format!("no shipped scenario `{name}`"),
            }],
        })
}
