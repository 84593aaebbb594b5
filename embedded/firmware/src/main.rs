//! The image: reset, then the 1 kHz control loop of [`rsp_firmware::ControlLoop`] forever,
//! supervised by the example patient's profile.
//!
//! A board support crate would read the encoders and the IMU and write the drives' torque
//! commands; here the measurement is the reference pose read through `black_box` (so the
//! compiler can neither fold the model into constants nor drop it) and the torques are
//! handed to `black_box` in place of the drives. The reference is
//! [`rsp_firmware::reference`], a 0.2 Hz dorsiflexion of ±10°. The model is evaluated in
//! `f64`, or with the `f32` feature in single precision (for a single-precision FPU).
//!
//! With the `qemu` feature the image is for QEMU's `mps2-an500` board (a Cortex-M7)
//! instead: it runs [`rsp_firmware::agreement_ticks`] with the model in `f64`, then in
//! `f32`, prints each tick over semihosting and exits, so that `scripts/embedded.sh` can
//! compare the target's numbers with the host's.

#![no_std]
#![no_main]

use core::panic::PanicInfo;

use cortex_m_rt::entry;

#[cfg(not(feature = "qemu"))]
#[entry]
fn main() -> ! {
    use core::hint::black_box;
    use rsp_firmware::profile::example;
    use rsp_firmware::{ControlLoop, PERIOD, reference};
    use rsp_runtime::Vec3;

    #[cfg(feature = "every-function")]
    keep_every_function();
    #[cfg(not(feature = "f32"))]
    type Loop = ControlLoop<f64>;
    #[cfg(feature = "f32")]
    type Loop = ControlLoop<f32>;
    // The example patient's profile validates (a host test checks it): without a valid
    // profile nothing moves.
    let Ok(mut control) = Loop::new(black_box(example())) else {
        loop {
            black_box(Vec3::zeros());
        }
    };
    let mut tick: u32 = 0;
    loop {
        let t = f64::from(tick) * PERIOD;
        let r = reference(t);
        let x = black_box(r.x);
        let xdot = black_box(r.xdot);
        // The reference's actuator angles, for the drives' position limits.
        black_box(control.joint_angles(&r.x).ok());
        // The supervisor's torques go to the drives in every state: the controller's, or a
        // stop's and a hold's after a fault (which an operator's reset ends).
        let decision = control.tick(t, x, xdot, &r);
        black_box((decision, control.resistance_estimate()));
        tick = tick.wrapping_add(1);
    }
}

#[cfg(feature = "qemu")]
#[entry]
fn main() -> ! {
    use cortex_m_semihosting::{debug, hprintln};
    #[cfg(feature = "every-function")]
    keep_every_function();
    rsp_firmware::agreement_ticks::<f64>(|tick| hprintln!("f64 {}", tick));
    rsp_firmware::agreement_ticks::<f32>(|tick| hprintln!("f32 {}", tick));
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        core::hint::spin_loop();
    }
}

/// Takes the address of every generated function in both precisions, so that each is in
/// the image once, out of line, under its own symbol: the size table's build
/// (`every-function`), not the shipped image, which keeps only what the loop calls
/// (inlined: the emitted functions are `#[inline(always)]`).
#[cfg(feature = "every-function")]
fn keep_every_function() {
    use core::hint::black_box;
    use rsp_firmware::ankle;
    macro_rules! keep {
        ($($t:ty),*) => {$(
            black_box(ankle::ik::<$t> as fn(_) -> _);
            black_box(ankle::jacobians::<$t> as fn(_, _) -> _);
            black_box(ankle::dynamics::<$t> as fn(_, _) -> _);
            black_box(ankle::terms::<$t> as fn(_, _) -> _);
            black_box(ankle::terms_direct::<$t> as fn(_, _) -> _);
            black_box(ankle::forward_dynamics::<$t> as fn(_, _, _, _) -> _);
        )*};
    }
    keep!(f64, f32);
    // The supervisor's tick, out of line, for its own row.
    black_box(rsp_runtime::safety::Supervisor::step as fn(_, _, _, _) -> _);
}

/// A panic cannot happen in the loop but for one unreachable bounds check in nalgebra's LU
/// (`docs/embedded.md`); should one, the drives stay at their last command and the core
/// spins until the watchdog resets it.
#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
