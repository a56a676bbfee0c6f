//! `cargo +nightly fuzz run obj`: the `.obj` mesh reader on arbitrary bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    match vkhr::mesh::obj::read(Path::new("fuzz.obj"), data) {
        Ok(mesh) => assert_eq!(mesh.validate(), Ok(())),
        Err(e) => assert!(!e.to_string().contains('\n'), "{e}"),
    }
});
