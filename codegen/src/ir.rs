//! The validated, typed form of a graph: straight-line SSA code over `f64`.

use crate::schema::{Form, Limits, Provenance};

/// Index of a value: the instruction that defines it.
pub type ValueId = usize;

/// One-operand operations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unary {
    /// `-a`
    Neg,
    /// `a · a`
    Sq,
    /// `2 · a`
    Twice,
    /// `1 / a`
    Inv,
    /// `√a`
    Sqrt,
    /// `|a|`
    Abs,
    /// `sin a`
    Sin,
    /// `cos a`
    Cos,
    /// `tan a`
    Tan,
    /// `asin a`
    Asin,
    /// `acos a`
    Acos,
    /// `atan a`
    Atan,
    /// `tanh a`
    Tanh,
    /// `exp a`
    Exp,
    /// `ln a`
    Log,
}

/// Two-operand operations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Binary {
    /// `a + b`
    Add,
    /// `a - b`
    Sub,
    /// `a · b`
    Mul,
    /// `a / b`
    Div,
    /// `atan2(a, b)`
    Atan2,
    /// `a^b`
    Pow,
    /// `a^b` with a constant exponent
    ConstPow,
    /// `min(a, b)`
    Min,
    /// `max(a, b)`
    Max,
    /// `|a| · sign(b)`
    CopySign,
}

/// Every op name of the format, with its arity (1 or 2) and typed form.
pub const OPS: &[(&str, Op0)] = &[
    ("neg", Op0::U(Unary::Neg)),
    ("sq", Op0::U(Unary::Sq)),
    ("twice", Op0::U(Unary::Twice)),
    ("inv", Op0::U(Unary::Inv)),
    ("sqrt", Op0::U(Unary::Sqrt)),
    ("fabs", Op0::U(Unary::Abs)),
    ("sin", Op0::U(Unary::Sin)),
    ("cos", Op0::U(Unary::Cos)),
    ("tan", Op0::U(Unary::Tan)),
    ("asin", Op0::U(Unary::Asin)),
    ("acos", Op0::U(Unary::Acos)),
    ("atan", Op0::U(Unary::Atan)),
    ("tanh", Op0::U(Unary::Tanh)),
    ("exp", Op0::U(Unary::Exp)),
    ("log", Op0::U(Unary::Log)),
    ("add", Op0::B(Binary::Add)),
    ("sub", Op0::B(Binary::Sub)),
    ("mul", Op0::B(Binary::Mul)),
    ("div", Op0::B(Binary::Div)),
    ("atan2", Op0::B(Binary::Atan2)),
    ("pow", Op0::B(Binary::Pow)),
    ("constpow", Op0::B(Binary::ConstPow)),
    ("fmin", Op0::B(Binary::Min)),
    ("fmax", Op0::B(Binary::Max)),
    ("copysign", Op0::B(Binary::CopySign)),
];

/// An op without operands (the entries of [`OPS`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op0 {
    /// A one-operand op.
    U(Unary),
    /// A two-operand op.
    B(Binary),
}

impl Unary {
    /// Applies the op to `a`, with the semantics the emitted Rust has.
    pub fn eval(self, a: f64) -> f64 {
        match self {
            Unary::Neg => -a,
            Unary::Sq => a * a,
            Unary::Twice => 2.0 * a,
            Unary::Inv => 1.0 / a,
            Unary::Sqrt => a.sqrt(),
            Unary::Abs => a.abs(),
            Unary::Sin => a.sin(),
            Unary::Cos => a.cos(),
            Unary::Tan => a.tan(),
            Unary::Asin => a.asin(),
            Unary::Acos => a.acos(),
            Unary::Atan => a.atan(),
            Unary::Tanh => a.tanh(),
            Unary::Exp => a.exp(),
            Unary::Log => a.ln(),
        }
    }

    /// Whether this is an add, subtract, multiply or negate (for operation counts).
    pub fn is_arithmetic(self) -> bool {
        matches!(self, Unary::Neg | Unary::Sq | Unary::Twice)
    }
}

impl Binary {
    /// Applies the op, with the semantics the emitted Rust has.
    pub fn eval(self, a: f64, b: f64) -> f64 {
        match self {
            Binary::Add => a + b,
            Binary::Sub => a - b,
            Binary::Mul => a * b,
            Binary::Div => a / b,
            Binary::Atan2 => a.atan2(b),
            Binary::Pow | Binary::ConstPow => a.powf(b),
            Binary::Min => a.min(b),
            Binary::Max => a.max(b),
            Binary::CopySign => a.copysign(b),
        }
    }

    /// Whether `op(a, b)` and `op(b, a)` are the same bits for all `a`, `b` (NaN payloads
    /// aside): add and multiply. Not `min` and `max`, whose result for `−0` and `+0` is
    /// unspecified and may depend on the order.
    pub fn commutes(self) -> bool {
        matches!(self, Binary::Add | Binary::Mul)
    }
}

/// One instruction; instruction `k` defines value `k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Op {
    /// Entry `index` (column-major) of input `port`.
    Input {
        /// Input number.
        port: usize,
        /// Entry within it.
        index: usize,
    },
    /// A finite constant.
    Const(f64),
    /// `op(a)`
    Unary(Unary, ValueId),
    /// `op(a, b)`
    Binary(Binary, ValueId, ValueId),
}

impl Op {
    /// The values this instruction reads, in order (none for inputs and constants).
    pub fn operands(&self) -> impl Iterator<Item = ValueId> {
        let (a, b) = match *self {
            Op::Unary(_, a) => (Some(a), None),
            Op::Binary(_, a, b) => (Some(a), Some(b)),
            Op::Input { .. } | Op::Const(_) => (None, None),
        };
        a.into_iter().chain(b)
    }
}

/// An input or output of a function.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Port {
    /// A Rust identifier.
    pub name: String,
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// Units.
    pub units: String,
    /// What it is.
    pub doc: String,
    /// What each column stands for (empty, or `cols` distinct names): an output's, from
    /// the graph file.
    pub columns: Vec<String>,
}

impl Port {
    /// `rows · cols`.
    pub fn len(&self) -> usize {
        self.rows * self.cols
    }

    /// Whether the port has no entries (never, after validation).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A validated function.
#[derive(Debug, Clone, PartialEq)]
pub struct Function {
    /// Its name.
    pub name: String,
    /// What it computes.
    pub doc: String,
    /// Inputs.
    pub inputs: Vec<Port>,
    /// Outputs with the values of their entries (column-major).
    pub outputs: Vec<(Port, Vec<ValueId>)>,
    /// The instructions, each referring only to earlier ones.
    pub body: Vec<Op>,
}

/// Why [`Function::eval`] could not evaluate a function.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum EvalError {
    /// Not one value slice per input.
    #[error("function `{function}`: takes {expected} input(s), {given} given")]
    InputCount {
        /// The function.
        function: String,
        /// Its inputs.
        expected: usize,
        /// The slices given.
        given: usize,
    },
    /// An input slice of the wrong length.
    #[error("function `{function}`: input `{input}` has {expected} entries, {given} given")]
    InputLength {
        /// The function.
        function: String,
        /// The input.
        input: String,
        /// Its entries.
        expected: usize,
        /// The values given.
        given: usize,
    },
    /// An instruction or output naming a value that is not defined before it (or an input
    /// entry that does not exist): never, after validation.
    #[error("function `{function}`: {place} refers to undefined value {value}")]
    Undefined {
        /// The function.
        function: String,
        /// `instruction k` or `output `name``.
        place: String,
        /// The value (or the input entry) referred to.
        value: usize,
    },
}

impl Function {
    /// Evaluates the function at `inputs` (one slice per input, column-major) by
    /// interpreting its instructions in order with [`Unary::eval`] and [`Binary::eval`],
    /// the semantics of the emitted Rust; returns each output's entries. It is the
    /// reference the optimisations are tested against (`codegen/tests/passes.rs`).
    pub fn eval(&self, inputs: &[&[f64]]) -> Result<Vec<Vec<f64>>, EvalError> {
        if inputs.len() != self.inputs.len() {
            return Err(EvalError::InputCount {
                function: self.name.clone(),
                expected: self.inputs.len(),
                given: inputs.len(),
            });
        }
        for (port, given) in self.inputs.iter().zip(inputs) {
            if port.len() != given.len() {
                return Err(EvalError::InputLength {
                    function: self.name.clone(),
                    input: port.name.clone(),
                    expected: port.len(),
                    given: given.len(),
                });
            }
        }
        let undefined = |place: String, value: usize| EvalError::Undefined {
            function: self.name.clone(),
            place,
            value,
        };
        let mut values: Vec<f64> = Vec::with_capacity(self.body.len());
        for (k, op) in self.body.iter().enumerate() {
            let get = |v: ValueId| {
                values
                    .get(v)
                    .copied()
                    .ok_or_else(|| undefined(format!("instruction {k}"), v))
            };
            let v =
                match *op {
                    Op::Input { port, index } => inputs
                        .get(port)
                        .and_then(|i| i.get(index))
                        .copied()
                        .ok_or_else(|| undefined(format!("instruction {k}"), index))?,
                    Op::Const(c) => c,
                    Op::Unary(u, a) => u.eval(get(a)?),
                    Op::Binary(b, x, y) => b.eval(get(x)?, get(y)?),
                };
            values.push(v);
        }
        self.outputs
            .iter()
            .map(|(port, ids)| {
                ids.iter()
                    .map(|v| {
                        values
                            .get(*v)
                            .copied()
                            .ok_or_else(|| undefined(format!("output `{}`", port.name), *v))
                    })
                    .collect()
            })
            .collect()
    }
}

/// A validated graph.
#[derive(Debug, Clone)]
pub struct Graph {
    /// The file, as given.
    pub file: String,
    /// The robot's name.
    pub model: String,
    /// Baked or parametric.
    pub form: Form,
    /// Provenance.
    pub provenance: Provenance,
    /// Parameter names (parametric form).
    pub parameters: Vec<String>,
    /// Singularity thresholds.
    pub limits: Limits,
    /// The functions.
    pub functions: Vec<Function>,
}

/// Operation counts of a function body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct OpCount {
    /// Adds, subtracts, multiplies, negations.
    pub arithmetic: usize,
    /// Divisions and reciprocals.
    pub divisions: usize,
    /// Square roots.
    pub square_roots: usize,
    /// Trigonometric, exponential and other library calls.
    pub transcendental: usize,
}

impl OpCount {
    /// Counts the operations of `body` (inputs and constants are free).
    pub fn of(body: &[Op]) -> Self {
        let mut c = Self::default();
        for op in body {
            match op {
                Op::Input { .. } | Op::Const(_) => {}
                Op::Unary(Unary::Inv, _) | Op::Binary(Binary::Div, ..) => c.divisions += 1,
                Op::Unary(Unary::Sqrt, _) => c.square_roots += 1,
                Op::Unary(u, _) if u.is_arithmetic() => c.arithmetic += 1,
                Op::Binary(Binary::Add | Binary::Sub | Binary::Mul, ..) => c.arithmetic += 1,
                Op::Unary(..) | Op::Binary(..) => c.transcendental += 1,
            }
        }
        c
    }

    /// All operations.
    pub fn total(&self) -> usize {
        self.arithmetic + self.divisions + self.square_roots + self.transcendental
    }
}
