//! Benchmarks (goals in the README's performance section):
//! - the impact phase of the two-car oblique offset example, 50 nodes per vehicle, dt = 5 ms;
//! - the same impact with tyres and the run-out to rest;
//! - one impulse–momentum solve.

use criterion::{Criterion, criterion_group, criterion_main};
use recontour_engine::{NoObserver, RunOptions, simulate};

/// The allocator of the product's binaries (see the workspace's `mimalloc` dependency), so that
/// the figures are theirs.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn oblique(road_friction: f64) -> recontour_engine::Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenarios/oblique-offset.json");
    let text = std::fs::read_to_string(path).expect("example scenario");
    let mut s = recontour_engine::json::parse_scenario(&text).expect("valid scenario");
    let sol = s.solver.get_or_insert_with(Default::default);
    sol.time_step_ms = Some(5.0);
    sol.nodes_per_vehicle = Some(50);
    s.environment.road_friction = road_friction;
    s
}

fn impact(c: &mut Criterion) {
    let s = oblique(0.0);
    c.bench_function("oblique offset impact, 50 nodes, dt 5 ms", |b| {
        b.iter(|| simulate(std::hint::black_box(&s), &RunOptions::default(), &mut NoObserver).expect("runs"))
    });
    let s = oblique(0.8);
    c.bench_function("oblique offset impact and run-out to rest, dt 5 ms", |b| {
        b.iter(|| simulate(std::hint::black_box(&s), &RunOptions::default(), &mut NoObserver).expect("runs"))
    });
}

fn impulse(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/impulse/oblique-offset.json");
    let input: recontour_engine::impulse::ImpulseInput =
        recontour_engine::json::parse(&std::fs::read_to_string(path).expect("example")).expect("valid");
    c.bench_function("impulse-momentum solve", |b| {
        b.iter(|| recontour_engine::impulse::solve(std::hint::black_box(&input)).expect("solves"))
    });
}

criterion_group!(benches, impact, impulse);
criterion_main!(benches);
