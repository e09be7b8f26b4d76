//! Bodies the test crates build their small models from.

use derail::model::{Body, BodyKind};
use nalgebra::{Matrix3, Vector3};

/// A 1000 kg body (inertia 10 kg·m² about every axis, not spinning) 1 m above
/// the rail top, named `mass`.
pub fn mass_1000_kg() -> Body {
    Body {
        name: "mass".into(),
        kind: BodyKind::Other,
        mass: 1000.0,
        inertia: Matrix3::identity() * 10.0,
        inertia_inv: Matrix3::identity() * 0.1,
        spins: false,
        nominal_position: Vector3::new(0.0, 0.0, 1.0),
    }
}
