//! `derail equilibrium`: settle a vehicle (or train) under gravity on the test
//! support and print wheel loads, suspension deflections and body heights.

use crate::analysis::equilibrium;
use crate::dynamics::step_size;
use crate::dynamics::{ExternalForces, Method};
use crate::model::compile::load_model;
use crate::model::Model;
use crate::state::State;
use crate::support::TestSupport;
use serde_json::json;
use std::path::PathBuf;

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Vehicle file (vehicles/*.toml) or consist file.
    #[arg(long)]
    pub vehicle: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Load a model and settle it on the default test support.
pub fn settle(path: &std::path::Path) -> anyhow::Result<(Model, TestSupport, State)> {
    let model = load_model(path)?;
    let mut support = TestSupport::default_for(&model);
    let eq = equilibrium(&model, &mut support, &State::nominal(&model))?;
    Ok((model, support, eq.state))
}

/// Run the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (model, mut sup, state) = settle(&args.vehicle)?;
    // Evaluate at the settled state so reports and support forces belong to it.
    let mut ws = crate::state::Workspace::new(&model);
    let mut rate = crate::state::Rate::zeros(&model);
    crate::dynamics::forward::derivative(&model, &mut sup, &state, &mut ws.eval, &mut rate);
    let rule = step_size::for_model(&model, &sup.couplings(&model), Method::Rk4);
    let names = &model.elements.names;
    let deflections: Vec<_> = names
        .iter()
        .zip(&ws.eval.reports)
        .filter(|(n, _)| n.contains(".primary.") || n.contains(".secondary."))
        .filter(|(n, _)| !n.ends_with("bump_stop"))
        .map(|(n, r)| (n.clone(), r.deflection))
        .collect();
    let cars: Vec<_> = model
        .vehicles
        .iter()
        .enumerate()
        .map(|(vi, v)| {
            let loads = sup.wheel_loads(vi);
            json!({
                "name": v.name,
                "wheel_loads_n": loads,
                "carbody_z_m": state.bodies[v.carbody].r.z,
            })
        })
        .collect();
    if args.json {
        let loads = sup.wheel_loads(0);
        let out = json!({
            "total_mass_kg": model.total_mass(),
            "wheel_loads_n": loads,
            "carbody_z_m": state.bodies[model.vehicles[0].carbody].r.z,
            "cars": cars,
            "body_z_m": model.bodies.iter().zip(&state.bodies).map(|(b, s)| (b.name.clone(), s.r.z)).collect::<std::collections::BTreeMap<_, _>>(),
            "suspension_deflection_m": deflections.iter().map(|(n, d)| (n.clone(), [d.x, d.y, d.z])).collect::<std::collections::BTreeMap<_, _>>(),
            "step": {"dt_s": rule.dt, "dt_stable_s": rule.dt_stable, "limiting_element": rule.limiting_element, "method": "rk4"},
        });
        outln!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    outln!(
        "static equilibrium of {}  (total mass {:.1} kg, weight {:.1} N)",
        args.vehicle.display(),
        model.total_mass(),
        model.total_mass() * crate::units::G
    );
    for (vi, v) in model.vehicles.iter().enumerate() {
        outln!("\n{}: wheel loads, N (left, right)", v.name);
        for (i, [l, r]) in sup.wheel_loads(vi).iter().enumerate() {
            outln!("  ws{}  {:>10.1}  {:>10.1}", i + 1, l, r);
        }
        outln!("  car body CG height {:.4} m", state.bodies[v.carbody].r.z);
    }
    outln!("\nbody heights (CG above rail top), m");
    for (b, s) in model.bodies.iter().zip(&state.bodies) {
        outln!("  {:<16} {:.5}", b.name, s.r.z);
    }
    outln!("\nsuspension deflections from the levelled/free position (x, y, z), mm");
    for (n, d) in &deflections {
        outln!(
            "  {:<36} {:>8.3} {:>8.3} {:>8.3}",
            n,
            d.x * 1e3,
            d.y * 1e3,
            d.z * 1e3
        );
    }
    outln!(
        "\nexplicit step rule (RK4): |λ|max = {:.0} 1/s set by {}; stable below {:.2e} s; default step {:.1e} s",
        rule.lambda_max, rule.limiting_element, rule.dt_stable, rule.dt
    );
    Ok(())
}
