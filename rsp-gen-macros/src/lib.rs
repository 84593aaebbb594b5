//! `model!("path/to/graph.json")`: the functions of an rspm expression graph, emitted into
//! the calling module at compile time by the same emitter as rspm's `build.rs`.
//!
//! ```ignore
//! mod my_robot {
//!     rsp_gen_macros::model!("generated/my-robot.json", model_interface = true);
//! }
//! let model = my_robot::model(); // an rsp_runtime::Model
//! ```
//!
//! `model_interface = true` is `rsp_codegen::Emitter::model_interface(true)`: the graph
//! must have the functions of `codegen/contract.json`'s model interface (a missing or
//! mis-shaped one is an error naming it), and `Functions`, `Model` and `model()` are
//! emitted with them. Without it (or with `false`) every function is emitted plainly,
//! whatever its name.
//!
//! The path is relative to the calling crate's root (`CARGO_MANIFEST_DIR`); absolute paths
//! are refused so that a crate builds the same anywhere. A test harness that compiles code
//! outside the crate (trybuild) may set `RSP_GEN_MACROS_BASE_DIR` to the directory paths
//! are relative to. The crate is rebuilt when the graph changes. A bad graph is a
//! `compile_error!` at the macro call naming the file, the function and the instruction.
//! Models with the model interface refer to `::rsp_runtime`, which the calling crate must
//! depend on.

use std::path::{Path, PathBuf};

use proc_macro::TokenStream;
use quote::quote;
use syn::parse::{Parse, ParseStream};
use syn::{LitBool, LitStr, Token, parse_macro_input};

/// `"path"` then optionally `, model_interface = true|false`.
struct Args {
    path: LitStr,
    model_interface: bool,
}

impl Parse for Args {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let path = input.parse()?;
        let mut model_interface = false;
        if input.parse::<Option<Token![,]>>()?.is_some() && !input.is_empty() {
            let key: syn::Ident = input.parse()?;
            if key != "model_interface" {
                return Err(syn::Error::new(
                    key.span(),
                    format!("unknown option `{key}`: the only option is `model_interface = true`"),
                ));
            }
            input.parse::<Token![=]>()?;
            model_interface = input.parse::<LitBool>()?.value;
            input.parse::<Option<Token![,]>>()?;
        }
        Ok(Self {
            path,
            model_interface,
        })
    }
}

/// Emits the functions of the graph file named by the string literal; with
/// `model_interface = true`, also the `rsp_runtime::Model` they make.
#[proc_macro]
pub fn model(input: TokenStream) -> TokenStream {
    let args = parse_macro_input!(input as Args);
    expand(&args.path, args.model_interface)
        .unwrap_or_else(syn::Error::into_compile_error)
        .into()
}

fn base_dir() -> Option<PathBuf> {
    std::env::var_os("RSP_GEN_MACROS_BASE_DIR")
        .or_else(|| std::env::var_os("CARGO_MANIFEST_DIR"))
        .map(PathBuf::from)
}

fn expand(lit: &LitStr, model_interface: bool) -> syn::Result<proc_macro2::TokenStream> {
    let error = |message: String| syn::Error::new(lit.span(), message);
    let relative = lit.value();
    if Path::new(&relative).is_absolute() {
        return Err(error(format!(
            "`{relative}`: give the graph's path relative to the crate root, not an absolute path"
        )));
    }
    let base = base_dir()
        .ok_or_else(|| error("CARGO_MANIFEST_DIR is not set: build with cargo".into()))?;
    let path = base.join(&relative);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| error(format!("{}: cannot read the graph: {e}", path.display())))?;
    let mut emitter = rsp_codegen::Emitter::new();
    emitter.model_interface(model_interface);
    let emitted = emitter
        .parse(&text, &relative)
        .and_then(|graph| emitter.emit(&graph))
        .map_err(|e| error(e.to_string()))?;
    let tokens = emitted.tokens;
    let include = path.display().to_string();
    Ok(quote! {
        // Rebuild when the graph changes.
        const _: &[u8] = include_bytes!(#include);
        #tokens
    })
}
