//! Runs the benchmark scenarios once each, for profilers that count instructions (callgrind):
//! `cargo run --release -p recontour-engine --example profile_impact -- [impact|runout] [reps]`.
//! Prints the result's diagnostics and the quantities the physics is checked by.

use recontour_engine::{NoObserver, RunOptions, simulate};

/// The allocator of the product's binaries (see the workspace's `mimalloc` dependency), so that
/// the instruction counts are theirs: with glibc's malloc the run-out here counted 2.4 % more
/// (allocating and freeing 3.6 % of it).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("impact");
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenarios/oblique-offset.json");
    let text = std::fs::read_to_string(path).expect("example scenario");
    let mut s = recontour_engine::json::parse_scenario(&text).expect("valid scenario");
    let sol = s.solver.get_or_insert_with(Default::default);
    sol.time_step_ms = Some(5.0);
    sol.nodes_per_vehicle = Some(50);
    s.environment.road_friction = if which == "runout" { 0.8 } else { 0.0 };
    let mut last = None;
    for _ in 0..reps {
        last = Some(simulate(&s, &RunOptions::default(), &mut NoObserver).expect("runs"));
    }
    let r = last.expect("at least one run");
    println!("{}", serde_json::to_string_pretty(&r.diagnostics).expect("json"));
    // The whole result to the bit: floats print in their shortest round-trip form.
    let all = serde_json::to_value(&r).expect("json");
    println!("result sha256 {}", recontour_engine::sim::canonical_sha256(&all));
    for v in &r.vehicles {
        println!(
            "{}: dv {:.6} km/h vf {:.6} km/h Ed {:.6} kJ rest {:?}",
            v.id,
            v.delta_v_kmh,
            v.vf_kmh,
            v.deformation_energy_j / 1000.0,
            v.rest.as_ref().map(|x| (x.x_m, x.y_m, x.heading_deg, x.t_s))
        );
    }
}
