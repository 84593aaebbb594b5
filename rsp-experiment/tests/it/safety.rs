//! The safety supervisor in the closed loop on the robot's own model: a scenario with a
//! patient profile runs the paper's controllers unchanged where nothing is wrong, a
//! reference that leaves the profile is refused before the run, and a reference beyond the
//! range of motion (past the pre-run check) is held inside it by every controller.

use crate::load;
use rsp_experiment::run::{self, Job};
use rsp_experiment::scenario::{self, ControllerKind, ScenarioError};
use rsp_runtime::safety::{self, Range, State, Supervisor};
use rsp_sim::{Outcome, Run, Sample, Simulation, Sinusoid, Trajectory};

/// The firmware's profile (`embedded/firmware/src/profile.rs`, a crate of its own
/// workspace), compiled here to be held to the file it copies.
#[path = "../../../embedded/firmware/src/profile.rs"]
mod firmware_profile;

/// The paper's four controllers.
const PAPER: [ControllerKind; 4] = [
    ControllerKind::Stbc,
    ControllerKind::Ctc,
    ControllerKind::Smc,
    ControllerKind::SmcTde,
];

/// `name` with the example patient profile.
fn supervised(name: &str) -> Result<scenario::Scenario, ScenarioError> {
    load(name).variant(|f| {
        f.safety = Some(scenario::schema::SafetySpec {
            profile: "patients/example.toml".into(),
        });
    })
}

#[test]
fn a_supervisor_that_finds_nothing_wrong_changes_no_run() {
    // Table IV's upper bound (a model 30 % heavy): no fault, every tick running, and the
    // run the same bits as without the supervisor; but for SMC+TDE's first two ticks,
    // where its delayed torque starts from zero and would drop the platform faster than
    // the profile's acceleration limit: shaped there, running after.
    let plain = load("table4-upper");
    let watched = supervised("table4-upper").unwrap();
    for k in PAPER {
        let (a, b) = (
            run::run(Job::new(&plain, k)).unwrap(),
            run::run(Job::new(&watched, k)).unwrap(),
        );
        assert_eq!(b.trace.len(), 10_000, "{}", k.name());
        let state = |s: &Sample| s.supervised.map(|d| (d.state, d.fault));
        let shaped: Vec<f64> = b
            .trace
            .iter()
            .filter(|s| state(s) != Some((State::Running, None)))
            .inspect(|s| assert_eq!(state(s), Some((State::Limiting, None)), "{}", k.name()))
            .map(|s| s.t)
            .collect();
        let strip = |s: &Sample| Sample {
            supervised: None,
            ..*s
        };
        if k == ControllerKind::SmcTde {
            assert_eq!(shaped, [0.0, 0.001]);
            let drop = a.trace[0].tau;
            assert!(drop.amax() < 0.25, "{drop:?}");
        } else {
            assert!(shaped.is_empty(), "{}: {shaped:?}", k.name());
            assert!(
                a.trace.iter().map(strip).eq(b.trace.iter().map(strip)),
                "{}",
                k.name()
            );
        }
    }
}

#[test]
fn the_firmwares_profile_is_the_example_patients_file_bit_for_bit() {
    let from_file = supervised("table4-upper").unwrap().safety.unwrap();
    assert_eq!(firmware_profile::example(), from_file);
    assert_eq!(
        firmware_profile::workspace(),
        rsp_model::workspace_box::half_widths()
    );
    assert_eq!(
        firmware_profile::example().validate(&firmware_profile::workspace()),
        Ok(())
    );
}

#[test]
fn a_reference_beyond_the_profile_is_refused_naming_the_time_and_axis() {
    let e = supervised("table4-upper")
        .unwrap()
        .variant(|f| f.trajectory.terms[0].amplitude_deg = 35.0)
        .unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("`trajectory`: the desired motion leaves the patient's profile at t = ")
            && text.contains("s: theta = -30.0134° is beyond the soft limit -30°"),
        "{text}"
    );
    // A profile that does not fit the robot's workspace is refused naming its field.
    let e = supervised("table4-upper")
        .unwrap()
        .variant(|f| f.workspace.psi_deg = 17.0)
        .unwrap_err();
    assert!(
        e.to_string().contains(
            "`safety.profile`: patients/example.toml: `hard.lower_deg[2]`: -18° lies beyond"
        ),
        "{e}"
    );
    // Its settings hold from 500 Hz to 10 kHz.
    let e = supervised("table4-upper")
        .unwrap()
        .variant(|f| f.control_rate_hz = 200.0)
        .unwrap_err();
    assert!(
        e.to_string().contains(
            "`safety`: the supervisor's settings hold for control rates of 500 to 10000 Hz"
        ),
        "{e}"
    );
    let e = load("table4-upper")
        .variant(|f| {
            f.safety = Some(scenario::schema::SafetySpec {
                profile: "patients/none.toml".into(),
            })
        })
        .unwrap_err();
    assert!(e.to_string().contains("cannot read"), "{e}");
}

#[test]
fn a_reference_beyond_the_range_of_motion_is_held_inside_it_by_every_controller() {
    // The scenario's own reference raised to 45° in theta after validation (as a faulty
    // reference generator would send it), at 0.3 Hz: 85°/s at its peak, beyond the
    // profile's 60°/s too. The plant is the robot's generated model.
    let s = supervised("table4-upper").unwrap();
    let profile = s.safety.unwrap();
    let beyond = Trajectory {
        ramp: 2.0,
        axes: [
            vec![],
            vec![Sinusoid {
                amplitude: 45f64.to_radians(),
                frequency: 0.3,
                phase: 0.0,
            }],
            vec![],
        ],
    };
    let plant = rsp_model::shipped::parametric(&s.plant);
    let controller_model = rsp_model::shipped::parametric(&s.controller_model);
    for k in PAPER {
        let mut controller = run::boxed_controller(&s, k).unwrap();
        let supervisor = Supervisor::new(profile, safety::Settings::at_period(s.settings.period));
        let r = Run::new(
            &controller_model,
            &mut *controller,
            (&beyond, &s.disturbance),
            run::noise(&s),
            s.settings,
            s.ankle,
        )
        .supervised(supervisor);
        let mut samples = Vec::new();
        let outcome = Simulation::new(&plant, r).run(|x| samples.push(*x));
        assert_eq!(outcome, Outcome::Completed, "{}", k.name());
        let worst = |range: &Range| excursion(&samples, range);
        let (soft, hard) = (worst(&profile.soft), worst(&profile.hard));
        let speed = samples.iter().map(|x| x.xdot.amax()).fold(0.0, f64::max);
        eprintln!(
            "{}: beyond soft {:.4}°, beyond hard {:.4}°, max speed {:.2}°/s",
            k.name(),
            soft.to_degrees(),
            hard.to_degrees(),
            speed.to_degrees()
        );
        assert_eq!(hard, 0.0, "{}", k.name());
        assert!(soft < 0.05f64.to_radians(), "{}: {soft}", k.name());
        assert!(speed <= profile.max_speed.amax(), "{}: {speed}", k.name());
        assert!(
            samples
                .iter()
                .any(|x| x.supervised.is_some_and(|d| d.state == State::Limiting))
        );
    }
}

/// The largest distance [rad] by which a sample's pose lies beyond `range`.
fn excursion(samples: &[Sample], range: &Range) -> f64 {
    samples
        .iter()
        .flat_map(|s| (0..3).map(move |i| (s.x[i] - range.upper[i]).max(range.lower[i] - s.x[i])))
        .fold(0.0, f64::max)
}

#[test]
fn a_drifting_pose_under_a_changing_disturbance_is_held_inside_the_hard_range() {
    // Table IV's disturbance scenario (its 0.5 N·m, 3 Hz torques on every joint) with the
    // example profile, theta's reading drifting at 20°/s from 3 s. The pose is distrusted
    // from the first inconsistent tick on; the stop dead-reckons on the rate, with the
    // model and the supervisor's observer evaluated at the predicted state, and so resists
    // the disturbance as it changes.
    let drift: scenario::schema::FaultSpec =
        toml::from_str("kind = \"drift\"\nstart_s = 3.0\naxis = \"theta\"\nrate_deg_s = 20.0")
            .unwrap();
    let s = load("table4-disturbance")
        .variant(|f| {
            f.safety = Some(scenario::schema::SafetySpec {
                profile: "patients/example.toml".into(),
            });
            f.faults = vec![drift];
        })
        .unwrap();
    let profile = s.safety.unwrap();
    for k in PAPER {
        let r = run::run(Job::new(&s, k)).unwrap();
        assert_eq!(r.outcome, Outcome::Completed, "{}", k.name());
        let first = r
            .trace
            .iter()
            .find_map(|x| x.supervised.and_then(|d| d.fault).map(|f| (x.t, f.name())));
        let (t, name) = first.unwrap();
        assert_eq!(name, "inconsistent", "{}", k.name());
        assert!((3.0..=3.005).contains(&t), "{}: {t}", k.name());
        let hard = excursion(&r.trace, &profile.hard);
        let speed = r.trace.iter().map(|x| x.xdot.amax()).fold(0.0, f64::max);
        eprintln!(
            "{}: detected at {t:.3} s, beyond hard {:.4}°, max speed {:.1}°/s",
            k.name(),
            hard.max(0.0).to_degrees(),
            speed.to_degrees()
        );
        assert!(hard <= 0.0, "{}: {hard}", k.name());
        assert!(
            r.trace
                .iter()
                .any(|x| x.supervised.is_some_and(|d| d.state == State::Holding)),
            "{}",
            k.name()
        );
    }
}

#[test]
fn a_spasm_while_the_pose_is_distrusted_still_makes_the_supervisor_compliant() {
    // The supervised Table V case 1 with theta's reading drifting from 3 s (the pose
    // distrusted until a reset, the stop dead-reckoned on the rate, then holding), and a
    // spasm of 20 N·m pulsing 10 times a second from 3.5 to 4 s: the observer runs on the
    // prediction, so the spasm is found, yielded to through the distrust found again at
    // every tick, and held once calm and at rest.
    let faults: Vec<scenario::schema::FaultSpec> = [
        "kind = \"drift\"\nstart_s = 3.0\naxis = \"theta\"\nrate_deg_s = 20.0",
        "kind = \"spasm\"\nstart_s = 3.5\nend_s = 4.0\npeak_nm = 20.0\nfrequency_hz = 10.0",
    ]
    .iter()
    .map(|t| toml::from_str(t).unwrap())
    .collect();
    let s = load("supervised-table5-case1")
        .variant(|f| {
            f.duration_s = 5.0;
            f.faults = faults;
        })
        .unwrap();
    let profile = s.safety.unwrap();
    for &k in &s.controllers {
        let r = run::run(Job::new(&s, k)).unwrap();
        assert_eq!(r.outcome, Outcome::Completed, "{}", k.name());
        let state = |x: &Sample| x.supervised.map(|d| d.state);
        let spasm = r.trace.iter().find(|x| {
            x.supervised
                .is_some_and(|d| matches!(d.fault, Some(safety::Fault::Spasm { .. })))
        });
        let at = spasm.map_or(f64::NAN, |x| x.t);
        assert!(
            (3.5..3.6).contains(&at),
            "{}: spasm found at {at}",
            k.name()
        );
        let after: Vec<_> = r.trace.iter().filter(|x| x.t >= at).map(state).collect();
        let compliant = after
            .iter()
            .take_while(|s| **s == Some(State::Compliant))
            .count();
        assert!(
            compliant > 400,
            "{}: compliant for {compliant} ticks",
            k.name()
        );
        assert!(
            after[compliant..]
                .iter()
                .all(|s| *s == Some(State::Holding)),
            "{}",
            k.name()
        );
        assert!(excursion(&r.trace, &profile.hard) <= 0.0, "{}", k.name());
    }
}
