//! Input files read with a size limit, so that a device (`/dev/zero`), a pipe or a huge file
//! fails with a clear error instead of exhausting memory.
//!
//! The limit is [`DEFAULT_MAX_INPUT_BYTES`] unless the environment variable
//! [`MAX_INPUT_BYTES_VAR`] sets another (a number of bytes, or with a `KiB`, `MiB` or `GiB`
//! suffix).

use std::io::{self, Read};
use std::path::Path;

/// The largest input file read by default: 64 MiB.
pub const DEFAULT_MAX_INPUT_BYTES: u64 = 64 << 20;

/// The environment variable that sets another limit on input files.
pub const MAX_INPUT_BYTES_VAR: &str = "GUIDEBOT_MAX_INPUT_BYTES";

/// The limit on input files, bytes: [`MAX_INPUT_BYTES_VAR`] if it is set, else the default.
pub fn max_input_bytes() -> io::Result<u64> {
    match std::env::var(MAX_INPUT_BYTES_VAR) {
        Err(std::env::VarError::NotPresent) => Ok(DEFAULT_MAX_INPUT_BYTES),
        Err(std::env::VarError::NotUnicode(_)) => Err(bad_limit("(not text)")),
        Ok(text) => parse_size(&text).ok_or_else(|| bad_limit(&text)),
    }
}

fn bad_limit(text: &str) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!(
            "{MAX_INPUT_BYTES_VAR}={}: not a size (give bytes, or a number with KiB, MiB or GiB)",
            text.escape_debug()
        ),
    )
}

/// `4096`, `512KiB`, `64MiB`, `2 GiB`.
fn parse_size(text: &str) -> Option<u64> {
    let text = text.trim();
    let digits = text.find(|c: char| !c.is_ascii_digit()).unwrap_or(text.len());
    let (number, unit) = text.split_at(digits);
    let shift = match unit.trim() {
        "" => 0,
        "KiB" => 10,
        "MiB" => 20,
        "GiB" => 30,
        _ => return None,
    };
    number.parse::<u64>().ok()?.checked_mul(1 << shift)
}

/// The bytes of the file at `path`, or an error if there are more than `limit`. Only
/// `limit + 1` bytes are ever read, so a file that never ends stops there.
pub fn read_limited(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    let file = std::fs::File::open(path)?;
    let hint = file.metadata().map_or(0, |m| m.len()).min(limit);
    let mut bytes = Vec::with_capacity(usize::try_from(hint).unwrap_or(0));
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(io::Error::new(
            io::ErrorKind::FileTooLarge,
            format!(
                "the file is larger than the input limit of {} (set {MAX_INPUT_BYTES_VAR} to \
                 raise it)",
                describe(limit)
            ),
        ));
    }
    Ok(bytes)
}

/// The bytes of the file at `path`, up to the limit of [`max_input_bytes`].
pub fn read(path: &Path) -> io::Result<Vec<u8>> {
    read_limited(path, max_input_bytes()?)
}

/// The text of the file at `path`, up to the limit of [`max_input_bytes`]; text that is not
/// UTF-8 is an error naming the line and column of the first bad byte.
pub fn read_to_string(path: &Path) -> io::Result<String> {
    String::from_utf8(read(path)?).map_err(|e| {
        let bytes = e.as_bytes();
        let at = e.utf8_error().valid_up_to();
        let before = &bytes[..at];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let column = at - before.iter().rposition(|&b| b == b'\n').map_or(0, |nl| nl + 1) + 1;
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("not UTF-8 text: an invalid byte at line {line}, column {column}"),
        )
    })
}

/// `64 MiB`, `1000 bytes`.
fn describe(bytes: u64) -> String {
    match bytes {
        b if b >= 1 << 30 && b % (1 << 30) == 0 => format!("{} GiB", b >> 30),
        b if b >= 1 << 20 && b % (1 << 20) == 0 => format!("{} MiB", b >> 20),
        b if b >= 1 << 10 && b % (1 << 10) == 0 => format!("{} KiB", b >> 10),
        b => format!("{b} bytes"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse() {
        assert_eq!(parse_size("4096"), Some(4096));
        assert_eq!(parse_size("64MiB"), Some(64 << 20));
        assert_eq!(parse_size(" 2 GiB "), Some(2 << 30));
        assert_eq!(parse_size("1.5MiB"), None);
        assert_eq!(parse_size("10MB"), None);
        assert_eq!(parse_size("-1"), None);
        assert_eq!(parse_size("99999999999999999999"), None);
        assert_eq!(parse_size("17179869184GiB"), None, "overflows");
    }

    #[cfg(unix)]
    #[test]
    fn an_endless_file_stops_at_the_limit() {
        let e = read_limited(Path::new("/dev/zero"), 1000).expect_err("too large");
        assert_eq!(e.kind(), io::ErrorKind::FileTooLarge);
        assert!(e.to_string().contains("input limit of 1000 bytes"), "{e}");
        assert!(e.to_string().contains(MAX_INPUT_BYTES_VAR), "{e}");
    }

    #[test]
    fn a_file_at_the_limit_is_read() {
        let path = std::env::temp_dir().join(format!("guidebot-input-{}", std::process::id()));
        std::fs::write(&path, [b'a'; 100]).expect("write");
        assert_eq!(read_limited(&path, 100).map(|b| b.len()).ok(), Some(100));
        assert!(read_limited(&path, 99).is_err());
        std::fs::write(&path, b"ok\nbad \xff").expect("write");
        let e = read_to_string(&path).expect_err("not UTF-8");
        assert!(e.to_string().ends_with("invalid byte at line 2, column 5"), "{e}");
        let _ = std::fs::remove_file(&path);
    }
}
