//! The C interface: the standalone controller for C and C++ real-time
//! loops, declared in `include/motionforce.h` (generated from this file by
//! cbindgen; `tests/capi_header.rs` fails when the two differ).
//!
//! A controller is built from the TOML text of a whole configuration (what
//! `Config.to_toml()` writes, or a scenario file) with
//! [`mf_controller_new`], called with [`mf_controller_update`] (or
//! [`mf_controller_torque`] then [`mf_controller_advance`]) and freed with
//! [`mf_controller_free`]. Every function returns a status: 0 or a
//! combination of the positive flags [`MF_DRIFT`] and [`MF_SATURATED`] when
//! a torque was written, a negative `MF_ERR_*` code otherwise, with the
//! message from [`mf_controller_last_error`]. On error no output is written
//! and the controller's states are left as they were.
//!
//! An update takes no lock and, for the built-in plants (fixed sizes, up to
//! six links), allocates nothing on success (`tests/alloc.rs`); an error
//! formats its message. No panic crosses the boundary: every entry point
//! catches one, and a controller that panicked refuses every later call
//! with [`MF_ERR_PANIC`]. A controller may move between threads but is
//! called from one at a time.

use crate::config::Config;
use crate::controller::Status;
use crate::error::Error;
use crate::sim::{self, Counts, StandaloneController};
use std::cell::{Cell, RefCell};
use std::ffi::{c_char, c_int, CStr};
use std::fmt::Write;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Success.
pub const MF_OK: c_int = 0;
/// Flag: the measured state is off the constraint by more than
/// `controller.drift_tol` (with `on_drift = "warn"`); the torque was written.
pub const MF_DRIFT: c_int = 1;
/// Flag: the torque was clamped to `controller.tau_max`; the states hold.
pub const MF_SATURATED: c_int = 2;
/// A pointer argument is NULL.
pub const MF_ERR_NULL: c_int = -1;
/// An array has another length than the plant's size for it.
pub const MF_ERR_SIZE: c_int = -2;
/// A measurement or the time is NaN or infinite.
pub const MF_ERR_NOT_FINITE: c_int = -3;
/// Another bad argument: a period that is negative or not finite, an advance
/// with no torque computed since the last one, text that is not UTF-8.
pub const MF_ERR_INPUT: c_int = -4;
/// The torque or the next states would not be finite.
pub const MF_ERR_DIVERGED: c_int = -5;
/// A matrix the law inverts is singular at this state.
pub const MF_ERR_SINGULAR: c_int = -6;
/// The measured state is off the constraint by more than
/// `controller.drift_tol` (with `on_drift = "raise"`).
pub const MF_ERR_DRIFT: c_int = -7;
/// A configuration (or a live change of one key) is invalid.
pub const MF_ERR_CONFIG: c_int = -8;
/// A panic inside the library (a bug): the controller refuses every later call.
pub const MF_ERR_PANIC: c_int = -9;
/// Any other failure.
pub const MF_ERR_OTHER: c_int = -10;

/// The sizes of the controller's plant.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct mf_sizes {
    /// Generalized coordinates: the length of `q` and `qdot`.
    pub n: usize,
    /// Inputs: the length of `tau`.
    pub m: usize,
    /// Reduced (tracked) coordinates.
    pub r: usize,
    /// Constraints: the length of `lam` and of `e_int`.
    pub c: usize,
}

/// A standalone controller (opaque).
#[allow(non_camel_case_types)]
pub struct mf_controller {
    inner: Box<dyn StandaloneController>,
    sizes: Counts,
    /// The message of the last failure, its room reserved when built; a
    /// cell, so that a call that only reads the controller records its
    /// failure too.
    last_error: RefCell<String>,
    poisoned: Cell<bool>,
}

/// A failure: its status code and its message.
struct Failure(c_int, String);

impl From<Error> for Failure {
    #[cold]
    fn from(e: Error) -> Self {
        let code = match e {
            Error::Config { .. } => MF_ERR_CONFIG,
            Error::Input { .. } => MF_ERR_INPUT,
            Error::Singular { .. } => MF_ERR_SINGULAR,
            Error::Diverged { .. } => MF_ERR_DIVERGED,
            Error::Drift { .. } => MF_ERR_DRIFT,
            Error::Callback { .. } | Error::Memory { .. } => MF_ERR_OTHER,
        };
        Failure(code, e.to_string())
    }
}

#[cold]
fn fail(code: c_int, message: impl Into<String>) -> Failure {
    Failure(code, message.into())
}

fn flags(s: Status) -> c_int {
    (if s.drifted { MF_DRIFT } else { 0 }) | (if s.saturated { MF_SATURATED } else { 0 })
}

/// Whether there are `len` values to read or write at `p`: none for a
/// `len` of 0, whatever `p`; NULL is refused otherwise.
#[inline]
fn present(null: bool, len: usize, what: &str) -> Result<bool, Failure> {
    match (len, null) {
        (0, _) => Ok(false),
        (_, true) => Err(fail(MF_ERR_NULL, format!("{what} is NULL"))),
        _ => Ok(true),
    }
}

/// The `len` values at `p`; NULL is refused unless `len` is 0.
///
/// # Safety
/// `p` points to `len` readable values, or is NULL.
#[inline]
unsafe fn input<'a>(p: *const f64, len: usize, what: &str) -> Result<&'a [f64], Failure> {
    Ok(match present(p.is_null(), len, what)? {
        // SAFETY: the caller's promise.
        true => unsafe { std::slice::from_raw_parts(p, len) },
        false => &[],
    })
}

/// Room for `len` values at `p`; NULL is refused unless `len` is 0.
///
/// # Safety
/// `p` points to `len` writable values, or is NULL.
#[inline]
unsafe fn output<'a>(p: *mut f64, len: usize, what: &str) -> Result<&'a mut [f64], Failure> {
    Ok(match present(p.is_null(), len, what)? {
        // SAFETY: the caller's promise.
        true => unsafe { std::slice::from_raw_parts_mut(p, len) },
        false => &mut [],
    })
}

/// Room for `want` values at `p`, which has `len`: another length is
/// [`MF_ERR_SIZE`], NULL is refused unless `len` is 0.
///
/// # Safety
/// `p` points to `len` writable values, or is NULL.
#[inline]
unsafe fn output_of<'a>(
    p: *mut f64,
    len: usize,
    want: usize,
    what: &str,
) -> Result<&'a mut [f64], Failure> {
    sized(what, len, want)?;
    // SAFETY: the caller's promise.
    unsafe { output(p, len, what) }
}

/// Writes `value` into `out`, refusing NULL; [`MF_OK`].
///
/// # Safety
/// `out` is NULL or writable.
#[inline]
unsafe fn put<T>(out: *mut T, value: T) -> Result<c_int, Failure> {
    // SAFETY: the caller's promise.
    *unsafe { out.as_mut() }.ok_or_else(|| fail(MF_ERR_NULL, "out is NULL"))? = value;
    Ok(MF_OK)
}

#[inline]
fn sized(what: &str, len: usize, want: usize) -> Result<(), Failure> {
    if len == want {
        Ok(())
    } else {
        Err(fail(
            MF_ERR_SIZE,
            format!("{what}: has {len} entries, needs {want}"),
        ))
    }
}

#[inline]
fn finite(what: &str, v: &[f64]) -> Result<(), Failure> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(fail(
            MF_ERR_NOT_FINITE,
            format!("{what}[{i}]: {} is not finite", v[i]),
        )),
    }
}

/// The measurements at `q`, `qdot`, `lam`, their sizes and values checked,
/// and the room for the torque.
struct Measured<'a> {
    t: f64,
    q: &'a [f64],
    qdot: &'a [f64],
    lam: &'a [f64],
    tau: &'a mut [f64],
}

impl mf_controller {
    /// Checks and reads the measurements, and the room for the torque.
    ///
    /// # Safety
    /// Each pointer points to its count of values, or is NULL.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    unsafe fn measured<'a>(
        &self,
        t: f64,
        q: *const f64,
        n_q: usize,
        qdot: *const f64,
        n_qdot: usize,
        lam: *const f64,
        n_lam: usize,
        tau: *mut f64,
        n_tau: usize,
    ) -> Result<Measured<'a>, Failure> {
        let s = self.sizes;
        sized("q", n_q, s.n)?;
        sized("qdot", n_qdot, s.n)?;
        sized("lam", n_lam, s.c)?;
        // SAFETY: the caller's promise.
        let (q, qdot, lam) = unsafe {
            (
                input(q, n_q, "q")?,
                input(qdot, n_qdot, "qdot")?,
                input(lam, n_lam, "lam")?,
            )
        };
        if !t.is_finite() {
            return Err(fail(MF_ERR_NOT_FINITE, format!("t: {t} is not finite")));
        }
        finite("q", q)?;
        finite("qdot", qdot)?;
        finite("lam", lam)?;
        // SAFETY: the caller's promise.
        let tau = unsafe { output_of(tau, n_tau, s.m, "tau_out")? };
        Ok(Measured {
            t,
            q,
            qdot,
            lam,
            tau,
        })
    }

    #[cold]
    fn record(&self, f: Failure) -> c_int {
        // a message being read (no call re-enters) is never borrowed here
        if let Ok(mut message) = self.last_error.try_borrow_mut() {
            message.clear();
            let _ = message.write_str(&f.1);
        }
        f.0
    }

    /// Refuses every later call after a panic, saying so.
    #[cold]
    fn poison(&self) -> c_int {
        self.poisoned.set(true);
        self.record(fail(
            MF_ERR_PANIC,
            "the controller panicked (a bug in motionforce); it refuses every later call",
        ))
    }
}

/// Runs `f` on the controller at `ctrl` (refusing NULL and a poisoned
/// controller), catching a panic; the status, a failure recorded.
///
/// # Safety
/// `ctrl` is NULL or a controller from [`mf_controller_new`] not yet freed.
#[inline]
unsafe fn guarded(
    ctrl: *mut mf_controller,
    f: impl FnOnce(*mut mf_controller) -> Result<c_int, Failure>,
) -> c_int {
    if ctrl.is_null() {
        return MF_ERR_NULL;
    }
    // SAFETY (here and below): the caller's promise; each borrow is taken
    // afresh from `ctrl` and ends before the next.
    if unsafe { (*ctrl).poisoned.get() } {
        return MF_ERR_PANIC;
    }
    match catch_unwind(AssertUnwindSafe(|| f(ctrl))) {
        Ok(Ok(code)) => code,
        Ok(Err(failure)) => unsafe { (*ctrl).record(failure) },
        Err(_) => unsafe { (*ctrl).poison() },
    }
}

/// [`guarded`] for what changes the controller.
///
/// # Safety
/// As [`guarded`].
#[inline]
unsafe fn entry(
    ctrl: *mut mf_controller,
    f: impl FnOnce(&mut mf_controller) -> Result<c_int, Failure>,
) -> c_int {
    // SAFETY: the caller's promise; `guarded` refused NULL.
    unsafe { guarded(ctrl, |c| f(&mut *c)) }
}

/// [`guarded`] for what only reads the controller: no `&mut` is made.
///
/// # Safety
/// As [`guarded`].
#[inline]
unsafe fn entry_ref(
    ctrl: *const mf_controller,
    f: impl FnOnce(&mf_controller) -> Result<c_int, Failure>,
) -> c_int {
    // SAFETY: the caller's promise; `guarded` refused NULL.
    unsafe { guarded(ctrl.cast_mut(), |c| f(&*c)) }
}

/// Copies `text` into `buf` (`len` bytes), truncated and NUL-terminated;
/// the length of `text`.
///
/// # Safety
/// `buf` points to `len` writable bytes, or is NULL.
unsafe fn write_c(text: &str, buf: *mut c_char, len: usize) -> usize {
    if !buf.is_null() && len > 0 {
        let k = text.len().min(len - 1);
        // SAFETY: `k + 1 <= len` bytes at `buf`, the caller's promise.
        unsafe {
            std::ptr::copy_nonoverlapping(text.as_ptr().cast::<c_char>(), buf, k);
            *buf.add(k) = 0;
        }
    }
    text.len()
}

/// # Safety
/// `p` is NULL or a NUL-terminated string.
unsafe fn text<'a>(p: *const c_char, what: &str) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(fail(MF_ERR_NULL, format!("{what} is NULL")));
    }
    // SAFETY: the caller's promise.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|e| fail(MF_ERR_INPUT, format!("{what} is not UTF-8: {e}")))
}

/// A controller of the configuration in the TOML text `toml` (the keys not
/// given take their defaults; a Python plant cannot be built here), or NULL with the reason
/// written into `err` (`err_len` bytes, NUL-terminated; `err` may be NULL):
/// the key at fault and its line (`plant.path: ... (line 4)`). The text
/// means what it means to Python; a plant's `robot:NAME` file is found as
/// docs/robots.md says (in `MOTIONFORCE_ROBOTS` where that is set).
///
/// # Safety
/// `toml` is NULL or a NUL-terminated string; `err` is NULL or points to
/// `err_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn mf_controller_new(
    toml: *const c_char,
    err: *mut c_char,
    err_len: usize,
) -> *mut mf_controller {
    let built = catch_unwind(|| -> Result<mf_controller, Failure> {
        // SAFETY: the caller's promise.
        let text = unsafe { text(toml, "toml") }?;
        let (cfg, tree) = Config::from_toml_tree(text)?;
        let inner = sim::build_controller(&cfg).map_err(|e| crate::config::with_line(e, &tree))?;
        let sizes = inner.sizes();
        Ok(mf_controller {
            inner,
            sizes,
            last_error: RefCell::new(String::with_capacity(1024)),
            poisoned: Cell::new(false),
        })
    });
    let message = match built {
        Ok(Ok(c)) => return Box::into_raw(Box::new(c)),
        Ok(Err(Failure(_, message))) => message,
        Err(_) => "building the controller panicked (a bug in motionforce)".to_string(),
    };
    // SAFETY: the caller's promise.
    unsafe { write_c(&message, err, err_len) };
    std::ptr::null_mut()
}

/// Frees a controller (NULL is ignored).
///
/// # Safety
/// `ctrl` is NULL or a controller from [`mf_controller_new`], not used after.
#[no_mangle]
pub unsafe extern "C" fn mf_controller_free(ctrl: *mut mf_controller) {
    if !ctrl.is_null() {
        // SAFETY: the caller's promise: it came from Box::into_raw.
        let owned = unsafe { Box::from_raw(ctrl) };
        let _ = catch_unwind(AssertUnwindSafe(move || drop(owned)));
    }
}

/// Writes the plant's sizes into `out`.
///
/// # Safety
/// `ctrl` is NULL or a live controller; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn mf_controller_sizes(
    ctrl: *const mf_controller,
    out: *mut mf_sizes,
) -> c_int {
    // SAFETY: the caller's promise.
    unsafe {
        entry_ref(ctrl, |c| {
            let s = c.sizes;
            let sizes = mf_sizes {
                n: s.n,
                m: s.m,
                r: s.r,
                c: s.c,
            };
            put(out, sizes)
        })
    }
}

/// Writes the configured control period (s) into `out`.
///
/// # Safety
/// `ctrl` is NULL or a live controller; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn mf_controller_period(ctrl: *const mf_controller, out: *mut f64) -> c_int {
    // SAFETY: the caller's promise.
    unsafe { entry_ref(ctrl, |c| put(out, c.inner.period())) }
}

/// The torque at time `t` (s) for the measured `q`, `qdot` (`n` each) and
/// constraint force `lam` (`c`), written into `tau_out` (`m`); the
/// controller's states then advance by forward Euler over `period` (s,
/// finite and >= 0). The `n_*` arguments are the arrays' lengths.
///
/// # Safety
/// `ctrl` is NULL or a live controller; each array pointer is NULL or points
/// to its count of values.
#[no_mangle]
pub unsafe extern "C" fn mf_controller_update(
    ctrl: *mut mf_controller,
    t: f64,
    period: f64,
    q: *const f64,
    n_q: usize,
    qdot: *const f64,
    n_qdot: usize,
    lam: *const f64,
    n_lam: usize,
    tau_out: *mut f64,
    n_tau: usize,
) -> c_int {
    // SAFETY: the caller's promise.
    unsafe {
        entry(ctrl, |c| {
            let x = c.measured(t, q, n_q, qdot, n_qdot, lam, n_lam, tau_out, n_tau)?;
            let status = c.inner.update(x.t, x.q, x.qdot, x.lam, period, x.tau)?;
            Ok(flags(status))
        })
    }
}

/// The torque of [`mf_controller_update`] without advancing the states (a
/// pure output: calling it twice writes the same torque); its state rates
/// are kept for [`mf_controller_advance`].
///
/// # Safety
/// As [`mf_controller_update`].
#[no_mangle]
pub unsafe extern "C" fn mf_controller_torque(
    ctrl: *mut mf_controller,
    t: f64,
    q: *const f64,
    n_q: usize,
    qdot: *const f64,
    n_qdot: usize,
    lam: *const f64,
    n_lam: usize,
    tau_out: *mut f64,
    n_tau: usize,
) -> c_int {
    // SAFETY: the caller's promise.
    unsafe {
        entry(ctrl, |c| {
            let x = c.measured(t, q, n_q, qdot, n_qdot, lam, n_lam, tau_out, n_tau)?;
            Ok(flags(c.inner.torque(x.t, x.q, x.qdot, x.lam, x.tau)?))
        })
    }
}

/// Advances the states by forward Euler over `period` (s, finite and >= 0)
/// at the rates of the last [`mf_controller_torque`]: torque then advance
/// is [`mf_controller_update`], bit for bit. [`MF_ERR_INPUT`] when no torque
/// was computed since the last advance (or update, reset).
///
/// # Safety
/// `ctrl` is NULL or a live controller.
#[no_mangle]
pub unsafe extern "C" fn mf_controller_advance(ctrl: *mut mf_controller, period: f64) -> c_int {
    // SAFETY: the caller's promise.
    unsafe {
        entry(ctrl, |c| {
            c.inner.advance(period)?;
            Ok(MF_OK)
        })
    }
}

/// The torque (`m` values into `tau_out`) and the rates of the controller's
/// states, `d/dt int e_lambda dt` (`c` into `e_int_rate`) and `d/dt c_hat`
/// (5 into `c_hat_rate`; both zero while the torque is saturated), for a
/// host that integrates the states itself. Changes nothing.
///
/// # Safety
/// As [`mf_controller_update`].
#[no_mangle]
pub unsafe extern "C" fn mf_controller_rates(
    ctrl: *mut mf_controller,
    t: f64,
    q: *const f64,
    n_q: usize,
    qdot: *const f64,
    n_qdot: usize,
    lam: *const f64,
    n_lam: usize,
    tau_out: *mut f64,
    n_tau: usize,
    e_int_rate: *mut f64,
    n_e_int_rate: usize,
    c_hat_rate: *mut f64,
    n_c_hat_rate: usize,
) -> c_int {
    // SAFETY: the caller's promise.
    unsafe {
        entry(ctrl, |c| {
            let x = c.measured(t, q, n_q, qdot, n_qdot, lam, n_lam, tau_out, n_tau)?;
            let e = output_of(e_int_rate, n_e_int_rate, c.sizes.c, "e_int_rate")?;
            let ch = output_of(c_hat_rate, n_c_hat_rate, 5, "c_hat_rate")?;
            Ok(flags(c.inner.rates(x.t, x.q, x.qdot, x.lam, x.tau, e, ch)?))
        })
    }
}

/// Back to the initial states, no torque pending, no saturation counted,
/// the plant's warm start forgotten: the torques that follow are a fresh
/// controller's, bit for bit.
///
/// # Safety
/// `ctrl` is NULL or a live controller.
#[no_mangle]
pub unsafe extern "C" fn mf_controller_reset(ctrl: *mut mf_controller) -> c_int {
    // SAFETY: the caller's promise.
    unsafe {
        entry(ctrl, |c| {
            c.inner.reset();
            Ok(MF_OK)
        })
    }
}

/// Writes the states: `int e_lambda dt` (`c` values) and `c_hat` (5).
///
/// # Safety
/// `ctrl` is NULL or a live controller; each array pointer is NULL or points
/// to its count of writable values.
#[no_mangle]
pub unsafe extern "C" fn mf_controller_state(
    ctrl: *mut mf_controller,
    e_int: *mut f64,
    n_e_int: usize,
    c_hat: *mut f64,
    n_c_hat: usize,
) -> c_int {
    // SAFETY: the caller's promise.
    unsafe {
        entry(ctrl, |c| {
            let e = output_of(e_int, n_e_int, c.sizes.c, "e_int")?;
            let ch = output_of(c_hat, n_c_hat, 5, "c_hat")?;
            c.inner.state_into(e, ch)?;
            Ok(MF_OK)
        })
    }
}

/// Writes into `out` the number of periods advanced under a saturated
/// torque since the start or the last reset.
///
/// # Safety
/// `ctrl` is NULL or a live controller; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn mf_controller_saturations(
    ctrl: *const mf_controller,
    out: *mut u64,
) -> c_int {
    // SAFETY: the caller's promise.
    unsafe { entry_ref(ctrl, |c| put(out, c.inner.saturations())) }
}

/// Sets one `controller.*` or `reference.*` key (`"controller.K_I"`), or a
/// whole section (`"controller"`), to the JSON text `value_json`
/// (`"[2.0]"`), validating its section only; the states are kept. A key
/// with an empty part (`"controller."`) is refused, as in Python. It allocates: call it between updates, not inside a
/// hard real-time period.
///
/// # Safety
/// `ctrl` is NULL or a live controller; `key` and `value_json` are NULL or
/// NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn mf_controller_set(
    ctrl: *mut mf_controller,
    key: *const c_char,
    value_json: *const c_char,
) -> c_int {
    // SAFETY: the caller's promise.
    unsafe {
        entry(ctrl, |c| {
            let key = text(key, "key")?;
            let value = text(value_json, "value_json")?;
            c.inner.set_value(key, value)?;
            Ok(MF_OK)
        })
    }
}

/// Copies the message of the last failure into `buf` (`len` bytes,
/// truncated and NUL-terminated; `buf` may be NULL) and returns its full
/// length in bytes, as `snprintf` does (0: no failure yet, or `ctrl` is NULL).
/// Every call on `ctrl` that returns an error code records its message, a
/// NULL argument's (`"out is NULL"`) included.
///
/// # Safety
/// `ctrl` is NULL or a live controller; `buf` is NULL or points to `len`
/// writable bytes.
#[no_mangle]
pub unsafe extern "C" fn mf_controller_last_error(
    ctrl: *const mf_controller,
    buf: *mut c_char,
    len: usize,
) -> usize {
    // SAFETY: the caller's promise.
    match unsafe { ctrl.as_ref() } {
        Some(c) => match c.last_error.try_borrow() {
            Ok(message) => unsafe { write_c(&message, buf, len) },
            Err(_) => unsafe { write_c("", buf, len) },
        },
        None => unsafe { write_c("", buf, len) },
    }
}

/// The library's version, a static NUL-terminated string.
#[no_mangle]
pub extern "C" fn mf_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}
