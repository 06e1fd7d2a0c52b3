//! The committed header `ffi/include/speechface.h` is what cbindgen makes of `ffi/src/lib.rs`
//! today. After changing the API: `SPEECHFACE_BLESS=1 cargo test -p speechface-ffi --test header`.

use std::path::PathBuf;

#[test]
fn the_committed_header_is_current() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).unwrap();
    let mut fresh = Vec::new();
    cbindgen::Builder::new()
        .with_crate(&dir)
        .with_config(config)
        .generate()
        .expect("cbindgen reads ffi/src/lib.rs")
        .write(&mut fresh);
    let path = dir.join("include/speechface.h");
    if std::env::var_os("SPEECHFACE_BLESS").is_some() {
        std::fs::write(&path, &fresh).unwrap();
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == fresh,
        "{} is stale: regenerate it with `SPEECHFACE_BLESS=1 cargo test -p speechface-ffi --test \
         header` and commit it",
        path.display()
    );
    let text = String::from_utf8(fresh).unwrap();
    for item in [
        "sf_model_open(",
        "sf_animator_init(",
        "typedef struct sf_frame {",
        "SF_ERR_OTHER = -99",
    ] {
        assert!(text.contains(item), "the header lacks {item}");
    }
}
