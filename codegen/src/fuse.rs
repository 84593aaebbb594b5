//! Multiply-adds: which sums absorb a product, so that the emitter writes the pair as one
//! `Real::mul_add`.
//!
//! A product (`mul`, `sq`, `twice`) whose only use is one operand of an `add` or `sub`
//! becomes part of that sum: `a·b + c`, `a·b − c` = `a.mul_add(b, −c)` and
//! `c − a·b` = `(−a).mul_add(b, c)`. For `f64` and `f32`, `mul_add` is the product and the
//! sum, each rounded (negation is exact, and rounding is symmetric), so the scalar
//! functions compute the same bits as without fusion; the AVX2 and AVX-512 batch kernels
//! fuse the pair into one FMA instruction (`rsp_runtime::batch`). A product used twice, or
//! returned, is left alone, and where both operands of a sum qualify the first is taken.

use crate::ir::{Binary, Function, Op, Unary, ValueId};

/// The product a multiply-add reads: `a · b`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Factors {
    /// `a · b` (`mul`).
    Product(ValueId, ValueId),
    /// `a · a` (`sq`).
    Square(ValueId),
    /// `2 · a` (`twice`).
    Twice(ValueId),
}

impl Factors {
    fn of(op: &Op) -> Option<Self> {
        match *op {
            Op::Binary(Binary::Mul, a, b) => Some(Self::Product(a, b)),
            Op::Unary(Unary::Sq, a) => Some(Self::Square(a)),
            Op::Unary(Unary::Twice, a) => Some(Self::Twice(a)),
            _ => None,
        }
    }

    /// The values the product reads (one or two).
    fn values(self) -> impl Iterator<Item = ValueId> {
        let (a, b) = match self {
            Self::Product(a, b) => (a, Some(b)),
            Self::Square(a) | Self::Twice(a) => (a, None),
        };
        core::iter::once(a).chain(b)
    }
}

/// A sum that absorbs a product: `product + addend`, or `addend − product` when `negated`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MulAdd {
    /// The absorbed product's factors.
    pub factors: Factors,
    /// Whether the product enters negated (`addend − a·b`).
    pub negated: bool,
    /// The other operand, negated where the sum subtracts it (`a·b − c`).
    pub addend: ValueId,
    /// Whether the addend enters negated.
    pub addend_negated: bool,
}

/// The fusion of one function: for each instruction, the multiply-add it becomes (if any),
/// and whether it is a product absorbed into one (and so not emitted itself).
#[derive(Debug, Clone)]
pub struct Fusion {
    mul_add: Vec<Option<MulAdd>>,
    absorbed: Vec<bool>,
}

impl Fusion {
    /// The multiply-adds of `f`.
    pub fn of(f: &Function) -> Self {
        let n = f.body.len();
        let mut uses = vec![0usize; n];
        let read = f.body.iter().flat_map(Op::operands);
        for v in read.chain(
            f.outputs
                .iter()
                .flat_map(|(_, values)| values.iter().copied()),
        ) {
            if let Some(u) = uses.get_mut(v) {
                *u += 1;
            }
        }
        let single_product = |v: ValueId| {
            uses.get(v)
                .is_some_and(|u| *u == 1)
                .then(|| f.body.get(v).and_then(Factors::of))
                .flatten()
        };
        let mut mul_add = vec![None; n];
        let mut absorbed = vec![false; n];
        for (k, op) in f.body.iter().enumerate() {
            let Op::Binary(sum @ (Binary::Add | Binary::Sub), x, y) = *op else {
                continue;
            };
            let subtract = sum == Binary::Sub;
            let fused = if let Some(factors) = single_product(x) {
                Some((
                    x,
                    MulAdd {
                        factors,
                        negated: false,
                        addend: y,
                        addend_negated: subtract,
                    },
                ))
            } else {
                single_product(y).map(|factors| {
                    (
                        y,
                        MulAdd {
                            factors,
                            negated: subtract,
                            addend: x,
                            addend_negated: false,
                        },
                    )
                })
            };
            if let Some((product, m)) = fused
                && let (Some(slot), Some(gone)) = (mul_add.get_mut(k), absorbed.get_mut(product))
            {
                *slot = Some(m);
                *gone = true;
            }
        }
        Self { mul_add, absorbed }
    }

    /// The multiply-add instruction `k` becomes, if it absorbs a product.
    pub fn mul_add(&self, k: usize) -> Option<MulAdd> {
        self.mul_add.get(k).copied().flatten()
    }

    /// Whether instruction `k` is a product absorbed into a multiply-add (not emitted).
    pub fn absorbed(&self, k: usize) -> bool {
        self.absorbed.get(k).copied().unwrap_or(false)
    }

    /// The values instruction `k` reads as emitted: a multiply-add reads its product's
    /// factors and its addend, an absorbed product nothing.
    pub fn operands(&self, f: &Function, k: usize) -> Vec<ValueId> {
        if self.absorbed(k) {
            return Vec::new();
        }
        if let Some(m) = self.mul_add(k) {
            return m.factors.values().chain([m.addend]).collect();
        }
        f.body
            .get(k)
            .map_or_else(Vec::new, |op| op.operands().collect())
    }

    /// Multiply-adds in the function.
    pub fn count(&self) -> usize {
        self.mul_add.iter().flatten().count()
    }
}
