//! Compiles `generated/*.c` (written by the generation step) with the system C compiler
//! twice, at `-O3` for the same baseline target as rustc's release profile and at
//! `-O3 -march=native` (the build machine's CPU, symbols renamed `native_*`), and emits the
//! default robot's `terms` under each emitter setting into `OUT_DIR`.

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

/// The x86-64 features `-march=native` can turn on, as the C compiler's predefined macro and
/// as `is_x86_feature_detected!` names them: the native build's run-time check.
const X86_FEATURES: [(&str, &str); 26] = [
    ("__SSE3__", "sse3"),
    ("__SSSE3__", "ssse3"),
    ("__SSE4_1__", "sse4.1"),
    ("__SSE4_2__", "sse4.2"),
    ("__POPCNT__", "popcnt"),
    ("__AVX__", "avx"),
    ("__AVX2__", "avx2"),
    ("__FMA__", "fma"),
    ("__F16C__", "f16c"),
    ("__BMI__", "bmi1"),
    ("__BMI2__", "bmi2"),
    ("__LZCNT__", "lzcnt"),
    ("__AVX512F__", "avx512f"),
    ("__AVX512CD__", "avx512cd"),
    ("__AVX512DQ__", "avx512dq"),
    ("__AVX512BW__", "avx512bw"),
    ("__AVX512VL__", "avx512vl"),
    ("__AVX512IFMA__", "avx512ifma"),
    ("__AVX512VBMI__", "avx512vbmi"),
    ("__AVX512VBMI2__", "avx512vbmi2"),
    ("__AVX512VNNI__", "avx512vnni"),
    ("__AVX512BITALG__", "avx512bitalg"),
    ("__AVX512VPOPCNTDQ__", "avx512vpopcntdq"),
    ("__AVX512BF16__", "avx512bf16"),
    ("__AVX512FP16__", "avx512fp16"),
    ("__AVXVNNI__", "avxvnni"),
];

/// The C sources of `generated/`, sorted.
fn sources() -> Vec<std::path::PathBuf> {
    let dir = std::path::Path::new("../../generated");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut sources: Vec<_> = std::fs::read_dir(dir)
        .expect("generated/ exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "c"))
        .collect();
    sources.sort();
    for s in &sources {
        println!("cargo:rerun-if-changed={}", s.display());
    }
    sources
}

/// A C file that includes `source` with every symbol it defines outside itself renamed
/// `native_<name>`: the exported functions (`CASADI_SYMBOL_EXPORT`, one `#define` each)
/// and the prefixed helpers (`casadi_sq`, …, through CasADi's own `CASADI_CODEGEN_PREFIX`),
/// so that a second compile links beside the first.
fn renamed(source: &std::path::Path) -> String {
    let text = std::fs::read_to_string(source).expect("reads a generated C file");
    let prefix = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("#define CASADI_PREFIX(ID) "))
        .find_map(|rest| rest.strip_suffix(" ## ID"))
        .unwrap_or_else(|| panic!("{}: no CASADI_PREFIX(ID) default", source.display()));
    let mut c = format!(
        "/* {} compiled a second time, its symbols renamed native_<name> (build.rs). */\n\
         #define CASADI_CODEGEN_PREFIX\n#define CODEGEN_PREFIX native_{prefix}\n",
        source.display()
    );
    for line in text.lines() {
        let Some(rest) = line.strip_prefix("CASADI_SYMBOL_EXPORT ") else {
            continue;
        };
        let name = rest
            .split('(')
            .next()
            .and_then(|head| head.split_whitespace().last())
            .map(|n| n.trim_start_matches('*'))
            .unwrap_or_else(|| panic!("{}: an export without a name", source.display()));
        c.push_str(&format!("#define {name} native_{name}\n"));
    }
    let path = source.canonicalize().expect("the source's absolute path");
    c.push_str(&format!("#include \"{}\"\n", path.display()));
    c
}

/// The x86-64 features the C compiler's `-march=native` turns on here, as Rust names them.
fn native_features(build: &cc::Build) -> Vec<&'static str> {
    let mut cmd = build.get_compiler().to_command();
    cmd.args(["-march=native", "-dM", "-E", "-x", "c", "-"]);
    cmd.stdin(std::process::Stdio::null());
    let out = cmd
        .output()
        .expect("the C compiler lists its predefined macros");
    let macros = String::from_utf8_lossy(&out.stdout);
    let defined: Vec<&str> = macros
        .lines()
        .filter_map(|l| l.strip_prefix("#define "))
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    X86_FEATURES
        .iter()
        .filter(|(m, _)| defined.contains(m))
        .map(|(_, f)| *f)
        .collect()
}

/// CasADi's C twice: at `-O3` for the baseline target (rustc's release profile's, no
/// `-march`), and at `-O3 -march=native` with its symbols renamed (see [`renamed`]), the
/// compiler's default floating-point contraction kept (gcc's `-ffp-contract=fast` for GNU
/// C: `a · b + c` may become one fused multiply-add where the CPU has it).
fn casadi_c() {
    let sources = sources();
    let mut build = cc::Build::new();
    build.opt_level(3).warnings(false);
    for s in &sources {
        build.file(s);
    }
    build.compile("rsp_casadi_c");

    let out = std::path::PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let mut native = cc::Build::new();
    native.opt_level(3).warnings(false).flag("-march=native");
    for s in &sources {
        let stem = s
            .file_stem()
            .and_then(|s| s.to_str())
            .expect("a UTF-8 name");
        let wrapper = out.join(format!("native_{}.c", stem.replace(['-', '.'], "_")));
        std::fs::write(&wrapper, renamed(s)).expect("writes");
        native.file(wrapper);
    }
    let x86 = std::env::var("CARGO_CFG_TARGET_ARCH").is_ok_and(|a| a == "x86_64");
    let features = if x86 {
        native_features(&native)
    } else {
        Vec::new()
    };
    native.compile("rsp_casadi_c_native");
    let checks: String = features
        .iter()
        .map(|f| format!("    if !std::arch::is_x86_feature_detected!(\"{f}\") {{ missing.push(\"{f}\"); }}\n"))
        .collect();
    let body = if features.is_empty() {
        "Vec::new()".to_owned()
    } else {
        format!("let mut missing = Vec::new();\n{checks}    missing")
    };
    let list: String = features.iter().map(|f| format!("\"{f}\", ")).collect();
    std::fs::write(
        out.join("native_features.rs"),
        format!(
            "/// The x86-64 features the C compiler's `-march=native` turned on when this crate \
             was built (none listed off x86-64).\n\
             pub const NATIVE_FEATURES: &[&str] = &[{list}];\n\
             /// The ones of [`NATIVE_FEATURES`] the running CPU lacks.\n\
             #[must_use]\n\
             pub fn native_missing() -> Vec<&'static str> {{\n    {body}\n}}\n"
        ),
    )
    .expect("writes");
}

fn main() {
    variants();
    casadi_c();
}
