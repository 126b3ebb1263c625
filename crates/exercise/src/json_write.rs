//! Writing JSON text without allocating: numbers by `zmij` (shortest round-trip decimal, the
//! formatter serde_json uses) and `itoa`, strings escaped. The log writers' hot path.

/// Appends `v` as a JSON number (shortest decimal that reads back as `v`); `null` where `v` is
/// not finite (the writers check their inputs first, so this is never reached on their path).
pub(crate) fn num(b: &mut Vec<u8>, v: f64) {
    if v.is_finite() {
        b.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
    } else {
        b.extend_from_slice(b"null");
    }
}

/// Appends an unsigned integer.
pub(crate) fn uint(b: &mut Vec<u8>, v: u64) {
    b.extend_from_slice(itoa::Buffer::new().format(v).as_bytes());
}

/// Appends `{"x":…,"y":…,"z":…}`.
pub(crate) fn xyz(b: &mut Vec<u8>, x: f64, y: f64, z: f64) {
    b.extend_from_slice(br#"{"x":"#);
    num(b, x);
    b.extend_from_slice(br#","y":"#);
    num(b, y);
    b.extend_from_slice(br#","z":"#);
    num(b, z);
    b.push(b'}');
}

/// Appends `{"x":…,"y":…,"z":…,"w":…}`.
pub(crate) fn xyzw(b: &mut Vec<u8>, x: f64, y: f64, z: f64, w: f64) {
    b.extend_from_slice(br#"{"x":"#);
    num(b, x);
    b.extend_from_slice(br#","y":"#);
    num(b, y);
    b.extend_from_slice(br#","z":"#);
    num(b, z);
    b.extend_from_slice(br#","w":"#);
    num(b, w);
    b.push(b'}');
}

/// Appends a JSON string literal (quotes, backslashes and control characters escaped).
pub(crate) fn string(b: &mut Vec<u8>, s: &str) {
    b.push(b'"');
    for ch in s.chars() {
        match ch {
            '"' => b.extend_from_slice(br#"\""#),
            '\\' => b.extend_from_slice(br"\\"),
            c if (c as u32) < 0x20 => {
                const HEX: &[u8; 16] = b"0123456789abcdef";
                let c = c as usize;
                b.extend_from_slice(&[b'\\', b'u', b'0', b'0', HEX[c >> 4], HEX[c & 15]]);
            }
            c => {
                let mut tmp = [0u8; 4];
                b.extend_from_slice(c.encode_utf8(&mut tmp).as_bytes());
            }
        }
    }
    b.push(b'"');
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_exactly_and_strings_are_escaped() {
        for v in [
            0.0,
            -0.0,
            1.0,
            0.1,
            -1e-300,
            1.234_567_890_123_456_7e20,
            f64::MAX,
        ] {
            let mut b = Vec::new();
            num(&mut b, v);
            let back: f64 = serde_json::from_slice(&b).unwrap();
            assert_eq!(
                back.to_bits(),
                v.to_bits(),
                "{}",
                String::from_utf8_lossy(&b)
            );
        }
        let mut b = Vec::new();
        num(&mut b, f64::NAN);
        assert_eq!(b, b"null");
        let mut b = Vec::new();
        string(&mut b, "a\"b\\c\nd → e");
        let back: String = serde_json::from_slice(&b).unwrap();
        assert_eq!(back, "a\"b\\c\nd → e");
        let mut b = Vec::new();
        uint(&mut b, u64::MAX);
        assert_eq!(b, u64::MAX.to_string().as_bytes());
    }
}
