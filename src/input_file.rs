//! Reading the files users name. A path that is not a regular file — a FIFO, a character device
//! such as `/dev/zero` or `/dev/stdin`, a directory — is refused before reading, since reading it
//! may never end; so is a file larger than any input clamp takes.

use std::io::{Error, ErrorKind, Read};
use std::path::Path;

/// The largest input file read: 4 GiB (a field at the grid limit of 10⁸ nodes is 800 MB).
pub const MAX_INPUT_BYTES: u64 = 4 << 30;

/// Opens `path` for reading if it is a regular file of at most [`MAX_INPUT_BYTES`].
pub fn open(path: &Path) -> std::io::Result<std::fs::File> {
    let file = std::fs::File::open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            "not a regular file (a directory, device or pipe), so it is not read",
        ));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            format!(
                "{} bytes is larger than any input clamp reads ({MAX_INPUT_BYTES} bytes)",
                meta.len()
            ),
        ));
    }
    Ok(file)
}

/// The bytes of a regular file (see [`open`]).
pub fn read(path: &Path) -> std::io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    open(path)?.read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// The text of a regular file (see [`open`]); not UTF-8 is an error.
pub fn read_to_string(path: &Path) -> std::io::Result<String> {
    let mut text = String::new();
    open(path)?.read_to_string(&mut text)?;
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_and_directories_are_refused_and_files_read() {
        let err = read(Path::new("/dev/zero")).unwrap_err();
        assert!(err.to_string().contains("not a regular file"), "{err}");
        assert!(read_to_string(Path::new("/tmp")).is_err());
        let text = read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("Cargo.toml")
                .as_path(),
        );
        assert!(text.unwrap().contains("[package]"));
    }
}
