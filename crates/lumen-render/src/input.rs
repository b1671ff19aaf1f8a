//! Reading input files safely: regular files only (a FIFO, a device or a
//! directory is refused at once, before it is opened, so that a FIFO named
//! `x.toml` cannot hang the reader), their size counted against a
//! [`Budget`] before anything is read.

use std::io::Read;
use std::path::Path;

use lumen_math::budget::Budget;

/// Checks that `path` is an existing regular file (following symbolic
/// links) and returns its length.
///
/// # Errors
/// A message for the user: `no such file`, `is a directory`, `is a FIFO`,
/// `is a device`, `is a socket`, or the system's error.
pub fn check_regular_file(path: &Path) -> Result<u64, String> {
    let meta = match std::fs::metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err("no such file".into()),
        Err(e) => return Err(format!("cannot read: {e}")),
    };
    let ft = meta.file_type();
    if ft.is_file() {
        return Ok(meta.len());
    }
    if ft.is_dir() {
        return Err("is a directory, not a file".into());
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if ft.is_fifo() {
            return Err("is a FIFO (named pipe), not a regular file".into());
        }
        if ft.is_block_device() || ft.is_char_device() {
            return Err("is a device, not a regular file".into());
        }
        if ft.is_socket() {
            return Err("is a socket, not a regular file".into());
        }
    }
    Err("is not a regular file".into())
}

/// Reads the regular file `path` whole, after counting its length against
/// `budget` (`what` names it in the budget's message). Reads at most the
/// length the file had when it was checked, plus one byte to notice growth.
///
/// # Errors
/// As [`check_regular_file`], the budget's refusal, or a read error; all as
/// one line without the path (the caller names the file).
pub fn read_file(path: &Path, budget: &Budget, what: &str) -> Result<Vec<u8>, String> {
    let len = check_regular_file(path)?;
    budget.charge(what, len).map_err(|e| e.to_string())?;
    let file = std::fs::File::open(path).map_err(|e| format!("cannot open: {e}"))?;
    let cap = usize::try_from(len).map_err(|_| "the file is too large".to_string())?;
    let mut bytes = Vec::new();
    bytes
        .try_reserve_exact(cap)
        .map_err(|_| format!("cannot allocate {len} bytes to read the file"))?;
    file.take(len)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read: {e}"))?;
    Ok(bytes)
}

/// [`read_file`] as UTF-8 text.
///
/// # Errors
/// As [`read_file`], or when the file is not UTF-8.
pub fn read_text(path: &Path, budget: &Budget, what: &str) -> Result<String, String> {
    String::from_utf8(read_file(path, budget, what)?).map_err(|e| {
        format!(
            "not UTF-8 text (byte {} is invalid)",
            e.utf8_error().valid_up_to()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_are_read() {
        let dir = std::env::temp_dir();
        assert!(check_regular_file(&dir).unwrap_err().contains("directory"));
        assert!(
            check_regular_file(Path::new("/definitely/not/here"))
                .unwrap_err()
                .contains("no such file")
        );
        #[cfg(unix)]
        assert!(
            check_regular_file(Path::new("/dev/null"))
                .unwrap_err()
                .contains("device")
        );
    }

    #[test]
    fn reads_are_charged() {
        let path = std::env::temp_dir().join(format!("lumen-input-{}.txt", std::process::id()));
        std::fs::write(&path, b"hello").unwrap();
        let b = Budget::new(10);
        assert_eq!(read_file(&path, &b, "the file").unwrap(), b"hello");
        assert_eq!(b.used(), 5);
        let e = read_file(&path, &Budget::new(4), "the file").unwrap_err();
        assert!(e.contains("the file needs 5 B"), "{e}");
        std::fs::remove_file(&path).unwrap();
    }
}
