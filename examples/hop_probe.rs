//! Hop probe (diagnostic): one full-length collision run, printing every 50 ms
//! the wheel-steps off the rails in that window, the largest vertical kinetic
//! energy of the wheelsets relative to their bogie frames, the largest wheel
//! lift and lateral displacement, the obstacle's place and speed relative to
//! the head car, whether it touches and the interface force, and the reach of
//! the head car's contact samples against the obstacle box's track extents
//! (what the early-stop rule's `clearance` compares).
//!
//! `cargo run --release --example hop_probe -- SCENARIO ANGLE SPEED [KEY=VALUE…]`

use derail::collision::forces::CollisionForces;
use derail::collision::run::{run, Observer, RunOptions};
use derail::collision::Scenario;
use derail::criteria::{Monitor, WheelSample};
use derail::state::{State, Workspace};
use std::path::Path;

struct Probe {
    next: f64,
    out_steps: usize,
    steps: usize,
    max_e: f64,
}

impl Observer for Probe {
    fn sample(
        &mut self,
        sc: &Scenario,
        state: &State,
        _: &Workspace,
        forces: &CollisionForces,
        wheels: &[WheelSample],
        _: &Monitor,
        _: bool,
    ) -> derail::Result<()> {
        self.steps += 1;
        let off = wheels.iter().filter(|w| !w.rail_contact).count();
        self.out_steps += off;
        let mut e = 0.0;
        for (i, b) in sc.model.bodies.iter().enumerate() {
            if b.name.contains(".ws") {
                let frame = b
                    .name
                    .replace(".ws1", ".bogie1")
                    .replace(".ws2", ".bogie1")
                    .replace(".ws3", ".bogie2")
                    .replace(".ws4", ".bogie2");
                let j = sc
                    .model
                    .bodies
                    .iter()
                    .position(|c| c.name == frame)
                    .unwrap();
                let dv = state.bodies[i].v.z - state.bodies[j].v.z;
                e += 0.5 * b.mass * dv * dv;
            }
        }
        self.max_e = self.max_e.max(e);
        if state.t + 1e-9 >= self.next {
            let lift = wheels.iter().map(|w| w.lift.abs()).fold(0.0, f64::max);
            let lat = wheels.iter().map(|w| w.lateral.abs()).fold(0.0, f64::max);
            let ob = &state.bodies[sc.obstacle];
            let head = &state.bodies[sc.head];
            let reach = derail::collision::clearance::SampleBounds::of(&sc.nose).reach(head, 0.0);
            let e = derail::collision::clearance::track_half_extents(
                ob.q.to_rotation_matrix().matrix(),
                &sc.obstacle_box.half,
            );
            println!(
                "   reach rear {:.2} y {:.2}..{:.2}; box x {:.2}..{:.2} y {:.2}..{:.2}",
                reach.rear_x - head.r.x,
                reach.min_y,
                reach.max_y,
                ob.r.x - e.x - head.r.x,
                ob.r.x + e.x - head.r.x,
                ob.r.y - e.y,
                ob.r.y + e.y
            );
            println!(
                "{:.3} off {:4} E {:8.1} J lift {:7.3} lat {:6.2} mm | ob dx {:6.2} y {:5.2} dvx {:6.2} vy {:5.2} touch {} F {:8.0}",
                state.t, self.out_steps, self.max_e, lift * 1e3, lat * 1e3,
                ob.r.x - head.r.x, ob.r.y, ob.v.x - head.v.x, ob.v.y,
                forces.interface.touching() as u8, forces.interface.force_on_train.norm()
            );
            self.next += 0.05;
            self.out_steps = 0;
            self.max_e = 0.0;
        }
        Ok(())
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let sets: Vec<String> = a[4..].to_vec();
    let sc = Scenario::load_with_sets(Path::new(&a[1]), &sets).unwrap();
    let opts = RunOptions {
        angle_deg: a[2].parse().unwrap(),
        speed_kmh: a[3].parse().unwrap(),
        duration_s: None,
        early_stop: false,
    };
    let mut p = Probe {
        next: 0.0,
        out_steps: 0,
        steps: 0,
        max_e: 0.0,
    };
    let s = run(&sc, &opts, &mut p).unwrap();
    println!("derailed {:?}", s.derailed);
}
