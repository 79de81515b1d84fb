//! `step` allocates nothing: a counting global allocator around many filter steps.
//!
//! One test in this binary only, so no other test allocates concurrently.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] fns

mod common;

use dekf_core::filter::{Coupling, StepLinearization, VehicleEstimator, VehicleSettings};
use dekf_core::vehicle::{FourDof, Inertial, Load};
use nalgebra::SVector;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

struct Counting;
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn dual_ekf_step_does_not_allocate() {
    let truth = Load::<f64>::load1().apply(&Inertial::unladen());
    let data = common::dlc_4dof(&truth, 80.0 / 3.6, 0.045, 1);
    let inputs: Vec<(f64, SVector<f64, 5>, SVector<f64, 4>)> =
        data.iter().map(|d| (d.dt, SVector::from(d.u), SVector::from(d.z))).collect();
    for (coupling, lin) in [
        (Coupling::ParallelAxis, StepLinearization::Separate),
        (Coupling::Independent, StepLinearization::Separate),
        (Coupling::ParallelAxis, StepLinearization::Shared),
    ] {
        let mut s = VehicleSettings::thesis_van();
        s.coupling = coupling;
        s.linearization = lin;
        let mut f = VehicleEstimator::new(FourDof::thesis_van(), &s, data[0].x[0]).unwrap();
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        let mut nis = 0.0;
        for (dt, u, z) in &inputs {
            let rep = f.step(*dt, u, z).unwrap();
            nis += rep.nis;
        }
        // Error paths too: a rejected input returns an error value without allocating.
        let bad = SVector::from([f64::NAN, 0.0, 0.0, 0.0, 0.0]);
        assert!(f.step(0.01, &bad, &inputs[0].2).is_err());
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert_eq!(
            after - before,
            0,
            "{coupling:?}: {} allocations in {} steps",
            after - before,
            inputs.len()
        );
        assert!(nis.is_finite() && f.steps() == inputs.len() as u64);
    }
}
