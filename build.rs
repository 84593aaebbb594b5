//! Emits the shipped model module from `generated/*.json` (see `src/generated.rs`) and the
//! parameter names of `codegen/contract.json` (see `src/params.rs`).

use std::path::Path;

fn main() {
    println!("cargo:rerun-if-changed=generated");
    println!("cargo:rerun-if-changed=codegen/contract.json");
    let out_dir = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    let parameters = rsp_codegen::contract::parameters_source().unwrap_or_else(|e| panic!("{e}"));
    write_if_changed(&Path::new(&out_dir).join("parameters.rs"), &parameters);
    let mut graphs: Vec<_> = std::fs::read_dir("generated")
        .expect("generated/ exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    graphs.sort();
    let mut modules = String::new();
    for path in &graphs {
        println!("cargo:rerun-if-changed={}", path.display());
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{file}: {e}"));
        // Every shipped graph is a robot model: the contract's interface is required.
        let emitted = rsp_codegen::Emitter::for_model()
            .emit_file(&text, &file)
            .unwrap_or_else(|e| panic!("\n{e}\n"));
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default();
        let module = stem.replace(['-', '.'], "_");
        let target = Path::new(&out_dir).join(format!("{module}.rs"));
        write_if_changed(&target, &emitted.source);
        modules.push_str(&format!(
            "#[doc = \"Generated from `{file}`.\"]\npub mod {module} {{\n    include!(concat!(env!(\"OUT_DIR\"), \"/{module}.rs\"));\n}}\n"
        ));
    }
    write_if_changed(&Path::new(&out_dir).join("generated_models.rs"), &modules);
}

fn write_if_changed(path: &Path, content: &str) {
    if std::fs::read_to_string(path).ok().as_deref() != Some(content) {
        std::fs::write(path, content).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}
