//! The case-file parser (`blockfrac_case::parse_str`): any text gives a case or an error
//! whose every line names the origin; it never panics.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // `load` refuses invalid UTF-8 before parsing; lossy conversion still exercises the
    // parser on the rest of the bytes.
    let text = String::from_utf8_lossy(data);
    // A folder that does not exist: a relative `mesh.file` fails to open at once instead
    // of reading whatever lies in the working directory.
    let base = Path::new("/nonexistent/blockfrac-fuzz");
    if let Err(e) = blockfrac_case::parse_str(&text, "fuzz", base) {
        let msg = e.to_string();
        assert!(!msg.is_empty());
        for line in msg.lines() {
            assert!(
                line.starts_with("fuzz:"),
                "a problem line without the origin: {line}"
            );
        }
    }
});
