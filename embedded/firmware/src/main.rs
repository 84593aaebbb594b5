//! The image: reset, then the 1 kHz control loop of [`rsp_firmware::ControlLoop`] forever.
//!
//! A board support crate would read the encoders and the IMU and write the drives' torque
//! commands; here the measurement is a fixed pose read through `black_box` (so the
//! compiler can neither fold the model into constants nor drop it) and the torques are
//! handed to `black_box` in place of the drives. The reference is a 0.2 Hz dorsiflexion
//! of ±10° about the home pose.

#![no_std]
#![no_main]

use core::hint::black_box;
use core::panic::PanicInfo;

use cortex_m_rt::entry;
use rsp_firmware::{ControlLoop, PERIOD};
use rsp_runtime::control::Reference;
use rsp_runtime::{Real, Vec3};

/// The reference's amplitude [rad] and angular frequency [rad/s].
const AMPLITUDE: f64 = 10.0 * core::f64::consts::PI / 180.0;
const OMEGA: f64 = 2.0 * core::f64::consts::PI * 0.2;

#[entry]
fn main() -> ! {
    #[cfg(feature = "every-function")]
    keep_every_function();
    let mut control = ControlLoop::new();
    let mut tick: u32 = 0;
    loop {
        let t = f64::from(tick) * PERIOD;
        let (s, c) = (Real::sin(OMEGA * t), Real::cos(OMEGA * t));
        let reference = Reference {
            x: Vec3::new(0.0, AMPLITUDE * s, 0.0),
            xdot: Vec3::new(0.0, AMPLITUDE * OMEGA * c, 0.0),
            xddot: Vec3::new(0.0, -AMPLITUDE * OMEGA * OMEGA * s, 0.0),
        };
        let x = black_box(reference.x);
        let xdot = black_box(reference.xdot);
        // A pose the model rejects holds the drives (zero torque) until the next tick.
        let within_limits = control.joint_angles(&reference.x).is_ok();
        let tau = match control.tick(t, x, xdot, &reference) {
            Ok(tau) if within_limits => tau,
            _ => Vec3::zeros(),
        };
        black_box((tau, control.resistance_estimate()));
        tick = tick.wrapping_add(1);
    }
}

/// Takes the address of every generated function, so that each is in the image once, out
/// of line, under its own symbol: the size table's build (`every-function`), not the
/// shipped image, which keeps only what the loop calls (and may inline `ik`).
#[cfg(feature = "every-function")]
fn keep_every_function() {
    use rsp_firmware::ankle;
    black_box(ankle::ik as fn(_) -> _);
    black_box(ankle::jacobians as fn(_, _) -> _);
    black_box(ankle::dynamics as fn(_, _) -> _);
    black_box(ankle::terms as fn(_, _) -> _);
    black_box(ankle::terms_direct as fn(_, _) -> _);
    black_box(ankle::forward_dynamics as fn(_, _, _, _) -> _);
}

/// A panic cannot happen in the loop (nothing in it indexes, unwraps or divides
/// integers); should one, the drives stay at their last command and the core spins until
/// the watchdog resets it.
#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
