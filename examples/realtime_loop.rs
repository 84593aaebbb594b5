//! Linking the runtime into a 1 kHz control loop.
//!
//! The STBC runs on the generated model of the default robot; a simulated plant stands in
//! for the hardware (on a real robot, `read_sensors` and `write_torques` talk to it). The
//! loop is paced by the wall clock for 10 s; each tick's control latency (sensors to torque
//! command: one model evaluation and the control law) is recorded, and a tick whose command
//! is ready after its deadline counts as a miss. Then 10⁶ unpaced ticks give the latency
//! distribution's tail.
//!
//! ```sh
//! cargo run --release --example realtime_loop           # sleep, then spin the last 100 µs
//! cargo run --release --example realtime_loop -- --spin # spin the whole period (one core busy)
//! ```
//! (Latencies on a desktop OS include scheduler noise; a real-time kernel and a pinned,
//! isolated core make the tail meaningful.)

use std::time::{Duration, Instant};

use rsp_model::shipped::ankle_3rcc;
use rsp_runtime::control::{Controller, Measurement, Stbc};
use rsp_runtime::integrate::rk4;
use rsp_runtime::{Model, Vec3};
use rsp_sim::{Sinusoid, Trajectory};

const PERIOD: Duration = Duration::from_millis(1);

/// The simulated robot: state `[x, xdot]`, integrated by RK4 over one period.
struct Plant {
    model: ankle_3rcc::Model,
    state: nalgebra::SVector<f64, 6>,
}

impl Plant {
    fn read_sensors(&self) -> (Vec3, Vec3) {
        (
            self.state.fixed_rows::<3>(0).into_owned(),
            self.state.fixed_rows::<3>(3).into_owned(),
        )
    }

    fn write_torques(&mut self, tau: &Vec3) {
        let model = &self.model;
        let dt = PERIOD.as_secs_f64() / 4.0;
        for _ in 0..4 {
            if let Ok(next) = rk4(0.0, &self.state, dt, |_, y| {
                let (x, xdot) = (
                    y.fixed_rows::<3>(0).into_owned(),
                    y.fixed_rows::<3>(3).into_owned(),
                );
                let xddot = model
                    .forward_dynamics(&x, &xdot, tau, &Vec3::zeros())?
                    .xddot;
                Ok::<_, rsp_runtime::ModelError>(nalgebra::SVector::<f64, 6>::from_iterator(
                    xdot.iter().chain(xddot.iter()).copied(),
                ))
            }) {
                self.state = next;
            }
        }
    }
}

fn percentile(sorted: &[Duration], p: f64) -> Duration {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted.get(i).copied().unwrap_or_default()
}

fn report(label: &str, latencies: &mut [Duration]) {
    latencies.sort_unstable();
    println!(
        "{label}: p50 {:?}, p99 {:?}, p99.9 {:?}, max {:?} over {} ticks",
        percentile(latencies, 0.5),
        percentile(latencies, 0.99),
        percentile(latencies, 0.999),
        latencies.last().copied().unwrap_or_default(),
        latencies.len()
    );
}

fn main() {
    let model = ankle_3rcc::model();
    let mut plant = Plant {
        model: ankle_3rcc::model(),
        state: nalgebra::SVector::zeros(),
    };
    let mut controller =
        Stbc::new(rsp_experiment::scenario::Gains::defaults(PERIOD.as_secs_f64()).stbc);
    let dfpf = Trajectory {
        ramp: 2.0,
        axes: [
            vec![],
            vec![Sinusoid {
                amplitude: 25f64.to_radians(),
                frequency: 0.2,
                phase: 0.0,
            }],
            vec![],
        ],
    };
    let ticks = 10_000;
    let mut latencies = Vec::with_capacity(ticks);
    let spin = std::env::args().any(|a| a == "--spin");
    let (mut misses, mut worst_error, mut worst_lateness) = (0usize, 0.0f64, Duration::ZERO);
    let start = Instant::now();
    for k in 0..ticks {
        let deadline = start + PERIOD * (k as u32 + 1);
        let release = start + PERIOD * k as u32;
        // Sleep most of the way, then spin: the OS sleep overshoots by tens of µs.
        if let Some(wait) = release
            .checked_duration_since(Instant::now())
            .and_then(|w| w.checked_sub(Duration::from_micros(100)))
            .filter(|_| !spin)
        {
            std::thread::sleep(wait);
        }
        while Instant::now() < release {
            std::hint::spin_loop();
        }
        let t0 = Instant::now();
        worst_lateness = worst_lateness.max(t0 - release);
        let (x, xdot) = plant.read_sensors();
        let t = k as f64 * PERIOD.as_secs_f64();
        let reference = dfpf.at(t);
        let tau = match model
            .terms(&x, &xdot)
            .and_then(|terms| controller.step(&Measurement { t, x, xdot }, &reference, &terms))
        {
            Ok(tau) => tau,
            Err(e) => {
                eprintln!("tick {k}: {e}; stopping");
                break;
            }
        };
        let ready = Instant::now();
        latencies.push(ready - t0);
        misses += usize::from(ready > deadline);
        worst_error = worst_error.max((reference.x - x).norm().to_degrees());
        plant.write_torques(&tau);
    }
    println!(
        "paced 1 kHz loop ({}), {:.2} s wall: {misses} deadline misses, latest wake-up {worst_lateness:?} after its release, max tracking error {worst_error:.4}°",
        if spin { "spinning" } else { "sleep + spin" },
        start.elapsed().as_secs_f64()
    );
    report("control latency (paced)", &mut latencies);

    let mut unpaced = Vec::with_capacity(1_000_000);
    let (x, xdot) = plant.read_sensors();
    let reference = dfpf.at(5.0);
    for k in 0..1_000_000 {
        let xk = x * (1.0 + 1e-9 * (k % 1000) as f64);
        let t0 = Instant::now();
        let _ = model.terms(&xk, &xdot).and_then(|terms| {
            controller.step(
                &Measurement {
                    t: 5.0,
                    x: xk,
                    xdot,
                },
                &reference,
                &terms,
            )
        });
        unpaced.push(t0.elapsed());
    }
    report("control latency (10⁶ unpaced ticks)", &mut unpaced);
}
