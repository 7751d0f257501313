//! Cost of one GNC step of the autopilot: EKF predict (0.1 s) + update with
//! all channels (with and without the out-of-sequence history), the EKF
//! fusing a USBL fix 1.0 s late (re-propagation of 10 steps), one GSTA
//! update (implicit solve), and the thrust allocation.
//!
//! Run: `cargo bench -p seaband-autopilot --bench autopilot_step`

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Vector3, Vector4};
use seaband_autopilot::{
    AllocationMode, AllocatorParams, ControlFeedback, ControlReference, Ekf, EkfParams, Gsta,
    GstaParams, HistoryParams, Measurements, ThrustAllocator, ThrusterHealth,
};
use seaband_vehicles::builtin;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = builtin::argus_mini();
    let tau = Vector4::new(60.0, 5.0, 2.0, 1.0);
    let m = Measurements {
        usbl_xy: Some([0.1, -0.1]),
        depth: Some(0.05),
        heading: Some(0.01),
        dvl_uvw: Some([0.2, 0.0, 0.0]),
        gyro_r: Some(0.0),
    };
    let mut no_history = EkfParams::field();
    no_history.history = HistoryParams::disabled();
    let mut ekf = Ekf::new(&model, no_history).unwrap();
    c.bench_function("ekf_predict_0.1s_and_update_all_channels", |b| {
        b.iter(|| {
            ekf.predict(0.1, black_box(&tau)).unwrap();
            black_box(ekf.update(black_box(&m)));
        })
    });
    let mut ekf = Ekf::new(&model, EkfParams::field()).unwrap();
    c.bench_function(
        "ekf_predict_0.1s_and_update_all_channels_with_history",
        |b| {
            b.iter(|| {
                ekf.predict(0.1, black_box(&tau)).unwrap();
                black_box(ekf.update(black_box(&m)));
            })
        },
    );
    // A step plus a USBL fix taken 1.0 s ago (10 steps replayed), every step.
    let mut ekf = Ekf::new(&model, EkfParams::field()).unwrap();
    let current = Measurements { usbl_xy: None, ..m };
    let fix = Measurements {
        usbl_xy: m.usbl_xy,
        ..Measurements::default()
    };
    for _ in 0..30 {
        ekf.predict(0.1, &tau).unwrap();
        ekf.update(&current);
    }
    c.bench_function("ekf_step_and_usbl_fix_1.0s_late", |b| {
        b.iter(|| {
            ekf.predict(0.1, black_box(&tau)).unwrap();
            ekf.update(black_box(&current));
            let t = ekf.time_s() - 1.0;
            black_box(ekf.update_at(t, black_box(&fix)));
        })
    });
    let mut gsta = Gsta::new(GstaParams::simulation(), &model).unwrap();
    let fb = ControlFeedback::from_state(
        &Vector4::new(0.0, 0.0, 2.0, 0.3),
        &Vector4::new(0.2, 0.01, 0.0, 0.01),
        &Vector4::zeros(),
    );
    let r = ControlReference::constant(Vector3::new(0.25, 0.0, 0.0), 0.5);
    c.bench_function("gsta_update", |b| {
        b.iter(|| {
            black_box(
                gsta.update(1.0 / 30.0, black_box(&fb), black_box(&r))
                    .unwrap(),
            )
        })
    });
    // Allocation on the Argus Mini: inside the envelope, and saturating on
    // every axis (the active set has to work), healthy and with thruster 0 dead.
    let mut alloc = ThrustAllocator::new(&model, AllocatorParams::default()).unwrap();
    let mut out = alloc.allocate(&tau);
    let saturating = Vector4::new(400.0, -150.0, 250.0, 60.0);
    c.bench_function("thrust_allocation_inside", |b| {
        b.iter(|| alloc.allocate_into(black_box(&tau), &mut out))
    });
    c.bench_function("thrust_allocation_saturating", |b| {
        b.iter(|| alloc.allocate_into(black_box(&saturating), &mut out))
    });
    alloc.set_health(0, ThrusterHealth::Dead).unwrap();
    c.bench_function("thrust_allocation_one_dead_saturating", |b| {
        b.iter(|| alloc.allocate_into(black_box(&saturating), &mut out))
    });
    c.bench_function("thrust_allocation_set_health_envelope", |b| {
        b.iter(|| {
            alloc
                .set_health(black_box(1), ThrusterHealth::Degraded { fraction: 0.5 })
                .unwrap()
        })
    });
    alloc.set_mode(AllocationMode::PseudoInverse);
    c.bench_function("thrust_allocation_pseudo_inverse_clip", |b| {
        b.iter(|| alloc.allocate_into(black_box(&saturating), &mut out))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
