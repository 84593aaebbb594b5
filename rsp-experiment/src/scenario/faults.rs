//! A scenario's `[[faults]]`: each checked (its window inside the run, the parameters its
//! kind takes and no others, each within its range) and made an `rsp_sim::faults::Fault`.

use rsp_model::problems::{Problems, Range, num};
use rsp_sim::faults::{Fault, FaultKind};

use super::bounds;
use super::schema::{FaultName, FaultSpec};

/// A drift rate [deg/s]: within a turn a second.
const DRIFT_DEG_S: Range = Range::closed(-360.0, 360.0, "deg/s", "a turn a second either way");

/// A spasm's pulses per second [Hz].
const SPASM_HZ: Range = Range::above(0.0, 100.0, "Hz", "muscle spasms pulse below 100 Hz");

/// A spasm's peak [N·m].
const SPASM_NM: Range = Range::above(
    0.0,
    bounds::MAX_TORQUE_NM,
    "N·m",
    "five times the gravity torque of the heaviest robot a model file admits",
);

impl FaultName {
    /// The name in scenario files and in `rspm faults`' rows.
    pub fn name(self) -> &'static str {
        match self {
            Self::Freeze => "freeze",
            Self::Spike => "spike",
            Self::Nan => "nan",
            Self::Drift => "drift",
            Self::Lost => "lost",
            Self::Stuck => "stuck",
            Self::Reversed => "reversed",
            Self::Saturation => "saturation",
            Self::Spasm => "spasm",
            Self::Late => "late",
            Self::Reference => "reference",
        }
    }

    /// The parameters it takes, by their field names.
    fn takes(self) -> &'static [&'static str] {
        match self {
            Self::Freeze | Self::Late => &[],
            Self::Spike => &["axis", "size_deg"],
            Self::Nan => &["axis"],
            Self::Drift => &["axis", "rate_deg_s"],
            Self::Lost | Self::Stuck | Self::Reversed => &["actuator"],
            Self::Saturation => &["limit_nm"],
            Self::Spasm => &["peak_nm", "frequency_hz"],
            Self::Reference => &["axis", "offset_deg"],
        }
    }
}

/// The faults of a run of `duration` [s], every problem recorded in `p` (the faults then
/// not to be used).
pub(super) fn resolve(p: &mut Problems, specs: &[FaultSpec], duration: f64) -> Vec<Fault> {
    specs
        .iter()
        .enumerate()
        .filter_map(|(i, spec)| fault(p, &format!("faults[{i}]"), spec, duration))
        .collect()
}

fn fault(p: &mut Problems, field: &str, spec: &FaultSpec, duration: f64) -> Option<Fault> {
    let before = p.len();
    let at = |name: &str| format!("{field}.{name}");
    p.check(
        spec.start_s.is_finite() && spec.start_s >= 0.0 && spec.start_s < duration,
        &at("start_s"),
        format!(
            "{} s is not within the run [0, {} s)",
            num(spec.start_s),
            num(duration)
        ),
    );
    let end = spec.end_s.unwrap_or(f64::INFINITY);
    if let Some(e) = spec.end_s {
        p.check(
            e.is_finite() && e > spec.start_s,
            &at("end_s"),
            format!(
                "{} s does not end after start_s ({} s)",
                num(e),
                num(spec.start_s)
            ),
        );
    }
    let given = [
        ("axis", spec.axis.is_some()),
        ("actuator", spec.actuator.is_some()),
        ("size_deg", spec.size_deg.is_some()),
        ("rate_deg_s", spec.rate_deg_s.is_some()),
        ("limit_nm", spec.limit_nm.is_some()),
        ("peak_nm", spec.peak_nm.is_some()),
        ("frequency_hz", spec.frequency_hz.is_some()),
        ("offset_deg", spec.offset_deg.is_some()),
    ];
    let name = spec.kind.name();
    for (param, present) in given {
        let taken = spec.kind.takes().contains(&param);
        p.check(
            present || !taken,
            &at(param),
            format!("a `{name}` fault needs it"),
        );
        p.check(
            taken || !present,
            &at(param),
            format!("a `{name}` fault takes no `{param}`"),
        );
    }
    if let Some(a) = spec.actuator {
        p.check(
            (1..=3).contains(&a),
            &at("actuator"),
            format!("must be 1 to 3, got {a}"),
        );
    }
    for (param, value, range) in [
        ("size_deg", spec.size_deg, &bounds::ANGLE_DEG),
        ("offset_deg", spec.offset_deg, &bounds::ANGLE_DEG),
        ("rate_deg_s", spec.rate_deg_s, &DRIFT_DEG_S),
        ("limit_nm", spec.limit_nm, &bounds::TORQUE_LIMIT_NM),
        ("peak_nm", spec.peak_nm, &SPASM_NM),
        ("frequency_hz", spec.frequency_hz, &SPASM_HZ),
    ] {
        if let Some(v) = value {
            p.in_range(&at(param), v, range);
        }
    }
    if p.len() > before {
        return None;
    }
    let axis = spec.axis.map_or(0, |a| a.index());
    let actuator = spec.actuator.unwrap_or(1).saturating_sub(1);
    let value = |v: Option<f64>| v.unwrap_or(0.0);
    let kind = match spec.kind {
        FaultName::Freeze => FaultKind::Freeze,
        FaultName::Spike => FaultKind::Spike {
            axis,
            size: value(spec.size_deg).to_radians(),
        },
        FaultName::Nan => FaultKind::Nan { axis },
        FaultName::Drift => FaultKind::Drift {
            axis,
            rate: value(spec.rate_deg_s).to_radians(),
        },
        FaultName::Lost => FaultKind::Lost { actuator },
        FaultName::Stuck => FaultKind::Stuck { actuator },
        FaultName::Reversed => FaultKind::Reversed { actuator },
        FaultName::Saturation => FaultKind::Saturation {
            limit: value(spec.limit_nm),
        },
        FaultName::Spasm => FaultKind::Spasm {
            peak: value(spec.peak_nm),
            frequency: value(spec.frequency_hz),
        },
        FaultName::Late => FaultKind::Late,
        FaultName::Reference => FaultKind::Reference {
            axis,
            offset: value(spec.offset_deg).to_radians(),
        },
    };
    Some(Fault {
        kind,
        start: spec.start_s,
        end,
    })
}
