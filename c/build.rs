//! The shared library's SONAME, so that a program linked against it records
//! `libmotionforce_c.so` and finds it through its rpath.

fn main() {
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libmotionforce_c.so");
    }
}
