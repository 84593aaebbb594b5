//! The quantities a sweep perturbs, by their names in sweep files and in the rows' columns,
//! and how each edits a scenario file.

use rsp_experiment::scenario::schema::ScenarioFile;

/// A quantity a sweep samples. Scales are dimensionless; each is named for what it sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Quantity {
    /// `controller_model.inertia_scale`: every mass and inertia tensor of the controllers'
    /// model (under the base's inertia reading).
    InertiaScale,
    /// `controller_model.kinematic_scale`: alpha1, alpha2, gamma and every eta_i.
    KinematicScale,
    /// `controller_model.scales.proximal_mass`.
    ProximalMass,
    /// `controller_model.scales.proximal_inertia`.
    ProximalInertia,
    /// `controller_model.scales.distal_mass`.
    DistalMass,
    /// `controller_model.scales.distal_inertia`.
    DistalInertia,
    /// `controller_model.scales.platform_mass`.
    PlatformMass,
    /// `controller_model.scales.platform_inertia`.
    PlatformInertia,
    /// `controller_model.scales.alpha1`.
    Alpha1,
    /// `controller_model.scales.alpha2`.
    Alpha2,
    /// `controller_model.scales.gamma`.
    Gamma,
    /// `controller_model.scales.eta1`.
    Eta1,
    /// `controller_model.scales.eta2`.
    Eta2,
    /// `controller_model.scales.eta3`.
    Eta3,
    /// `noise.relative_amplitude`, set (not scaled): 1e-4 is 0.01 % of each signal's peak.
    NoiseRelativeAmplitude,
    /// Multiplies every disturbance pulse's torque and every sine's amplitude.
    DisturbanceScale,
    /// Multiplies every trajectory term's amplitude.
    TrajectoryAmplitudeScale,
    /// Multiplies every trajectory term's frequency.
    TrajectoryFrequencyScale,
}

impl Quantity {
    /// Every quantity, in the order sweeps draw them and rows list them.
    pub const ALL: [Quantity; 18] = [
        Self::InertiaScale,
        Self::KinematicScale,
        Self::ProximalMass,
        Self::ProximalInertia,
        Self::DistalMass,
        Self::DistalInertia,
        Self::PlatformMass,
        Self::PlatformInertia,
        Self::Alpha1,
        Self::Alpha2,
        Self::Gamma,
        Self::Eta1,
        Self::Eta2,
        Self::Eta3,
        Self::NoiseRelativeAmplitude,
        Self::DisturbanceScale,
        Self::TrajectoryAmplitudeScale,
        Self::TrajectoryFrequencyScale,
    ];

    /// Its key in a sweep file's `[parameters]` and its column in the rows.
    pub fn name(self) -> &'static str {
        match self {
            Self::InertiaScale => "inertia_scale",
            Self::KinematicScale => "kinematic_scale",
            Self::ProximalMass => "proximal_mass_scale",
            Self::ProximalInertia => "proximal_inertia_scale",
            Self::DistalMass => "distal_mass_scale",
            Self::DistalInertia => "distal_inertia_scale",
            Self::PlatformMass => "platform_mass_scale",
            Self::PlatformInertia => "platform_inertia_scale",
            Self::Alpha1 => "alpha1_scale",
            Self::Alpha2 => "alpha2_scale",
            Self::Gamma => "gamma_scale",
            Self::Eta1 => "eta1_scale",
            Self::Eta2 => "eta2_scale",
            Self::Eta3 => "eta3_scale",
            Self::NoiseRelativeAmplitude => "noise_relative_amplitude",
            Self::DisturbanceScale => "disturbance_scale",
            Self::TrajectoryAmplitudeScale => "trajectory_amplitude_scale",
            Self::TrajectoryFrequencyScale => "trajectory_frequency_scale",
        }
    }

    /// The quantity named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|q| q.name() == name)
    }

    /// Whether it must stay positive (every scale); the noise amplitude may be zero.
    pub fn is_scale(self) -> bool {
        self != Self::NoiseRelativeAmplitude
    }

    /// Sets it to `v` in `file`: the controller-model scales and the noise amplitude
    /// replace the base's value, the disturbance and trajectory scales multiply it.
    pub fn apply(self, v: f64, file: &mut ScenarioFile) {
        let cm = &mut file.controller_model;
        let parts = &mut cm.scales;
        match self {
            Self::InertiaScale => cm.inertia_scale = v,
            Self::KinematicScale => cm.kinematic_scale = v,
            Self::ProximalMass => parts.proximal_mass = v,
            Self::ProximalInertia => parts.proximal_inertia = v,
            Self::DistalMass => parts.distal_mass = v,
            Self::DistalInertia => parts.distal_inertia = v,
            Self::PlatformMass => parts.platform_mass = v,
            Self::PlatformInertia => parts.platform_inertia = v,
            Self::Alpha1 => parts.alpha1 = v,
            Self::Alpha2 => parts.alpha2 = v,
            Self::Gamma => parts.gamma = v,
            Self::Eta1 => parts.eta1 = v,
            Self::Eta2 => parts.eta2 = v,
            Self::Eta3 => parts.eta3 = v,
            Self::NoiseRelativeAmplitude => file.noise.relative_amplitude = v,
            Self::DisturbanceScale => {
                let d = &mut file.disturbance;
                d.pulses.iter_mut().for_each(|p| p.torque_nm *= v);
                d.sines.iter_mut().for_each(|s| s.amplitude_nm *= v);
            }
            Self::TrajectoryAmplitudeScale => {
                let terms = &mut file.trajectory.terms;
                terms.iter_mut().for_each(|t| t.amplitude_deg *= v);
            }
            Self::TrajectoryFrequencyScale => {
                let terms = &mut file.trajectory.terms;
                terms.iter_mut().for_each(|t| t.frequency_hz *= v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_round_trip() {
        let mut names: Vec<_> = Quantity::ALL.iter().map(|q| q.name()).collect();
        for q in Quantity::ALL {
            assert_eq!(Quantity::from_name(q.name()), Some(q));
        }
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), Quantity::ALL.len());
        assert_eq!(Quantity::from_name("inertia"), None);
    }
}
