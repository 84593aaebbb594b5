//! The FMI 2.0 co-simulation entry points (fmi2Functions.h): each catches any panic,
//! checks the instance's state and its arguments, and reports through the importer's
//! logger.

#![allow(non_snake_case, non_camel_case_types)]

use core::ffi::{c_char, c_int, c_uint, c_void};
use std::ffi::{CStr, CString};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use rsp_experiment::scenario::{self, ControllerKind, Scenario};

use super::controller::ControllerUnit;
use super::description::{Causality, Kind, Type, UNIT_FILE, UnitFile, Variable, variables};
use super::plant::PlantUnit;

type fmi2Status = c_int;
const OK: fmi2Status = 0;
const WARNING: fmi2Status = 1;
const ERROR: fmi2Status = 3;

/// The importer's logger: `(environment, instance, status, category, format, ...)`.
type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, fmi2Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`; `Default` has no logger (what a Rust caller without one passes).
#[repr(C)]
#[derive(Clone, Copy)]
pub struct fmi2CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, fmi2Status)>,
    component_environment: *mut c_void,
}

impl Default for fmi2CallbackFunctions {
    fn default() -> Self {
        Self {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: core::ptr::null_mut(),
        }
    }
}

/// Where an instance is in FMI's co-simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Instantiated,
    Initialization,
    Step,
    Terminated,
    /// After an error: only freeing, resetting and reading are allowed.
    Failed,
}

enum Body {
    /// Built at the end of initialization.
    None,
    Controller(Box<ControllerUnit>),
    Plant(Box<PlantUnit>),
}

/// One FMU instance.
pub struct Component {
    name: CString,
    callbacks: fmi2CallbackFunctions,
    logging: bool,
    unit: UnitFile,
    controller: ControllerKind,
    scenario: Scenario,
    variables: Vec<Variable>,
    mode: Mode,
    time: f64,
    stop: Option<f64>,
    reals: Vec<f64>,
    integers: Vec<i32>,
    booleans: Vec<bool>,
    body: Body,
}

impl Component {
    fn log(&self, status: fmi2Status, message: &str) {
        if status == OK && !self.logging {
            return;
        }
        log_to(&self.callbacks, &self.name, status, message);
    }

    /// Fails the instance with `message`.
    fn fail(&mut self, message: &str) -> fmi2Status {
        self.log(ERROR, message);
        self.mode = Mode::Failed;
        ERROR
    }

    /// The starting values of every variable.
    fn start_values(&mut self) {
        self.reals.clear();
        self.integers.clear();
        self.booleans.clear();
        for v in &self.variables {
            match v.kind {
                Type::Real => self.reals.push(v.start),
                Type::Integer => self.integers.push(v.start as i32),
                Type::Boolean => self.booleans.push(v.start != 0.0),
            }
        }
        self.time = 0.0;
        self.body = Body::None;
    }

    /// The variable of type `kind` with value reference `vr`.
    fn variable(&self, kind: Type, vr: c_uint) -> Option<&Variable> {
        self.variables
            .iter()
            .filter(|v| v.kind == kind)
            .nth(vr as usize)
    }

    /// Whether the variable of type `kind` at `vr` may be set now.
    fn settable(&self, kind: Type, vr: c_uint) -> Result<(), String> {
        let v = self
            .variable(kind, vr)
            .ok_or_else(|| format!("no {kind:?} variable with value reference {vr}"))?;
        let allowed = match (v.causality, self.mode) {
            (Causality::Input, Mode::Initialization | Mode::Step | Mode::Instantiated) => true,
            (Causality::Parameter, Mode::Instantiated | Mode::Initialization) => true,
            (Causality::Parameter, Mode::Step) => v.tunable,
            _ => false,
        };
        if allowed {
            Ok(())
        } else {
            Err(format!(
                "`{}` ({:?}) cannot be set in {:?} mode",
                v.name, v.causality, self.mode
            ))
        }
    }

    fn build(&mut self) -> Result<(), String> {
        self.body = match self.unit.kind {
            Kind::Controller => {
                let external = self.booleans.first().copied().unwrap_or(false);
                Body::Controller(Box::new(ControllerUnit::new(
                    self.controller,
                    &self.scenario,
                    &self.reals,
                    external,
                )?))
            }
            Kind::Plant => {
                // Without a stop time, as long as a run may be.
                let period = self.scenario.settings.period;
                let stop = self.stop.unwrap_or(scenario::MAX_TICKS * period);
                Body::Plant(Box::new(PlantUnit::new(
                    &self.scenario,
                    stop,
                    &mut self.reals,
                )))
            }
        };
        Ok(())
    }
}

fn log_to(callbacks: &fmi2CallbackFunctions, instance: &CStr, status: fmi2Status, message: &str) {
    if let Some(logger) = callbacks.logger {
        // The message is the format (an importer that does not format shows it as it
        // is), its '%' escaped, with no arguments.
        let text = CString::new(message.replace('\0', " ").replace('%', "%%")).unwrap_or_default();
        let category = if status == OK {
            c"logAll"
        } else {
            c"logStatusError"
        };
        // SAFETY: the importer's logger, with a format that converts nothing.
        unsafe {
            logger(
                callbacks.component_environment,
                instance.as_ptr(),
                status,
                category.as_ptr(),
                text.as_ptr(),
            );
        }
    }
}

/// Runs `body` on the instance `c`, catching a panic.
fn with(c: *mut c_void, body: impl FnOnce(&mut Component) -> fmi2Status) -> fmi2Status {
    if c.is_null() || !c.cast::<Component>().is_aligned() {
        return ERROR;
    }
    // SAFETY: a non-null instance pointer came from fmi2Instantiate and is not freed, by
    // the FMI contract; one thread at a time.
    let component = unsafe { &mut *c.cast::<Component>() };
    match catch_unwind(AssertUnwindSafe(|| body(component))) {
        Ok(status) => status,
        Err(_) => {
            let c = unsafe { &mut *c.cast::<Component>() };
            c.fail("internal error: rspm panicked (a bug; please report it)")
        }
    }
}

/// The folder of a `file:` URI (`file:///a/b`, `file:/a/b`, `file://localhost/a/b`),
/// percent-decoded.
fn folder_of(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    // `file:///p`, `file://localhost/p` or `file:/p`; another host is not this machine's.
    let rest = match rest.strip_prefix("//") {
        Some(authority) => authority.strip_prefix("localhost").unwrap_or(authority),
        None => rest,
    };
    if !rest.starts_with('/') {
        return None;
    }
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while let Some(&b) = bytes.get(i) {
        let hex = bytes
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok())
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        match (b, hex) {
            (b'%', Some(decoded)) => {
                out.push(decoded);
                i += 3;
            }
            _ => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8(out).ok().map(PathBuf::from)
}

/// The instance's description: what `fmu.toml` and the scenario say, or why not.
fn load(resources: &str, guid: &str) -> Result<(UnitFile, ControllerKind, Scenario), String> {
    let folder = folder_of(resources)
        .ok_or_else(|| format!("the resource location {resources:?} is not a file: URI"))?;
    let path = folder.join(UNIT_FILE);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let unit: UnitFile = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    if unit.guid != guid {
        return Err(format!(
            "the GUID {guid:?} is not this FMU's ({:?})",
            unit.guid
        ));
    }
    let scenario = scenario::load(folder.join(&unit.scenario))
        .map_err(|e| rsp_experiment::error::chain(&e))?;
    let controller = match (&unit.kind, &unit.controller) {
        (Kind::Controller, Some(name)) => ControllerKind::from_name(name)
            .ok_or_else(|| format!("{UNIT_FILE}: no controller {name:?}"))?,
        (Kind::Controller, None) => {
            return Err(format!(
                "{UNIT_FILE}: a controller unit names its `controller`"
            ));
        }
        (Kind::Plant, _) => ControllerKind::Stbc,
    };
    Ok((unit, controller, scenario))
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// The FMI contract: NUL-terminated strings, a callback struct the importer keeps valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const fmi2CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    let made = catch_unwind(|| {
        if functions.is_null() || instance_name.is_null() {
            return None;
        }
        // SAFETY: by the FMI contract.
        let callbacks = unsafe { *functions };
        let name = unsafe { CStr::from_ptr(instance_name) }.to_owned();
        let text = |p: *const c_char| {
            if p.is_null() {
                String::new()
            } else {
                // SAFETY: a NUL-terminated string, by the FMI contract.
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        };
        if fmu_type != 1 {
            log_to(
                &callbacks,
                &name,
                ERROR,
                "this FMU is for co-simulation only (fmi2CoSimulation)",
            );
            return None;
        }
        match load(&text(resource_location), &text(guid)) {
            Err(message) => {
                log_to(&callbacks, &name, ERROR, &message);
                None
            }
            Ok((unit, controller, scenario)) => {
                let vars = variables(
                    unit.kind,
                    controller,
                    &scenario.gains,
                    scenario.safety.is_some(),
                );
                let mut c = Component {
                    name,
                    callbacks,
                    logging: logging_on != 0,
                    unit,
                    controller,
                    scenario,
                    variables: vars,
                    mode: Mode::Instantiated,
                    time: 0.0,
                    stop: None,
                    reals: Vec::new(),
                    integers: Vec::new(),
                    booleans: Vec::new(),
                    body: Body::None,
                };
                c.start_values();
                Some(Box::into_raw(Box::new(c)).cast::<c_void>())
            }
        }
    });
    made.ok().flatten().unwrap_or(core::ptr::null_mut())
}

/// # Safety
/// `c` is null or an instance not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: from fmi2Instantiate's Box::into_raw, freed once.
        let _ = catch_unwind(|| drop(unsafe { Box::from_raw(c.cast::<Component>()) }));
    }
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    on: c_int,
    _n: usize,
    _categories: *const *const c_char,
) -> fmi2Status {
    with(c, |c| {
        c.logging = on != 0;
        OK
    })
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    _tolerance_defined: c_int,
    _tolerance: f64,
    start: f64,
    stop_defined: c_int,
    stop: f64,
) -> fmi2Status {
    with(c, |c| {
        if c.mode != Mode::Instantiated {
            return c.fail("fmi2SetupExperiment is allowed only after fmi2Instantiate");
        }
        if start != 0.0 {
            return c.fail(&format!(
                "the run starts at rest at t = 0 s, not at {start} s"
            ));
        }
        if stop_defined != 0 {
            let period = c.scenario.settings.period;
            let most = scenario::MAX_TICKS * period;
            if !(stop.is_finite() && stop >= period && stop <= most) {
                return c.fail(&format!(
                    "the stop time must be one control period ({period} s) to {most} s, not {stop} s"
                ));
            }
            c.stop = Some(stop);
        }
        OK
    })
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> fmi2Status {
    with(c, |c| match c.mode {
        Mode::Instantiated => {
            c.mode = Mode::Initialization;
            OK
        }
        m => c.fail(&format!("fmi2EnterInitializationMode in {m:?} mode")),
    })
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> fmi2Status {
    with(c, |c| {
        if c.mode != Mode::Initialization {
            return c.fail(&format!("fmi2ExitInitializationMode in {:?} mode", c.mode));
        }
        match c.build() {
            Ok(()) => {
                c.mode = Mode::Step;
                OK
            }
            Err(message) => c.fail(&message),
        }
    })
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> fmi2Status {
    with(c, |c| match c.mode {
        Mode::Step => {
            c.mode = Mode::Terminated;
            OK
        }
        m => c.fail(&format!("fmi2Terminate in {m:?} mode")),
    })
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> fmi2Status {
    with(c, |c| {
        c.start_values();
        c.stop = None;
        c.mode = Mode::Instantiated;
        OK
    })
}

/// Reads `n` values of type `kind` at the value references `vr` into `out`.
fn get<T: Copy>(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    out: *mut T,
    values: fn(&Component) -> &[T],
) -> fmi2Status {
    with(c, |c| {
        if n == 0 {
            return OK;
        }
        if vr.is_null() || out.is_null() || !out.is_aligned() || !vr.is_aligned() {
            return c.fail("fmi2Get*: a null or misaligned array");
        }
        // SAFETY: the FMI contract: `n` value references and `n` writable values.
        let (refs, out) = unsafe {
            (
                core::slice::from_raw_parts(vr, n),
                core::slice::from_raw_parts_mut(out, n),
            )
        };
        for (r, o) in refs.iter().zip(out.iter_mut()) {
            match values(c).get(*r as usize) {
                Some(v) => *o = *v,
                None => return c.fail(&format!("fmi2Get*: no variable with value reference {r}")),
            }
        }
        OK
    })
}

/// Writes `n` values of type `kind` from `values` at the value references `vr`.
fn set<T: Copy>(
    c: *mut c_void,
    kind: Type,
    vr: *const c_uint,
    n: usize,
    values: *const T,
    slots: fn(&mut Component) -> &mut Vec<T>,
    check: fn(&T) -> bool,
) -> fmi2Status {
    with(c, |c| {
        if n == 0 {
            return OK;
        }
        if vr.is_null() || values.is_null() || !values.is_aligned() || !vr.is_aligned() {
            return c.fail("fmi2Set*: a null or misaligned array");
        }
        // SAFETY: the FMI contract: `n` value references and `n` values.
        let (refs, given) = unsafe {
            (
                core::slice::from_raw_parts(vr, n),
                core::slice::from_raw_parts(values, n),
            )
        };
        for (r, v) in refs.iter().zip(given) {
            if let Err(message) = c.settable(kind, *r) {
                return c.fail(&message);
            }
            if !check(v) {
                let name = c
                    .variable(kind, *r)
                    .map(|v| v.name.clone())
                    .unwrap_or_default();
                return c.fail(&format!("`{name}`: the value is not finite"));
            }
            if let Some(slot) = slots(c).get_mut(*r as usize) {
                *slot = *v;
            }
        }
        OK
    })
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    out: *mut f64,
) -> fmi2Status {
    get(c, vr, n, out, |c| &c.reals)
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    out: *mut c_int,
) -> fmi2Status {
    get(c, vr, n, out, |c| &c.integers)
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    out: *mut c_int,
) -> fmi2Status {
    with(c, |c| {
        if n == 0 {
            return OK;
        }
        if vr.is_null() || out.is_null() || !out.is_aligned() || !vr.is_aligned() {
            return c.fail("fmi2GetBoolean: a null or misaligned array");
        }
        // SAFETY: the FMI contract.
        let (refs, out) = unsafe {
            (
                core::slice::from_raw_parts(vr, n),
                core::slice::from_raw_parts_mut(out, n),
            )
        };
        for (r, o) in refs.iter().zip(out.iter_mut()) {
            match c.booleans.get(*r as usize) {
                Some(b) => *o = c_int::from(*b),
                None => {
                    return c.fail(&format!(
                        "fmi2GetBoolean: no variable with value reference {r}"
                    ));
                }
            }
        }
        OK
    })
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _out: *mut *const c_char,
) -> fmi2Status {
    with(c, |c| {
        if n == 0 {
            OK
        } else {
            c.fail("this FMU has no String variables")
        }
    })
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    values: *const f64,
) -> fmi2Status {
    set(
        c,
        Type::Real,
        vr,
        n,
        values,
        |c| &mut c.reals,
        |v| v.is_finite(),
    )
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    values: *const c_int,
) -> fmi2Status {
    set(
        c,
        Type::Integer,
        vr,
        n,
        values,
        |c| &mut c.integers,
        |_| true,
    )
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    values: *const c_int,
) -> fmi2Status {
    with(c, |c| {
        if n == 0 {
            return OK;
        }
        if vr.is_null() || values.is_null() || !values.is_aligned() || !vr.is_aligned() {
            return c.fail("fmi2SetBoolean: a null or misaligned array");
        }
        // SAFETY: the FMI contract.
        let (refs, given) = unsafe {
            (
                core::slice::from_raw_parts(vr, n),
                core::slice::from_raw_parts(values, n),
            )
        };
        for (r, v) in refs.iter().zip(given) {
            if let Err(message) = c.settable(Type::Boolean, *r) {
                return c.fail(&message);
            }
            if let Some(slot) = c.booleans.get_mut(*r as usize) {
                *slot = *v != 0;
            }
        }
        OK
    })
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _values: *const *const c_char,
) -> fmi2Status {
    with(c, |c| {
        if n == 0 {
            OK
        } else {
            c.fail("this FMU has no String variables")
        }
    })
}

/// # Safety
/// The FMI contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: *mut c_void,
    current: f64,
    step: f64,
    _no_set_prior: c_int,
) -> fmi2Status {
    with(c, |c| {
        if c.mode != Mode::Step {
            return c.fail(&format!("fmi2DoStep in {:?} mode", c.mode));
        }
        let period = c.scenario.settings.period;
        // A master that computes each step as a difference of times rounds it (fmpy's
        // simulate_fmu: 1e-12 of the period at 8 s).
        if (step - period).abs() > 1e-9 * period {
            return c.fail(&format!(
                "the communication step must be the control period {period} s, not {step} s"
            ));
        }
        if (current - c.time).abs() > 1e-9 * period.max(c.time.abs() * 1e-3) {
            return c.fail(&format!(
                "the step starts at {current} s, but the unit stands at {} s",
                c.time
            ));
        }
        // The tick's own time, as the simulator counts it (no accumulated rounding).
        let tick = (c.time / period).round();
        let t = tick * period;
        let result = match &mut c.body {
            Body::Controller(unit) => unit.step(t, &mut c.reals, &mut c.integers),
            Body::Plant(unit) => unit.step(t, period, &mut c.reals),
            Body::None => Err("the unit was not initialized".to_owned()),
        };
        match result {
            Ok(()) => {
                c.time = (tick + 1.0) * period;
                OK
            }
            Err(message) => c.fail(&message),
        }
    })
}

/// The functions this FMU does not provide (its capability flags say so): an error.
macro_rules! unsupported {
    ($($name:ident($($arg:ident: $ty:ty),*);)*) => {$(
        /// Not provided (the model description's capability flags are false): an error.
        ///
        /// # Safety
        /// The FMI contract.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: *mut c_void, $($arg: $ty),*) -> fmi2Status {
            $(let _ = $arg;)*
            with(c, |c| {
                c.log(ERROR, concat!(stringify!($name), " is not provided by this FMU"));
                ERROR
            })
        }
    )*};
}

unsupported! {
    fmi2GetFMUstate(state: *mut *mut c_void);
    fmi2SetFMUstate(state: *mut c_void);
    fmi2FreeFMUstate(state: *mut *mut c_void);
    fmi2SerializedFMUstateSize(state: *mut c_void, size: *mut usize);
    fmi2SerializeFMUstate(state: *mut c_void, bytes: *mut c_char, size: usize);
    fmi2DeSerializeFMUstate(bytes: *const c_char, size: usize, state: *mut *mut c_void);
    fmi2GetDirectionalDerivative(u: *const c_uint, nu: usize, z: *const c_uint, nz: usize, du: *const f64, dz: *mut f64);
    fmi2SetRealInputDerivatives(vr: *const c_uint, n: usize, order: *const c_int, values: *const f64);
    fmi2GetRealOutputDerivatives(vr: *const c_uint, n: usize, order: *const c_int, values: *mut f64);
    fmi2CancelStep();
    fmi2GetStatus(kind: c_int, value: *mut c_int);
    fmi2GetRealStatus(kind: c_int, value: *mut f64);
    fmi2GetIntegerStatus(kind: c_int, value: *mut c_int);
    fmi2GetBooleanStatus(kind: c_int, value: *mut c_int);
    fmi2GetStringStatus(kind: c_int, value: *mut *const c_char);
}

/// Quiets the unused-constant lint for the status the units never return.
const _: fmi2Status = WARNING;
