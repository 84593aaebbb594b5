//! Status codes, the calling thread's last error message, and the guard every entry point
//! runs its body in: no panic crosses the boundary, and every failure is a status with a
//! message.

use core::cell::RefCell;
use core::ffi::c_char;
use core::fmt::{self, Write};
use std::panic::{AssertUnwindSafe, catch_unwind};

use rsp_runtime::ModelError;

/// What an entry point returns: `RSPM_STATUS_OK`, or why it did nothing.
///
/// After any other status, `rspm_last_error()` names the argument, the field or the pose.
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RspmStatus {
    /// Done; every output written.
    Ok = 0,
    /// A pointer argument is null.
    NullArgument = 1,
    /// A pointer argument is not aligned for its type.
    Misaligned = 2,
    /// An input holds NaN or an infinity, or the evaluation would have returned one.
    NonFinite = 3,
    /// An input lies beyond its bound (`rsp_runtime::bounds`: a unit slip or garbage).
    OutOfRange = 4,
    /// A limb cannot reach the pose.
    Unreachable = 5,
    /// The pose is too close to a singularity for the model's thresholds.
    Singular = 6,
    /// Forward kinematics found no pose of the model's working mode.
    NoSolution = 7,
    /// An argument is not one the call accepts (an unknown controller name, a gain out of
    /// its range, a buffer too small).
    InvalidArgument = 8,
    /// A model, scenario or profile file is unreadable or invalid.
    File = 9,
    /// The supervisor refused to resume.
    Refused = 10,
    /// A bug in rspm: the call panicked, and the panic was caught at the boundary.
    Internal = 11,
}

/// Why a call failed: its status, and what the message says.
#[derive(Debug)]
pub enum Failure {
    /// A null pointer argument.
    Null(&'static str),
    /// A misaligned pointer argument.
    Misaligned(&'static str),
    /// The model refused an input: the call, and the pose [rad] where it was evaluated.
    Model(&'static str, Option<[f64; 3]>, ModelError),
    /// An invalid argument, in words.
    Invalid(String),
    /// A file's error, in words (naming the file and the field).
    File(String),
    /// The supervisor's refusal to resume, in words.
    Refused(String),
    /// The controller (named) estimates no external torque.
    NoEstimate(&'static str),
}

impl Failure {
    /// The status this failure returns.
    pub fn status(&self) -> RspmStatus {
        match self {
            Self::Null(_) => RspmStatus::NullArgument,
            Self::Misaligned(_) => RspmStatus::Misaligned,
            Self::Model(_, _, e) => match e {
                ModelError::NonFiniteInput { .. } | ModelError::NonFiniteOutput { .. } => {
                    RspmStatus::NonFinite
                }
                ModelError::OutOfRange { .. } => RspmStatus::OutOfRange,
                ModelError::Unreachable { .. } => RspmStatus::Unreachable,
                ModelError::Singular { .. } => RspmStatus::Singular,
                ModelError::NoConvergence { .. } | ModelError::LeftWorkingMode { .. } => {
                    RspmStatus::NoSolution
                }
                // `ModelError` is non-exhaustive: a kind added later is a refused input.
                _ => RspmStatus::InvalidArgument,
            },
            Self::Invalid(_) | Self::NoEstimate(_) => RspmStatus::InvalidArgument,
            Self::File(_) => RspmStatus::File,
            Self::Refused(_) => RspmStatus::Refused,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Null(name) => write!(f, "`{name}` is a null pointer"),
            Self::Misaligned(name) => write!(f, "`{name}` is not aligned for its type"),
            Self::Model(call, None, e) => write!(f, "{call}: {e}"),
            Self::Model(call, Some([phi, theta, psi]), e) => {
                write!(f, "{call} at x = [{phi}, {theta}, {psi}] rad: {e}")
            }
            Self::Invalid(m) | Self::File(m) | Self::Refused(m) => f.write_str(m),
            Self::NoEstimate(name) => write!(f, "`{name}` estimates no external torque"),
        }
    }
}

/// A model error of an input to the call `call`.
pub fn model(call: &'static str) -> impl Fn(ModelError) -> Failure {
    move |e| Failure::Model(call, None, e)
}

/// A model error of the call `call` at the pose `x` [rad].
pub fn at_pose(call: &'static str, x: &rsp_runtime::Vec3) -> impl Fn(ModelError) -> Failure {
    let x = [x.x, x.y, x.z];
    move |e| Failure::Model(call, Some(x), e)
}

/// The longest message kept [bytes, with its NUL]; a longer one is cut at a character.
const MESSAGE_BYTES: usize = 1024;

/// A NUL-terminated message in a fixed buffer: recording one allocates nothing. The
/// bytes come first, so that a pointer to the message is a pointer to its text.
#[repr(C)]
struct Message {
    bytes: [u8; MESSAGE_BYTES],
    len: usize,
}

impl Write for Message {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let room = MESSAGE_BYTES - 1 - self.len;
        let mut take = s.len().min(room);
        while !s.is_char_boundary(take) {
            take -= 1;
        }
        let end = self.len + take;
        if let (Some(to), Some(from)) = (self.bytes.get_mut(self.len..end), s.get(..take)) {
            to.copy_from_slice(from.as_bytes());
            self.len = end;
        }
        Ok(())
    }
}

thread_local! {
    static LAST_ERROR: RefCell<Message> = const {
        RefCell::new(Message { bytes: [0; MESSAGE_BYTES], len: 0 })
    };
}

/// Makes `what` the calling thread's last error message.
fn record(what: &dyn fmt::Display) {
    LAST_ERROR.with(|cell| {
        if let Ok(mut m) = cell.try_borrow_mut() {
            m.len = 0;
            // A NUL inside a message would cut it short in C; writing stops at none.
            let _ = write!(m, "{what}");
            let len = m.len;
            if let Some(end) = m.bytes.get_mut(len) {
                *end = 0;
            }
        }
    });
}

/// Runs an entry point's body: `RSPM_STATUS_OK` if it succeeds; otherwise its failure's
/// status, with the message recorded for `rspm_last_error`. A panic is caught here and
/// reported as `RSPM_STATUS_INTERNAL`.
pub fn guard(body: impl FnOnce() -> Result<(), Failure>) -> RspmStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => RspmStatus::Ok,
        Ok(Err(failure)) => {
            record(&failure);
            failure.status()
        }
        Err(_) => {
            record(&"internal error: rspm panicked (a bug; please report it)");
            RspmStatus::Internal
        }
    }
}

/// The message of the latest call on this thread that did not return `RSPM_STATUS_OK`
/// (UTF-8, NUL-terminated; empty if none failed yet). The pointer stays valid for the
/// thread's lifetime; the text changes at the thread's next failing call.
#[unsafe(no_mangle)]
pub extern "C" fn rspm_last_error() -> *const c_char {
    LAST_ERROR.with(|cell| cell.as_ptr().cast::<c_char>().cast_const())
}

impl RspmStatus {
    /// Every status with its name, in the order of their codes.
    const NAMED: [(Self, &'static core::ffi::CStr); 12] = [
        (Self::Ok, c"ok"),
        (Self::NullArgument, c"null_argument"),
        (Self::Misaligned, c"misaligned"),
        (Self::NonFinite, c"non_finite"),
        (Self::OutOfRange, c"out_of_range"),
        (Self::Unreachable, c"unreachable"),
        (Self::Singular, c"singular"),
        (Self::NoSolution, c"no_solution"),
        (Self::InvalidArgument, c"invalid_argument"),
        (Self::File, c"file"),
        (Self::Refused, c"refused"),
        (Self::Internal, c"internal"),
    ];
}

/// The name of the status with code `status` (`"ok"`, `"null_argument"`, …), a static
/// string; `"unknown"` for a code that is no status.
#[unsafe(no_mangle)]
pub extern "C" fn rspm_status_name(status: i32) -> *const c_char {
    RspmStatus::NAMED
        .iter()
        .find(|(s, _)| *s as i32 == status)
        .map_or(c"unknown", |(_, name)| *name)
        .as_ptr()
}
