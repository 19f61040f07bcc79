//! `include/motionforce.h` is what cbindgen generates from `rust/capi.rs`:
//! this test fails when the committed header drifts from the code.
//! `MF_BLESS=1 cargo test --test capi_header` writes the header afresh.

use std::path::Path;

#[test]
fn the_committed_header_is_the_generated_one() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(root.join("cbindgen.toml")).unwrap();
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(root.join("rust/capi.rs"))
        .generate()
        .expect("cbindgen reads rust/capi.rs")
        .write(&mut generated);
    let generated = String::from_utf8(generated).unwrap();
    let path = root.join("include/motionforce.h");
    if std::env::var_os("MF_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/motionforce.h differs from what rust/capi.rs generates; \
         regenerate it with `MF_BLESS=1 cargo test --test capi_header`"
    );
}
