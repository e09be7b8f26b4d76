//! Where each vehicle and link of the train-to-train crash test sits in the
//! 1-D train: the braking car, the standing train (reversed), the moving train
//! and its traction car, front to back. Shared by the 1-D phases and the 3-D
//! co-simulation window.

/// The vehicles of a crash test by index in the 1-D train.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// Cars per train.
    pub n: usize,
}

impl Layout {
    /// The braking car.
    pub fn braking_car(&self) -> usize {
        0
    }
    /// Standing train's car k (1 = its head car).
    pub fn standing(&self, k: usize) -> usize {
        self.n + 1 - k
    }
    /// Moving train's car k (1 = its head car).
    pub fn moving(&self, k: usize) -> usize {
        self.n + k
    }
    /// The traction car.
    pub fn traction_car(&self) -> usize {
        2 * self.n + 1
    }
    /// The link between the braking car and the standing train.
    pub fn braking_link(&self) -> usize {
        0
    }
    /// The train-to-train interface.
    pub fn interface(&self) -> usize {
        self.n
    }
    /// The traction car's coupler.
    pub fn traction_link(&self) -> usize {
        2 * self.n
    }
    /// Vehicle count.
    pub fn len(&self) -> usize {
        2 * self.n + 2
    }
    /// Never empty.
    pub fn is_empty(&self) -> bool {
        false
    }
}
