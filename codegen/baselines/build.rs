//! Compiles `generated/*.c` (written by the generation step) with the system C compiler at
//! `-O3`, the same baseline target as rustc's release profile (no `-march=native`), and
//! emits the default robot's `terms` under each emitter setting into `OUT_DIR`.

use rsp_codegen::{Emitter, Passes};

/// The emitter settings measured: all passes, each one off, none.
const VARIANTS: [(&str, Passes); 5] = [
    (
        "all",
        Passes {
            fold_constants: true,
            eliminate_common_subexpressions: true,
            eliminate_dead_code: true,
        },
    ),
    (
        "no_folding",
        Passes {
            fold_constants: false,
            eliminate_common_subexpressions: true,
            eliminate_dead_code: true,
        },
    ),
    (
        "no_cse",
        Passes {
            fold_constants: true,
            eliminate_common_subexpressions: false,
            eliminate_dead_code: true,
        },
    ),
    (
        "no_dce",
        Passes {
            fold_constants: true,
            eliminate_common_subexpressions: true,
            eliminate_dead_code: false,
        },
    ),
    (
        "none",
        Passes {
            fold_constants: false,
            eliminate_common_subexpressions: false,
            eliminate_dead_code: false,
        },
    ),
];

fn variants() {
    let path = "../../generated/ankle-3rcc.json";
    let text = std::fs::read_to_string(path).expect("the default graph");
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let mut graph = Emitter::new().parse(&text, path).expect("a valid graph");
    // Emitted plainly (no model interface), so the lone function keeps its name.
    graph.functions.retain(|f| f.name == "terms");
    let mut modules = String::new();
    for (name, passes) in VARIANTS {
        let mut e = Emitter::new();
        e.passes(passes);
        let emitted = e.emit(&graph).expect("emits");
        let ops = emitted.report.first().map_or(0, |r| r.ops.total());
        let file: syn::File = syn::parse2(emitted.tokens).expect("parses");
        std::fs::write(
            out.join(format!("terms_{name}.rs")),
            prettyplease::unparse(&file),
        )
        .expect("writes");
        modules.push_str(&format!(
            "/// the bundle `terms` emitted with `{name}`: {ops} operations.\npub mod {name} {{\n    include!(concat!(env!(\"OUT_DIR\"), \"/terms_{name}.rs\"));\n}}\n"
        ));
    }
    std::fs::write(out.join("variants.rs"), modules).expect("writes");
}

fn main() {
    variants();
    let dir = std::path::Path::new("../../generated");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut build = cc::Build::new();
    build.opt_level(3).warnings(false);
    let mut sources: Vec<_> = std::fs::read_dir(dir)
        .expect("generated/ exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "c"))
        .collect();
    sources.sort();
    for s in &sources {
        println!("cargo:rerun-if-changed={}", s.display());
        build.file(s);
    }
    build.compile("rsp_casadi_c");
}
