//! One generated function over many states: structure of arrays in, structure of arrays
//! out, a vector of lanes at a time.
//!
//! The emitter writes, for each function of a baked graph, a [`Kernel`]: the function with
//! its inputs and outputs flattened to `I` and `O` values (ports in the graph's order,
//! each matrix column-major). [`run`] feeds it `N` states at a time from a structure of
//! arrays and writes the outputs back the same way:
//! - `input` holds `I` columns of `len` values: column `k` is
//!   `input[k * len..(k + 1) * len]`, the `k`-th flattened input of every state;
//! - `output` holds `O` columns of `len` values in the same layout.
//!
//! The last, partial group of states is padded with copies of its last state, evaluated
//! with the same vector code, and only its real lanes are written: the tail needs no
//! scalar copy of the math. Nothing allocates.
//!
//! [`Width`] names the lane widths of this target, and with the `std` feature
//! [`run_widest`] picks the widest the running CPU has (AVX-512F, AVX2 with FMA, or the
//! x86-64 baseline's SSE2), so a binary built for the baseline uses the CPU it runs on;
//! [`collect`] does so into a buffer of its own, with each state's bits independent of
//! the batch's size.
//!
//! Each lane agrees with the scalar function to within rounding, not bit for bit: the
//! scalar and SSE2 widths run on [`Lanes`] (whose sines and cosines near zero are
//! polynomials), and the AVX2 and AVX-512 kernels on vector types of their own that also
//! fuse each multiply-add the emitter writes (`Real::mul_add`) and compute `atan2` by
//! reduction to a polynomial, so that no library call splits their vector code;
//! [`Width::Fma`] is their arithmetic one state at a time. A lane's value depends on its
//! own inputs only, and the widths that fuse compute the same bits, as do the two that do
//! not ([`Width::fused`]).
//! `tests/it/batch.rs` bounds every output at 1e-14 of its size over 10,000 states at every
//! width (measured: 1.3e-15).

use core::fmt;
use core::mem::MaybeUninit;

use crate::lanes::Lanes;
use crate::real::Real;

/// A generated function with flattened inputs and outputs (`I` and `O` values).
pub trait Kernel<const I: usize, const O: usize> {
    /// The function's name in the graph.
    const NAME: &'static str;
    /// The input ports in order, each with its entry count (they sum to `I`).
    const INPUTS: &'static [(&'static str, usize)];
    /// The output ports in order, each with its entry count (they sum to `O`).
    const OUTPUTS: &'static [(&'static str, usize)];
    /// The function at one point (one lane set): `I` inputs to `O` outputs.
    fn eval<T: Real>(input: [T; I]) -> [T; O];
}

/// What is wrong with a batch's buffers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BatchError {
    /// `input` does not hold `I` columns of `len` values.
    InputLength {
        /// The function.
        function: &'static str,
        /// `I · len`.
        expected: usize,
        /// `input.len()`.
        found: usize,
    },
    /// `output` does not hold `O` columns of `len` values.
    OutputLength {
        /// The function.
        function: &'static str,
        /// `O · len`.
        expected: usize,
        /// `output.len()`.
        found: usize,
    },
    /// [`collect`]'s output of `O · len` values cannot be allocated.
    OutputTooLarge {
        /// The function.
        function: &'static str,
        /// `O · len` (saturated).
        values: usize,
    },
}

impl fmt::Display for BatchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (what, function, expected, found) = match self {
            Self::OutputTooLarge { function, values } => {
                return write!(
                    f,
                    "batch {function}: {values} output values cannot be allocated"
                );
            }
            Self::InputLength {
                function,
                expected,
                found,
            } => ("input", function, expected, found),
            Self::OutputLength {
                function,
                expected,
                found,
            } => ("output", function, expected, found),
        };
        write!(
            f,
            "batch {function}: the {what} buffer holds {found} values, \
             not {expected} (one column of len values per flattened {what})"
        )
    }
}

impl core::error::Error for BatchError {}

/// Evaluates `K` at every state of `input` (`len` states), `N` lanes at a time, into
/// `output`. Both buffers are column-major structures of arrays (see the module doc).
///
/// # Errors
/// A buffer whose length is not `I · len` (`O · len`).
#[inline(always)]
pub fn run<K: Kernel<I, O>, const I: usize, const O: usize, const N: usize>(
    len: usize,
    input: &[f64],
    output: &mut [f64],
) -> Result<(), BatchError>
where
    Lanes<f64, N>: Real,
{
    drive::<K, I, O, Lanes<f64, N>, N>(len, input, slots(output))
}

/// `output` as slots the driver writes: it writes only initialised values, so the buffer
/// stays initialised.
fn slots(output: &mut [f64]) -> &mut [MaybeUninit<f64>] {
    // SAFETY: `MaybeUninit<f64>` has `f64`'s layout, and nothing writes an uninitialised
    // value through the slots (the driver stores the kernel's values only).
    unsafe { &mut *(core::ptr::from_mut(output) as *mut [MaybeUninit<f64>]) }
}

/// `N` `f64` lanes the batch driver loads from and stores to arrays.
trait Pack<const N: usize>: Real {
    /// The vector of these lanes.
    fn load(lanes: [f64; N]) -> Self;
    /// The lanes of this vector.
    fn store(self) -> [f64; N];
}

impl<const N: usize> Pack<N> for Lanes<f64, N>
where
    Self: Real,
{
    #[inline(always)]
    fn load(lanes: [f64; N]) -> Self {
        Self(lanes)
    }
    #[inline(always)]
    fn store(self) -> [f64; N] {
        self.0
    }
}

/// [`run`] over the lane type `V`. Where it returns `Ok`, it has written every one of
/// `output`'s `O · len` slots.
#[inline(always)]
fn drive<K: Kernel<I, O>, const I: usize, const O: usize, V: Pack<N>, const N: usize>(
    len: usize,
    input: &[f64],
    output: &mut [MaybeUninit<f64>],
) -> Result<(), BatchError> {
    check::<K, I, O>(len, input, output)?;
    let full = len - len % N;
    for start in (0..full).step_by(N) {
        // Whole lane groups: fixed-size loads and stores, which compile to vector moves.
        let point: [V; I] = core::array::from_fn(|k| {
            let at = k * len + start;
            let column = input
                .get(at..at + N)
                .and_then(|c| <[f64; N]>::try_from(c).ok());
            V::load(column.unwrap_or([0.0; N]))
        });
        for (j, value) in K::eval(point).into_iter().enumerate() {
            let at = j * len + start;
            if let Some(column) = output.get_mut(at..at + N) {
                for (slot, v) in column.iter_mut().zip(value.store()) {
                    slot.write(v);
                }
            }
        }
    }
    if full < len {
        // The last, partial group: padded with its last state, only real lanes written.
        let lanes = len - full;
        let point: [V; I] = core::array::from_fn(|k| {
            let at = k * len + full;
            let column = input.get(at..at + lanes).unwrap_or(&[]);
            let last = column.last().copied().unwrap_or(0.0);
            V::load(core::array::from_fn(|l| {
                column.get(l).copied().unwrap_or(last)
            }))
        });
        for (j, value) in K::eval(point).into_iter().enumerate() {
            let at = j * len + full;
            let value = value.store();
            if let (Some(column), Some(value)) =
                (output.get_mut(at..at + lanes), value.get(..lanes))
            {
                for (slot, v) in column.iter_mut().zip(value) {
                    slot.write(*v);
                }
            }
        }
    }
    Ok(())
}

fn check<K: Kernel<I, O>, const I: usize, const O: usize>(
    len: usize,
    input: &[f64],
    output: &[MaybeUninit<f64>],
) -> Result<(), BatchError> {
    let function = K::NAME;
    // Saturated: a product past usize::MAX can match no slice's length.
    let (want_in, want_out) = (I.saturating_mul(len), O.saturating_mul(len));
    if input.len() != want_in {
        return Err(BatchError::InputLength {
            function,
            expected: want_in,
            found: input.len(),
        });
    }
    if output.len() != want_out {
        return Err(BatchError::OutputLength {
            function,
            expected: want_out,
            found: output.len(),
        });
    }
    Ok(())
}

/// A lane width and the instruction set it is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Width {
    /// One state at a time, at the target's baseline features.
    Scalar,
    /// 2 lanes: SSE2, the x86-64 baseline (any target: the compiler's own vectors).
    Sse2,
    /// One state at a time with the AVX2 and AVX-512 kernels' arithmetic (fused
    /// multiply-adds, their `sin`, `cos` and `atan2`), so their bits, compiled for AVX2
    /// and FMA (x86-64 only): for fewer states than a vector holds.
    Fma,
    /// 4 lanes, compiled for AVX2 and FMA (x86-64 only).
    Avx2,
    /// 8 lanes, compiled for AVX-512F (x86-64 only).
    Avx512,
}

impl Width {
    /// Every width, narrowest first (the one-lane widths first, the baseline's before the
    /// fused).
    pub const ALL: [Width; 5] = [
        Width::Scalar,
        Width::Sse2,
        Width::Fma,
        Width::Avx2,
        Width::Avx512,
    ];

    /// States evaluated at once.
    #[must_use]
    pub fn lanes(self) -> usize {
        match self {
            Self::Scalar | Self::Fma => 1,
            Self::Sse2 => 2,
            Self::Avx2 => 4,
            Self::Avx512 => 8,
        }
    }

    /// Whether it fuses multiply-adds: [`Width::Fma`], [`Width::Avx2`] and
    /// [`Width::Avx512`], which compute the same bits as each other (and the unfused
    /// [`Width::Scalar`] and [`Width::Sse2`] the same bits as each other).
    #[must_use]
    pub fn fused(self) -> bool {
        matches!(self, Self::Fma | Self::Avx2 | Self::Avx512)
    }

    /// A short name: `scalar`, `sse2`, `fma`, `avx2`, `avx512`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Scalar => "scalar",
            Self::Sse2 => "sse2",
            Self::Fma => "fma",
            Self::Avx2 => "avx2",
            Self::Avx512 => "avx512",
        }
    }

    /// Whether the running CPU can execute this width's code.
    #[cfg(feature = "std")]
    #[must_use]
    pub fn available(self) -> bool {
        match self {
            Self::Scalar | Self::Sse2 => true,
            #[cfg(target_arch = "x86_64")]
            Self::Fma | Self::Avx2 => {
                std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            Self::Avx512 => std::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            Self::Fma | Self::Avx2 | Self::Avx512 => false,
        }
    }

    /// The widest width the running CPU has.
    #[cfg(feature = "std")]
    #[must_use]
    pub fn widest() -> Self {
        Self::ALL
            .into_iter()
            .rev()
            .find(|w| w.available())
            .unwrap_or(Self::Scalar)
    }
}

impl fmt::Display for Width {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ({} lane{})",
            self.name(),
            self.lanes(),
            if self.lanes() == 1 { "" } else { "s" }
        )
    }
}

/// What [`run_at`] refuses besides bad buffers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DispatchError {
    /// The buffers do not fit.
    Batch(BatchError),
    /// The running CPU lacks the width's instructions.
    Unavailable(Width),
}

impl fmt::Display for DispatchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Batch(e) => e.fmt(f),
            Self::Unavailable(w) => write!(f, "this CPU cannot run the {w} batch code"),
        }
    }
}

impl core::error::Error for DispatchError {}

impl From<BatchError> for DispatchError {
    fn from(e: BatchError) -> Self {
        Self::Batch(e)
    }
}

/// [`run`] at the width `width`, if the running CPU has it.
///
/// # Errors
/// Bad buffers, or a width the CPU cannot run.
#[cfg(feature = "std")]
pub fn run_at<K: Kernel<I, O>, const I: usize, const O: usize>(
    width: Width,
    len: usize,
    input: &[f64],
    output: &mut [f64],
) -> Result<(), DispatchError> {
    if !width.available() {
        return Err(DispatchError::Unavailable(width));
    }
    // SAFETY: the CPU has the width's instructions (checked just above).
    Ok(unsafe { dispatch::<K, I, O>(width, len, input, output) }?)
}

/// [`run`] at the widest width the running CPU has; returns the width used.
///
/// # Errors
/// Bad buffers.
#[cfg(feature = "std")]
pub fn run_widest<K: Kernel<I, O>, const I: usize, const O: usize>(
    len: usize,
    input: &[f64],
    output: &mut [f64],
) -> Result<Width, BatchError> {
    widest::<K, I, O>(len, input, slots(output))
}

/// Every state of `input` (`len` states) into a new buffer of `O` columns (see the module
/// doc), which is not zeroed first: the driver writes each of its values. At
/// [`run_widest`]'s width, but for fewer states than its vector holds one state at a time
/// with the same arithmetic, so that each state's values are the same bits alone and in a
/// batch of any size. Returns the buffer and the width whose arithmetic it used.
///
/// # Errors
/// An input buffer that does not hold `I · len` values, or an output too large to allocate.
#[cfg(feature = "std")]
pub fn collect<K: Kernel<I, O>, const I: usize, const O: usize>(
    len: usize,
    input: &[f64],
) -> Result<(std::vec::Vec<f64>, Width), BatchError> {
    let size = O.saturating_mul(len);
    let mut output = std::vec::Vec::new();
    if output.try_reserve_exact(size).is_err() {
        return Err(BatchError::OutputTooLarge {
            function: K::NAME,
            values: size,
        });
    }
    let slots = output
        .spare_capacity_mut()
        .get_mut(..size)
        .unwrap_or(&mut []);
    let width = if len < Width::widest().lanes() {
        narrow::<K, I, O>(len, input, slots)?
    } else {
        widest::<K, I, O>(len, input, slots)?
    };
    // SAFETY: the driver returned `Ok`, so it wrote each of the first `size` slots.
    unsafe { output.set_len(size) };
    Ok((output, width))
}

/// [`run_widest`] into slots. [`Width::widest`] is always a vector width (AVX2 runs
/// wherever the fused one-lane width does, SSE2 everywhere): only those are compiled here.
#[cfg(feature = "std")]
fn widest<K: Kernel<I, O>, const I: usize, const O: usize>(
    len: usize,
    input: &[f64],
    output: &mut [MaybeUninit<f64>],
) -> Result<Width, BatchError> {
    let width = Width::widest();
    match width {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `widest` found AVX-512F.
        Width::Avx512 => unsafe { x86::avx512::<K, I, O>(len, input, output) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `widest` found AVX2 and FMA.
        Width::Avx2 => unsafe { x86::avx2::<K, I, O>(len, input, output) },
        _ => drive::<K, I, O, Lanes<f64, 2>, 2>(len, input, output),
    }
    .map(|()| width)
}

/// [`run`] one state at a time with the arithmetic of [`widest`]'s width, so that each
/// state gives the bits it gives in a batch: the fused one-lane width where the CPU has
/// AVX2 and FMA (as every CPU with AVX-512F does), else the scalar one. For fewer states
/// than a vector holds, which would otherwise be evaluated padded; returns the width used.
#[cfg(feature = "std")]
fn narrow<K: Kernel<I, O>, const I: usize, const O: usize>(
    len: usize,
    input: &[f64],
    output: &mut [MaybeUninit<f64>],
) -> Result<Width, BatchError> {
    #[cfg(target_arch = "x86_64")]
    if Width::Fma.available() {
        // SAFETY: the CPU has AVX2 and FMA (checked just above).
        return unsafe { x86::fma::<K, I, O>(len, input, output) }.map(|()| Width::Fma);
    }
    drive::<K, I, O, Lanes<f64, 1>, 1>(len, input, output).map(|()| Width::Scalar)
}

/// [`run`] compiled for `width`.
///
/// # Safety
/// The running CPU must have `width`'s instructions ([`Width::available`]).
#[cfg(feature = "std")]
unsafe fn dispatch<K: Kernel<I, O>, const I: usize, const O: usize>(
    width: Width,
    len: usize,
    input: &[f64],
    output: &mut [f64],
) -> Result<(), BatchError> {
    let output = slots(output);
    match width {
        Width::Scalar => drive::<K, I, O, Lanes<f64, 1>, 1>(len, input, output),
        Width::Sse2 => drive::<K, I, O, Lanes<f64, 2>, 2>(len, input, output),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the caller guarantees AVX2 and FMA.
        Width::Fma => unsafe { x86::fma::<K, I, O>(len, input, output) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the caller guarantees AVX2 and FMA.
        Width::Avx2 => unsafe { x86::avx2::<K, I, O>(len, input, output) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the caller guarantees AVX-512F.
        Width::Avx512 => unsafe { x86::avx512::<K, I, O>(len, input, output) },
        // Never available off x86-64, so never reached; the baseline is always right.
        #[cfg(not(target_arch = "x86_64"))]
        Width::Fma | Width::Avx2 | Width::Avx512 => {
            drive::<K, I, O, Lanes<f64, 2>, 2>(len, input, output)
        }
    }
}

/// The kernels compiled for wider x86-64 instruction sets than the baseline.
#[cfg(all(feature = "std", target_arch = "x86_64"))]
mod x86;
