//! The committed include/rspm.h is exactly cbindgen's reading of this crate (the drift
//! check): a change to the ABI that is not in the header fails here. `RSPM_BLESS=1`
//! rewrites the header.

use std::path::Path;

#[test]
fn the_committed_header_is_cbindgens_reading_of_the_crate() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config =
        cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen reads the crate")
        .write(&mut generated);
    let generated = String::from_utf8(generated).expect("UTF-8 header");
    let path = crate_dir.join("include/rspm.h");
    if std::env::var_os("RSPM_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write include/rspm.h");
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    rsp_test_support::assert_same_text(
        "include/rspm.h (RSPM_BLESS=1 rewrites it)",
        &committed,
        &generated,
    );
}
