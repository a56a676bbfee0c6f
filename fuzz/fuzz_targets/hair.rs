//! `cargo +nightly fuzz run hair`: the `.hair` reader on arbitrary bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use vkhr::hair::{validate, yuksel};

fuzz_target!(|data: &[u8]| {
    match yuksel::read(Path::new("fuzz.hair"), data) {
        // Whatever a reader accepts must uphold the HairStyle invariants...
        Ok((style, _)) => assert_eq!(validate(&style), Ok(())),
        // ...and whatever it rejects must be explained in one line.
        Err(e) => assert!(!e.to_string().contains('\n'), "{e}"),
    }
});
