//! `cargo +nightly fuzz run tfxproj`: the `.tfxproj` parser on arbitrary text.
//!
//! The project sits in a folder that does not exist, so the sections it names fail to
//! read: this exercises the line parser and the error paths without touching real files
//! (and without growing millions of follow strands from a real guide file).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use vkhr::hair::{tfxproj, validate};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match tfxproj::read(Path::new("/nonexistent/vkhr-fuzz/project.tfxproj"), &text) {
        Ok((style, _)) => assert_eq!(validate(&style), Ok(())),
        Err(e) => assert!(!e.to_string().contains('\n'), "{e}"),
    }
});
