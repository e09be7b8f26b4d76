//! Coupler between the rear end of one car and the front end of the next: a
//! massless two-force link of neutral length L_c with a dead band, a linear spring
//! (optionally elastic–perfectly-plastic at the connector yield strength), a
//! restoring moment once the swing angle passes the bell-mouth limit
//! (slope·(excess angle in °)^n) and breakage on force, moment or stroke limits
//! (ref: \[PLANAR\], docs/references.md).
//!
//! The reference's torque law, slope·(angle in degrees)^order, is applied to the
//! angle *beyond* the swing limit: with slope 1.3·10⁵ lbf·ft/°⁸ the full angle
//! (17.5°⁸ ≈ 9·10⁹) would give an absurd 10¹⁵ lbf·ft at the limit itself.

use crate::error::Result;
use crate::spec::planar::CouplerSpec;
use crate::validate::Bound;
use crate::validate::Ctx;
use nalgebra::Vector2;

/// Excess swing angle used for the step rule when no moment limit is given, °.
const UNLIMITED_SWING_EXCESS_DEG: f64 = 5.0;

/// One coupler design, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct CouplerModel {
    /// Neutral length between car ends, m.
    pub length_m: f64,
    /// Half the total free play, m: no force while |stretch| ≤ this.
    pub half_play_m: f64,
    /// Axial stiffness beyond the play, N/m.
    pub stiffness_n_per_m: f64,
    /// Swing (bell-mouth) limit, rad.
    pub max_swing_rad: f64,
    /// Restoring-moment slope, N·m/°ⁿ.
    pub torque_slope_nm_per_deg_n: f64,
    /// Polynomial order n.
    pub torque_order: f64,
    /// Breaks above this tensile force, N (∞: never).
    pub break_force_n: f64,
    /// Breaks above this compressive force, N (∞: never). Couplers rarely fail in
    /// buff (they override or the draft gear bottoms), hence a separate limit.
    pub break_buff_force_n: f64,
    /// Breaks above this |swing moment|, N·m (∞: never).
    pub break_moment_nm: f64,
    /// Look-ahead of the step-size control, s (the fixed step): the swing
    /// stiffness is reported at the angle the swing rate reaches within it.
    pub step_horizon_s: f64,
    /// Axial force saturates here, N (∞: elastic).
    pub yield_force_n: f64,
    /// Separates once |permanent set| exceeds this, m (∞: never).
    pub break_stroke_m: f64,
}

/// Per-run state of one coupler.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CouplerState {
    /// Broken couplers transmit nothing.
    pub broken: bool,
    /// Permanent set from yielding, m (positive: stretched).
    pub plastic_m: f64,
}

/// Why a coupler broke.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BreakCause {
    /// Axial force above the limit.
    Force,
    /// Swing moment above the limit.
    Moment,
    /// Permanent set of a yielding connector above its stroke.
    Stroke,
}

/// What one coupler did in one evaluation (forces on the two cars).
#[derive(Debug, Clone, Copy, Default)]
pub struct CouplerLoad {
    /// Force on the leading car at its rear end, N.
    pub force_a: Vector2<f64>,
    /// Moment on the leading car about its CG, N·m.
    pub moment_a: f64,
    /// Force on the trailing car at its front end, N.
    pub force_b: Vector2<f64>,
    /// Moment on the trailing car about its CG, N·m.
    pub moment_b: f64,
    /// Axial force, N (positive in tension).
    pub axial_n: f64,
    /// Larger swing moment of the two ends, N·m (absolute).
    pub swing_moment_nm: f64,
    /// Lateral stiffness of the swing moment at the current angles,
    /// max(dM/dα)/ℓ², N/m (for the step-size control).
    pub swing_stiffness_n_per_m: f64,
}

/// Geometry and velocity of the two coupler ends.
#[derive(Debug, Clone, Copy)]
pub struct Ends {
    /// Rear end of the leading car, world, m.
    pub pa: Vector2<f64>,
    /// Velocity of that point, m/s.
    pub va: Vector2<f64>,
    /// Lever from the leading car's CG to `pa`, m.
    pub ra: Vector2<f64>,
    /// Yaw of the leading car, rad.
    pub psi_a: f64,
    /// Front end of the trailing car, world, m.
    pub pb: Vector2<f64>,
    /// Velocity of that point, m/s.
    pub vb: Vector2<f64>,
    /// Lever from the trailing car's CG to `pb`, m.
    pub rb: Vector2<f64>,
    /// Yaw of the trailing car, rad.
    pub psi_b: f64,
    /// Yaw rates of the leading and the trailing car, rad/s.
    pub w: [f64; 2],
}

#[inline]
fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Wrap an angle into (−π, π].
#[inline]
pub fn wrap(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let r = a.rem_euclid(tau);
    if r > std::f64::consts::PI {
        r - tau
    } else {
        r
    }
}

impl CouplerModel {
    /// Compile `[coupler]` (also when `enabled = false`: its length still sets the
    /// spacing of the car ends).
    pub fn compile(ctx: &Ctx, s: &CouplerSpec) -> Result<CouplerModel> {
        use crate::units::*;
        // Each quantity checked as given (its unit variant's key and number),
        // then converted to SI.
        let one = |a: (&str, Option<f64>, f64),
                   b: (&str, Option<f64>, f64),
                   required: bool,
                   bound: Bound|
         -> Result<Option<f64>> {
            match (a.1, b.1) {
                (Some(_), Some(_)) => Err(ctx.err(
                    &format!("coupler.{}", b.0),
                    format!("give only one of {}, {}", a.0, b.0),
                )),
                (Some(v), None) => Ok(Some(
                    bound.check(ctx, &format!("coupler.{}", a.0), v)? * a.2,
                )),
                (None, Some(v)) => Ok(Some(
                    bound.check(ctx, &format!("coupler.{}", b.0), v)? * b.2,
                )),
                (None, None) if required => {
                    Err(ctx.err(&format!("coupler.{}", a.0), format!("missing (or {})", b.0)))
                }
                (None, None) => Ok(None),
            }
        };
        let length_m = one(
            ("length_ft", s.length_ft, FT_M),
            ("length_m", s.length_m, 1.0),
            true,
            Bound::Positive,
        )?
        .unwrap_or(0.0);
        ctx.positive("coupler.length_m", length_m)?;
        let play = one(
            ("dead_band_ft", s.dead_band_ft, FT_M),
            ("dead_band_m", s.dead_band_m, 1.0),
            true,
            Bound::NonNegative,
        )?
        .unwrap_or(0.0);
        ctx.non_negative("coupler.dead_band_m", play)?;
        if play >= 2.0 * length_m {
            let given = |ft: Option<f64>, a: &'static str, b: &'static str| {
                if ft.is_some() {
                    a
                } else {
                    b
                }
            };
            let play_key = given(s.dead_band_ft, "dead_band_ft", "dead_band_m");
            let length_key = given(s.length_ft, "length_ft", "length_m");
            return Err(ctx.err(
                &format!("coupler.{play_key}"),
                format!("free play must be shorter than twice the coupler length (coupler.{length_key})"),
            ));
        }
        let k = one(
            (
                "stiffness_lbf_per_ft",
                s.stiffness_lbf_per_ft,
                LBF_PER_FT_N_PER_M,
            ),
            ("stiffness_n_per_m", s.stiffness_n_per_m, 1.0),
            true,
            Bound::Positive,
        )?
        .unwrap_or(0.0);
        ctx.positive("coupler.stiffness_n_per_m", k)?;
        let swing = ctx.non_negative("coupler.max_swing_deg", s.max_swing_deg)?;
        if swing >= 90.0 {
            return Err(ctx.err("coupler.max_swing_deg", "must be below 90°"));
        }
        let slope = one(
            (
                "torque_slope_lbf_ft_per_deg_n",
                s.torque_slope_lbf_ft_per_deg_n,
                LBF_FT_N_M,
            ),
            (
                "torque_slope_nm_per_deg_n",
                s.torque_slope_nm_per_deg_n,
                1.0,
            ),
            true,
            Bound::NonNegative,
        )?
        .unwrap_or(0.0);
        ctx.non_negative("coupler.torque_slope_nm_per_deg_n", slope)?;
        let order = ctx.positive("coupler.torque_order", s.torque_order)?;
        if order < 1.0 {
            return Err(ctx.err(
                "coupler.torque_order",
                "must be at least 1 (moment must start from zero at the limit)",
            ));
        }
        let limit = |v: Option<f64>, key: &str| -> Result<f64> {
            match v {
                Some(v) => ctx.positive(key, v),
                None => Ok(f64::INFINITY),
            }
        };
        let break_force_n = limit(
            one(
                ("break_force_lbf", s.break_force_lbf, LBF_N),
                ("break_force_n", s.break_force_n, 1.0),
                false,
                Bound::Positive,
            )?,
            "coupler.break_force_n",
        )?;
        let break_buff_force_n = limit(
            one(
                ("break_buff_force_lbf", s.break_buff_force_lbf, LBF_N),
                ("break_buff_force_n", s.break_buff_force_n, 1.0),
                false,
                Bound::Positive,
            )?,
            "coupler.break_buff_force_n",
        )?;
        let break_moment_nm = limit(
            one(
                ("break_moment_lbf_ft", s.break_moment_lbf_ft, LBF_FT_N_M),
                ("break_moment_nm", s.break_moment_nm, 1.0),
                false,
                Bound::Positive,
            )?,
            "coupler.break_moment_nm",
        )?;
        let yield_force_n = limit(
            one(
                ("yield_force_lbf", s.yield_force_lbf, LBF_N),
                ("yield_force_n", s.yield_force_n, 1.0),
                false,
                Bound::Positive,
            )?,
            "coupler.yield_force_n",
        )?;
        let break_stroke_m = limit(s.break_stroke_m, "coupler.break_stroke_m")?;
        Ok(CouplerModel {
            length_m,
            half_play_m: 0.5 * play,
            stiffness_n_per_m: k,
            max_swing_rad: swing.to_radians(),
            torque_slope_nm_per_deg_n: slope,
            torque_order: order,
            break_force_n,
            break_buff_force_n,
            break_moment_nm,
            yield_force_n,
            break_stroke_m,
            step_horizon_s: 0.0,
        })
    }

    /// Spring deflection beyond the dead band for a stretch `delta` (m, length − L_c,
    /// minus any permanent set): zero inside ±play/2.
    #[inline]
    pub fn engaged(&self, delta: f64) -> f64 {
        if delta > self.half_play_m {
            delta - self.half_play_m
        } else if delta < -self.half_play_m {
            delta + self.half_play_m
        } else {
            0.0
        }
    }

    /// Restoring moment for swing angle `alpha` (rad, signed), N·m, same sign as alpha.
    #[inline]
    pub fn swing_moment(&self, alpha: f64) -> f64 {
        let excess_deg = (alpha.abs() - self.max_swing_rad).to_degrees();
        if excess_deg <= 0.0 {
            return 0.0;
        }
        alpha.signum() * self.torque_slope_nm_per_deg_n * excess_deg.powf(self.torque_order)
    }

    /// Tangent dM/dα of the swing moment at `alpha`, N·m/rad (0 inside the limit).
    #[inline]
    pub fn swing_tangent(&self, alpha: f64) -> f64 {
        let x = (alpha.abs() - self.max_swing_rad).to_degrees();
        if x <= 0.0 {
            return 0.0;
        }
        self.tangent_at_excess_deg(x)
    }

    /// dM/dα at `x` degrees past the swing limit, N·m/rad: slope·n·x^(n−1)·180/π.
    #[inline]
    fn tangent_at_excess_deg(&self, x: f64) -> f64 {
        self.torque_slope_nm_per_deg_n * self.torque_order * x.powf(self.torque_order - 1.0) * 180.0
            / std::f64::consts::PI
    }

    /// Potential of the swing moment, J: ∫ M dα = slope·(π/180)·x^(n+1)/(n+1), x in °.
    pub fn swing_energy(&self, alpha: f64) -> f64 {
        let x = (alpha.abs() - self.max_swing_rad).to_degrees();
        if x <= 0.0 {
            return 0.0;
        }
        self.torque_slope_nm_per_deg_n * x.powf(self.torque_order + 1.0) / (self.torque_order + 1.0)
            * std::f64::consts::PI
            / 180.0
    }

    /// Lateral stiffness of the swing moment at its largest admissible angle,
    /// (dM/dα)/L_c², N/m (for the step rule).
    pub fn swing_lateral_stiffness_n_per_m(&self) -> f64 {
        if self.torque_slope_nm_per_deg_n == 0.0 {
            return 0.0;
        }
        let x = if self.break_moment_nm.is_finite() {
            (self.break_moment_nm / self.torque_slope_nm_per_deg_n).powf(1.0 / self.torque_order)
        } else {
            UNLIMITED_SWING_EXCESS_DEG
        };
        self.tangent_at_excess_deg(x) / (self.length_m * self.length_m)
    }

    /// Forces of one coupler for ends `e`, axial damping `c` (N·s/m); updates the
    /// permanent set and breakage in `st`. Returns the break cause the moment it
    /// breaks (the coupler then transmits nothing, from this evaluation on). A
    /// coupler that is not `breakable` never breaks, whatever its limits.
    pub fn evaluate(
        &self,
        e: &Ends,
        c: f64,
        breakable: bool,
        st: &mut CouplerState,
    ) -> (CouplerLoad, Option<BreakCause>) {
        if st.broken {
            return (CouplerLoad::default(), None);
        }
        let d = e.pa - e.pb; // from trailing car's front to leading car's rear
        let len = d.norm();
        if len < 1e-9 {
            // Ends coincide: direction undefined; the contact model keeps cars apart.
            return (CouplerLoad::default(), None);
        }
        let u = d / len;
        let nrm = Vector2::new(-u.y, u.x);
        let rate = u.dot(&(e.va - e.vb));
        let s = self.engaged(len - self.length_m - st.plastic_m);
        let mut spring = self.stiffness_n_per_m * s;
        if spring.abs() > self.yield_force_n {
            // Elastic–perfectly-plastic: the excess becomes permanent set.
            let excess = (spring.abs() - self.yield_force_n) / self.stiffness_n_per_m;
            st.plastic_m += spring.signum() * excess;
            spring = spring.signum() * self.yield_force_n;
        }
        let mut axial = if s != 0.0 { spring + c * rate } else { 0.0 };
        // A yielding connector transmits at most its yield strength, damping included.
        axial = axial.clamp(-self.yield_force_n, self.yield_force_n);
        let phi = u.y.atan2(u.x);
        let (alpha_a, alpha_b) = (wrap(phi - e.psi_a), wrap(phi - e.psi_b));
        let ma = self.swing_moment(alpha_a);
        let mb = self.swing_moment(alpha_b);
        let swing = ma.abs().max(mb.abs());
        // Step-size control: the swing moment stiffens as the angle's (n−1)th power,
        // so its stiffness is taken where the angle will be a step from now.
        let phi_rate = nrm.dot(&(e.va - e.vb)) / len;
        let ahead = |alpha: f64, w: f64| {
            let grow = (phi_rate - w).abs() * self.step_horizon_s;
            self.swing_tangent(alpha.abs() + grow)
        };
        let swing_stiffness_n_per_m =
            ahead(alpha_a, e.w[0]).max(ahead(alpha_b, e.w[1])) / (len * len);
        let cause = if !breakable {
            None
        } else if axial > self.break_force_n || -axial > self.break_buff_force_n {
            Some(BreakCause::Force)
        } else if swing > self.break_moment_nm {
            Some(BreakCause::Moment)
        } else if st.plastic_m.abs() > self.break_stroke_m {
            Some(BreakCause::Stroke)
        } else {
            None
        };
        if cause.is_some() {
            st.broken = true;
            // Nothing transmitted: the statistics see zero; the break event keeps the
            // load that broke it.
            let load = CouplerLoad {
                axial_n: axial,
                swing_moment_nm: swing,
                ..Default::default()
            };
            return (load, cause);
        }
        // Massless link: end moments M_a + M_b must be balanced by a shear (M_a+M_b)/ℓ.
        let f_on_link_at_a = u * axial + nrm * ((ma + mb) / len);
        let force_a = -f_on_link_at_a;
        let force_b = f_on_link_at_a;
        let load = CouplerLoad {
            force_a,
            moment_a: ma + cross(e.ra, force_a),
            force_b,
            moment_b: mb + cross(e.rb, force_b),
            axial_n: axial,
            swing_moment_nm: swing,
            swing_stiffness_n_per_m,
        };
        (load, None)
    }

    /// Elastic + swing potential stored in one coupler, J.
    pub fn energy(&self, e: &Ends, st: &CouplerState) -> f64 {
        if st.broken {
            return 0.0;
        }
        let d = e.pa - e.pb;
        let len = d.norm();
        let s = self.engaged(len - self.length_m - st.plastic_m);
        let phi = d.y.atan2(d.x);
        0.5 * self.stiffness_n_per_m * s * s
            + self.swing_energy(wrap(phi - e.psi_a))
            + self.swing_energy(wrap(phi - e.psi_b))
    }
}
