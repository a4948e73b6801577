//! Reading the raw file: the `$MeshFormat` header and section counts checked before `mshio`
//! sees the bytes (it panics on some values), the `$PhysicalNames` section (which `mshio`
//! 0.4 does not read), and `mshio` itself with its errors turned into messages.

use std::collections::HashMap;
use std::fmt::Write as _;

use mshio::MshFile;

/// What the `$MeshFormat` line says about the encoding of the numbers that follow.
#[derive(Clone, Copy, Debug)]
pub(super) struct Format {
    /// File type 1 (binary) rather than 0 (ASCII).
    binary: bool,
    /// Bytes of a `size_t` in a binary file (the data size, 4 or 8).
    size_t: usize,
    /// Byte order of a binary file (from its endianness marker, the integer 1).
    little_endian: bool,
}

/// Check the `$MeshFormat` section before handing the bytes to `mshio` (which panics on some
/// header values).
pub(super) fn check_header(bytes: &[u8]) -> Result<Format, String> {
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    let rest = &bytes[start..];
    let Some(rest) = rest.strip_prefix(b"$MeshFormat") else {
        return Err("not a Gmsh MSH file: it does not begin with $MeshFormat".into());
    };
    let line_end = |s: &[u8]| s.iter().position(|&b| b == b'\n');
    let after = match line_end(rest) {
        Some(i) if rest[..i].iter().all(|b| b.is_ascii_whitespace()) => &rest[i + 1..],
        _ => return Err("$MeshFormat: the section header line is malformed".into()),
    };
    let Some(i) = line_end(after) else {
        return Err("$MeshFormat: the file ends inside the format line".into());
    };
    let line = String::from_utf8_lossy(&after[..i]);
    let f: Vec<&str> = line.split_whitespace().collect();
    if f.len() != 3 {
        return Err(format!(
            "$MeshFormat: expected `version file-type data-size`, found `{}`",
            line.trim()
        ));
    }
    if f[0] != "4.1" {
        return Err(format!(
            "$MeshFormat: version {} is not supported (only MSH 4.1; in Gmsh use -format msh41)",
            f[0]
        ));
    }
    if f[1] != "0" && f[1] != "1" {
        return Err(format!(
            "$MeshFormat: file type {} is neither 0 (ASCII) nor 1 (binary)",
            f[1]
        ));
    }
    if f[2] != "4" && f[2] != "8" {
        return Err(format!(
            "$MeshFormat: data size {} is not supported (4 or 8)",
            f[2]
        ));
    }
    let binary = f[1] == "1";
    let mut little_endian = true;
    if binary {
        let Some(marker) = after.get(i + 1..i + 5) else {
            return Err("$MeshFormat: the file ends before the binary endianness marker".into());
        };
        let marker = [marker[0], marker[1], marker[2], marker[3]];
        little_endian = i32::from_le_bytes(marker) == 1;
    }
    Ok(Format {
        binary,
        size_t: if f[2] == "4" { 4 } else { 8 },
        little_endian,
    })
}

/// Check the entry counts in the headers of the `$Nodes` and `$Elements` sections before
/// handing the bytes to `mshio`, which computes `count - 1` (an arithmetic overflow, a
/// panic in a build with overflow checks) when a section declares no entries. Only the
/// first line that is exactly the section's start tag is looked at; a count that cannot
/// be read is left to `mshio` to report.
pub(super) fn check_section_counts(bytes: &[u8], format: Format) -> Result<(), String> {
    for (section, what) in [("$Nodes", "nodes"), ("$Elements", "elements")] {
        let Some(body) = section_body(bytes, section.as_bytes()) else {
            continue;
        };
        // The header is `numEntityBlocks numEntries minTag maxTag`.
        let count = if format.binary {
            let w = format.size_t;
            body.get(w..2 * w).map(|b| {
                let mut v = [0u8; 8];
                if format.little_endian {
                    v[..w].copy_from_slice(b);
                    u64::from_le_bytes(v)
                } else {
                    v[8 - w..].copy_from_slice(b);
                    u64::from_be_bytes(v)
                }
            })
        } else {
            let head = &body[..body.len().min(256)];
            String::from_utf8_lossy(head)
                .split_ascii_whitespace()
                .nth(1)
                .and_then(|t| t.parse::<u64>().ok())
        };
        if count == Some(0) {
            return Err(format!(
                "{section}: the section declares 0 {what}; omit the section or list its {what}"
            ));
        }
    }
    Ok(())
}

/// The bytes after the first line that holds only `tag` (leading spaces allowed, then `\n`
/// or `\r\n`), where `mshio` would start that section.
fn section_body<'a>(bytes: &'a [u8], tag: &[u8]) -> Option<&'a [u8]> {
    let mut from = 0;
    while let Some(k) = bytes[from..].windows(tag.len()).position(|w| w == tag) {
        let at = from + k;
        from = at + 1;
        let line_start = bytes[..at]
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |p| p + 1);
        if !bytes[line_start..at]
            .iter()
            .all(|&b| b == b' ' || b == b'\t')
        {
            continue;
        }
        let rest = &bytes[at + tag.len()..];
        if let Some(r) = rest.strip_prefix(b"\n") {
            return Some(r);
        }
        if let Some(r) = rest.strip_prefix(b"\r\n") {
            return Some(r);
        }
    }
    None
}

/// Physical names keyed by (dimension, physical tag). `mshio` 0.4 does not read this section.
pub(super) fn parse_physical_names(bytes: &[u8]) -> Result<HashMap<(i32, i32), String>, String> {
    let mut names = HashMap::new();
    let key = b"$PhysicalNames";
    let Some(pos) = bytes
        .windows(key.len())
        .enumerate()
        .find(|&(i, w)| w == key && (i == 0 || bytes[i - 1] == b'\n'))
        .map(|(i, _)| i)
    else {
        return Ok(names);
    };
    let mut lines = bytes[pos..].split(|&b| b == b'\n').skip(1);
    let mut next = |what: &str| -> Result<String, String> {
        lines
            .next()
            .map(|l| String::from_utf8_lossy(l).trim().to_string())
            .ok_or_else(|| format!("$PhysicalNames: the file ends before {what}"))
    };
    let count_line = next("the number of names")?;
    let count: usize = count_line
        .parse()
        .map_err(|_| format!("$PhysicalNames: `{count_line}` is not a number of physical names"))?;
    for k in 0..count {
        let line = next("all physical names are listed")?;
        let bad = || {
            format!(
                "$PhysicalNames: entry {} `{line}` is not `dim tag \"name\"`",
                k + 1
            )
        };
        let (dim, rest) = split_token(&line).ok_or_else(bad)?;
        let (tag, name) = split_token(rest).ok_or_else(bad)?;
        let dim: i32 = dim.parse().map_err(|_| bad())?;
        let tag: i32 = tag.parse().map_err(|_| bad())?;
        let name = name.trim();
        let name = name
            .strip_prefix('"')
            .and_then(|n| n.strip_suffix('"'))
            .ok_or_else(bad)?;
        if names.insert((dim, tag), name.to_string()).is_some() {
            return Err(format!(
                "$PhysicalNames: physical tag {tag} of dimension {dim} is named twice"
            ));
        }
    }
    match next("$EndPhysicalNames")? {
        l if l == "$EndPhysicalNames" => Ok(names),
        l => Err(format!(
            "$PhysicalNames: expected $EndPhysicalNames after {count} names, found `{l}`"
        )),
    }
}

/// The first whitespace-separated token of `s` and the rest.
fn split_token(s: &str) -> Option<(&str, &str)> {
    let s = s.trim_start();
    let end = s.find(char::is_whitespace)?;
    Some((&s[..end], &s[end..]))
}

/// Run `mshio`, turning its errors (and any panic) into a message.
pub(super) fn parse_with_mshio(bytes: &[u8]) -> Result<MshFile<u64, i32, f64>, String> {
    let result = std::panic::catch_unwind(|| match mshio::parse_msh_bytes(bytes) {
        Ok(f) => Ok(f),
        Err(e) => Err(describe_mshio_error(bytes, &e)),
    });
    match result {
        Ok(r) => r,
        Err(_) => Err("the MSH parser (mshio) failed on malformed content".into()),
    }
}

/// The message of an `mshio` error: the byte offset and line where parsing failed, what
/// failed, and the chain of sections being parsed.
fn describe_mshio_error(bytes: &[u8], e: &mshio::MshParserError<&[u8]>) -> String {
    use mshio::error::MshParserErrorKind as K;
    let mut contexts = Vec::new();
    let mut kind = None;
    let mut at = None;
    for (input, k) in &e.backtrace {
        if at.is_none() {
            let off = (input.as_ptr() as usize).saturating_sub(bytes.as_ptr() as usize);
            at = Some(off.min(bytes.len()));
        }
        match k {
            K::Context(c) => contexts.push(c.to_string()),
            K::NomError(_) => {}
            other => {
                if kind.is_none() {
                    kind = Some(other.to_string());
                }
            }
        }
    }
    let mut s = String::from("cannot parse");
    if let Some(off) = at {
        let line = bytes[..off].iter().filter(|&&b| b == b'\n').count() + 1;
        let _ = write!(s, " at byte {off} (line {line})");
    }
    let _ = write!(
        s,
        ": {}",
        kind.unwrap_or_else(|| "unexpected or missing content".into())
    );
    if !contexts.is_empty() {
        contexts.reverse();
        let _ = write!(s, " (in {})", contexts.join(" > "));
    }
    s
}
