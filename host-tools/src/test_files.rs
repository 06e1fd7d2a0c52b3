//! Files for unit tests, each in a temporary folder of its own that is removed when the file's
//! guard is dropped (also when the test fails).

use std::path::{Path, PathBuf};

/// A path in a fresh temporary folder; derefs to the [`Path`].
pub(crate) struct TmpFile {
    path: PathBuf,
    _dir: tempfile::TempDir,
}

impl std::ops::Deref for TmpFile {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for TmpFile {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

/// `name` in a fresh temporary folder, not created.
pub(crate) fn tmp_path(name: &str) -> TmpFile {
    let dir = tempfile::Builder::new()
        .prefix("speechface-test-")
        .tempdir()
        .expect("a temporary folder");
    TmpFile {
        path: dir.path().join(name),
        _dir: dir,
    }
}

/// `name` in a fresh temporary folder, holding `text`.
pub(crate) fn tmp_file(name: &str, text: &str) -> TmpFile {
    let f = tmp_path(name);
    std::fs::write(&*f, text).expect("a writable temporary folder");
    f
}
