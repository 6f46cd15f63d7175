//! String escapes of the ASCII stream, as 3Delight writes and reads them: `\"`, `\\`, `\n`,
//! `\t` by name, other control bytes as 3-digit octal, bytes >= 0x7f raw. Reading also
//! accepts `\r`, `\a`, `\b`, `\f`, `\v` and 1–3 digit octal escapes.

/// Appends `s` quoted and escaped.
pub fn escape_into(out: &mut Vec<u8>, s: &[u8]) {
    out.push(b'"');
    for &b in s {
        match b {
            b'"' => out.extend_from_slice(b"\\\""),
            b'\\' => out.extend_from_slice(b"\\\\"),
            b'\n' => out.extend_from_slice(b"\\n"),
            b'\t' => out.extend_from_slice(b"\\t"),
            0..=0x1f => {
                out.push(b'\\');
                out.push(b'0' + (b >> 6));
                out.push(b'0' + ((b >> 3) & 7));
                out.push(b'0' + (b & 7));
            }
            _ => out.push(b),
        }
    }
    out.push(b'"');
}

/// Decodes the body of a quoted string (without the quotes). Unknown escapes keep the
/// escaped byte; their offsets within `raw` are returned so that the reader can warn.
pub fn unescape(raw: &[u8]) -> (Vec<u8>, Vec<usize>) {
    let mut out = Vec::with_capacity(raw.len());
    let mut unknown = Vec::new();
    let mut i = 0;
    while i < raw.len() {
        let b = raw[i];
        if b != b'\\' || i + 1 == raw.len() {
            out.push(b);
            i += 1;
            continue;
        }
        let e = raw[i + 1];
        i += 2;
        match e {
            b'n' => out.push(b'\n'),
            b't' => out.push(b'\t'),
            b'r' => out.push(b'\r'),
            b'a' => out.push(0x07),
            b'b' => out.push(0x08),
            b'f' => out.push(0x0c),
            b'v' => out.push(0x0b),
            b'0'..=b'7' => {
                let mut v = u32::from(e - b'0');
                let mut digits = 1;
                while digits < 3 && i < raw.len() && (b'0'..=b'7').contains(&raw[i]) {
                    v = v * 8 + u32::from(raw[i] - b'0');
                    i += 1;
                    digits += 1;
                }
                out.push((v & 0xff) as u8);
            }
            b'"' | b'\\' | b'\'' | b'?' => out.push(e),
            _ => {
                unknown.push(i - 2);
                out.push(e);
            }
        }
    }
    (out, unknown)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_and_octal_escapes() {
        let (s, bad) = unescape(br#"a\"b\\c\nd\te\101\7\0018"#);
        assert_eq!(s, b"a\"b\\c\nd\teA\x07\x018");
        assert!(bad.is_empty());
    }

    #[test]
    fn unknown_escape_is_kept_and_reported() {
        let (s, bad) = unescape(br"x\qy");
        assert_eq!(s, b"xqy");
        assert_eq!(bad, vec![1]);
    }

    #[test]
    fn escape_round_trips_every_byte() {
        let all: Vec<u8> = (0..=255u8).collect();
        let mut q = Vec::new();
        escape_into(&mut q, &all);
        assert_eq!(q[0], b'"');
        let (back, bad) = unescape(&q[1..q.len() - 1]);
        assert_eq!(back, all);
        assert!(bad.is_empty());
    }
}
