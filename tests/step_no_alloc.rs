//! No heap allocation in the world step after the first steps of a run.
//!
//! A counting global allocator (this test binary only) counts, per thread,
//! the allocations (`alloc`, `alloc_zeroed`, `realloc`) made while a closure
//! runs. For each shipped vehicle the model is prepared as `emvib run` does
//! (static equilibrium where the scenario asks for it), stepped through a
//! warm-up, and then 1000 steps are counted in two parts:
//!
//! - **our layers**: [`World::step_before_physics`] (controllers such as the
//!   driver, element internal states such as the drives and air gaps,
//!   element forces, applying them) and [`World::step_after_physics`] (road,
//!   excitation, state view): asserted to be zero;
//! - **rapier's step** (`world.phys.step()`, the multibody solver and the
//!   impulse-joint loop closures): counted, printed and asserted to be zero.
//!
//! `EMVIB_ALLOC_TRACE=N` prints backtraces of the first N counted
//! allocations (for finding them).
//!
//! `--nocapture` prints the counts. rapier's step allocates nothing per
//! step with the vendored patch (vendor/README.md: in-place LU factors,
//! generalized-force and solver buffers kept, the stage cursors reset in
//! place, forces set outside the modified-body set); the published 0.36.1
//! allocated 8 to 108 times per step on these vehicles and our force
//! application 1 to 5 times (the modified-body list's regrowth).

use emvib::world::World;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

mod common;

struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
    static IN_TRACE: Cell<bool> = const { Cell::new(false) };
}

/// Backtraces still to print (`EMVIB_ALLOC_TRACE`).
static TRACE: AtomicU64 = AtomicU64::new(0);

fn note() {
    // `try_with`: thread-local storage may be gone while a thread exits.
    let on = ON.try_with(|c| c.get()).unwrap_or(false);
    if !on {
        return;
    }
    let _ = COUNT.try_with(|c| c.set(c.get() + 1));
    if TRACE.load(Ordering::Relaxed) > 0 && !IN_TRACE.try_with(|c| c.replace(true)).unwrap_or(true)
    {
        let _ = ON.try_with(|c| c.set(false));
        eprintln!(
            "counted allocation:\n{}",
            std::backtrace::Backtrace::force_capture()
        );
        TRACE.fetch_sub(1, Ordering::Relaxed);
        let _ = ON.try_with(|c| c.set(true));
        let _ = IN_TRACE.try_with(|c| c.set(false));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Runs `f` and returns its result and the allocations it made on this thread.
fn counted<R>(f: impl FnOnce() -> R) -> (R, u64) {
    COUNT.with(|c| c.set(0));
    ON.with(|c| c.set(true));
    let r = f();
    ON.with(|c| c.set(false));
    (r, COUNT.with(|c| c.get()))
}

#[test]
fn the_counter_sees_allocations() {
    let (v, n) = counted(|| vec![1.0f64; 100]);
    assert_eq!(v.len(), 100);
    assert!(n >= 1, "a Vec must count");
    let (_, n) = counted(|| {
        let mut s = String::new();
        for k in 0..100 {
            s.push_str(&k.to_string());
        }
        s.len()
    });
    assert!(n >= 100);
    let (x, n) = counted(|| (0..100).map(|k| k as f64).sum::<f64>());
    assert_eq!(x, 4950.0);
    assert_eq!(n, 0);
}

struct Counts {
    ours: u64,
    rapier: u64,
}

/// Prepares `file` as a run would, steps `warmup` steps, then counts `steps`.
fn count_steps(file: &str, sets: &[&str], warmup: usize, steps: usize) -> Counts {
    if let Some(n) = std::env::var_os("EMVIB_ALLOC_TRACE") {
        let n = n.to_str().and_then(|s| s.parse().ok()).unwrap_or(1);
        TRACE.store(n, Ordering::Relaxed);
    }
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let model = Arc::new(emvib::model::load(Path::new(&common::repo(file)), &sets).unwrap());
    let eq = model.desc.scenario.equilibrium;
    let (mut w, _, _): (World, _, _) = emvib::sim::prepare(model, eq).unwrap();
    for _ in 0..warmup {
        w.step().unwrap();
    }
    let (mut ours, mut rapier) = (0, 0);
    for _ in 0..steps {
        let (r, n) = counted(|| w.step_before_physics());
        r.unwrap();
        ours += n;
        let ((), n) = counted(|| w.phys.step());
        rapier += n;
        let (r, n) = counted(|| w.step_after_physics());
        r.unwrap();
        ours += n;
    }
    assert!(w.time().is_finite());
    println!(
        "{file}: {steps} steps after {warmup}: our layers {ours} allocations, rapier's step {rapier}"
    );
    Counts { ours, rapier }
}

fn check(file: &str, sets: &[&str]) {
    let c = count_steps(file, sets, 200, 1000);
    assert_eq!(
        c.ours, 0,
        "{file}: allocations in the element/drive/driver layers"
    );
    assert_eq!(c.rapier, 0, "{file}: allocations in rapier's step");
}

/// One test per shipped vehicle.
macro_rules! vehicle_tests {
    ($($name:ident: $file:literal,)*) => {$(
        #[test]
        fn $name() {
            check($file, &[]);
        }
    )*};
}

vehicle_tests! {
    quarter_car_steps_without_allocating: "models/quarter_car.toml",
    coupled_four_hub_ev_steps_without_allocating: "models/four_hub_ev_stiff_bearing.toml",
    ideal_four_hub_ev_steps_without_allocating: "models/four_hub_ev_ideal.toml",
    paper_four_hub_ev_steps_without_allocating: "models/four_hub_ev.toml",
    six_by_six_steps_without_allocating: "models/six_by_six.toml",
    six_by_six_on_the_c30_road_steps_without_allocating: "models/six_by_six_road_c30.toml",
    six_by_six_maximal_steps_without_allocating: "models/six_by_six_maximal.toml",
    metro_car_steps_without_allocating: "models/metro_car.toml",
}
