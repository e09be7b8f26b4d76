//! The model builder: bodies, elements and vehicles accumulated while files are
//! compiled, then frozen into a [`Model`] with the element names in report order.

use crate::elements::{ElementKind, Elements};
use crate::model::{Body, Model, VehicleIndex, N_ACCUMULATORS};
use crate::units::G;
use nalgebra::Vector3;

/// Accumulates bodies and elements while vehicles are compiled.
#[derive(Debug, Default)]
pub struct ModelBuilder {
    /// Bodies so far.
    pub bodies: Vec<Body>,
    /// Elements so far.
    pub elements: Elements,
    /// Vehicles so far.
    pub vehicles: Vec<VehicleIndex>,
    /// Internal states allocated so far (after the accumulators).
    pub n_internal: usize,
    /// Element names per kind, concatenated in report order by `build`.
    pub(super) names: Names,
}

impl ModelBuilder {
    /// Empty builder.
    pub fn new() -> Self {
        ModelBuilder {
            n_internal: N_ACCUMULATORS,
            ..Default::default()
        }
    }

    /// Add a body; returns its index.
    pub fn add_body(&mut self, body: Body) -> usize {
        self.bodies.push(body);
        self.bodies.len() - 1
    }

    /// Add a coupler named `name`; allocates its internal state.
    pub fn add_coupler(&mut self, name: String, mut c: crate::elements::Coupler) {
        c.z_index = self.n_internal;
        self.n_internal += 1;
        self.elements.couplers.push(c);
        self.names.couplers.push(name);
    }

    /// Add a car-end contact named `name` (no internal state).
    pub fn add_end_contact(&mut self, name: String, c: crate::elements::EndContact) {
        self.elements.end_contacts.push(c);
        self.names.end_contacts.push(name);
    }

    /// Finish: elements sorted into report order with their names.
    pub fn build(self) -> Model {
        let mut elements = self.elements;
        let mut n = self.names;
        // Elements added directly (tests, other models) get generic names.
        let pad = |mut v: Vec<String>, len: usize, kind: &str| {
            for i in v.len()..len {
                v.push(format!("{kind}[{i}]"));
            }
            v
        };
        // In report order, the one `ElementKind::ALL` gives.
        let names: Vec<String> = ElementKind::ALL
            .into_iter()
            .flat_map(|k| {
                let (v, label) = n.take(k);
                pad(v, elements.count(k), label)
            })
            .collect();
        elements.names = names;
        debug_assert_eq!(elements.names.len(), elements.len());
        Model {
            bodies: self.bodies,
            elements,
            vehicles: self.vehicles,
            gravity: Vector3::new(0.0, 0.0, -G),
            n_internal: self.n_internal,
        }
    }
}

/// Names per kind before they are concatenated in report order.
#[derive(Debug, Default)]
pub(super) struct Names {
    pub(super) spring_dampers: Vec<String>,
    pub(super) axials: Vec<String>,
    pub(super) bump_stops: Vec<String>,
    pub(super) torsions: Vec<String>,
    pub(super) couplers: Vec<String>,
    pub(super) end_contacts: Vec<String>,
}

impl Names {
    /// The names given to elements of `kind` (taken out), and the label of the
    /// generic name of one added without a name.
    fn take(&mut self, kind: ElementKind) -> (Vec<String>, &'static str) {
        let (v, label) = match kind {
            ElementKind::SpringDamper => (&mut self.spring_dampers, "spring_damper"),
            ElementKind::Axial => (&mut self.axials, "axial"),
            ElementKind::BumpStop => (&mut self.bump_stops, "bump_stop"),
            ElementKind::Torsion => (&mut self.torsions, "torsion"),
            ElementKind::Coupler => (&mut self.couplers, "coupler"),
            ElementKind::EndContact => (&mut self.end_contacts, "end_contact"),
        };
        (std::mem::take(v), label)
    }
}
