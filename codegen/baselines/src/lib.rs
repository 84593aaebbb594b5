//! Benchmark baselines, never part of the runtime: [`casadi`], CasADi's generated C for the
//! default robot's `ik`, `terms` and `terms_direct` behind a small safe wrapper, compiled
//! for the baseline target and for the build machine's CPU (`-march=native`); and
//! [`variants`], the default robot's `terms` emitted under each emitter setting, to measure
//! what each optimisation buys.

/// The bundle `terms` under each emitter setting (`all`, `no_folding`,
/// `no_cse`, `no_dce`, `none`).
pub mod variants {
    include!(concat!(env!("OUT_DIR"), "/variants.rs"));
}

/// CasADi's own C, each function in two builds ([`Build`]): the x86-64 baseline target
/// (`-O3`, what rustc's release profile targets) and `-O3 -march=native`, the build
/// machine's CPU with the compiler's default floating-point contraction (gcc's
/// `-ffp-contract=fast` for GNU C, so `a · b + c` may be one fused multiply-add: the two
/// builds may differ in the last bits). The native build only runs on a CPU with the build
/// machine's features ([`NATIVE_FEATURES`]); [`Function::compiled`] refuses it elsewhere.
/// A benchmark tool: rspm links it only behind its `casadi-c` feature.
pub mod casadi {

    use std::ffi::CStr;
    use std::os::raw::{c_char, c_int};

    type CasadiInt = i64;
    type Eval = unsafe extern "C" fn(
        *const *const f64,
        *const *mut f64,
        *mut CasadiInt,
        *mut f64,
        c_int,
    ) -> c_int;
    type Work = unsafe extern "C" fn(
        *mut CasadiInt,
        *mut CasadiInt,
        *mut CasadiInt,
        *mut CasadiInt,
    ) -> c_int;
    type NameOut = unsafe extern "C" fn(CasadiInt) -> *const c_char;

    macro_rules! casadi_functions {
    ($($name:ident),*) => {
        mod ffi {
            use super::*;
            unsafe extern "C" {
                $(pub fn $name(arg: *const *const f64, res: *const *mut f64, iw: *mut CasadiInt, w: *mut f64, mem: c_int) -> c_int;)*
            }
            pub mod work {
                use super::super::*;
                unsafe extern "C" {
                    $(#[link_name = concat!(stringify!($name), "_work")] pub fn $name(a: *mut CasadiInt, r: *mut CasadiInt, iw: *mut CasadiInt, w: *mut CasadiInt) -> c_int;)*
                }
            }
            pub mod name_out {
                use super::super::*;
                unsafe extern "C" {
                    $(#[link_name = concat!(stringify!($name), "_name_out")] pub fn $name(i: CasadiInt) -> *const c_char;)*
                }
            }
            /// The same functions compiled with `-march=native` (renamed by build.rs).
            pub mod native {
                use super::super::*;
                unsafe extern "C" {
                    $(#[link_name = concat!("native_", stringify!($name))] pub fn $name(arg: *const *const f64, res: *const *mut f64, iw: *mut CasadiInt, w: *mut f64, mem: c_int) -> c_int;)*
                }
                pub mod work {
                    use super::super::super::*;
                    unsafe extern "C" {
                        $(#[link_name = concat!("native_", stringify!($name), "_work")] pub fn $name(a: *mut CasadiInt, r: *mut CasadiInt, iw: *mut CasadiInt, w: *mut CasadiInt) -> c_int;)*
                    }
                }
                pub mod name_out {
                    use super::super::super::*;
                    unsafe extern "C" {
                        $(#[link_name = concat!("native_", stringify!($name), "_name_out")] pub fn $name(i: CasadiInt) -> *const c_char;)*
                    }
                }
            }
        }
    };
}

    include!(concat!(env!("OUT_DIR"), "/native_features.rs"));

    /// Which compile of CasADi's C.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
    pub enum Build {
        /// `-O3` for the target's baseline (x86-64: SSE2, no FMA).
        Baseline,
        /// `-O3 -march=native`: the build machine's CPU ([`NATIVE_FEATURES`]).
        Native,
    }

    impl Build {
        /// Both builds, baseline first.
        pub const ALL: [Build; 2] = [Build::Baseline, Build::Native];

        /// `baseline` or `native`.
        #[must_use]
        pub fn name(self) -> &'static str {
            match self {
                Self::Baseline => "baseline",
                Self::Native => "native",
            }
        }
    }

    /// The native build asked for on a CPU without the build machine's features.
    #[derive(Debug, Clone, PartialEq, Eq)]
    pub struct NativeUnavailable {
        /// The features of [`NATIVE_FEATURES`] this CPU lacks.
        pub missing: Vec<&'static str>,
    }

    impl std::fmt::Display for NativeUnavailable {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(
                f,
                "CasADi's C compiled with -march=native needs the build machine's CPU features; \
                 this CPU lacks {}",
                self.missing.join(", ")
            )
        }
    }

    impl std::error::Error for NativeUnavailable {}

    casadi_functions!(
        ankle_3rcc_ik,
        ankle_3rcc_terms,
        ankle_3rcc_terms_direct,
        ankle_3rcc_parametric_ik,
        ankle_3rcc_parametric_terms,
        ankle_3rcc_parametric_terms_direct
    );

    /// Which generated C function.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Which {
        /// `ik(x)`, baked.
        Ik,
        /// `terms(x, xdot)`, baked.
        Terms,
        /// `terms_direct(x, xdot)`, baked.
        TermsDirect,
        /// `ik(x, p)`, parametric.
        ParametricIk,
        /// `terms(x, xdot, p)`, parametric.
        ParametricTerms,
        /// `terms_direct(x, xdot, p)`, parametric.
        ParametricTermsDirect,
    }

    /// Output sizes, in the graphs' order.
    const IK_OUT: &[usize] = &[3, 3, 9, 9, 9, 9, 3, 3, 9];
    const TERMS_OUT: &[usize] = &[9, 3, 3, 3, 9, 9, 3, 3, 9];

    /// One CasADi function with its work and output buffers, allocated once.
    pub struct Function {
        build: Build,
        eval: Eval,
        iw: Vec<CasadiInt>,
        w: Vec<f64>,
        outputs: Vec<Vec<f64>>,
        names: Vec<String>,
        res: Vec<*mut f64>,
    }

    impl Function {
        /// The function `which`, baseline build, ready to call.
        #[must_use]
        pub fn new(which: Which) -> Self {
            Self::of(which, Build::Baseline)
        }

        /// The function `which` in the compile `build`.
        ///
        /// # Errors
        /// [`Build::Native`] on a CPU that lacks some of [`NATIVE_FEATURES`] (its code
        /// would stop at an illegal instruction).
        pub fn compiled(which: Which, build: Build) -> Result<Self, NativeUnavailable> {
            let missing = match build {
                Build::Baseline => Vec::new(),
                Build::Native => native_missing(),
            };
            if missing.is_empty() {
                Ok(Self::of(which, build))
            } else {
                Err(NativeUnavailable { missing })
            }
        }

        /// The function `which` in the compile `build`, which the CPU can run.
        fn of(which: Which, build: Build) -> Self {
            macro_rules! which {
                ($f:ident, $outs:expr) => {
                    match build {
                        Build::Baseline => (
                            ffi::$f as Eval,
                            ffi::work::$f as Work,
                            ffi::name_out::$f as NameOut,
                            $outs,
                        ),
                        Build::Native => (
                            ffi::native::$f as Eval,
                            ffi::native::work::$f as Work,
                            ffi::native::name_out::$f as NameOut,
                            $outs,
                        ),
                    }
                };
            }
            let (eval, work, name_out, outs): (Eval, Work, NameOut, &[usize]) = match which {
                Which::Ik => which!(ankle_3rcc_ik, IK_OUT),
                Which::Terms => which!(ankle_3rcc_terms, TERMS_OUT),
                Which::TermsDirect => which!(ankle_3rcc_terms_direct, TERMS_OUT),
                Which::ParametricIk => which!(ankle_3rcc_parametric_ik, IK_OUT),
                Which::ParametricTerms => which!(ankle_3rcc_parametric_terms, TERMS_OUT),
                Which::ParametricTermsDirect => {
                    which!(ankle_3rcc_parametric_terms_direct, TERMS_OUT)
                }
            };
            let (mut a, mut r, mut iw, mut w) = (0, 0, 0, 0);
            // SAFETY: the `_work` function only writes the four sizes.
            unsafe { work(&mut a, &mut r, &mut iw, &mut w) };
            let names = (0..outs.len())
                .map(|i| {
                    // SAFETY: `_name_out(i)` returns a pointer to a static NUL-terminated
                    // string, or null for an `i` out of range.
                    let p = unsafe { name_out(i as CasadiInt) };
                    if p.is_null() {
                        String::new()
                    } else {
                        // SAFETY: non-null, so a static NUL-terminated string (above).
                        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
                    }
                })
                .collect();
            let mut outputs: Vec<Vec<f64>> = outs.iter().map(|n| vec![0.0; *n]).collect();
            let res = outputs.iter_mut().map(|o| o.as_mut_ptr()).collect();
            Self {
                build,
                eval,
                iw: vec![0; iw.max(0) as usize],
                w: vec![0.0; w.max(0) as usize],
                outputs,
                names,
                res,
            }
        }

        /// Which compile this is.
        #[must_use]
        pub fn build(&self) -> Build {
            self.build
        }

        /// The outputs' names, in the graph's order, as CasADi's C reports them
        /// (`<function>_name_out`).
        pub fn names(&self) -> &[String] {
            &self.names
        }

        /// [`Function::call`], each output with its name.
        pub fn call_named(&mut self, inputs: &[&[f64]]) -> Vec<(&str, &[f64])> {
            self.call(inputs);
            self.names
                .iter()
                .map(String::as_str)
                .zip(self.outputs.iter().map(Vec::as_slice))
                .collect()
        }

        /// Evaluates with the given inputs (`x`, then `xdot` and `p` where the function has
        /// them); returns the outputs, column-major, in the graph's order.
        pub fn call(&mut self, inputs: &[&[f64]]) -> &[Vec<f64>] {
            let mut args = [std::ptr::null::<f64>(); 3];
            for (slot, input) in args.iter_mut().zip(inputs) {
                *slot = input.as_ptr();
            }
            // SAFETY: `args` points at the caller's inputs of the graph's sizes, `res` at
            // output buffers of the graph's sizes (kept alive by `self.outputs`), and the work
            // buffers have the sizes the function asked for.
            unsafe {
                (self.eval)(
                    args.as_ptr(),
                    self.res.as_ptr(),
                    self.iw.as_mut_ptr(),
                    self.w.as_mut_ptr(),
                    0,
                )
            };
            &self.outputs
        }
    }
}
