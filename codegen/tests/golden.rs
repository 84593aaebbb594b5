//! A byte-exact golden emission: `golden/every-op.json`, a small graph with each op of the
//! format once (and work for each optimisation), emits exactly `golden/every-op.rs`
//! (`golden_compiled.rs` compiles that file and checks what it computes).
//!
//! After a deliberate change to the emitter, review the difference and re-bless the file:
//! `RSPM_BLESS=1 cargo test -p rsp-codegen --test golden`.

use rsp_codegen::Emitter;

const GRAPH: &str = include_str!("golden/every-op.json");
const NAME: &str = "codegen/tests/golden/every-op.json";

#[test]
fn the_small_graph_emits_exactly_the_blessed_rust() {
    let source = Emitter::new().emit_file(GRAPH, NAME).unwrap().source;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/every-op.rs");
    if std::env::var_os("RSPM_BLESS").is_some() {
        std::fs::write(&path, &source).unwrap();
        return;
    }
    let kept = std::fs::read_to_string(&path).unwrap();
    if source != kept {
        let diff = similar::TextDiff::from_lines(&kept, &source);
        let diff = diff
            .unified_diff()
            .context_radius(2)
            .header("blessed", "emitted")
            .to_string();
        panic!(
            "the emission of {NAME} differs from {}: review the change, then re-bless it with \
             RSPM_BLESS=1 cargo test -p rsp-codegen --test golden\n{}",
            path.display(),
            diff.lines().take(40).collect::<Vec<_>>().join("\n")
        );
    }
}
