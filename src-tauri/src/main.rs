// No console window on Windows release builds.
#![cfg_attr(not(debug_assertions), windows_subsystem = "windows")]

/// mimalloc instead of the system's malloc for the Rust side, as in the `recontour` CLI (see the
/// workspace's `mimalloc` dependency).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    recontour_desktop::run();
}
