//! Emission: a validated (and optimised) graph to Rust tokens.
//!
//! Each function becomes `pub fn name<T: Real>(inputs) -> NameOutputs<T>`, generic over
//! `rsp_runtime::Real` (`f64`, `f32`, `Lanes<f64, N>`): array inputs destructured once, one
//! assignment per instruction, constants as `T::from_f64(c)`, and the outputs returned by
//! value in a struct of fixed-size arrays (column-major), plus a `NameKernel` for the
//! batch path (`rsp_runtime::batch`). Nothing allocates, indexes or panics.
//!
//! A product whose only use is a sum is written into it as one `a.mul_add(b, c)`
//! ([`crate::fuse`]): the same two roundings for `f64` and `f32` (so the scalar functions
//! compute the graph's bits), one FMA instruction in the batch path's wide kernels. It
//! also computes each such product where it is consumed, which shortens what the compiler
//! must keep live.
//!
//! A function of at most [`SSA_LIMIT`] operations is written as single assignments, one
//! `let vK = …;` per value in order (`v0, v1, …`), so that it reads as the math. A larger
//! one keeps its values in registers `r0, r1, …` (`let mut` locals, declared once)
//! assigned by a linear scan over each value's last use, as CasADi's own C does with its
//! work vector: one `let` per value nests one lexical scope per instruction, and rustc's
//! debug-info writer recurses once per scope, so at ~10,000 instructions it overflows its
//! stack. After `mem2reg` LLVM sees the same SSA either way, and the arithmetic is the same
//! expression for expression, so both forms compute the same bits.
//! With [`crate::Emitter::model_interface`], a graph also gets the model interface of
//! `codegen/contract.json` (`ik`, `dynamics`, `terms`, `forward_dynamics`): a `Functions`
//! type implementing `rsp_runtime::generated::ModelFunctions`, whose methods return the
//! runtime's own value types, and `model()`.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use crate::contract::{Contract, PortSpec};
use crate::error::Sink;
use crate::fuse::{Factors, Fusion};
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
    /// One local per emitted value up to [`SSA_LIMIT`] operations, else registers reused
    /// by [`allocate`]. Products absorbed into a multiply-add get none.
    fn of(f: &Function, fusion: &Fusion) -> Self {
        if OpCount::of(&f.body).total() > SSA_LIMIT {
            let (of, count) = allocate(f, fusion);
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
            .enumerate()
            .map(|(k, op)| match op {
                Op::Input { .. } | Op::Const(_) => usize::MAX,
                _ if fusion.absorbed(k) => usize::MAX,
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

/// Register of each value (`usize::MAX` for inputs, constants and absorbed products), and
/// the register count. A multiply-add reads its product's factors where it stands.
fn allocate(f: &Function, fusion: &Fusion) -> (Vec<usize>, usize) {
    let n = f.body.len();
    let mut last_use = vec![0usize; n];
    for k in 0..n {
        for v in fusion.operands(f, k) {
            if let Some(l) = last_use.get_mut(v) {
                *l = k;
            }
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
        if matches!(op, Op::Input { .. } | Op::Const(_)) || fusion.absorbed(k) {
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
            quote!(T::from_f64(-#lit))
        }
        Some(Op::Const(c)) => {
            let lit = literal(*c);
            quote!(T::from_f64(#lit))
        }
        _ => slots
            .local(slots.of.get(v).copied().unwrap_or(usize::MAX))
            .into_token_stream(),
    }
}

use quote::ToTokens;

/// `-v`, a negative constant written as such.
fn negated(f: &Function, slots: &Slots, v: ValueId) -> TokenStream {
    match f.body.get(v) {
        Some(Op::Const(c)) => {
            let lit = literal(c.abs());
            if c.is_sign_negative() {
                quote!(T::from_f64(#lit))
            } else {
                quote!(T::from_f64(-#lit))
            }
        }
        _ => {
            let v = value(f, slots, v);
            quote!(-#v)
        }
    }
}

fn expression(f: &Function, slots: &Slots, fusion: &Fusion, k: usize, op: &Op) -> TokenStream {
    let value = |v| value(f, slots, v);
    if let Some(m) = fusion.mul_add(k) {
        let (a, b) = match m.factors {
            Factors::Product(a, b) => (a, value(b)),
            Factors::Square(a) => (a, value(a)),
            Factors::Twice(a) => (a, value(a)),
        };
        let a = match (m.factors, m.negated) {
            (Factors::Twice(_), false) => quote!(T::from_f64(2.0f64)),
            (Factors::Twice(_), true) => quote!(T::from_f64(-2.0f64)),
            (_, false) => value(a),
            // A constant's negation is a literal; a value's needs parentheses as receiver
            // (`-a.mul_add(b, c)` would negate the sum).
            (_, true) if matches!(f.body.get(a), Some(Op::Const(_))) => negated(f, slots, a),
            (_, true) => {
                let a = value(a);
                quote!((-#a))
            }
        };
        let c = if m.addend_negated {
            negated(f, slots, m.addend)
        } else {
            value(m.addend)
        };
        return quote!(#a.mul_add(#b, #c));
    }
    match *op {
        Op::Unary(u, a) => {
            let a = value(a);
            match u {
                Unary::Neg => quote!(-#a),
                Unary::Sq => quote!(#a * #a),
                Unary::Twice => quote!(T::from_f64(2.0f64) * #a),
                Unary::Inv => quote!(T::from_f64(1.0f64) / #a),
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
fn function_doc(f: &Function, fusion: &Fusion, instructions_in: usize) -> Vec<String> {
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
    doc.push(format!(
        "Of the sums, {} absorb a product as one `mul_add` (see `Real::mul_add`).",
        fusion.count()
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
        quote!(#n: &[T; #len])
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
    let fusion = Fusion::of(f);
    let slots = Slots::of(f, &fusion);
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
        .enumerate()
        .filter(|(k, (op, _))| {
            !matches!(op, Op::Input { .. } | Op::Const(_)) && !fusion.absorbed(*k)
        })
        .map(|(k, (op, r))| {
            let e = expression(f, &slots, &fusion, k, op);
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
        quote!(#[doc = #doc] pub #n: [T; #len])
    });
    let values = f.outputs.iter().map(|(p, values)| {
        let n = ident(&p.name);
        let vs = values.iter().map(|v| value(f, &slots, *v));
        quote!(#n: [#(#vs),*])
    });
    let fn_doc = docs(&function_doc(f, &fusion, instructions_in));
    let struct_doc = format!(" Outputs of [`{}`].", f.name);
    let kernel = kernel(f);
    let columns = column_names(f);
    quote! {
        #[doc = #struct_doc]
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct #out_ty<T = f64> {
            #(#fields,)*
        }

        #columns

        #fn_doc
        #[must_use]
        #[inline(always)]
        #[allow(clippy::all)]
        pub fn #name<T: ::rsp_runtime::Real>(#(#params),*) -> #out_ty<T> {
            #(#destructure)*
            #(#assignments)*
            #out_ty { #(#values,)* }
        }

        #kernel
    }
}

/// For each output whose columns the graph names, an associated constant of `f`'s outputs
/// struct, `<PORT>_COLUMNS`, the names in column order; nothing if none is named.
fn column_names(f: &Function) -> TokenStream {
    let consts: Vec<TokenStream> = f
        .outputs
        .iter()
        .filter(|(p, _)| !p.columns.is_empty())
        .map(|(p, _)| {
            let name = format_ident!("{}_COLUMNS", p.name.to_uppercase());
            let len = Literal::usize_unsuffixed(p.columns.len());
            let names = p.columns.iter().map(|c| Literal::string(c));
            let doc = format!(" What each column of `{}` stands for, in order.", p.name);
            quote!(#[doc = #doc] pub const #name: [&'static str; #len] = [#(#names),*];)
        })
        .collect();
    if consts.is_empty() {
        return TokenStream::new();
    }
    let out_ty = outputs_type(f);
    quote! {
        impl<T> #out_ty<T> {
            #(#consts)*
        }
    }
}

/// `f` as an `rsp_runtime::batch::Kernel`: its inputs and outputs flattened, ports in
/// order, so that the batch driver can feed it lanes from a structure of arrays.
fn kernel(f: &Function) -> TokenStream {
    let name = ident(&f.name);
    let out_ty = outputs_type(f);
    let kernel = format_ident!("{}Kernel", camel(&f.name));
    let count = |ports: &mut dyn Iterator<Item = &Port>| {
        Literal::usize_unsuffixed(ports.map(Port::len).sum::<usize>())
    };
    let i = count(&mut f.inputs.iter());
    let o = count(&mut f.outputs.iter().map(|(p, _)| p));
    let ports = |ports: &mut dyn Iterator<Item = &Port>| {
        let entries: Vec<TokenStream> = ports
            .map(|p| {
                let (n, len) = (&p.name, Literal::usize_unsuffixed(p.len()));
                quote!((#n, #len))
            })
            .collect();
        quote!(&[#(#entries),*])
    };
    let input_ports = ports(&mut f.inputs.iter());
    let output_ports = ports(&mut f.outputs.iter().map(|(p, _)| p));
    let inputs: Vec<Vec<Ident>> = f
        .inputs
        .iter()
        .enumerate()
        .map(|(port, p)| (0..p.len()).map(|k| input_name(f, port, k)).collect())
        .collect();
    let flat_inputs = inputs.iter().flatten();
    let args = inputs.iter().map(|names| quote!(&[#(#names),*]));
    let outputs: Vec<(Ident, Vec<Ident>)> = f
        .outputs
        .iter()
        .map(|(p, _)| {
            let names = (0..p.len()).map(|k| format_ident!("{}_{}", p.name, k));
            (ident(&p.name), names.collect())
        })
        .collect();
    let pattern = outputs.iter().map(|(n, names)| quote!(#n: [#(#names),*]));
    let flat_outputs = outputs.iter().flat_map(|(_, names)| names);
    let doc = format!(
        " [`{}`] with its inputs and outputs flattened (ports in order, matrices column-major),\n for `rsp_runtime::batch`.",
        f.name
    );
    let name_str = &f.name;
    quote! {
        #[doc = #doc]
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
        pub struct #kernel;

        impl ::rsp_runtime::batch::Kernel<#i, #o> for #kernel {
            const NAME: &'static str = #name_str;
            const INPUTS: &'static [(&'static str, usize)] = #input_ports;
            const OUTPUTS: &'static [(&'static str, usize)] = #output_ports;

            #[inline(always)]
            fn eval<T: ::rsp_runtime::Real>(input: [T; #i]) -> [T; #o] {
                let [#(#flat_inputs),*] = input;
                let #out_ty { #(#pattern),* } = #name(#(#args),*);
                [#(#flat_outputs),*]
            }
        }
    }
}

/// The function whose parametric form is split at `p` ([`crate::hoist`]): the plant's,
/// evaluated at every integration stage with one parameter vector.
pub const HOISTED: &str = "forward_dynamics";

/// Checks the graph against the contract's model interface (and, in the parametric form,
/// its regressor): every function present, its inputs as the contract says (then `p`, one entry per contract parameter, in the
/// parametric form, whose `parameters` must be the contract's), every output and
/// diagnostic present with the contract's entry count. Each problem goes to `sink`.
fn check_interface(graph: &Graph, contract: &Contract, sink: &mut Sink) -> bool {
    let parametric = graph.form == Form::Parametric;
    let mut ok = true;
    if parametric
        && !graph
            .parameters
            .iter()
            .map(String::as_str)
            .eq(contract.parameter_names())
    {
        sink.push(
            None,
            None,
            format!(
                "the model interface needs the parameters of codegen/contract.json ({} names, `{}` first), found {} names",
                contract.parameters.len(),
                contract.parameter_names().next().unwrap_or_default(),
                graph.parameters.len()
            ),
        );
        ok = false;
    }
    let regressor = &contract.regressor;
    let functions = contract
        .interface
        .iter()
        .map(|spec| (&spec.name, &spec.inputs, &spec.outputs))
        .chain(parametric.then_some((&regressor.name, &regressor.inputs, &regressor.outputs)));
    for (name, inputs, outputs) in functions {
        let name = name.as_str();
        let Some(f) = graph.functions.iter().find(|f| f.name == name) else {
            sink.push(
                None,
                None,
                format!("the model interface needs a function `{name}`, which is missing"),
            );
            ok = false;
            continue;
        };
        let mut want: Vec<(&str, usize)> =
            inputs.iter().map(|i| (i.name.as_str(), i.len())).collect();
        if parametric {
            want.push((
                contract.parameter_input.name.as_str(),
                contract.parameters.len(),
            ));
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
        for out in outputs.iter().chain(&contract.diagnostics) {
            let len = out.len();
            match f.outputs.iter().find(|(p, _)| p.name == out.name) {
                Some((p, _)) if p.rows == out.rows && p.cols == out.cols => {}
                Some((p, _)) => {
                    sink.push(
                        Some(name),
                        None,
                        format!(
                            "output `{}` must be {}×{} ({len} entries) for the model interface, found {}×{}",
                            out.name, out.rows, out.cols, p.rows, p.cols
                        ),
                    );
                    ok = false;
                }
                None => {
                    sink.push(
                        Some(name),
                        None,
                        format!("the model interface needs an output `{}`", out.name),
                    );
                    ok = false;
                }
            }
        }
    }
    ok
}

/// The runtime's constructor of a fixed-size value of `port`'s shape from its entries.
fn conversion(port: &PortSpec) -> Option<Ident> {
    match (port.rows, port.cols) {
        (3, 1) => Some(ident("vector3")),
        (3, 3) => Some(ident("matrix3")),
        _ => None,
    }
}

/// The `ModelFunctions` implementation of a graph with the model interface of
/// `codegen/contract.json`: each interface function's outputs converted into the runtime
/// type the contract names (a struct literal, so rustc checks the field lists), with the
/// diagnostics and the first non-finite output. A graph with some of the functions
/// missing or their ports wrong is an error naming them. With `split` (the parametric
/// [`HOISTED`] function split at `p`), `Functions` keeps the prelude's values and calls
/// the rest. `instantiated` implements the interface for `Functions<f64>` and
/// `Functions<f32>` each instead of for every `Functions<S>` (see
/// `Emitter::instantiated`).
pub fn interface(
    graph: &Graph,
    split: Option<&crate::hoist::Split>,
    instantiated: bool,
    sink: &mut Sink,
) -> Option<TokenStream> {
    let contract = match crate::contract::get() {
        Ok(c) => c,
        Err(e) => {
            sink.push(None, None, e);
            return None;
        }
    };
    if !check_interface(graph, contract, sink) {
        return None;
    }
    let parametric = graph.form == Form::Parametric;
    let rt = quote!(::rsp_runtime::generated);
    let pre_len = split.and_then(|s| s.rest.inputs.iter().find(|p| p.name == "pre"));
    // The methods converting from `f64` with `from` and back with `to`: `S`'s in the
    // generic implementation, `f64`'s or `f32`'s in the instantiated ones.
    let mut methods = |from: &TokenStream, to: &TokenStream| -> Option<TokenStream> {
        let diagnostics = contract.diagnostics.iter().map(|d| {
            let d = ident(&d.name);
            quote!(#d: o.#d.map(#to))
        });
        let diag = quote!(#rt::Diagnostics { #(#diagnostics),* });
        let mut methods = Vec::new();
        for spec in &contract.interface {
            let name = ident(&spec.name);
            let ty = ident(&spec.ty);
            let args: Vec<Ident> = spec.inputs.iter().map(|i| ident(&i.name)).collect();
            let params = spec.inputs.iter().map(|i| {
                let n = ident(&i.name);
                let len = Literal::usize_unsuffixed(i.len());
                quote!(#n: &[f64; #len])
            });
            let call = match (spec.name == HOISTED, parametric, pre_len) {
                (true, true, Some(_)) => {
                    let n = format_ident!("{}_hoisted", HOISTED);
                    quote!(#n(#(&#args,)* &self.pre))
                }
                (_, true, _) => quote!(#name(#(&#args,)* &self.p)),
                (_, false, _) => quote!(#name(#(&#args),*)),
            };
            let mut fields = Vec::new();
            for out in &spec.outputs {
                let Some(convert) = conversion(out) else {
                    sink.push(
                        Some(&spec.name),
                        None,
                        format!(
                            "codegen/contract.json: output `{}` is {}×{}, a shape the runtime has no type for",
                            out.name, out.rows, out.cols
                        ),
                    );
                    return None;
                };
                let o = ident(&out.name);
                fields.push(quote!(#o: #rt::#convert(o.#o.map(#to))));
            }
            let checked = spec.outputs.iter().map(|out| {
                let (n, o) = (&out.name, ident(&out.name));
                quote!((#n, &o.#o[..]))
            });
            let doc = format!(" `{}`: {}", spec.name, spec.doc);
            methods.push(quote! {
                #[doc = #doc]
                fn #name(&self, #(#params),*) -> #rt::Evaluated<::rsp_runtime::#ty> {
                    #(let #args = (*#args).map(#from);)*
                    let o = #call;
                    #rt::Evaluated {
                        non_finite: #rt::first_non_finite(&[#(#checked),*]),
                        diagnostics: #diag,
                        value: ::rsp_runtime::#ty { #(#fields,)* },
                    }
                }
            });
        }
        Some(quote!(#(#methods)*))
    };
    let implementations = if instantiated {
        // One implementation per precision, each method a plain function: compiled once,
        // in the crate that includes this code, and called (not compiled again) by the
        // crates that use it.
        let mut each = Vec::new();
        for precision in [quote!(f64), quote!(f32)] {
            let body = methods(
                &quote!(<#precision as ::rsp_runtime::Real>::from_f64),
                &quote!(<#precision as ::rsp_runtime::Scalar>::to_f64),
            )?;
            each.push(quote!(impl #rt::ModelFunctions for Functions<#precision> { #body }));
        }
        quote!(#(#each)*)
    } else {
        let body = methods(&quote!(S::from_f64), &quote!(S::to_f64))?;
        quote! {
            impl<S: ::rsp_runtime::Scalar> #rt::ModelFunctions for Functions<S> {
                #body
            }
        }
    };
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
                    quote!(#[doc = #doc] pre: [S; #k],),
                    quote!(pre: #prelude(&p).pre,),
                )
            }
            None => (quote!(), quote!()),
        };
        (
            quote! {
                /// Names of the parameter vector's entries, in order (those of
                /// `codegen/contract.json`, which the emitter checked).
                pub const PARAMETERS: [&str; #n] = [#(#names),*];

                /// The generated functions evaluated in the precision `S` with one parameter
                /// vector (laid out as [`PARAMETERS`]), with what depends on it alone
                /// computed once (in `S`).
                #[derive(Debug, Clone, Copy, PartialEq)]
                pub struct Functions<S = f64> {
                    /// The parameter vector, in `S`.
                    p: [S; #n],
                    #pre_field
                }

                impl<S: ::rsp_runtime::Scalar> Functions<S> {
                    /// The functions with parameters `p` (rounded to `S`).
                    #[must_use]
                    pub fn new(p: [f64; #n]) -> Self {
                        let p = p.map(S::from_f64);
                        Self { p, #pre_init }
                    }

                    /// The parameter vector, in `S`.
                    #[must_use]
                    pub fn p(&self) -> &[S; #n] {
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

                /// [`model`] evaluated in single precision (inputs rounded to `f32`, outputs
                /// widened back to `f64`).
                #[must_use]
                pub fn model_f32(p: [f64; #n], limits: ::rsp_runtime::Limits) -> ModelF32 {
                    ::rsp_runtime::GeneratedModel::new(Functions::new(p), limits)
                }
            },
        )
    } else {
        (
            quote! {
                /// The generated functions evaluated in the precision `S`, parameters baked in.
                #[derive(Debug, Clone, Copy, PartialEq, Default)]
                pub struct Functions<S = f64>(::core::marker::PhantomData<S>);
            },
            quote! {
                /// The generated model with the model file's singularity thresholds.
                #[must_use]
                pub fn model() -> Model {
                    ::rsp_runtime::GeneratedModel::new(Functions::default(), LIMITS)
                }

                /// [`model`] evaluated in single precision (inputs rounded to `f32`, outputs
                /// widened back to `f64`).
                #[must_use]
                pub fn model_f32() -> ModelF32 {
                    ::rsp_runtime::GeneratedModel::new(Functions::default(), LIMITS)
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

        #implementations

        /// The generated model: an `rsp_runtime::Model`.
        pub type Model = ::rsp_runtime::GeneratedModel<Functions>;

        /// The generated model evaluated in single precision: an `rsp_runtime::Model`.
        pub type ModelF32 = ::rsp_runtime::GeneratedModel<Functions<f32>>;

        #constructor
    })
}
