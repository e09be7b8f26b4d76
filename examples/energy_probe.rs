//! Energy probe (diagnostic): one collision run with the energy ledger's error
//! split exactly into where it comes from, step by step.
//!
//! Over a step the ledger total changes by the sum of four brackets:
//!
//! ```text
//!   Σ_bodies [ΔE_b − Q(P_b)]           integrator (E_b: kinetic + gravitational)
//! + ΔU_el + ΔD_el + Q(P_el)            force elements (suspension, couplers)
//! + Σ_wheels [ΔU_w + ΔD_w + Q(P_w)]    wheel–rail, ground and rail-side contact
//! + ΔU_x + ΔD_x + Q(P_x)               other external (interface, obstacle ground)
//! ```
//!
//! with P the power of a source's forces on the bodies, D its dissipation, U its
//! stored energy and Q(P) the integral of P, carried as extra internal states the
//! integrator advances exactly like the ledger's dissipation accumulators (same
//! stages, weights and sub-steps). A bracket is zero for a force that is the
//! gradient of its stored energy (plus its dissipation) and is resolved by the
//! step; a stored energy that jumps without work shows in its own bracket.
//!
//! `cargo run --release --example energy_probe -- SCENARIO ANGLE SPEED`; env:
//! `THR` (J, default 2e5) lists the steps whose ledger jump exceeds it, `T_SPLIT`
//! (s) counts sub-steps up to that time, `DUMP_W=car1.ws4.R DUMP_T0= DUMP_T1=`
//! prints that wheel's evaluations in the window.

use derail::body::{BodyKin, Loads};
use derail::collision::forces::CollisionForces;
use derail::collision::run::initial_state;
use derail::collision::Scenario;
use derail::dynamics::energy::ledger;
use derail::dynamics::forward::derivative;
use derail::dynamics::{step_size, ExternalForces, ExternalPower, Integrator, Method};
use derail::elements::Coupling;
use derail::model::Model;
use derail::state::Workspace;
use nalgebra::Vector3;

#[derive(Clone, Copy, Default, Debug)]
struct WheelStage {
    p: f64,
    d: f64,
    u: f64,
    p_ground: f64,
    n_patches: usize,
    max_pen: f64,
    stiffness: f64,
    ground_pen: f64,
    slip: f64,
    z: f64,
    y: f64,
    vz: f64,
    t: f64,
    min_gap: f64,
    roll: f64,
    yaw: f64,
    pat: [[f64; 5]; 4],
}

#[derive(Clone, Default)]
struct Stage {
    wheels: Vec<WheelStage>,
    p_body: Vec<f64>,
    p_el: f64,
    p_x: f64,
    d_x: f64,
    u_x: f64,
}

struct Probe {
    inner: CollisionForces,
    n_inner: usize,
    nb: usize,
    nw: usize,
    ring: [Stage; 4],
    n_calls: usize,
    record: bool,
    dump: Vec<(usize, WheelStage)>,
    rates: [f64; 2],
}

fn power(kin: &[BodyKin], loads: &Loads, out: &mut [f64]) -> f64 {
    let mut s = 0.0;
    for (b, kb) in kin.iter().enumerate() {
        out[b] = loads.force[b].dot(&kb.v) + loads.torque[b].dot(&kb.w);
        s += out[b];
    }
    s
}

impl ExternalForces for Probe {
    fn n_internal(&self) -> usize {
        // inner, then ∫P_el, ∫(P_x + D_x), per wheel ∫(P_w + D_w), per body ∫P_b
        self.n_inner + 2 + self.nw + self.nb
    }
    fn apply(
        &mut self,
        model: &Model,
        t: f64,
        kin: &[BodyKin],
        z: &[f64],
        loads: &mut Loads,
        dz: &mut [f64],
    ) -> ExternalPower {
        let slot = self.n_calls % 4;
        self.n_calls += 1;
        let st = &mut self.ring[slot];
        st.p_el = power(kin, loads, &mut st.p_body);
        let ni = self.n_inner;
        let out = self
            .inner
            .apply(model, t, kin, &z[..ni], loads, &mut dz[..ni]);
        self.rates[0] = self.rates[0].max(out.rate);
        self.rates[1] = self.rates[1].max(out.impact_rate);
        let p_all = power(kin, loads, &mut st.p_body);
        let wr = &self.inner.wheel_rail;
        let (mut p_wr, mut d_wr, mut u_wr) = (0.0, 0.0, 0.0);
        for (k, (&b, res)) in wr.wheelsets.iter().zip(&wr.results).enumerate() {
            let kb = &kin[b];
            for s in 0..2 {
                let w = &res.wheels[s];
                let mut ws = WheelStage::default();
                let mut fg = Vector3::zeros();
                let mut mg = Vector3::zeros();
                if w.ground.active {
                    fg = w.ground.friction + Vector3::z() * w.ground.normal_force;
                    mg = (w.ground.point - kb.r).cross(&fg);
                    ws.ground_pen = w.ground.penetration;
                    let vp = kb.v + kb.w.cross(&(w.ground.point - kb.r));
                    ws.slip = (vp.x * vp.x + vp.y * vp.y).sqrt();
                }
                ws.p_ground = fg.dot(&kb.v) + mg.dot(&kb.w);
                ws.p = w.force.dot(&kb.v) + w.moment.dot(&kb.w);
                ws.d = w.dissipation;
                ws.n_patches = w.n_patches;
                ws.u = w.energy;
                for (j, p) in w.patches().iter().enumerate() {
                    ws.max_pen = ws.max_pen.max(p.geom.penetration);
                    ws.stiffness += p.hertz.stiffness;
                    ws.pat[j] = [
                        p.geom.penetration,
                        p.normal_force,
                        p.geom.s_wheel,
                        p.geom.l_rail,
                        p.geom.contact_angle,
                    ];
                }
                ws.z = kb.r.z;
                ws.y = kb.r.y;
                ws.vz = kb.v.z;
                ws.t = t;
                if self.record {
                    let rot = kb.q.to_rotation_matrix().into_inner();
                    let f = derail::contact::geometry::PoseFrame::new(kb.r, &rot);
                    let side = if s == 0 {
                        derail::contact::Side::Left
                    } else {
                        derail::contact::Side::Right
                    };
                    ws.min_gap = derail::contact::geometry::min_gap(&wr.contact.geometry, side, &f);
                    ws.roll = f.a.z.asin();
                    ws.yaw = -f.a.x.asin();
                    self.dump.push((2 * k + s, ws));
                }
                p_wr += ws.p;
                d_wr += ws.d;
                u_wr += ws.u;
                st.wheels[2 * k + s] = ws;
            }
        }
        // The ledger's external energy holds only the Hertz part of u_wr (the
        // ground penalty energy is added by this probe); the other external
        // terms are what remains.
        let u_hertz: f64 = st.wheels.iter().map(|w| w.u).sum();
        st.p_x = p_all - st.p_el - p_wr;
        st.d_x = out.dissipation - d_wr;
        st.u_x = out.energy - u_hertz;
        let _ = u_wr;
        dz[ni] = st.p_el;
        dz[ni + 1] = st.p_x + st.d_x;
        for (i, w) in st.wheels.iter().enumerate() {
            dz[ni + 2 + i] = w.p + w.d;
        }
        for b in 0..self.nb {
            dz[ni + 2 + self.nw + b] = st.p_body[b];
        }
        out
    }
    fn couplings(&self, model: &Model) -> Vec<Coupling> {
        self.inner.couplings(model)
    }
}

fn main() -> anyhow::Result<()> {
    let a: Vec<String> = std::env::args().collect();
    let sc = Scenario::load(std::path::Path::new(&a[1]))?;
    let angle: f64 = a[2].parse()?;
    let speed: f64 = a[3].parse()?;
    let thr: f64 = std::env::var("THR")
        .ok()
        .map(|s| s.parse().unwrap())
        .unwrap_or(2e5);
    let inner = CollisionForces::new(&sc);
    let nb = sc.model.bodies.len();
    let nw = 2 * inner.wheel_rail.wheelsets.len();
    let n_inner = inner.n_internal();
    let mut state = initial_state(&sc, &inner, angle, speed)?;
    state.z.resize(state.z.len() + 2 + nw + nb, 0.0);
    let blank = Stage {
        wheels: vec![WheelStage::default(); nw],
        p_body: vec![0.0; nb],
        ..Default::default()
    };
    let mut probe = Probe {
        inner,
        n_inner,
        nb,
        nw,
        ring: std::array::from_fn(|_| blank.clone()),
        n_calls: 0,
        record: std::env::var("DUMP_W").is_ok(),
        dump: Vec::new(),
        rates: [0.0; 2],
    };
    let rule = step_size::for_model(&sc.model, &probe.couplings(&sc.model), Method::Rk4);
    let dt = if sc.run.dt_s > 0.0 {
        sc.run.dt_s
    } else {
        rule.dt
    };
    eprintln!(
        "step rule: lambda_max {:.1} by {} dt_stable {:.3e} dt {:.1e}",
        rule.lambda_max, rule.limiting_element, rule.dt_stable, rule.dt
    );
    {
        let b = probe.inner.wheel_rail.wheelsets[0];
        let bb = &sc.model.bodies[b];
        eprintln!("wheelset mass {} inertia {:?}", bb.mass, bb.inertia);
        let c = probe.couplings(&sc.model);
        eprintln!("coupling[0] k {:.3e} point {:?}", c[0].k, c[0].b.point);
    }
    let integ = Integrator {
        method: Method::Rk4,
        dt,
    };
    let names: Vec<String> = probe
        .inner
        .wheel_rail
        .wheelsets
        .iter()
        .flat_map(|&b| {
            let n = sc.model.bodies[b].name.clone();
            [format!("{n}.L"), format!("{n}.R")]
        })
        .collect();
    let body_e = |st: &derail::state::State, b: usize| {
        let m = &sc.model.bodies[b];
        let s = &st.bodies[b];
        0.5 * m.mass * s.v.norm_squared() + 0.5 * s.w.dot(&(m.inertia * s.w))
            - m.mass * sc.model.gravity.dot(&s.r)
    };
    let n_ext = probe.n_internal();
    let mut ws = Workspace::with_external(&sc.model, n_ext);
    derivative(&sc.model, &mut probe, &state, &mut ws.eval, &mut ws.k[0]);
    let e0 = ledger(&sc.model, &state, &ws.eval);
    let mut prev = e0;
    let mut s1 = probe.ring[(probe.n_calls - 1) % 4].clone();
    let mut eb_prev: Vec<f64> = (0..nb).map(|b| body_e(&state, b)).collect();
    let mut zprev = state.z.clone();
    let steps = (sc.run.duration_s / dt).round() as usize;
    let mut cum = [0.0f64; 4]; // integrator, elements, wheel-rail, other external
    let mut cum_w = vec![0.0f64; nw];
    let mut worst_w = vec![(0.0f64, 0.0f64); nw];
    let mut cum_b = vec![0.0f64; nb];
    let mut cum_total = 0.0;
    let mut listed = 0;
    let mut checkpoints = Vec::new();
    let (mut substeps, mut sub_steps, mut max_sub) = (0usize, 0usize, 0usize);
    let mut max_total = (0.0f64, 0.0f64, [0.0f64; 4]);
    let (mut by_stab, mut by_imp) = (0usize, 0usize);
    let t_split: f64 = std::env::var("T_SPLIT")
        .ok()
        .map(|s| s.parse().unwrap())
        .unwrap_or(0.2);
    let mut early_sub = 0usize;
    for k in 1..=steps {
        probe.rates = ws.eval.external_rates;
        let nsub = integ.advance_resolving(&sc.model, &mut probe, &mut state, &mut ws)?;
        if nsub > 1 {
            let (a, b) = (probe.rates[0] * dt / 1.39, probe.rates[1] * dt / 0.5);
            if a >= b {
                by_stab += 1
            } else {
                by_imp += 1
            }
        }
        substeps += nsub;
        if state.t <= t_split {
            early_sub += nsub;
        }
        if nsub > 1 {
            sub_steps += 1;
            max_sub = max_sub.max(nsub);
        }
        derivative(&sc.model, &mut probe, &state, &mut ws.eval, &mut ws.k[0]);
        let end = probe.ring[(probe.n_calls - 1) % 4].clone();
        let zq = sc.model.n_internal + n_inner;
        let dq = |i: usize| state.z[zq + i] - zprev[zq + i];
        let l = ledger(&sc.model, &state, &ws.eval);
        let mut e_int = 0.0;
        let (mut wb, mut wbe) = (0, 0.0f64);
        for b in 0..nb {
            let e = body_e(&state, b);
            let err = e - eb_prev[b] - dq(2 + nw + b);
            e_int += err;
            cum_b[b] += err;
            if err.abs() > wbe.abs() {
                (wb, wbe) = (b, err);
            }
            eb_prev[b] = e;
        }
        let e_el = (l.elastic_elements - prev.elastic_elements)
            + (l.dissipated_damping - prev.dissipated_damping)
            + dq(0);
        let mut e_wr = 0.0;
        let (mut ww, mut wwe) = (0, 0.0f64);
        for w in 0..nw {
            let e = end.wheels[w].u - s1.wheels[w].u + dq(2 + w);
            e_wr += e;
            cum_w[w] += e;
            if e.abs() > worst_w[w].1.abs() {
                worst_w[w] = (state.t, e);
            }
            if e.abs() > wwe.abs() {
                (ww, wwe) = (w, e);
            }
        }
        let e_x = end.u_x - s1.u_x + dq(1);
        let d_total = l.total() - prev.total();
        cum_total += d_total;
        if cum_total.abs() > max_total.0.abs() {
            max_total = (cum_total, state.t, cum);
        }
        for (c, v) in cum.iter_mut().zip([e_int, e_el, e_wr, e_x]) {
            *c += v;
        }
        if d_total.abs() > thr && listed < 40 {
            listed += 1;
            for (i, n) in sc.model.elements.names.iter().enumerate() {
                if n.starts_with("coupler") {
                    let r = &ws.eval.reports[i];
                    print!(
                        "  [{n}: stroke {:.3} tube {:.3} swing {:.1} deg]",
                        r.deflection.x,
                        r.deflection.y,
                        r.deflection.z.to_degrees()
                    );
                }
            }
            println!();
            let w = &end.wheels[ww];
            println!(
                "* t {:.4} dTot {:+.2e} = integ {:+.2e} ({}) + elem {:+.2e} + wheel {:+.2e} ({}: np {} pen {:.2} mm k {:.1e} gpen {:.2} mm slip {:.3} z {:.3} y {:.3} vz {:+.2}) + other {:+.2e}",
                state.t, d_total, e_int, sc.model.bodies[wb].name, e_el, e_wr, names[ww],
                w.n_patches, w.max_pen * 1e3, w.stiffness, w.ground_pen * 1e3, w.slip, w.z, w.y, w.vz, e_x
            );
        }
        if k % (steps / 6).max(1) == 0 {
            let (p, m) = sc
                .model
                .bodies
                .iter()
                .zip(&state.bodies)
                .enumerate()
                .filter(|(i, _)| *i != sc.obstacle)
                .fold((0.0, 0.0), |(p, m), (_, (b, s))| {
                    (p + b.mass * s.v.x, m + b.mass)
                });
            eprintln!("t {:.3} train speed {:.10}", state.t, p / m);
        }
        if k % (steps / 30).max(1) == 0 {
            checkpoints.push((state.t, cum_total, cum));
        }
        prev = l;
        s1 = end;
        zprev.copy_from_slice(&state.z);
    }
    println!("sub-stepping: {sub_steps} of {steps} steps subdivided ({by_stab} for stability, {by_imp} for an impact), {substeps} sub-steps in all ({early_sub} up to t = {t_split} s), at most {max_sub} per step");
    println!(
        "t      total     integ     elements  wheel     other   (cumulative, fraction of KE0)"
    );
    {
        let (tot, t, c) = max_total;
        let f = |x: f64| x / e0.kinetic;
        println!("largest |total| at t = {t:.4}: {:+.5} = integ {:+.5} elem {:+.5} wheel {:+.5} other {:+.5} (the latter three up to the step before)", f(tot), f(c[0]), f(c[1]), f(c[2]), f(c[3]));
    }
    for (t, tot, c) in &checkpoints {
        let f = |x: f64| x / e0.kinetic;
        println!(
            "{t:.2} {:+.5} {:+.5} {:+.5} {:+.5} {:+.5}",
            f(*tot),
            f(c[0]),
            f(c[1]),
            f(c[2]),
            f(c[3])
        );
    }
    let mut ow: Vec<usize> = (0..nw).collect();
    ow.sort_by(|&a, &b| cum_w[b].abs().total_cmp(&cum_w[a].abs()));
    print!("wheels:");
    for &w in ow.iter().take(5) {
        print!(
            " {} {:+.2e} (worst step {:+.2e} at {:.3});",
            names[w], cum_w[w], worst_w[w].1, worst_w[w].0
        );
    }
    println!();
    let mut ob: Vec<usize> = (0..nb).collect();
    ob.sort_by(|&a, &b| cum_b[b].abs().total_cmp(&cum_b[a].abs()));
    print!("bodies (integrator):");
    for &b in ob.iter().take(5) {
        print!(" {} {:+.2e};", sc.model.bodies[b].name, cum_b[b]);
    }
    println!();
    if let Ok(wn) = std::env::var("DUMP_W") {
        let t0: f64 = std::env::var("DUMP_T0").unwrap().parse().unwrap();
        let t1: f64 = std::env::var("DUMP_T1").unwrap().parse().unwrap();
        let w = names.iter().position(|n| *n == wn).unwrap();
        for st in probe.dump.iter().filter(|(w2, _)| *w2 == w).map(|x| &x.1) {
            if st.t >= t0 && st.t <= t1 {
                print!(
                    "  t {:.5} mingap {:+.2}mm roll {:+.1}mr yaw {:+.1}mr z {:.4} y {:.4} vz {:+.2} P {:+.3e} U {:.3e} gpen {:.2}mm slip {:.3} np {}",
                    st.t, st.min_gap * 1e3, st.roll * 1e3, st.yaw * 1e3, st.z, st.y, st.vz, st.p, st.u,
                    st.ground_pen * 1e3, st.slip, st.n_patches
                );
                for p in st.pat.iter().take(st.n_patches) {
                    print!(
                        " [pen {:.3}mm N {:.3e} s {:.1}mm l {:.1}mm ang {:.1}]",
                        p[0] * 1e3,
                        p[1],
                        p[2] * 1e3,
                        p[3] * 1e3,
                        p[4].to_degrees()
                    );
                }
                println!();
            }
        }
    }
    Ok(())
}
