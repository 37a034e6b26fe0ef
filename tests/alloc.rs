//! The loop allocates nothing per step: a counting global allocator measures a run of N steps and
//! of 3N steps of the same scenario; their counts must be equal (whatever the loop, the plant and
//! the controller allocate happens once, at the start). Allocations are counted per thread, so
//! that tests running in parallel do not see each other's.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

use loopsim::plant::PlantKind;
use loopsim::runner::build_plant;
use loopsim::scenario::Scenario;
use loopsim::sim::{run_loop_into, Divergence, Sample, SampleSink};

struct Counting;

thread_local! {
    /// Allocations made by this thread (a const-initialised cell: reading it allocates nothing).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: during thread teardown the cell may already be gone.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

fn allocated() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A sink that keeps nothing (the recording's cost is not the loop's).
struct Discard(usize);

impl SampleSink for Discard {
    fn wants_poses(&self) -> bool {
        false
    }
    fn sample(&mut self, _: &Sample<'_>) {
        self.0 += 1;
    }
    fn finish(&mut self, _: usize, _: Option<Divergence>) {}
}

/// Allocations of a run of `steps` steps of the bundled scenario `file` on `plant`, every step
/// recorded (into a sink that keeps nothing).
fn allocations(file: &str, plant: PlantKind, steps: usize) -> usize {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
    let scenario = Scenario::load(&path).unwrap();
    let setup = scenario.build().unwrap();
    let mut opts = setup.loop_options(&scenario.file);
    opts.steps = steps;
    opts.record_every = 1;
    let mut p = build_plant(plant, &setup, &scenario.file.physics_settings()).unwrap();
    let mut c = setup.controller.clone_box();
    let mut sink = Discard(0);
    let before = allocated();
    run_loop_into(p.as_mut(), c.as_mut(), &opts, None, None, &mut sink);
    let after = allocated();
    assert_eq!(sink.0, steps + 1);
    after - before
}

/// Allocations per step beyond the first N steps.
fn per_step(file: &str, plant: PlantKind) -> f64 {
    let (n, m) = (500, 1500);
    let a = allocations(file, plant, n);
    let b = allocations(file, plant, m);
    (b as f64 - a as f64) / (m - n) as f64
}

/// The cart-pendulum on its analytic twin under LQR (continuous and sampled designs), a fixed
/// state feedback, PDC (the paper's gains and loopsim's own) and a constant input, every step
/// recorded: no allocation per step.
#[test]
fn the_analytic_cart_loops_allocate_nothing_per_step() {
    for file in [
        "cart_pendulum_lqr.toml",
        "cart_pendulum_lqr_sampled.toml",
        "cart_pendulum_state_feedback.toml",
        "cart_pendulum_pdc_own.toml",
        "cart_pendulum_pdc_paper.toml",
        "cart_pendulum_release.toml",
    ] {
        let file = format!("scenarios/{file}");
        assert_eq!(per_step(&file, PlantKind::Analytic), 0.0, "{file}");
    }
}

/// The generic twin of a 16-body tree (beyond the eight bodies its per-body arrays hold on the
/// stack): its work arrays are kept between steps, so no step allocates.
#[test]
fn the_generic_twin_of_a_large_tree_allocates_nothing_per_step() {
    let file = "tests/scenarios/tree_16_release.toml";
    assert_eq!(per_step(file, PlantKind::Analytic), 0.0);
}
