//! A copy of the shipped `scenarios/` and `vehicles/` files under a scratch
//! root, so a test can edit one file while the scenario's relative paths
//! (`../vehicles/…`) keep working.

use std::path::Path;

/// Copy the files of `scenarios/` and `vehicles/`, subdirectories included, into
/// `root/scenarios` and `root/vehicles`.
pub fn copy_shipped(root: &Path) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    for sub in ["scenarios", "vehicles"] {
        copy_tree(&repo.join(sub), &root.join(sub));
    }
}

/// Copy the files under `from` (subdirectories too: the bogie templates in
/// `vehicles/running-gear/`) to `to`.
fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let q = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_tree(&p, &q);
        } else {
            std::fs::copy(&p, &q).unwrap();
        }
    }
}
