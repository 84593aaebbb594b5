//! The image's memory map for cortex-m-rt's `link.x`: `memory.x` (an STM32H743's; with
//! the `qemu` feature, QEMU's mps2-an500's) as `memory.x` in the linker's search path, and
//! `-Tlink.x` for the binary (bare-metal targets only; the library builds anywhere).

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=memory-mps2-an500.x");
    println!("cargo:rerun-if-changed=build.rs");
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() != Ok("none") {
        return;
    }
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let memory: &[u8] = if std::env::var_os("CARGO_FEATURE_QEMU").is_some() {
        include_bytes!("memory-mps2-an500.x")
    } else {
        include_bytes!("memory.x")
    };
    std::fs::write(out.join("memory.x"), memory).expect("write memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
}
