//! The generic baselines of `derail bench-contact`: the wheel and the rail as
//! triangle meshes and parry3d's queries on them, with none of the wheel–rail
//! structure the search uses.
//!
//! Meshes (built once, from the same wheel and rail tables the search reads):
//! - each wheel revolved about its axle, in the wheelset frame: the profile
//!   sampled every [`STEP`] (1 mm) from one end of the wheel table to the other,
//!   and, since only the part near the bottom can touch the rail, only a band of
//!   ±[`BAND_HALF_ANGLE`] (0.1 rad) about the bottom, in angular steps whose
//!   chord is 1 mm at the nominal rolling radius;
//! - each rail extruded along x over ±[`RAIL_HALF_LENGTH`] (0.1 m) in 1 mm
//!   steps, its head sampled every 1 mm over the rail table, in the track frame,
//!   wound so its faces point up, with parry's pseudo-normals (`ORIENTED`) for
//!   inside tests.
//!
//! Two queries:
//! - [`MeshBaseline::contact`], the mesh–mesh contact query as it stands:
//!   `parry3d_f64::query::contact` between the posed wheel mesh and the rail mesh
//!   with zero prediction. In parry 0.25 a TriMesh–TriMesh pair goes through the
//!   composite-shape path of the default dispatcher (every wheel triangle in the
//!   rail mesh's bounding box against the rail triangles in its own, each pair by
//!   GJK/EPA) and returns the single deepest *triangle pair*. Triangle meshes are
//!   open surfaces: a wheel sunk 0.3 mm into the rail has no triangle inside the
//!   rail's triangles, only the ones on the curve where the two surfaces cross,
//!   so this query finds where the surfaces cross (the rim of the overlap) and a
//!   depth of a few µm, not the overlap. `query::contact_manifolds` (one manifold
//!   per triangle pair) has the same limitation and is not used.
//! - [`MeshBaseline::vertex_contacts`], node-to-surface as finite-element codes
//!   do it: every wheel vertex inside the rail mesh's bounding box is projected
//!   on the rail mesh (`project_local_point_with_max_dist`, 5 mm), the
//!   pseudo-normals say whether it lies inside the rail; the deepest inside
//!   vertex of each run of neighbouring profile columns with inside vertices is
//!   one contact (up to [`MAX_PATCHES`], deepest first), its depth the distance
//!   to the rail surface, its normal the direction to the projection.
use crate::contact::geometry::MAX_PATCHES;
use crate::contact::sampled::Sampled;
use crate::contact::track::{Side, TrackGeometry};
use crate::error::{Error, Result};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};
use std::time::Instant;

/// Profile sampling of both meshes, and the rail's step along x, m.
pub const STEP: f64 = 1e-3;
/// Half-width of the meshed band of the wheel about its bottom, rad.
pub const BAND_HALF_ANGLE: f64 = 0.1;
/// Half-length of the meshed rail, m.
pub const RAIL_HALF_LENGTH: f64 = 0.1;
/// Farthest a wheel vertex is projected on the rail mesh, m.
pub const PROJECT_MAX_DIST: f64 = 5e-3;

/// A wheel vertex inside the rail: (depth m, the vertex, its projection on the
/// rail), track frame.
type Inside = (f64, Point3<f64>, Point3<f64>);

/// The mesh baseline: both wheels' bands and both rails.
pub struct MeshBaseline {
    /// Wheel bands in the wheelset frame, `[left, right]`.
    wheels: [TriMesh; 2],
    /// Rails in the track frame, `[left, right]`.
    rails: [TriMesh; 2],
    /// Bounding boxes of the rails.
    rail_boxes: [Aabb; 2],
    /// Profile columns of a wheel mesh (vertices are stored row by row, one row
    /// per angle).
    columns: usize,
    /// Triangles of one wheel band.
    pub wheel_triangles: usize,
    /// Triangles of one rail.
    pub rail_triangles: usize,
    /// Wall time of the build, s.
    pub build_seconds: f64,
}

/// The mesh's contact of one wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshContact {
    /// Contact point on the wheel mesh, track frame, m.
    pub wheel_point: Vector3<f64>,
    /// Contact point on the rail mesh, track frame, m.
    pub rail_point: Vector3<f64>,
    /// Unit normal, pointing up (from the rail into the wheel).
    pub normal: Vector3<f64>,
    /// Penetration depth of the deepest triangle pair, m (≥ 0).
    pub depth: f64,
    /// Contact angle as the search reports it (positive toward the track
    /// centre), rad.
    pub contact_angle: f64,
    /// Distance of the wheel point from the axle, m.
    pub rolling_radius: f64,
}

/// Values of `t` at steps of at most `step` from `t.u0` to `t.u1()`, both ends
/// included, with the table's value there.
fn samples(t: &Sampled, step: f64) -> Vec<(f64, f64)> {
    let (u0, u1) = (t.u0, t.u1());
    let n = ((u1 - u0) / step).ceil().max(1.0) as usize;
    (0..=n)
        .map(|i| {
            let u = if i == n {
                u1
            } else {
                u0 + (u1 - u0) * i as f64 / n as f64
            };
            let v = t
                .eval(u)
                .map(|w| w[0])
                .unwrap_or(t.nodes[t.nodes.len() - 1][0]);
            (u, v)
        })
        .collect()
}

/// Triangles of a grid of `rows` × `cols` vertices stored row by row; `flip`
/// reverses the winding.
fn grid_triangles(rows: usize, cols: usize, flip: bool) -> Vec<[u32; 3]> {
    let mut idx = Vec::with_capacity(2 * (rows - 1) * (cols - 1));
    let at = |r: usize, c: usize| (r * cols + c) as u32;
    for r in 0..rows - 1 {
        for c in 0..cols - 1 {
            let (a, b) = (
                [at(r, c), at(r + 1, c), at(r + 1, c + 1)],
                [at(r, c), at(r + 1, c + 1), at(r, c + 1)],
            );
            if flip {
                idx.push([a[0], a[2], a[1]]);
                idx.push([b[0], b[2], b[1]]);
            } else {
                idx.push(a);
                idx.push(b);
            }
        }
    }
    idx
}

fn mesh(
    vertices: Vec<Point3<f64>>,
    rows: usize,
    cols: usize,
    flip: bool,
    flags: TriMeshFlags,
    what: &str,
) -> Result<TriMesh> {
    TriMesh::with_flags(vertices, grid_triangles(rows, cols, flip), flags)
        .map_err(|e| Error::Run(format!("cannot mesh the {what}: {e:?}")))
}

/// A contact from a point on the wheel and its projection on the rail.
fn contact_of(
    side: Side,
    position: &Vector3<f64>,
    orientation: &UnitQuaternion<f64>,
    wheel_point: Vector3<f64>,
    rail_point: Vector3<f64>,
    normal: Vector3<f64>,
    depth: f64,
) -> MeshContact {
    let n = if normal.z < 0.0 { -normal } else { normal };
    let axle = orientation * Vector3::y();
    let rel = wheel_point - position;
    MeshContact {
        wheel_point,
        rail_point,
        normal: n,
        depth: depth.max(0.0),
        contact_angle: (-side.sign() * n.y).atan2(n.z),
        rolling_radius: (rel - axle * rel.dot(&axle)).norm(),
    }
}

impl MeshBaseline {
    /// Build the four meshes from the geometry tables (see the module docs).
    pub fn build(g: &TrackGeometry) -> Result<MeshBaseline> {
        let start = Instant::now();
        let profile = samples(&g.wheel, STEP);
        let head = samples(&g.rail, STEP);
        if profile.len() < 2 || head.len() < 2 {
            return Err(Error::Run("profile tables too short to mesh".into()));
        }
        let n_theta = ((2.0 * BAND_HALF_ANGLE * g.r0 / STEP).ceil() as usize).max(1);
        let n_x = ((2.0 * RAIL_HALF_LENGTH / STEP).ceil() as usize).max(1);
        let d = g.taping_half;
        let wheel = |sigma: f64| {
            let mut v = Vec::with_capacity((n_theta + 1) * profile.len());
            for i in 0..=n_theta {
                let th = -BAND_HALF_ANGLE + 2.0 * BAND_HALF_ANGLE * i as f64 / n_theta as f64;
                let (sn, cs) = th.sin_cos();
                for &(s, r) in &profile {
                    v.push(Point3::new(r * sn, sigma * (d + s), -r * cs));
                }
            }
            mesh(
                v,
                n_theta + 1,
                profile.len(),
                false,
                TriMeshFlags::empty(),
                "wheel",
            )
        };
        let rail = |sigma: f64| {
            let mut v = Vec::with_capacity((n_x + 1) * head.len());
            for i in 0..=n_x {
                let x = -RAIL_HALF_LENGTH + 2.0 * RAIL_HALF_LENGTH * i as f64 / n_x as f64;
                for &(l, z) in &head {
                    v.push(Point3::new(x, sigma * l, z));
                }
            }
            // Faces up on both sides (the right rail is mirrored).
            mesh(
                v,
                n_x + 1,
                head.len(),
                sigma < 0.0,
                TriMeshFlags::ORIENTED,
                "rail",
            )
        };
        let wheels = [wheel(1.0)?, wheel(-1.0)?];
        let rails = [rail(1.0)?, rail(-1.0)?];
        Ok(MeshBaseline {
            rail_boxes: [rails[0].local_aabb(), rails[1].local_aabb()],
            columns: profile.len(),
            wheel_triangles: wheels[0].num_triangles(),
            rail_triangles: rails[0].num_triangles(),
            wheels,
            rails,
            build_seconds: start.elapsed().as_secs_f64(),
        })
    }

    /// The deepest contact of the wheel on `side` of a wheelset at `position`
    /// with `orientation` (wheelset → track), or `None` when its band does not
    /// touch the rail.
    pub fn contact(
        &self,
        side: Side,
        position: &Vector3<f64>,
        orientation: &UnitQuaternion<f64>,
    ) -> Option<MeshContact> {
        let k = side as usize;
        let pose = Isometry3::from_parts(Translation3::from(*position), *orientation);
        let c = parry3d_f64::query::contact(
            &pose,
            &self.wheels[k],
            &Isometry3::identity(),
            &self.rails[k],
            0.0,
        )
        .ok()
        .flatten()?;
        Some(contact_of(
            side,
            position,
            orientation,
            c.point1.coords,
            c.point2.coords,
            c.normal2.into_inner(),
            -c.dist,
        ))
    }

    /// Node-to-surface contacts of the wheel on `side` (see the module docs),
    /// deepest first; empty when no wheel vertex lies inside the rail.
    pub fn vertex_contacts(
        &self,
        side: Side,
        position: &Vector3<f64>,
        orientation: &UnitQuaternion<f64>,
    ) -> Vec<MeshContact> {
        let k = side as usize;
        let pose = Isometry3::from_parts(Translation3::from(*position), *orientation);
        let rail = &self.rails[k];
        // The rail's box in the wheelset frame: vertices outside it are skipped.
        let local_box = self.rail_boxes[k].transform_by(&pose.inverse());
        let cols = self.columns;
        // Per profile column: the deepest inside vertex (depth, wheel point, rail point).
        let mut best: Vec<Option<Inside>> = vec![None; cols];
        for (j, v) in self.wheels[k].vertices().iter().enumerate() {
            if !local_box.contains_local_point(v) {
                continue;
            }
            let w = pose * v;
            let Some(proj) = rail.project_local_point_with_max_dist(&w, false, PROJECT_MAX_DIST)
            else {
                continue;
            };
            if !proj.is_inside {
                continue;
            }
            let depth = (proj.point - w).norm();
            let slot = &mut best[j % cols];
            if slot.is_none_or(|b| depth > b.0) {
                *slot = Some((depth, w, proj.point));
            }
        }
        // Runs of neighbouring columns with an inside vertex: one contact each.
        let mut out: Vec<MeshContact> = Vec::new();
        let mut run: Option<Inside> = None;
        for b in best.iter().chain(std::iter::once(&None)) {
            match (b, run) {
                (Some(b), Some(r)) if b.0 <= r.0 => {}
                (Some(b), _) => run = Some(*b),
                (None, Some((d, w, r))) => {
                    let dir = r - w;
                    let n = if dir.norm() > 0.0 {
                        dir / dir.norm()
                    } else {
                        Vector3::z()
                    };
                    out.push(contact_of(
                        side,
                        position,
                        orientation,
                        w.coords,
                        r.coords,
                        n,
                        d,
                    ));
                    run = None;
                }
                (None, None) => {}
            }
        }
        out.sort_by(|a, b| b.depth.total_cmp(&a.depth));
        out.truncate(MAX_PATCHES);
        out
    }
}
