//! Broad phase of the train–obstacle interface: the nose samples that can
//! reach the obstacle's material within the next step, refreshed once per step
//! (the crush field changes only at a commit), so the step's stages and
//! sub-steps evaluate a few hundred samples instead of every one near the box.

use super::crush_field::CrushField;
use super::interface::{FrontCrush, InterfaceParams, PairKinematics};
use super::nose::Nose;
use crate::body::BodyKin;
use nalgebra::Vector3;

/// The nose samples that can touch the obstacle before the crush field is next
/// committed.
///
/// A sample is kept unless the material stays out of its reach: the upper bound
/// of the penetration over a ball around it ([`CrushField::penetration_bound`],
/// decided by [`CrushField::may_reach`]) is below the activation depth. The
/// ball's radius is what the sample can move relative to the obstacle within
/// the horizon h (one step):
/// `h·(1.5·|v_rel| + R) + 0.01 m`, with v_rel the sample's own velocity
/// relative to the obstacle at the refresh (`v₀ + ω × ρ`, ρ from the car's CG;
/// a block of samples is tested first with the speed at its centre plus
/// |ω| times its radius) and R the sum of the front end's stroke rates at the
/// refresh. The factor 1.5 leaves room for the relative speed to grow by half
/// within the step: at 30 m/s that is 15 m/s in 1 ms, where the interface's
/// largest forces (6 MN of core crush on the 15 t obstacle) change it by
/// 0.4 m/s. A stroke that starts within the step moves a sample back along the
/// car's x axis, away from the face it pushes on, at most as fast as the
/// approach, so it does not add to the reach; the 0.01 m is the rest (alone it
/// covers a relative acceleration of 2·10⁴ m/s² over a 1 ms step, ½·a·h² =
/// 0.01 m, whatever the speed). (Bounding |v_rel| by |v₀| + |ω|·|ρ| instead, as
/// before, kept up to twice the samples in an oblique impact: with the obstacle
/// turning, v₀ and ω × ρ are each tens of m/s at the nose and cancel.)
/// [`CollisionForces`](super::forces::CollisionForces) can check the list
/// against every sample at every evaluation (`verify_candidates`).
#[derive(Debug, Clone, Default)]
pub struct Candidates {
    /// False until the first refresh: then every sample is evaluated.
    refreshed: bool,
    /// Front samples kept (indices into `Nose::samples`, ascending).
    pub front: Vec<u32>,
    /// Car-body samples kept (indices into `Nose::body_samples`, ascending).
    pub body: Vec<u32>,
}

/// Fixed part of a candidate ball's radius, m.
const CANDIDATE_SLACK_M: f64 = 0.01;

impl Candidates {
    /// An empty list sized for `nose` (every sample is evaluated until the first
    /// refresh).
    pub fn new(nose: &Nose) -> Self {
        Candidates {
            refreshed: false,
            front: Vec::with_capacity(nose.samples.len()),
            body: Vec::with_capacity(nose.body_samples.len()),
        }
    }

    /// The kept front and car-body samples, or `None` before the first refresh
    /// (then every sample is evaluated).
    pub(super) fn kept(&self) -> Option<(&[u32], &[u32])> {
        self.refreshed.then_some((&self.front[..], &self.body[..]))
    }

    /// How many front and car-body samples are kept (all before the first
    /// refresh).
    pub fn count(&self, nose: &Nose) -> (usize, usize) {
        if self.refreshed {
            (self.front.len(), self.body.len())
        } else {
            (nose.samples.len(), nose.body_samples.len())
        }
    }

    /// Rebuild the list for the pose and crush now and a horizon of
    /// `horizon_s` (the step); `crush_rate` is the sum of the front end's stroke
    /// rates of the last evaluation, m/s. Allocation-free once sized.
    #[allow(clippy::too_many_arguments)]
    pub fn refresh(
        &mut self,
        nose: &Nose,
        field: &CrushField,
        params: &InterfaceParams,
        car: &BodyKin,
        obstacle: &BodyKin,
        cg_in_face: &Vector3<f64>,
        crush: &FrontCrush,
        crush_rate: f64,
        horizon_s: f64,
    ) {
        self.refreshed = true;
        self.front.clear();
        self.body.clear();
        let k = PairKinematics::new(car, obstacle, cg_in_face);
        let w = k.w.norm();
        let eps = params.activation;
        // Reach of a point whose speed relative to the obstacle is at most `v`.
        let reach = |v: f64| horizon_s * (1.5 * v + crush_rate) + CANDIDATE_SLACK_M;
        // Speed relative to the obstacle of the car point at `p` (car frame).
        let speed = |p: &Vector3<f64>| (k.v0 + k.w.cross(p)).norm();
        let size = field.size();
        let keep = |p: &Vector3<f64>| -> bool {
            let q = k.face.point(p);
            field.may_reach(&[q.x, q.y, q.z], reach(speed(p)), eps)
        };
        for b in &nose.blocks {
            let (a, s) = (crush.absorbers[b.region], crush.structure);
            let c = Vector3::new(b.centre.x - a, b.centre.y, b.centre.z);
            let r = reach(speed(&c) + w * (b.radius + s));
            if !k.near(&size, &c, b.radius + s + r, eps) {
                continue;
            }
            for i in b.start..b.end {
                let (p, _, _) = nose.deformed(&nose.samples[i], a, s);
                if keep(&p) {
                    self.front.push(i as u32);
                }
            }
        }
        for b in &nose.body_blocks {
            let r = reach(speed(&b.centre) + w * b.radius);
            if !k.near(&size, &b.centre, b.radius + r, eps) {
                continue;
            }
            for i in b.start..b.end {
                let smp = &nose.body_samples[i];
                if nose.body_present(smp, crush.absorbers[smp.region], crush.structure)
                    && keep(&smp.p)
                {
                    self.body.push(i as u32);
                }
            }
        }
    }
}
