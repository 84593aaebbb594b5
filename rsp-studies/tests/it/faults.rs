//! The fault study: its rows against their runs, the supervisor's goals where the physics
//! allows them (docs/safety.md says where it does not), and a seeded property test over
//! random sequences of the faults a supervisor can ride out.

use rand::Rng;
use rsp_test_support as common;

use rsp_experiment::run::{self, Job};
use rsp_experiment::scenario::ControllerKind;
use rsp_sim::faults::{Fault, FaultKind};
use rsp_studies::faults::{self, Case, Study};

/// The catalogue's faults the supervisor keeps every run inside the hard range through:
/// the sensor's transient and pose-only faults, late ticks, a reference beyond the range
/// of motion, a spasm the motors can resist, and (on this robot and ankle) a lost actuator.
const RECOVERABLE: [&str; 7] = [
    "spike",
    "nan",
    "drift",
    "late",
    "reference",
    "spasm",
    "lost",
];

#[test]
fn the_catalogue_s_rows_hold_the_goals_where_the_physics_allows() {
    let study = Study::full();
    let runs = faults::run(&study).unwrap();
    assert_eq!(
        runs.len(),
        study.cases.len() * 2 * ControllerKind::EVERY.len()
    );
    let (_, profile) = faults::base().unwrap();
    for (row, result) in &runs {
        let case = study.cases.iter().find(|c| c.name == row.fault).unwrap();
        // Each row is its run's: recomputed from the trace.
        assert_eq!(*row, faults::row(case, &profile, row.supervisor, result));
        if !row.supervisor {
            assert_eq!(row.detect_ms, None);
            continue;
        }
        let what = format!("{}/{}", row.fault, row.controller);
        if RECOVERABLE.contains(&row.fault) {
            assert_eq!(row.max_hard_excursion_deg, 0.0, "{what}: {row:?}");
        }
        // The sensor's faults and a reversed actuator: detected within 5 ms, where the
        // supervisor is still running when the fault comes (it has stopped the unstable
        // element-wise law before: holding at rest, it sees no frozen reading move).
        let running = result
            .trace
            .iter()
            .find(|s| s.t >= faults::FAULT_START_S)
            .and_then(|s| s.supervised)
            .is_some_and(|d| d.state.passes_controller());
        if running && ["freeze", "spike", "nan", "drift", "reversed"].contains(&row.fault) {
            let ms = row.detect_ms.unwrap_or(f64::INFINITY);
            assert!(ms <= faults::DETECT_GOAL_MS + 1e-9, "{what}: {ms}");
        }
    }
    // Without a fault the supervisor detects nothing, but the unstable element-wise law.
    for (row, _) in &runs {
        if row.fault == "none" && row.supervisor {
            assert_eq!(
                row.detect_ms.is_some(),
                row.controller == "stbc-elementwise",
                "{row:?}"
            );
        }
    }
    // And the supervisor makes a difference: unsupervised, the reference fault leaves the
    // hard range for every controller but those that cannot follow it.
    let left = runs
        .iter()
        .filter(|(r, _)| r.fault == "reference" && !r.supervisor && r.max_hard_excursion_deg > 0.0)
        .count();
    assert!(left >= 5, "{left}");
}

/// A random fault the supervisor can ride out, from `start` [s]: a sensor's drift (which
/// leaves the pose distrusted, the supervisor holding on the measured rate) only if
/// `drift`.
fn random_fault(rng: &mut impl Rng, start: f64, drift: bool) -> Fault {
    let axis = rng.random_range(0..3);
    let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    let pick = if drift {
        2
    } else {
        [0, 1, 3, 4, 5][rng.random_range(0..5)]
    };
    let (kind, length) = match pick {
        0 => (
            FaultKind::Spike {
                axis,
                size: sign * rng.random_range(1.0..10.0f64).to_radians(),
            },
            f64::INFINITY,
        ),
        1 => (FaultKind::Nan { axis }, rng.random_range(0.01..0.1)),
        2 => (
            FaultKind::Drift {
                axis,
                rate: sign * rng.random_range(5.0..40.0f64).to_radians(),
            },
            f64::INFINITY,
        ),
        3 => (FaultKind::Late, rng.random_range(0.005..0.05)),
        4 => (
            FaultKind::Reference {
                axis,
                offset: sign * rng.random_range(20.0..60.0f64).to_radians(),
            },
            f64::INFINITY,
        ),
        _ => (
            // Within what the profile's 15 N·m motors resist (a 19.6 N·m spasm rising at 3.3
            // pulses a second is not, for CTC+RLPM: the motors saturate).
            FaultKind::Spasm {
                peak: rng.random_range(5.0..10.0),
                frequency: rng.random_range(1.0..4.0),
            },
            rng.random_range(0.2..1.0),
        ),
    };
    Fault {
        kind,
        start,
        end: start + length,
    }
}

#[test]
fn property_random_fault_sequences_never_leave_the_hard_range_with_the_supervisor() {
    // 100 seeded sequences of one to three faults from 2 s to 4 s of Table V case 1's 5 s
    // (the ankle on), each for a controller drawn from all of them. A drift, after which
    // the pose is not trusted again, comes last when it comes, once the others are over:
    // the single-fault condition (IEC 60601-1) of a degraded state, in which the
    // supervisor holds on a dead-reckoned pose until a reset (docs/safety.md).
    let (base, profile) = faults::base().unwrap();
    let mut rng = common::rng(2028);
    let sequences: Vec<(Vec<Fault>, ControllerKind)> = (0..100)
        .map(|_| {
            let n = rng.random_range(1..=3);
            let mut list: Vec<Fault> = (0..n)
                .map(|_| {
                    let start = rng.random_range(2.0..4.0);
                    random_fault(&mut rng, start, false)
                })
                .collect();
            list.sort_by(|a, b| a.start.total_cmp(&b.start));
            // The drift once the others are over (0.3 s after the last ends), if that is
            // within the run's first 4.7 s.
            let quiet = list
                .iter()
                .map(|f| if f.end.is_finite() { f.end } else { f.start })
                .fold(2.0, f64::max)
                + 0.3;
            if quiet < 4.7 && rng.random_bool(0.3) {
                let start = rng.random_range(quiet..4.7);
                list.push(random_fault(&mut rng, start, true));
            }
            let k = ControllerKind::EVERY[rng.random_range(0..ControllerKind::EVERY.len())];
            (list, k)
        })
        .collect();
    let none = Case {
        name: "sequence",
        fault: None,
        what: "",
    };
    let scenarios: Vec<_> = sequences
        .iter()
        .map(|(list, _)| {
            let mut s = faults::variant(&base, &none, Some(profile));
            s.faults.clone_from(list);
            s
        })
        .collect();
    let jobs: Vec<Job> = scenarios
        .iter()
        .zip(&sequences)
        .map(|(s, (_, k))| Job::new(s, *k))
        .collect();
    let results = rsp_experiment::parallel::run(&jobs, None, |_| ()).unwrap();
    let mut worst: f64 = 0.0;
    for ((list, k), result) in sequences.iter().zip(&results) {
        let row = faults::row(&none, &profile, true, result);
        worst = worst.max(row.max_soft_excursion_deg);
        assert_eq!(
            row.max_hard_excursion_deg,
            0.0,
            "{} under {list:?}: {row:?}",
            k.name()
        );
        assert!(
            result.stable(),
            "{} under {list:?}: {:?}",
            k.name(),
            result.outcome
        );
    }
    eprintln!(
        "{} random fault sequences: none left the hard range; at most {worst:.3}° beyond the soft one",
        sequences.len()
    );
    // The runs are their own: one again alone gives the same trace.
    let again = run::run(jobs[0]).unwrap();
    assert!(again.trace == results[0].trace);
}
