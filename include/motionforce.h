/* The C interface of motionforce: a standalone robust / adaptive robust
 * motion/force controller for C and C++ loops. Generated from rust/capi.rs by
 * cbindgen (tests/capi_header.rs); do not edit. */

#ifndef MOTIONFORCE_H
#define MOTIONFORCE_H

#include <stddef.h>
#include <stdint.h>

// Success.
#define MF_OK 0

// Flag: the measured state is off the constraint by more than
// `controller.drift_tol` (with `on_drift = "warn"`); the torque was written.
#define MF_DRIFT 1

// Flag: the torque was clamped to `controller.tau_max`; the states hold.
#define MF_SATURATED 2

// A pointer argument is NULL.
#define MF_ERR_NULL -1

// An array has another length than the plant's size for it.
#define MF_ERR_SIZE -2

// A measurement or the time is NaN or infinite.
#define MF_ERR_NOT_FINITE -3

// Another bad argument: a period that is negative or not finite, an advance
// with no torque computed since the last one, text that is not UTF-8.
#define MF_ERR_INPUT -4

// The torque or the next states would not be finite.
#define MF_ERR_DIVERGED -5

// A matrix the law inverts is singular at this state.
#define MF_ERR_SINGULAR -6

// The measured state is off the constraint by more than
// `controller.drift_tol` (with `on_drift = "raise"`).
#define MF_ERR_DRIFT -7

// A configuration (or a live change of one key) is invalid.
#define MF_ERR_CONFIG -8

// A panic inside the library (a bug): the controller refuses every later call.
#define MF_ERR_PANIC -9

// Any other failure.
#define MF_ERR_OTHER -10

// A standalone controller (opaque).
typedef struct mf_controller mf_controller;

// The sizes of the controller's plant.
typedef struct mf_sizes {
  // Generalized coordinates: the length of `q` and `qdot`.
  size_t n;
  // Inputs: the length of `tau`.
  size_t m;
  // Reduced (tracked) coordinates.
  size_t r;
  // Constraints: the length of `lam` and of `e_int`.
  size_t c;
} mf_sizes;

#ifdef __cplusplus
extern "C" {
#endif // __cplusplus

// A controller of the configuration in the TOML text `toml` (the keys not
// given take their defaults; a Python plant cannot be built here), or NULL with the reason
// written into `err` (`err_len` bytes, NUL-terminated; `err` may be NULL):
// the key at fault and its line (`plant.path: ... (line 4)`). The text
// means what it means to Python; a plant's `robot:NAME` file is found as
// docs/robots.md says (in `MOTIONFORCE_ROBOTS` where that is set).
//
// # Safety
// `toml` is NULL or a NUL-terminated string; `err` is NULL or points to
// `err_len` writable bytes.
struct mf_controller *mf_controller_new(const char *toml,
                                        char *err,
                                        size_t err_len);

// Frees a controller (NULL is ignored).
//
// # Safety
// `ctrl` is NULL or a controller from [`mf_controller_new`], not used after.
void mf_controller_free(struct mf_controller *ctrl);

// Writes the plant's sizes into `out`.
//
// # Safety
// `ctrl` is NULL or a live controller; `out` is NULL or writable.
int mf_controller_sizes(const struct mf_controller *ctrl,
                        struct mf_sizes *out);

// Writes the configured control period (s) into `out`.
//
// # Safety
// `ctrl` is NULL or a live controller; `out` is NULL or writable.
int mf_controller_period(const struct mf_controller *ctrl,
                         double *out);

// The torque at time `t` (s) for the measured `q`, `qdot` (`n` each) and
// constraint force `lam` (`c`), written into `tau_out` (`m`); the
// controller's states then advance by forward Euler over `period` (s,
// finite and >= 0). The `n_*` arguments are the arrays' lengths.
//
// # Safety
// `ctrl` is NULL or a live controller; each array pointer is NULL or points
// to its count of values.
int mf_controller_update(struct mf_controller *ctrl,
                         double t,
                         double period,
                         const double *q,
                         size_t n_q,
                         const double *qdot,
                         size_t n_qdot,
                         const double *lam,
                         size_t n_lam,
                         double *tau_out,
                         size_t n_tau);

// The torque of [`mf_controller_update`] without advancing the states (a
// pure output: calling it twice writes the same torque); its state rates
// are kept for [`mf_controller_advance`].
//
// # Safety
// As [`mf_controller_update`].
int mf_controller_torque(struct mf_controller *ctrl,
                         double t,
                         const double *q,
                         size_t n_q,
                         const double *qdot,
                         size_t n_qdot,
                         const double *lam,
                         size_t n_lam,
                         double *tau_out,
                         size_t n_tau);

// Advances the states by forward Euler over `period` (s, finite and >= 0)
// at the rates of the last [`mf_controller_torque`]: torque then advance
// is [`mf_controller_update`], bit for bit. [`MF_ERR_INPUT`] when no torque
// was computed since the last advance (or update, reset).
//
// # Safety
// `ctrl` is NULL or a live controller.
int mf_controller_advance(struct mf_controller *ctrl,
                          double period);

// The torque (`m` values into `tau_out`) and the rates of the controller's
// states, `d/dt int e_lambda dt` (`c` into `e_int_rate`) and `d/dt c_hat`
// (5 into `c_hat_rate`; both zero while the torque is saturated), for a
// host that integrates the states itself. Changes nothing.
//
// # Safety
// As [`mf_controller_update`].
int mf_controller_rates(struct mf_controller *ctrl,
                        double t,
                        const double *q,
                        size_t n_q,
                        const double *qdot,
                        size_t n_qdot,
                        const double *lam,
                        size_t n_lam,
                        double *tau_out,
                        size_t n_tau,
                        double *e_int_rate,
                        size_t n_e_int_rate,
                        double *c_hat_rate,
                        size_t n_c_hat_rate);

// Back to the initial states, no torque pending, no saturation counted,
// the plant's warm start forgotten: the torques that follow are a fresh
// controller's, bit for bit.
//
// # Safety
// `ctrl` is NULL or a live controller.
int mf_controller_reset(struct mf_controller *ctrl);

// Writes the states: `int e_lambda dt` (`c` values) and `c_hat` (5).
//
// # Safety
// `ctrl` is NULL or a live controller; each array pointer is NULL or points
// to its count of writable values.
int mf_controller_state(struct mf_controller *ctrl,
                        double *e_int,
                        size_t n_e_int,
                        double *c_hat,
                        size_t n_c_hat);

// Writes into `out` the number of periods advanced under a saturated
// torque since the start or the last reset.
//
// # Safety
// `ctrl` is NULL or a live controller; `out` is NULL or writable.
int mf_controller_saturations(const struct mf_controller *ctrl,
                              uint64_t *out);

// Sets one `controller.*` or `reference.*` key (`"controller.K_I"`), or a
// whole section (`"controller"`), to the JSON text `value_json`
// (`"[2.0]"`), validating its section only; the states are kept. A key
// with an empty part (`"controller."`) is refused, as in Python. It allocates: call it between updates, not inside a
// hard real-time period.
//
// # Safety
// `ctrl` is NULL or a live controller; `key` and `value_json` are NULL or
// NUL-terminated strings.
int mf_controller_set(struct mf_controller *ctrl,
                      const char *key,
                      const char *value_json);

// Copies the message of the last failure into `buf` (`len` bytes,
// truncated and NUL-terminated; `buf` may be NULL) and returns its full
// length in bytes, as `snprintf` does (0: no failure yet, or `ctrl` is NULL).
// Every call on `ctrl` that returns an error code records its message, a
// NULL argument's (`"out is NULL"`) included.
//
// # Safety
// `ctrl` is NULL or a live controller; `buf` is NULL or points to `len`
// writable bytes.
size_t mf_controller_last_error(const struct mf_controller *ctrl,
                                char *buf,
                                size_t len);

// The library's version, a static NUL-terminated string.
const char *mf_version(void);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus

#endif  /* MOTIONFORCE_H */
