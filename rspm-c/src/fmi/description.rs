//! What a unit is: its resources file, its variables (one table for the model description
//! and for the instance's values), and `modelDescription.xml`.

use std::fmt::Write;

use rsp_experiment::scenario::{ControllerKind, Gains, Scenario};
use rsp_runtime::Vec3;
use serde::{Deserialize, Serialize};

/// Which unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// The controller of a scenario.
    Controller,
    /// The plant of a scenario.
    Plant,
}

impl Kind {
    /// The FMU's model identifier: the name of its binary.
    pub fn model_identifier(self) -> &'static str {
        match self {
            Self::Controller => "rspm_controller",
            Self::Plant => "rspm_plant",
        }
    }
}

/// `resources/fmu.toml`: what the library reads at `fmi2Instantiate`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnitFile {
    /// Which unit.
    pub kind: Kind,
    /// The controller's name, for a controller unit.
    pub controller: Option<String>,
    /// The scenario file, relative to `resources/`.
    pub scenario: String,
    /// The model description's GUID.
    pub guid: String,
}

/// The name of the file in `resources/`.
pub const UNIT_FILE: &str = "fmu.toml";

/// A variable's type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    /// `fmi2Real`.
    Real,
    /// `fmi2Integer`.
    Integer,
    /// `fmi2Boolean`.
    Boolean,
}

/// A variable's causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// A parameter (tunable, or fixed before initialization ends).
    Parameter,
    /// An input.
    Input,
    /// An output.
    Output,
}

/// One scalar variable; its value reference is its position among the variables of its
/// type.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Its name.
    pub name: String,
    /// Its type.
    pub kind: Type,
    /// Its causality.
    pub causality: Causality,
    /// For a parameter: whether it may change during the simulation.
    pub tunable: bool,
    /// Its unit (one of [`UNITS`]).
    pub unit: Option<&'static str>,
    /// What it is.
    pub description: String,
    /// Its start value (0/1 for a Boolean).
    pub start: f64,
}

/// The units the variables use, with their SI base-unit exponents (kg, m, s, rad).
pub const UNITS: [(&str, [i32; 4]); 4] = [
    ("rad", [0, 0, 0, 1]),
    ("rad/s", [0, 0, -1, 1]),
    ("rad/s2", [0, 0, -2, 1]),
    ("N.m", [1, 2, -2, 0]),
];

/// The task-space axes.
const AXES: [&str; 3] = ["phi", "theta", "psi"];

fn real(
    name: String,
    causality: Causality,
    unit: Option<&'static str>,
    description: String,
) -> Variable {
    Variable {
        name,
        kind: Type::Real,
        causality,
        tunable: false,
        unit,
        description,
        start: 0.0,
    }
}

/// Three variables `{prefix}_{axis}` (or `{prefix}_{1,2,3}` per actuator).
fn triple(
    prefix: &str,
    causality: Causality,
    unit: &'static str,
    what: &str,
    per_actuator: bool,
) -> impl Iterator<Item = Variable> {
    (0..3).map(move |i| {
        let (name, on) = if per_actuator {
            (format!("{prefix}_{}", i + 1), format!("actuator {}", i + 1))
        } else {
            (format!("{prefix}_{}", AXES[i]), AXES[i].to_owned())
        };
        real(
            name,
            causality,
            Some(unit),
            format!("{what}, {on} [{unit}]"),
        )
    })
}

/// A controller's tunable gain: where it lives in [`Gains`].
#[derive(Clone, Copy)]
pub enum Slot {
    /// A per-axis gain's component.
    Axis(fn(&mut Gains) -> &mut Vec3, usize),
    /// A scalar gain.
    Scalar(fn(&mut Gains) -> &mut f64),
}

impl Slot {
    /// The gain's value in `gains`.
    pub fn get(&self, gains: &mut Gains) -> f64 {
        match self {
            Self::Axis(field, axis) => field(gains).get(*axis).copied().unwrap_or(f64::NAN),
            Self::Scalar(field) => *field(gains),
        }
    }

    /// Sets the gain in `gains`.
    pub fn set(&self, gains: &mut Gains, value: f64) {
        match self {
            Self::Axis(field, axis) => {
                if let Some(v) = field(gains).get_mut(*axis) {
                    *v = value;
                }
            }
            Self::Scalar(field) => *field(gains) = value,
        }
    }
}

/// The tunable gains of `kind`: name, description, and where each lives.
pub fn gain_slots(kind: ControllerKind) -> Vec<(String, &'static str, Slot)> {
    type Axes = fn(&mut Gains) -> &mut Vec3;
    type Scalar = fn(&mut Gains) -> &mut f64;
    /// A family's name, its per-axis gains and its scalar ones (name, what, where).
    type Family = (
        &'static str,
        Vec<(&'static str, &'static str, Axes)>,
        Vec<(&'static str, &'static str, Scalar)>,
    );
    let (family, axes, scalars): Family = match kind {
        ControllerKind::Stbc
        | ControllerKind::StbcElementwise
        | ControllerKind::StbcLpm
        | ControllerKind::StbcRlpm => (
            "stbc",
            vec![
                ("kp", "Kp [1/s2]", |g| &mut g.stbc.pd.kp),
                ("kd", "Kd [1/s]", |g| &mut g.stbc.pd.kd),
                ("ga", "the adaptation gain Ga", |g| &mut g.stbc.ga),
                ("b", "B [1/s]", |g| &mut g.stbc.b),
                ("upsilon", "Upsilon [1/s2]", |g| &mut g.stbc.upsilon),
            ],
            vec![("epsilon", "the boundary layer epsilon [rad/s2]", |g| {
                &mut g.stbc.epsilon
            })],
        ),
        ControllerKind::StbcIntegral => (
            "stbc_integral",
            vec![
                ("kp", "Kp [1/s2]", |g| &mut g.stbc_integral.pd.kp),
                ("kd", "Kd [1/s]", |g| &mut g.stbc_integral.pd.kd),
                ("ga", "the adaptation gain Ga", |g| &mut g.stbc_integral.ga),
                ("b", "B [1/s]", |g| &mut g.stbc_integral.b),
                ("upsilon", "Upsilon [1/s2]", |g| {
                    &mut g.stbc_integral.upsilon
                }),
            ],
            vec![("leakage", "the adaptation's leakage [1/s]", |g| {
                &mut g.stbc_integral.leakage
            })],
        ),
        ControllerKind::Ctc | ControllerKind::CtcRlpm => (
            "ctc",
            vec![
                ("kp", "Kp [1/s2]", |g| &mut g.ctc.kp),
                ("kd", "Kd [1/s]", |g| &mut g.ctc.kd),
            ],
            vec![],
        ),
        ControllerKind::Smc => (
            "smc",
            vec![
                ("kp", "Kp [1/s2]", |g| &mut g.smc.pd.kp),
                ("kd", "Kd [1/s]", |g| &mut g.smc.pd.kd),
                ("a", "the sliding surface's slope a [1/s]", |g| &mut g.smc.a),
                ("gamma", "the switching gain gamma [rad/s2]", |g| {
                    &mut g.smc.gamma
                }),
                ("boundary_layer", "the boundary layer Phi [rad/s]", |g| {
                    &mut g.smc.boundary_layer
                }),
            ],
            vec![],
        ),
        ControllerKind::SmcTde => (
            "smc_tde",
            vec![
                ("kp", "Kp [1/s2]", |g| &mut g.smc_tde.pd.kp),
                ("kd", "Kd [1/s]", |g| &mut g.smc_tde.pd.kd),
                ("a", "the sliding surface's slope a [1/s]", |g| {
                    &mut g.smc_tde.a
                }),
                (
                    "switching_rate",
                    "the switching gain's growth Kbar [1/s2]",
                    |g| &mut g.smc_tde.switching.rate,
                ),
                (
                    "switching_vicinity",
                    "the sliding manifold's vicinity [rad/s]",
                    |g| &mut g.smc_tde.switching.vicinity,
                ),
                (
                    "switching_floor",
                    "the switching gain's floor [rad/s2]",
                    |g| &mut g.smc_tde.switching.floor,
                ),
                ("boundary_layer", "the boundary layer Phi [rad/s]", |g| {
                    &mut g.smc_tde.boundary_layer
                }),
            ],
            vec![],
        ),
    };
    let mut slots = Vec::new();
    for (name, what, field) in axes {
        for (axis, on) in AXES.iter().enumerate() {
            slots.push((
                format!("{family}.{name}_{on}"),
                what,
                Slot::Axis(field, axis),
            ));
        }
    }
    for (name, what, field) in scalars {
        slots.push((format!("{family}.{name}"), what, Slot::Scalar(field)));
    }
    slots
}

/// The controller unit's Real variables, in value-reference order: the measurement
/// (0-5), the external reference (6-14), the torques (15-17), the reference tracked
/// (18-20), then the gains.
pub(crate) const CONTROLLER_TAU: usize = 15;
/// The first of the controller's reference outputs.
pub(crate) const CONTROLLER_REFERENCE: usize = 18;
/// The first of the controller's gains.
pub(crate) const CONTROLLER_GAINS: usize = 21;

/// The plant unit's Real variables: the torques (0-2), the external moment (3-5), the true
/// pose and rates (6-11), the measured pose and rates (12-17).
pub(crate) const PLANT_MOMENT: usize = 3;
/// The first of the plant's true-state outputs.
pub(crate) const PLANT_STATE: usize = 6;
/// The first of the plant's measured outputs.
pub(crate) const PLANT_MEASURED: usize = 12;

/// Every variable of the unit `kind` (for a controller unit, of `controller` with
/// `gains`; supervised if `supervised`).
pub fn variables(
    kind: Kind,
    controller: ControllerKind,
    gains: &Gains,
    supervised: bool,
) -> Vec<Variable> {
    use Causality::{Input, Output, Parameter};
    let mut v = Vec::new();
    match kind {
        Kind::Controller => {
            v.extend(triple("x", Input, "rad", "the measured pose", false));
            v.extend(triple("xdot", Input, "rad/s", "the measured rate", false));
            let external = "(read with external_reference)";
            v.extend(triple(
                "x_d",
                Input,
                "rad",
                &format!("the desired pose {external}"),
                false,
            ));
            v.extend(triple(
                "xdot_d",
                Input,
                "rad/s",
                &format!("the desired rate {external}"),
                false,
            ));
            v.extend(triple(
                "xddot_d",
                Input,
                "rad/s2",
                &format!("the desired acceleration {external}"),
                false,
            ));
            v.extend(triple(
                "tau",
                Output,
                "N.m",
                "the commanded torque, held over the step",
                true,
            ));
            v.extend(triple(
                "reference",
                Output,
                "rad",
                "the desired pose at the step's start",
                false,
            ));
            let mut g = *gains;
            for (name, what, slot) in gain_slots(controller) {
                let mut p = real(
                    name,
                    Parameter,
                    None,
                    format!("{} gain: {what}", controller.name()),
                );
                p.tunable = true;
                p.start = slot.get(&mut g);
                v.push(p);
            }
            v.push(Variable {
                name: "external_reference".into(),
                kind: Type::Boolean,
                causality: Parameter,
                tunable: false,
                unit: None,
                description:
                    "track the inputs x_d, xdot_d, xddot_d instead of the scenario's trajectory"
                        .into(),
                start: 0.0,
            });
            if supervised {
                for (name, what) in [
                    (
                        "supervisor_state",
                        "the safety supervisor's state after the step (0 running, 1 limiting, 2 stopping, 3 holding, 4 compliant)",
                    ),
                    (
                        "supervisor_fault",
                        "the fault it detected at the step (0 none; rspm.h's rspm_fault)",
                    ),
                ] {
                    v.push(Variable {
                        name: name.into(),
                        kind: Type::Integer,
                        causality: Output,
                        tunable: false,
                        unit: None,
                        description: what.into(),
                        start: 0.0,
                    });
                }
            }
        }
        Kind::Plant => {
            v.extend(triple("tau", Input, "N.m", "the actuator torque", true));
            v.extend(
                triple(
                    "moment",
                    Input,
                    "N.m",
                    "an external moment on the platform (world frame)",
                    false,
                )
                .map(|mut m| {
                    m.name = m
                        .name
                        .replace("_phi", "_x")
                        .replace("_theta", "_y")
                        .replace("_psi", "_z");
                    m.description = m
                        .description
                        .replace(", phi", ", x")
                        .replace(", theta", ", y")
                        .replace(", psi", ", z");
                    m
                }),
            );
            v.extend(triple("x", Output, "rad", "the true pose", false));
            v.extend(triple("xdot", Output, "rad/s", "the true rate", false));
            v.extend(triple(
                "x_measured",
                Output,
                "rad",
                "the measured pose",
                false,
            ));
            v.extend(triple(
                "xdot_measured",
                Output,
                "rad/s",
                "the measured rate",
                false,
            ));
        }
    }
    v
}

/// `text` with XML's five special characters escaped.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// The shortest text of `v` that reads back as `v`.
fn number(v: f64) -> String {
    format!("{v:?}")
}

/// `modelDescription.xml` of the unit `kind` for `scenario` (a controller unit: of
/// `controller`), with `guid`.
pub fn model_description(
    kind: Kind,
    controller: ControllerKind,
    scenario: &Scenario,
    guid: &str,
) -> String {
    let supervised = scenario.safety.is_some();
    let vars = variables(kind, controller, &scenario.gains, supervised);
    let what = match kind {
        Kind::Controller => format!(
            "the {} controller of the scenario {}",
            controller.name(),
            scenario.name
        ),
        Kind::Plant => format!("the plant of the scenario {}", scenario.name),
    };
    let s = &scenario.settings;
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" generationTool="rspm {}" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        escape(&format!("{}-{}", scenario.name, kind.model_identifier())),
        escape(guid),
        escape(&format!(
            "rspm: {what} (3-RCC spherical parallel manipulator)"
        )),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="false" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"/>"#,
        kind.model_identifier()
    );
    let _ = writeln!(x, "  <UnitDefinitions>");
    for (name, [kg, m, sec, rad]) in UNITS {
        let mut base = String::new();
        for (exp, unit) in [(kg, "kg"), (m, "m"), (sec, "s"), (rad, "rad")] {
            if exp != 0 {
                let _ = write!(base, r#" {unit}="{exp}""#);
            }
        }
        let _ = writeln!(
            x,
            r#"    <Unit name="{}"><BaseUnit{base}/></Unit>"#,
            escape(name)
        );
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0.0" stopTime="{}" stepSize="{}"/>"#,
        number(s.duration),
        number(s.period)
    );
    let _ = writeln!(x, "  <ModelVariables>");
    let mut counts = [0usize; 3];
    let mut outputs = Vec::new();
    for (index, v) in vars.iter().enumerate() {
        let slot = match v.kind {
            Type::Real => 0,
            Type::Integer => 1,
            Type::Boolean => 2,
        };
        let vr = counts[slot];
        counts[slot] += 1;
        let (causality, variability, initial) = match (v.causality, v.kind) {
            (Causality::Input, _) => ("input", "continuous", None),
            (Causality::Output, Type::Real) if kind == Kind::Plant => {
                ("output", "continuous", Some("calculated"))
            }
            (Causality::Output, _) => ("output", "discrete", Some("calculated")),
            (Causality::Parameter, _) if v.tunable => ("parameter", "tunable", Some("exact")),
            (Causality::Parameter, _) => ("parameter", "fixed", Some("exact")),
        };
        if v.causality == Causality::Output {
            outputs.push(index + 1);
        }
        let initial = initial.map_or(String::new(), |i| format!(r#" initial="{i}""#));
        let _ = writeln!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{vr}" description="{}" causality="{causality}" variability="{variability}"{initial}>"#,
            escape(&v.name),
            escape(&v.description)
        );
        let start = match (v.causality, v.kind) {
            (Causality::Output, _) => String::new(),
            (_, Type::Boolean) => format!(r#" start="{}""#, v.start != 0.0),
            (_, Type::Integer) => format!(r#" start="{}""#, v.start as i64),
            (_, Type::Real) => format!(r#" start="{}""#, number(v.start)),
        };
        let unit = v
            .unit
            .map_or(String::new(), |u| format!(r#" unit="{}""#, escape(u)));
        let element = match v.kind {
            Type::Real => "Real",
            Type::Integer => "Integer",
            Type::Boolean => "Boolean",
        };
        let _ = writeln!(x, "      <{element}{start}{unit}/>");
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    for section in ["Outputs", "InitialUnknowns"] {
        let _ = writeln!(x, "    <{section}>");
        for index in &outputs {
            // The outputs change only in fmi2DoStep: no input reaches them directly.
            let _ = writeln!(x, r#"      <Unknown index="{index}" dependencies=""/>"#);
        }
        let _ = writeln!(x, "    </{section}>");
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}
