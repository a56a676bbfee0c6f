//! `cargo +nightly fuzz run tfx`: the TressFX `.tfx` reader (v3 and v4) on arbitrary bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use vkhr::hair::{tfx, validate};

fuzz_target!(|data: &[u8]| {
    match tfx::read(Path::new("fuzz.tfx"), data) {
        Ok((style, _)) => assert_eq!(validate(&style), Ok(())),
        Err(e) => assert!(!e.to_string().contains('\n'), "{e}"),
    }
});
