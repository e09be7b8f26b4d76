//! A copy of the shipped `scenarios/` and `vehicles/` files under a scratch
//! root, so a test can edit one file while the scenario's relative paths
//! (`../vehicles/…`) keep working.

use std::path::Path;

/// Copy the files (not subdirectories) of `scenarios/` and `vehicles/` into
/// `root/scenarios` and `root/vehicles`.
pub fn copy_shipped(root: &Path) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    for sub in ["scenarios", "vehicles"] {
        std::fs::create_dir_all(root.join(sub)).unwrap();
        for e in std::fs::read_dir(repo.join(sub)).unwrap() {
            let p = e.unwrap().path();
            if p.is_file() {
                std::fs::copy(&p, root.join(sub).join(p.file_name().unwrap())).unwrap();
            }
        }
    }
}
