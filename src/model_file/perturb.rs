//! The controller's view of an uncertain robot (docs/model.md §8): the model file with its inertia
//! and kinematic parameters scaled, under one of the readings the paper's wording admits.

use serde::{Deserialize, Serialize};

use super::{Axes, ModelFile, Problem};

/// Which inertia parameters an inertia scale applies to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
pub enum InertiaReading {
    /// Every mass and every inertia tensor, each tensor as a whole (the default).
    #[default]
    #[serde(rename = "masses-and-tensors")]
    MassesAndTensors,
    /// The inertia tensors only; the masses stay exact.
    #[serde(rename = "tensors-only")]
    TensorsOnly,
}

/// How a kinematic scale applies to the azimuths `eta_i` (`alpha1`, `alpha2` and `gamma`
/// are scaled under both readings).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
pub enum KinematicReading {
    /// `eta_i` multiplied by the scale (the default).
    #[default]
    #[serde(rename = "scaled")]
    Scaled,
    /// `eta_i` offset by `(scale − 1)` times their 120° spacing (×1.15: +18° each).
    #[serde(rename = "eta-offset")]
    EtaOffset,
}

impl InertiaReading {
    /// The name in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::MassesAndTensors => "masses-and-tensors",
            Self::TensorsOnly => "tensors-only",
        }
    }
}

impl KinematicReading {
    /// The name in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Scaled => "scaled",
            Self::EtaOffset => "eta-offset",
        }
    }
}

/// The spacing of the azimuths `eta_i` [deg] that [`KinematicReading::EtaOffset`] offsets by.
pub const ETA_SPACING_DEG: f64 = 120.0;

/// A perturbation of the robot's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Perturbation {
    /// Scale of the inertia parameters.
    pub inertia_scale: f64,
    /// Scale of `alpha1`, `alpha2`, `gamma`, `eta_i`.
    pub kinematic_scale: f64,
    /// Which inertia parameters are scaled.
    pub inertia_reading: InertiaReading,
    /// How `eta_i` are perturbed.
    pub kinematic_reading: KinematicReading,
    /// Each quantity's own scale, on top of the two above.
    pub parts: PartScales,
}

/// One scale per perturbable quantity (dimensionless, 1 leaves it exact), multiplied with
/// a [`Perturbation`]'s overall scales: a mass scale applies under either inertia reading,
/// and an `eta_i` scale enters the kinematic reading as `kinematic_scale · eta_i` would.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct PartScales {
    /// Mass of each proximal link.
    pub proximal_mass: f64,
    /// Inertia tensor of each proximal link.
    pub proximal_inertia: f64,
    /// Mass of each distal link.
    pub distal_mass: f64,
    /// Inertia tensor of each distal link.
    pub distal_inertia: f64,
    /// Mass of the platform.
    pub platform_mass: f64,
    /// Inertia tensor of the platform.
    pub platform_inertia: f64,
    /// `alpha1`.
    pub alpha1: f64,
    /// `alpha2`.
    pub alpha2: f64,
    /// `gamma`.
    pub gamma: f64,
    /// `eta_1`.
    pub eta1: f64,
    /// `eta_2`.
    pub eta2: f64,
    /// `eta_3`.
    pub eta3: f64,
}

impl Default for PartScales {
    fn default() -> Self {
        Self::EXACT
    }
}

impl PartScales {
    /// Every scale 1.
    pub const EXACT: Self = Self {
        proximal_mass: 1.0,
        proximal_inertia: 1.0,
        distal_mass: 1.0,
        distal_inertia: 1.0,
        platform_mass: 1.0,
        platform_inertia: 1.0,
        alpha1: 1.0,
        alpha2: 1.0,
        gamma: 1.0,
        eta1: 1.0,
        eta2: 1.0,
        eta3: 1.0,
    };

    /// Every scale with its name in scenario files (`controller_model.scales.NAME`).
    pub fn named(&self) -> [(&'static str, f64); 12] {
        [
            ("proximal_mass", self.proximal_mass),
            ("proximal_inertia", self.proximal_inertia),
            ("distal_mass", self.distal_mass),
            ("distal_inertia", self.distal_inertia),
            ("platform_mass", self.platform_mass),
            ("platform_inertia", self.platform_inertia),
            ("alpha1", self.alpha1),
            ("alpha2", self.alpha2),
            ("gamma", self.gamma),
            ("eta1", self.eta1),
            ("eta2", self.eta2),
            ("eta3", self.eta3),
        ]
    }

    /// Whether every scale is 1.
    pub fn is_exact(&self) -> bool {
        *self == Self::EXACT
    }
}

impl Perturbation {
    /// docs/model.md §8's standard reading: masses and tensors scaled by `inertia`, every kinematic
    /// parameter by `kinematic`.
    pub fn scaled(inertia: f64, kinematic: f64) -> Self {
        Self {
            inertia_scale: inertia,
            kinematic_scale: kinematic,
            inertia_reading: InertiaReading::MassesAndTensors,
            kinematic_reading: KinematicReading::Scaled,
            parts: PartScales::EXACT,
        }
    }
}

impl ModelFile {
    /// The model a controller with uncertain knowledge of the robot uses (docs/model.md §8).
    ///
    /// Kinematic perturbation needs the `cones` form of the axes; with explicit axes only
    /// `kinematic_scale = 1` is accepted.
    pub fn perturbed(&self, p: &Perturbation) -> Result<ModelFile, Problem> {
        let mut file = self.clone();
        let q = &p.parts;
        for (body, mass, tensor) in [
            (
                &mut file.bodies.proximal,
                q.proximal_mass,
                q.proximal_inertia,
            ),
            (&mut file.bodies.distal, q.distal_mass, q.distal_inertia),
            (
                &mut file.bodies.platform,
                q.platform_mass,
                q.platform_inertia,
            ),
        ] {
            if p.inertia_reading == InertiaReading::MassesAndTensors {
                body.mass_kg *= p.inertia_scale;
            }
            body.mass_kg *= mass;
            for entry in body.inertia_kg_m2.iter_mut().flatten() {
                *entry *= p.inertia_scale * tensor;
            }
        }
        let s = p.kinematic_scale;
        let kinematic = [q.alpha1, q.alpha2, q.gamma, q.eta1, q.eta2, q.eta3];
        if s != 1.0 || kinematic.iter().any(|&v| v != 1.0) {
            let k = &mut file.kinematics;
            k.alpha1_deg *= s * q.alpha1;
            k.alpha2_deg *= s * q.alpha2;
            match &mut k.axes {
                Axes::Cones {
                    gamma_deg, eta_deg, ..
                } => {
                    *gamma_deg *= s * q.gamma;
                    for (eta, own) in eta_deg.iter_mut().zip([q.eta1, q.eta2, q.eta3]) {
                        let scale = s * own;
                        *eta = match p.kinematic_reading {
                            KinematicReading::Scaled => *eta * scale,
                            KinematicReading::EtaOffset => *eta + (scale - 1.0) * ETA_SPACING_DEG,
                        };
                    }
                }
                Axes::Explicit { .. } => {
                    return Err(Problem {
                        field: "kinematics.axes".into(),
                        reason: "kinematic parameters can only be perturbed in the `cones` form"
                            .into(),
                    });
                }
            }
        }
        Ok(file)
    }
}
