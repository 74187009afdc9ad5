//! Output over semihosting without `core::fmt` (a few hundred bytes instead of kilobytes), so that
//! a build without the measurement harness reports its result at little cost.

use cortex_m_semihosting::hio;

/// Writes `bytes` to the host's stdout (ignoring a missing host: there is nothing else to do).
pub fn bytes(bytes: &[u8]) {
    if let Ok(mut out) = hio::hstdout() {
        let _ = out.write_all(bytes);
    }
}

/// `key: value\n` for a decimal value.
pub fn number(key: &str, value: u64) {
    let mut buf = [0u8; 20];
    let mut i = buf.len();
    let mut v = value;
    loop {
        i -= 1;
        buf[i] = b'0' + (v % 10) as u8;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    line(key, &buf[i..]);
}

/// `key: value\n` for a value as eight hexadecimal digits.
pub fn hex(key: &str, value: u32) {
    let mut buf = [0u8; 8];
    for (i, b) in buf.iter_mut().enumerate() {
        let nibble = (value >> (28 - 4 * i)) & 0xf;
        *b = b"0123456789abcdef"[nibble as usize];
    }
    line(key, &buf);
}

/// `key: value\n`.
pub fn line(key: &str, value: &[u8]) {
    bytes(key.as_bytes());
    bytes(b": ");
    bytes(value);
    bytes(b"\n");
}
