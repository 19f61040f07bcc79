//! motionforce's C library: the C interface of `motionforce::capi`
//! (declared in `include/motionforce.h`) built without Python, as
//! `libmotionforce_c.so` and `libmotionforce_c.a`.
//!
//! `cargo build --release -p motionforce-c` writes both into
//! `target/release/`. The `mf_*` functions are defined once, in
//! `rust/capi.rs`; linking this crate exports them.

pub use motionforce::capi::*;
