//! Wheel–rail contact verification: profiles, Hertz, Kalker, flange climb vs Nadal,
//! energy. Every test states its contract.

use derail::contact::profile::{builtin, to_coordinate_file};

/// Contract: the shipped files in profiles/ are exactly the generator output
/// (run with DERAIL_WRITE_PROFILES=1 to regenerate them).
#[test]
fn shipped_profiles_equal_generator() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
    for (name, file) in [("S1002", "s1002.txt"), ("60E1", "60e1.txt")] {
        let text = to_coordinate_file(&builtin(name).unwrap());
        let path = dir.join(file);
        if std::env::var("DERAIL_WRITE_PROFILES").is_ok() {
            std::fs::write(&path, &text).unwrap();
        }
        let shipped = std::fs::read_to_string(&path).unwrap();
        assert!(shipped == text, "{file} differs from the generator output");
    }
}
