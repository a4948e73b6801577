//! Random mutations of the reference text never make the parser panic.

use std::path::Path;

/// A small deterministic xorshift generator (no dependency needed).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.0 = x;
        x
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const ALPHABET: &[u8] = b" \n\t\"'[]{}=.,#-+_01234567890eEabcMPaLsmuxyz/\\^";

#[test]
fn byte_mutations_never_panic() {
    let base = blockfrac_case::REFERENCE_CASE_TOML.as_bytes();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut rejected = 0;
    for _ in 0..1500 {
        let mut bytes = base.to_vec();
        for _ in 0..1 + rng.below(4) {
            let i = rng.below(bytes.len());
            match rng.below(4) {
                0 => bytes[i] = ALPHABET[rng.below(ALPHABET.len())],
                1 => {
                    bytes.remove(i);
                }
                2 => bytes.insert(i, ALPHABET[rng.below(ALPHABET.len())]),
                _ => {
                    // Duplicate a short slice elsewhere.
                    let j = rng.below(bytes.len());
                    let len = rng.below(40).min(bytes.len() - j);
                    let piece = bytes[j..j + len].to_vec();
                    let k = rng.below(bytes.len());
                    bytes.splice(k..k, piece);
                }
            }
        }
        let text = String::from_utf8_lossy(&bytes);
        let r =
            std::panic::catch_unwind(|| blockfrac_case::parse_str(&text, "fuzz", Path::new(".")));
        match r {
            Err(_) => panic!("panicked on:\n{text}"),
            Ok(Err(e)) => {
                rejected += 1;
                // Every problem line names the origin and a key.
                for l in e.to_string().lines() {
                    assert!(l.starts_with("fuzz:"), "{l}");
                }
            }
            Ok(Ok(_)) => {}
        }
    }
    assert!(
        rejected > 100,
        "mutations should mostly be rejected: {rejected}"
    );
}

#[test]
fn pathological_inputs_do_not_panic() {
    let deep = format!("a = {}", "[".repeat(100_000));
    let inputs = [
        String::new(),
        "\u{0}".to_string(),
        deep,
        "x = \"".to_string(),
        "[[schedule]]\n".repeat(1000),
        "schedule = 5".to_string(),
        "geometry = 1\nmesh = []\nrock = \"x\"".to_string(),
    ];
    for t in inputs {
        let r = std::panic::catch_unwind(|| blockfrac_case::parse_str(&t, "p", Path::new(".")));
        assert!(matches!(r, Ok(Err(_))), "{t:.60}");
    }
}
