//! Emission: a validated (and optimised) graph to Rust tokens.
//!
//! Each function becomes `pub fn name(inputs) -> NameOutputs`: array inputs destructured
//! once, one assignment per instruction over `f64`, and the outputs returned by value in a
//! struct of fixed-size arrays (column-major). Nothing allocates, indexes or panics.
//!
//! A function of at most [`SSA_LIMIT`] operations is written as single assignments, one
//! `let vK = …;` per value in order (`v0, v1, …`), so that it reads as the math. A larger
//! one keeps its values in registers `r0, r1, …` (`let mut` locals, declared once)
//! assigned by a linear scan over each value's last use, as CasADi's own C does with its
//! work vector: one `let` per value nests one lexical scope per instruction, and rustc's
//! debug-info writer recurses once per scope, so at ~10,000 instructions it overflows its
//! stack. After `mem2reg` LLVM sees the same SSA either way, and the arithmetic is the same
//! expression for expression, so both forms compute the same bits.
//! A graph that has the model interface (`ik`, `dynamics`, `terms`, `forward_dynamics`)
//! also gets a `Functions` type implementing `rsp_runtime::generated::ModelFunctions`,
//! and `model()`.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use crate::error::Sink;
use crate::ir::{Binary, Function, Graph, Op, OpCount, Port, Unary, ValueId};
use crate::schema::Form;

fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

/// `terms_direct` -> `TermsDirect`.
fn camel(name: &str) -> String {
    name.split('_')
        .map(|w| {
            let mut c = w.chars();
            c.next()
                .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                .unwrap_or_default()
        })
        .collect()
}

fn outputs_type(f: &Function) -> Ident {
    format_ident!("{}Outputs", camel(&f.name))
}

fn shape(p: &Port) -> String {
    if p.cols == 1 {
        format!("{}", p.rows)
    } else {
        format!("{}×{} column-major", p.rows, p.cols)
    }
}

fn input_name(f: &Function, port: usize, index: usize) -> Ident {
    let name = f.inputs.get(port).map_or("input", |p| p.name.as_str());
    format_ident!("{}_{}", name, index)
}

/// A finite `f64` literal in Rust's shortest round-trip form (`{:?}`, which switches to an
/// exponent for very large and small magnitudes, unlike `Literal::f64_suffixed`).
fn literal(v: f64) -> TokenStream {
    format!("{v:?}f64")
        .parse()
        .unwrap_or_else(|_| Literal::f64_suffixed(v).into_token_stream())
}

/// The largest function (in emitted operations) written as single assignments; larger
/// ones reuse registers ([`allocate`]). The default robot's `ik` (438 baked, 514
/// parametric), `terms` (1,438, 1,864), `jacobians` (2,074, 2,790) and `forward_dynamics`
/// (1,056, 1,476) are below it; `dynamics` and `terms_direct` (8,564 and 8,594 baked, about
/// 9,400 parametric, from over 10,000 graph instructions) are above, near the ~10,000
/// nested scopes at which rustc's debug-info writer overflows its stack with one `let` per
/// value (measured with rustc 1.95: without the limit, a debug build of the root crate
/// overflows its stack in LLVM's `DwarfCompileUnit::createAndAddScopeChildren`). The limit
/// leaves a factor of two below that.
pub const SSA_LIMIT: usize = 4096;

/// Where a function's values live: the local of each value.
struct Slots {
    /// Local of each value (`usize::MAX` for inputs and constants).
    of: Vec<usize>,
    /// How many locals.
    count: usize,
    /// `v` for single assignments, `r` for reused registers.
    prefix: &'static str,
}

impl Slots {
    /// One local per value up to [`SSA_LIMIT`] operations, else registers reused by
    /// [`allocate`].
    fn of(f: &Function) -> Self {
        if OpCount::of(&f.body).total() > SSA_LIMIT {
            let (of, count) = allocate(f);
            return Self {
                of,
                count,
                prefix: "r",
            };
        }
        let mut count = 0;
        let of = f
            .body
            .iter()
            .map(|op| match op {
                Op::Input { .. } | Op::Const(_) => usize::MAX,
                Op::Unary(..) | Op::Binary(..) => {
                    count += 1;
                    count - 1
                }
            })
            .collect();
        Self {
            of,
            count,
            prefix: "v",
        }
    }

    /// The local `k`.
    fn local(&self, k: usize) -> Ident {
        format_ident!("{}{}", self.prefix, k)
    }
}

/// Register of each value (`usize::MAX` for inputs and constants), and the register count.
fn allocate(f: &Function) -> (Vec<usize>, usize) {
    let n = f.body.len();
    let mut last_use = vec![0usize; n];
    for (k, op) in f.body.iter().enumerate() {
        let mut touch = |v: ValueId| {
            if let Some(l) = last_use.get_mut(v) {
                *l = k;
            }
        };
        match *op {
            Op::Unary(_, a) => touch(a),
            Op::Binary(_, a, b) => {
                touch(a);
                touch(b);
            }
            Op::Input { .. } | Op::Const(_) => {}
        }
    }
    // Outputs are read at the end.
    for (_, values) in &f.outputs {
        for v in values {
            if let Some(l) = last_use.get_mut(*v) {
                *l = usize::MAX;
            }
        }
    }
    let mut register = vec![usize::MAX; n];
    let mut free: Vec<usize> = Vec::new();
    let mut count = 0;
    // Registers whose value dies at instruction k, freed after k reads its operands.
    let mut dying: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (k, op) in f.body.iter().enumerate() {
        if let Some(regs) = dying.get_mut(k) {
            free.append(regs);
        }
        if matches!(op, Op::Input { .. } | Op::Const(_)) {
            continue;
        }
        let r = free.pop().unwrap_or_else(|| {
            count += 1;
            count - 1
        });
        if let Some(slot) = register.get_mut(k) {
            *slot = r;
        }
        if let Some(list) = last_use.get(k).and_then(|l| dying.get_mut(*l)) {
            list.push(r);
        }
    }
    (register, count)
}

fn value(f: &Function, slots: &Slots, v: ValueId) -> TokenStream {
    match f.body.get(v) {
        Some(Op::Input { port, index }) => input_name(f, *port, *index).into_token_stream(),
        Some(Op::Const(c)) if c.is_sign_negative() => {
            let lit = literal(-c);
            quote!((-#lit))
        }
        Some(Op::Const(c)) => literal(*c).into_token_stream(),
        _ => slots
            .local(slots.of.get(v).copied().unwrap_or(usize::MAX))
            .into_token_stream(),
    }
}

use quote::ToTokens;

fn expression(f: &Function, slots: &Slots, op: &Op) -> TokenStream {
    let value = |v| value(f, slots, v);
    match *op {
        Op::Unary(u, a) => {
            let a = value(a);
            match u {
                Unary::Neg => quote!(-#a),
                Unary::Sq => quote!(#a * #a),
                Unary::Twice => quote!(2.0f64 * #a),
                Unary::Inv => quote!(1.0f64 / #a),
                Unary::Sqrt => quote!(#a.sqrt()),
                Unary::Abs => quote!(#a.abs()),
                Unary::Sin => quote!(#a.sin()),
                Unary::Cos => quote!(#a.cos()),
                Unary::Tan => quote!(#a.tan()),
                Unary::Asin => quote!(#a.asin()),
                Unary::Acos => quote!(#a.acos()),
                Unary::Atan => quote!(#a.atan()),
                Unary::Tanh => quote!(#a.tanh()),
                Unary::Exp => quote!(#a.exp()),
                Unary::Log => quote!(#a.ln()),
            }
        }
        Op::Binary(b, x, y) => {
            let (x, y) = (value(x), value(y));
            match b {
                Binary::Add => quote!(#x + #y),
                Binary::Sub => quote!(#x - #y),
                Binary::Mul => quote!(#x * #y),
                Binary::Div => quote!(#x / #y),
                Binary::Atan2 => quote!(#x.atan2(#y)),
                Binary::Pow | Binary::ConstPow => quote!(#x.powf(#y)),
                Binary::Min => quote!(#x.min(#y)),
                Binary::Max => quote!(#x.max(#y)),
                Binary::CopySign => quote!(#x.copysign(#y)),
            }
        }
        Op::Input { .. } | Op::Const(_) => quote!(),
    }
}

/// The doc comment of a function: what it computes, its ports, and its size.
fn function_doc(f: &Function, instructions_in: usize) -> Vec<String> {
    let c = OpCount::of(&f.body);
    let mut doc = vec![f.doc.clone(), String::new(), "Inputs:".to_owned()];
    doc.extend(
        f.inputs
            .iter()
            .map(|p| format!("- `{}`: {} [{}], {}", p.name, shape(p), p.units, p.doc)),
    );
    doc.push(String::new());
    doc.push("Outputs:".to_owned());
    doc.extend(
        f.outputs
            .iter()
            .map(|(p, _)| format!("- `{}`: {} [{}], {}", p.name, shape(p), p.units, p.doc)),
    );
    doc.push(String::new());
    doc.push(format!(
        "Emitted operations: {} ({} add/sub/mul/neg, {} divisions, {} square roots, {} other calls), from {} graph instructions.",
        c.total(),
        c.arithmetic,
        c.divisions,
        c.square_roots,
        c.transcendental,
        instructions_in
    ));
    doc
}

fn docs(lines: &[String]) -> TokenStream {
    lines
        .iter()
        .map(|l| {
            let l = format!(" {l}");
            quote!(#[doc = #l])
        })
        .collect()
}

/// One function and its outputs struct.
pub fn function(f: &Function, instructions_in: usize) -> TokenStream {
    let name = ident(&f.name);
    let out_ty = outputs_type(f);
    let mut used = vec![Vec::new(); f.inputs.len()];
    for (port, p) in used.iter_mut().zip(&f.inputs) {
        *port = vec![false; p.len()];
    }
    for op in &f.body {
        if let Op::Input { port, index } = op
            && let Some(slot) = used.get_mut(*port).and_then(|u| u.get_mut(*index))
        {
            *slot = true;
        }
    }
    let params = f.inputs.iter().map(|p| {
        let n = ident(&p.name);
        let len = Literal::usize_unsuffixed(p.len());
        quote!(#n: &[f64; #len])
    });
    let destructure = f
        .inputs
        .iter()
        .zip(&used)
        .enumerate()
        .map(|(port, (p, used))| {
            let n = ident(&p.name);
            let names = used.iter().enumerate().map(|(i, u)| {
                if *u {
                    input_name(f, port, i).into_token_stream()
                } else {
                    quote!(_)
                }
            });
            quote!(let [#(#names),*] = *#n;)
        });
    let slots = Slots::of(f);
    let mut assigned = vec![0usize; slots.count];
    for r in slots.of.iter().filter(|r| **r != usize::MAX) {
        if let Some(c) = assigned.get_mut(*r) {
            *c += 1;
        }
    }
    // Each local is declared by its first assignment, `mut` if it is reused.
    let mut declared = vec![false; slots.count];
    let assignments: Vec<TokenStream> = f
        .body
        .iter()
        .zip(&slots.of)
        .filter(|(op, _)| !matches!(op, Op::Input { .. } | Op::Const(_)))
        .map(|(op, r)| {
            let e = expression(f, &slots, op);
            let first = declared
                .get_mut(*r)
                .map(|d| !std::mem::replace(d, true))
                .unwrap_or(false);
            let reused = assigned.get(*r).is_some_and(|n| *n > 1);
            let r = slots.local(*r);
            match (first, reused) {
                (true, true) => quote!(let mut #r = #e;),
                (true, false) => quote!(let #r = #e;),
                (false, _) => quote!(#r = #e;),
            }
        })
        .collect();
    let fields = f.outputs.iter().map(|(p, _)| {
        let n = ident(&p.name);
        let len = Literal::usize_unsuffixed(p.len());
        let doc = format!(" `{}`: {} [{}], {}", p.name, shape(p), p.units, p.doc);
        quote!(#[doc = #doc] pub #n: [f64; #len])
    });
    let values = f.outputs.iter().map(|(p, values)| {
        let n = ident(&p.name);
        let vs = values.iter().map(|v| value(f, &slots, *v));
        quote!(#n: [#(#vs),*])
    });
    let fn_doc = docs(&function_doc(f, instructions_in));
    let struct_doc = format!(" Outputs of [`{}`].", f.name);
    quote! {
        #[doc = #struct_doc]
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct #out_ty {
            #(#fields,)*
        }

        #fn_doc
        #[must_use]
        #[allow(clippy::all)]
        pub fn #name(#(#params),*) -> #out_ty {
            #(#destructure)*
            #(#assignments)*
            #out_ty { #(#values,)* }
        }
    }
}

/// A function of the model interface: its name, its inputs (3-vectors, then `p` in the
/// parametric form) and its outputs with their entry counts.
type InterfaceFn = (
    &'static str,
    &'static [&'static str],
    &'static [(&'static str, usize)],
);

/// The functions the model interface needs.
const INTERFACE: &[InterfaceFn] = &[
    (
        "ik",
        &["x"],
        &[
            ("theta", 3),
            ("beta", 3),
            ("e", 9),
            ("j_a", 9),
            ("j_sigma", 9),
            ("j_p", 9),
        ],
    ),
    (
        "dynamics",
        &["x", "xdot"],
        &[("h", 9), ("c", 9), ("g", 3), ("hdot", 9)],
    ),
    (
        "terms",
        &["x", "xdot"],
        &[
            ("h", 9),
            ("c_xdot", 3),
            ("g", 3),
            ("hdot_xdot", 3),
            ("j_sigma", 9),
            ("j_a", 9),
        ],
    ),
    (
        "forward_dynamics",
        &["x", "xdot", "tau", "moment"],
        &[("xddot", 3), ("j_a", 9)],
    ),
];

const DIAGNOSTICS: &[(&str, usize)] = &[("reach_excess", 3), ("j_theta", 3), ("j_x", 9)];

/// The function whose parametric form is split at `p` ([`crate::hoist`]): the plant's,
/// evaluated at every integration stage with one parameter vector.
pub const HOISTED: &str = "forward_dynamics";

/// The `ModelFunctions` implementation, if the graph has the model interface; a graph
/// with some but not all of its functions, or with their ports wrong, is an error.
/// With `split` (the parametric [`HOISTED`] function split at `p`), `Functions` keeps the
/// prelude's values and calls the rest.
pub fn interface(
    graph: &Graph,
    split: Option<&crate::hoist::Split>,
    sink: &mut Sink,
) -> Option<TokenStream> {
    let present: Vec<_> = INTERFACE
        .iter()
        .map(|(name, ..)| graph.functions.iter().find(|f| f.name == *name))
        .collect();
    if present.iter().all(Option::is_none) {
        return None;
    }
    let parametric = graph.form == Form::Parametric;
    let mut ok = true;
    for ((name, inputs, outputs), f) in INTERFACE.iter().zip(&present) {
        let Some(f) = f else {
            sink.push(
                None,
                None,
                format!("the model interface needs a function `{name}`, which is missing"),
            );
            ok = false;
            continue;
        };
        let mut want: Vec<(&str, usize)> = inputs.iter().map(|i| (*i, 3)).collect();
        if parametric {
            want.push(("p", graph.parameters.len()));
        }
        let have: Vec<(&str, usize)> = f
            .inputs
            .iter()
            .map(|p| (p.name.as_str(), p.len()))
            .collect();
        if have != want {
            sink.push(
                Some(name),
                None,
                format!("the model interface needs inputs {want:?}, found {have:?}"),
            );
            ok = false;
        }
        for (out, len) in outputs.iter().chain(DIAGNOSTICS) {
            match f.outputs.iter().find(|(p, _)| p.name == *out) {
                Some((p, _)) if p.len() == *len => {}
                Some((p, _)) => {
                    sink.push(Some(name), None, format!("output `{out}` must have {len} entries for the model interface, found {}", p.len()));
                    ok = false;
                }
                None => {
                    sink.push(
                        Some(name),
                        None,
                        format!("the model interface needs an output `{out}`"),
                    );
                    ok = false;
                }
            }
        }
    }
    if !ok {
        return None;
    }
    let rt = quote!(::rsp_runtime::generated);
    let call = |name: &str| {
        let n = ident(name);
        let (inputs, _) = INTERFACE
            .iter()
            .find(|(f, ..)| *f == name)
            .map(|(_, i, o)| (*i, *o))
            .unwrap_or((&[], &[]));
        let args = inputs.iter().map(|i| ident(i));
        if parametric {
            quote!(#n(#(#args,)* &self.p))
        } else {
            quote!(#n(#(#args),*))
        }
    };
    let fields = |name: &str| -> Vec<TokenStream> {
        INTERFACE
            .iter()
            .find(|(f, ..)| *f == name)
            .map(|(_, _, outs)| {
                outs.iter()
                    .map(|(o, _)| {
                        let o = ident(o);
                        quote!(#o: o.#o)
                    })
                    .collect()
            })
            .unwrap_or_default()
    };
    let (ik_call, dyn_call, terms_call) = (call("ik"), call("dynamics"), call("terms"));
    let (ik_fields, dyn_fields, terms_fields) = (fields("ik"), fields("dynamics"), fields("terms"));
    let fd_fields = fields("forward_dynamics");
    let pre_len = split.and_then(|s| s.rest.inputs.iter().find(|p| p.name == "pre"));
    let fd_call = match (parametric, pre_len) {
        (true, Some(_)) => {
            let n = format_ident!("{}_hoisted", HOISTED);
            quote!(#n(x, xdot, tau, moment, &self.pre))
        }
        _ => call("forward_dynamics"),
    };
    let diag = quote!(diagnostics: #rt::Diagnostics { reach_excess: o.reach_excess, j_theta: o.j_theta, j_x: o.j_x });
    let l = &graph.limits;
    let (a, b, c) = (l.min_abs_j_theta, l.max_cond_j_x, l.min_abs_cos_theta);
    let (functions_struct, constructor) = if parametric {
        let n = Literal::usize_unsuffixed(graph.parameters.len());
        let names = graph.parameters.iter();
        let (pre_field, pre_init) = match pre_len {
            Some(port) => {
                let k = Literal::usize_unsuffixed(port.len());
                let prelude = format_ident!("{}_prelude", HOISTED);
                let doc =
                    format!(" `{HOISTED}_prelude(p)`: the parameter-only values of `{HOISTED}`.");
                (
                    quote!(#[doc = #doc] pre: [f64; #k],),
                    quote!(pre: #prelude(&p).pre,),
                )
            }
            None => (quote!(), quote!()),
        };
        (
            quote! {
                /// Names of the parameter vector's entries, in order.
                pub const PARAMETERS: [&str; #n] = [#(#names),*];

                /// The generated functions evaluated with one parameter vector (laid out as
                /// [`PARAMETERS`]), with what depends on it alone computed once.
                #[derive(Debug, Clone, Copy, PartialEq)]
                pub struct Functions {
                    /// The parameter vector.
                    p: [f64; #n],
                    #pre_field
                }

                impl Functions {
                    /// The functions with parameters `p`.
                    #[must_use]
                    pub fn new(p: [f64; #n]) -> Self {
                        Self { p, #pre_init }
                    }

                    /// The parameter vector.
                    #[must_use]
                    pub fn p(&self) -> &[f64; #n] {
                        &self.p
                    }
                }
            },
            quote! {
                /// The generated model with parameters `p` (laid out as [`PARAMETERS`]) and the
                /// singularity thresholds `limits`.
                #[must_use]
                pub fn model(p: [f64; #n], limits: ::rsp_runtime::Limits) -> Model {
                    ::rsp_runtime::GeneratedModel::new(Functions::new(p), limits)
                }
            },
        )
    } else {
        (
            quote! {
                /// The generated functions, parameters baked in.
                #[derive(Debug, Clone, Copy, PartialEq, Default)]
                pub struct Functions;
            },
            quote! {
                /// The generated model with the model file's singularity thresholds.
                #[must_use]
                pub fn model() -> Model {
                    ::rsp_runtime::GeneratedModel::new(Functions, LIMITS)
                }
            },
        )
    };
    Some(quote! {
        /// The model file's singularity thresholds.
        pub const LIMITS: ::rsp_runtime::Limits = ::rsp_runtime::Limits {
            min_abs_j_theta: #a,
            max_cond_j_x: #b,
            min_abs_cos_theta: #c,
        };

        #functions_struct

        impl #rt::ModelFunctions for Functions {
            fn ik(&self, x: &[f64; 3]) -> #rt::IkValues {
                let o = #ik_call;
                #rt::IkValues { #(#ik_fields,)* #diag }
            }

            fn dynamics(&self, x: &[f64; 3], xdot: &[f64; 3]) -> #rt::DynamicsValues {
                let o = #dyn_call;
                #rt::DynamicsValues { #(#dyn_fields,)* #diag }
            }

            fn terms(&self, x: &[f64; 3], xdot: &[f64; 3]) -> #rt::TermsValues {
                let o = #terms_call;
                #rt::TermsValues { #(#terms_fields,)* #diag }
            }

            fn forward_dynamics(
                &self,
                x: &[f64; 3],
                xdot: &[f64; 3],
                tau: &[f64; 3],
                moment: &[f64; 3],
            ) -> #rt::ForwardDynamicsValues {
                let o = #fd_call;
                #rt::ForwardDynamicsValues { #(#fd_fields,)* #diag }
            }
        }

        /// The generated model: an `rsp_runtime::Model`.
        pub type Model = ::rsp_runtime::GeneratedModel<Functions>;

        #constructor
    })
}
