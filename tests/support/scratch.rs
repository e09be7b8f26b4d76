//! A scratch directory for one test, under the system temp dir and removed when
//! dropped (also when the test fails: the drop runs while the panic unwinds), so
//! a test run leaves no files behind.

use std::path::{Path, PathBuf};

/// A fresh, empty directory `derail-{tag}-{pid}`, removed on drop.
pub struct Scratch(PathBuf);

impl Scratch {
    /// Create it (empty; a leftover of the same name is removed first). `tag`
    /// names the test, so tests running in parallel never share one.
    pub fn new(tag: &str) -> Scratch {
        let d = std::env::temp_dir().join(format!("derail-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Scratch(d)
    }

    /// Write `text` to `rel` inside it (making its parent directories); returns
    /// the file's path.
    #[allow(dead_code)]
    pub fn write(&self, rel: &str, text: &str) -> PathBuf {
        let p = self.0.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, text).unwrap();
        p
    }
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
