//! rsp-codegen: rspm's expression graphs (JSON, `docs/graph-format.md`) to flat,
//! allocation-free Rust.
//!
//! One library serves both front doors, the root crate's `build.rs` and the
//! `rsp_gen_macros::model!` proc-macro, and writes the reviewed copy of the shipped model
//! that `rspm regen` commits (`generated/*.rs`, the same bytes `build.rs` compiles). Generation returns tokens or a string; writing
//! files is the caller's business, so everything here is testable without Cargo.
//!
//! ```no_run
//! let text = std::fs::read_to_string("generated/ankle-3rcc.json").unwrap();
//! let emitted = rsp_codegen::Emitter::new()
//!     .model_interface(true)
//!     .emit_file(&text, "generated/ankle-3rcc.json")
//!     .unwrap();
//! std::fs::write("model.rs", emitted.source).unwrap();
//! ```

pub mod contract;
mod emit;
pub mod error;
pub mod fuse;
pub mod hoist;
pub mod ir;
pub mod optimize;
pub mod schema;
pub mod validate;

use proc_macro2::TokenStream;
use quote::quote;

pub use emit::SSA_LIMIT;
pub use error::{GraphError, GraphErrors};
pub use ir::{Graph, OpCount};
pub use optimize::Passes;

/// What was emitted for one function.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FunctionReport {
    /// The function.
    pub name: String,
    /// Instructions in the graph.
    pub instructions: usize,
    /// Operations emitted, after the optimisations.
    pub ops: OpCount,
}

/// Emitted Rust.
#[derive(Debug, Clone)]
pub struct Emitted {
    /// The items (functions, output structs, the model interface if asked for).
    pub tokens: TokenStream,
    /// One entry per function.
    pub report: Vec<FunctionReport>,
    /// The provenance line.
    pub provenance: String,
}

/// A pretty-printed emitted file.
#[derive(Debug, Clone)]
pub struct EmittedFile {
    /// The Rust source, headed by its provenance.
    pub source: String,
    /// One entry per function.
    pub report: Vec<FunctionReport>,
}

/// The emitter and its options.
#[derive(Debug, Clone, Default)]
pub struct Emitter {
    passes: Passes,
    model_interface: bool,
    instantiated: bool,
}

impl Emitter {
    /// An emitter with every optimisation on.
    pub fn new() -> Self {
        Self::default()
    }

    /// Chooses the optimisations.
    pub fn passes(&mut self, passes: Passes) -> &mut Self {
        self.passes = passes;
        self
    }

    /// The emitter of a robot's model graph for a crate that other crates use: every
    /// optimisation, the model interface required and [instantiated](Self::instantiated).
    /// `build.rs` compiles the shipped graphs with it and `rspm regen` writes their
    /// reviewed copy (`generated/*.rs`) with it, so the two are the same bytes.
    pub fn for_model() -> Self {
        let mut emitter = Self::new();
        emitter.model_interface(true).instantiated(true);
        emitter
    }

    /// Whether the graph is a model: with `true`, the functions of `codegen/contract.json`'s
    /// model interface must be present with the contract's ports (a missing or mis-shaped
    /// one is an error naming it), and the emitted code also has a `Functions` type
    /// implementing `rsp_runtime::generated::ModelFunctions`, `Model` and `model()`. With
    /// `false` (the default) every function is emitted plainly, whatever its name.
    pub fn model_interface(&mut self, on: bool) -> &mut Self {
        self.model_interface = on;
        self
    }

    /// Whether the model interface is implemented for `Functions<f64>` and
    /// `Functions<f32>` each rather than for every `Functions<S>` (without the model
    /// interface, nothing changes). Generic code is compiled in every crate that uses it,
    /// at that crate's optimisation level; an instantiated implementation is compiled
    /// once, in the crate that includes the emitted code, whether or not both precisions
    /// are used, and called from the crates above it. The default, `false`, suits a model
    /// used in the crate that emits it (`rsp_gen_macros::model!`).
    pub fn instantiated(&mut self, on: bool) -> &mut Self {
        self.instantiated = on;
        self
    }

    /// Parses and validates a graph; `file` names it in errors.
    pub fn parse(&self, text: &str, file: &str) -> Result<Graph, GraphErrors> {
        validate::parse(text, file)
    }

    /// Emits the items of a validated graph.
    pub fn emit(&self, graph: &Graph) -> Result<Emitted, GraphErrors> {
        let mut sink = error::Sink::new(&graph.file);
        let optimized: Vec<ir::Function> = graph
            .functions
            .iter()
            .map(|f| optimize::optimize(f, self.passes))
            .collect();
        // The plant's function in the parametric form, split at `p` (see `hoist`).
        let split = (graph.form == schema::Form::Parametric)
            .then(|| optimized.iter().find(|f| f.name == emit::HOISTED))
            .flatten()
            .and_then(|f| {
                let p = f.inputs.iter().position(|port| port.name == "p")?;
                hoist::split(f, p)
            });
        let interface = self
            .model_interface
            .then(|| emit::interface(graph, split.as_ref(), self.instantiated, &mut sink))
            .flatten();
        let mut report = Vec::new();
        let mut functions: Vec<TokenStream> = Vec::new();
        for (f, o) in graph.functions.iter().zip(&optimized) {
            report.push(FunctionReport {
                name: f.name.clone(),
                instructions: f.body.len(),
                ops: OpCount::of(&o.body),
            });
            functions.push(emit::function(o, f.body.len()));
        }
        for f in split.iter().flat_map(|s| [&s.prelude, &s.rest]) {
            report.push(FunctionReport {
                name: f.name.clone(),
                instructions: f.body.len(),
                ops: OpCount::of(&f.body),
            });
            functions.push(emit::function(f, f.body.len()));
        }
        let p = &graph.provenance;
        let provenance = format!(
            "@generated by rsp-codegen {} from {} (graph schema v{}, {}, casadi {}, model {} sha256 {}). Do not edit.",
            env!("CARGO_PKG_VERSION"),
            graph.file,
            schema::SCHEMA_VERSION,
            p.generator,
            p.casadi,
            p.model_file,
            p.model_sha256
        );
        let model = &graph.model;
        let op_names = report.iter().map(|r| r.name.as_str());
        let op_counts = report
            .iter()
            .map(|r| proc_macro2::Literal::usize_unsuffixed(r.ops.total()));
        let tokens = quote! {
            /// Where this code came from.
            pub const PROVENANCE: &str = #provenance;
            /// Each function's emitted operation count.
            pub const OPERATIONS: &[(&str, usize)] = &[#((#op_names, #op_counts)),*];
            /// The robot's name.
            pub const MODEL_NAME: &str = #model;
            #interface
            #(#functions)*
        };
        sink.finish(Emitted {
            tokens,
            report,
            provenance,
        })
    }

    /// Parses, validates and emits a graph as a pretty-printed Rust file.
    pub fn emit_file(&self, text: &str, file: &str) -> Result<EmittedFile, GraphErrors> {
        let emitted = self.emit(&self.parse(text, file)?)?;
        let syntax: syn::File = syn::parse2(emitted.tokens).map_err(|e| {
            GraphErrors(vec![GraphError {
                location: error::Location {
                    file: file.to_owned(),
                    function: None,
                    instruction: None,
                },
                message: format!("emitted code does not parse (an emitter bug): {e}"),
            }])
        })?;
        let mut source = format!("// {}\n", emitted.provenance);
        for r in &emitted.report {
            source.push_str(&format!(
                "// {}: {} graph instructions -> {} operations\n",
                r.name,
                r.instructions,
                r.ops.total()
            ));
        }
        source.push('\n');
        source.push_str(&prettyplease::unparse(&syntax));
        Ok(EmittedFile {
            source,
            report: emitted.report,
        })
    }
}
