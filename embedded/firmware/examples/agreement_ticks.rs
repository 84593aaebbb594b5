//! The host's side of the target agreement check: `rsp_firmware::agreement_ticks` on this
//! machine, each tick printed as the QEMU image prints it (`scripts/embedded.sh` compares
//! the two outputs).

fn main() {
    rsp_firmware::agreement_ticks::<f64>(|tick| println!("f64 {tick}"));
    rsp_firmware::agreement_ticks::<f32>(|tick| println!("f32 {tick}"));
}
