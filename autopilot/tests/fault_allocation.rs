//! Fault-tolerant allocation (issue 16 §2) against a brute-force optimum:
//! every single-thruster loss on the Argus Mini (App. A) and the BlueROV2,
//! for demands inside and outside the remaining envelope.
//!
//! The brute force knows nothing of the active-set solver: it minimises the
//! weighted τ error `‖W(B f − τ_d)‖` (the allocator's `weighted_error`, the
//! objective's definition) over the box of the working thrusters' forces by
//! random sampling (20 000 uniform points plus every vertex of the box),
//! then a compass search (coordinate pattern search with bound handling,
//! step halving down to 1e-9 of the range) from the best three samples. For
//! a convex objective on a box, compass search converges to the optimum
//! (Lewis & Torczon 1999), so the brute force is an upper bound on the
//! optimum that is tight up to its own convergence.
//!
//! Tolerance: the solver's weighted error may exceed the brute force's by at
//! most `1e-6` (units: the normalised error of the module docs, about
//! 1 µN of thruster force); run with `--nocapture` for the gaps.

use nalgebra::Vector4;
use seaband_autopilot::{
    AllocationMode, AllocatorParams, SpeedEnvelope, ThrustAllocator, ThrusterHealth,
    axis_force_limits, steady_speed,
};
use seaband_vehicles::{Allocator, VehicleModel, builtin};

const TOL: f64 = 1e-6;

/// xorshift64*: a deterministic generator for the test (no dependency).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Ranges `[lo, hi]` of every thruster of `model` under `health`.
fn ranges(model: &VehicleModel, health: &[ThrusterHealth]) -> Vec<(f64, f64)> {
    model
        .thrusters
        .iter()
        .zip(health)
        .map(|(t, h)| h.force_range(t.f_min, t.f_max))
        .collect()
}

/// Brute-force minimum of the weighted τ error over the box (module docs).
fn brute_force(
    alloc: &ThrustAllocator,
    box_: &[(f64, f64)],
    tau_d: &Vector4<f64>,
    seed: u64,
) -> (f64, Vec<f64>) {
    let m = box_.len();
    let err = |f: &[f64]| alloc.weighted_error(&alloc.generalized_force(f), tau_d);
    let free: Vec<usize> = (0..m).filter(|&j| box_[j].0 < box_[j].1).collect();
    let mut rng = Rng(seed | 1);
    let mut pool: Vec<(f64, Vec<f64>)> = Vec::new();
    let push = |f: Vec<f64>, pool: &mut Vec<(f64, Vec<f64>)>| {
        let e = err(&f);
        pool.push((e, f));
        if pool.len() > 64 {
            pool.sort_by(|a, b| a.0.total_cmp(&b.0));
            pool.truncate(3);
        }
    };
    let base: Vec<f64> = box_.iter().map(|&(lo, _)| lo).collect();
    for mask in 0..(1u32 << free.len()) {
        let mut f = base.clone();
        for (bit, &j) in free.iter().enumerate() {
            f[j] = if mask & (1 << bit) != 0 {
                box_[j].1
            } else {
                box_[j].0
            };
        }
        push(f, &mut pool);
    }
    for _ in 0..20_000 {
        let mut f = base.clone();
        for &j in &free {
            f[j] = box_[j].0 + rng.uniform() * (box_[j].1 - box_[j].0);
        }
        push(f, &mut pool);
    }
    pool.sort_by(|a, b| a.0.total_cmp(&b.0));
    pool.truncate(3);
    let mut best = (f64::INFINITY, Vec::new());
    for (e0, f0) in pool {
        let (mut e, mut f) = (e0, f0);
        let mut step: Vec<f64> = box_.iter().map(|&(lo, hi)| 0.25 * (hi - lo)).collect();
        let mut evals = 0;
        while free
            .iter()
            .any(|&j| step[j] > 1e-9 * (box_[j].1 - box_[j].0))
            && evals < 400_000
        {
            let mut improved = false;
            for &j in &free {
                for dir in [1.0, -1.0] {
                    let mut g = f.clone();
                    g[j] = (f[j] + dir * step[j]).clamp(box_[j].0, box_[j].1);
                    let eg = err(&g);
                    evals += 1;
                    if eg < e {
                        e = eg;
                        f = g;
                        improved = true;
                    }
                }
            }
            if !improved {
                for s in &mut step {
                    *s *= 0.5;
                }
            }
        }
        if e < best.0 {
            best = (e, f);
        }
    }
    best
}

/// Demands scaled by the healthy vehicle's per-axis capacity `c`: inside,
/// at and beyond what one loss leaves.
fn demands(model: &VehicleModel) -> Vec<Vector4<f64>> {
    let c = axis_force_limits(model).unwrap();
    [
        [0.0, 0.0, 0.0, 0.0],
        [0.3, 0.0, 0.0, 0.0],
        [1.5, 0.0, 0.0, 0.0],
        [-1.2, 0.0, 0.0, 0.0],
        [0.0, 0.5, 0.0, 0.0],
        [0.0, 0.0, 1.3, 0.0],
        [0.0, 0.0, -1.3, 0.0],
        [0.0, 0.0, 0.0, 0.8],
        [0.5, 0.3, 0.2, 0.3],
        [1.0, -0.8, 0.9, 0.7],
        [-0.6, 1.1, -0.4, -1.0],
    ]
    .iter()
    .map(|k| Vector4::from_fn(|i, _| k[i] * c[i]))
    .collect()
}

#[test]
fn every_single_thruster_loss_gives_the_best_achievable_tau() {
    let mut worst_gap = f64::NEG_INFINITY;
    let mut cases = 0;
    for model in [builtin::argus_mini(), builtin::bluerov2()] {
        for dead in 0..model.thrusters.len() {
            let mut alloc = ThrustAllocator::new(&model, AllocatorParams::default()).unwrap();
            alloc.set_health(dead, ThrusterHealth::Dead).unwrap();
            let box_ = ranges(&model, alloc.health());
            for (k, tau_d) in demands(&model).iter().enumerate() {
                let a = alloc.allocate(tau_d);
                assert!(a.converged, "{} dead {dead} demand {k}", model.name);
                assert_eq!(a.produced[dead], 0.0);
                for (j, &(lo, hi)) in box_.iter().enumerate() {
                    assert!(a.forces[j] >= lo && a.forces[j] <= hi);
                }
                let ours = alloc.weighted_error(&a.tau, tau_d);
                let (brute, _) = brute_force(&alloc, &box_, tau_d, 0x9e37 + 31 * k as u64);
                let gap = ours - brute;
                worst_gap = worst_gap.max(gap);
                cases += 1;
                assert!(
                    gap <= TOL * (1.0 + brute),
                    "{} thruster {dead} dead, demand {k} {:?}: solver error {ours:.9}, \
                     brute force {brute:.9}",
                    model.name,
                    tau_d.as_slice()
                );
            }
        }
    }
    println!(
        "{cases} cases; largest (solver − brute force) weighted error: {worst_gap:.3e} \
         (negative: the solver is better than the brute force)"
    );
}

/// A demand the remaining thrusters can produce exactly: a fifth of the
/// post-loss envelope on every axis (the fractions add up to 0.8 < 1, so the
/// demand lies in the convex hull of the eight pure-axis extremes, inside the
/// convex achievable set).
fn inside_demand(env: &seaband_autopilot::TauEnvelope) -> Vector4<f64> {
    let lim = env.symmetric_limit();
    Vector4::new(0.2 * lim[0], -0.2 * lim[1], 0.2 * lim[2], 0.2 * lim[3])
}

#[test]
fn without_fault_tolerance_a_dead_thruster_gives_a_measurably_worse_tau() {
    for model in [builtin::argus_mini(), builtin::bluerov2()] {
        for dead in 0..model.thrusters.len() {
            let mut ft = ThrustAllocator::new(&model, AllocatorParams::default()).unwrap();
            ft.set_health(dead, ThrusterHealth::Dead).unwrap();
            let tau_d = inside_demand(ft.envelope());
            let mut off = ft.clone();
            off.set_mode(AllocationMode::PseudoInverse);
            let a_ft = ft.allocate(&tau_d);
            let a_off = off.allocate(&tau_d);
            let e_ft = (a_ft.tau - tau_d).norm();
            let e_off = (a_off.tau - tau_d).norm();
            println!(
                "{} thruster {dead} dead, τ_d {:?}: |τ − τ_d| fault-tolerant {e_ft:.2e}, \
                 off {e_off:.2} (N, N·m)",
                model.name,
                tau_d.map(|x| (x * 10.0).round() / 10.0).as_slice()
            );
            // The demand is inside the remaining envelope: FT meets it.
            assert!(e_ft < 1e-4 * tau_d.norm(), "{e_ft}");
            // Off: the dead thruster's share is simply missing.
            assert!(e_off > 0.05 * tau_d.norm(), "{e_off}");
            assert!(
                off.weighted_error(&a_off.tau, &tau_d)
                    > 100.0 * ft.weighted_error(&a_ft.tau, &tau_d)
            );
        }
    }
}

#[test]
fn healthy_and_unsaturated_is_the_pseudo_inverse_of_app_a() {
    for model in [builtin::argus_mini(), builtin::bluerov2()] {
        let c = axis_force_limits(&model).unwrap();
        let ft = ThrustAllocator::new(&model, AllocatorParams::default()).unwrap();
        let pinv = Allocator::new(&model).unwrap();
        for k in [
            [0.3, 0.2, -0.1, 0.2],
            [-0.5, 0.1, 0.4, -0.3],
            [0.0, 0.0, 0.0, 0.0],
        ] {
            let tau = Vector4::from_fn(|i, _| k[i] * c[i]);
            let a = ft.allocate(&tau);
            let f = pinv.allocate(&tau);
            let scale = 1.0 + f.amax();
            assert!(
                (&a.forces - &f).amax() < 1e-6 * scale,
                "{}: {} vs {}",
                model.name,
                a.forces,
                f
            );
            assert!((a.tau - tau).amax() < 1e-6 * (1.0 + tau.amax()));
            assert!(a.at_limit.iter().all(|&l| !l));
        }
    }
}

#[test]
fn a_stuck_thruster_is_compensated_only_with_fault_tolerance() {
    // Every thruster in turn stuck at +50 % of f_max (issue 16 §3), a demand
    // inside what is left.
    for model in [builtin::argus_mini(), builtin::bluerov2()] {
        for j in 0..model.thrusters.len() {
            let stuck = 0.5 * model.thrusters[j].f_max;
            let mut ft = ThrustAllocator::new(&model, AllocatorParams::default()).unwrap();
            ft.set_health(j, ThrusterHealth::Stuck { force_n: stuck })
                .unwrap();
            let env = *ft.envelope();
            let box_ = ranges(&model, ft.health());
            // The Argus Mini's thrusters 0 and 3 have the long yaw arms
            // (0.293 and −0.329 m): stuck at +50 % (58.75 N), the other two
            // horizontal thrusters cannot cancel their sway and yaw, so the
            // vehicle cannot hold still. Then the solver still gives the best
            // τ it can (checked against the brute force).
            let argus_long_arm = model.name == "argus_mini" && (j == 0 || j == 3);
            assert_eq!(
                env.hover_feasible, !argus_long_arm,
                "{} thruster {j}",
                model.name
            );
            if argus_long_arm {
                let a = ft.allocate(&Vector4::zeros());
                let (brute, _) = brute_force(&ft, &box_, &Vector4::zeros(), 5);
                let ours = ft.weighted_error(&a.tau, &Vector4::zeros());
                assert!(brute > 1e-3 && ours <= brute + TOL, "{ours} vs {brute}");
                assert!(!env.axis_feasible[2] && env.axis_feasible[0]);
                println!(
                    "{} thruster {j} stuck at {stuck} N: cannot hold still; least residual \
                     τ {:?}; pure surge only in [{:.1}, {:.1}] N",
                    model.name,
                    a.tau.map(|x| (x * 100.0).round() / 100.0).as_slice(),
                    env.min[0],
                    env.max[0]
                );
                continue;
            }
            // The envelope need not be centred on zero any more; a fifth of
            // the smaller side of each axis stays inside.
            let tau_d = inside_demand(&env);
            let a = ft.allocate(&tau_d);
            assert_eq!(a.produced[j], stuck);
            let e_ft = (a.tau - tau_d).norm();
            let mut off = ft.clone();
            off.set_mode(AllocationMode::PseudoInverse);
            let b = off.allocate(&tau_d);
            assert_eq!(b.produced[j], stuck);
            let e_off = (b.tau - tau_d).norm();
            println!(
                "{} thruster {j} stuck at {stuck} N: |τ − τ_d| fault-tolerant {e_ft:.2e}, \
                 off {e_off:.2}; envelope max {:?} min {:?}",
                model.name,
                env.max.map(|x| x.round()).as_slice(),
                env.min.map(|x| x.round()).as_slice()
            );
            assert!(e_ft < 1e-4 * (1.0 + tau_d.norm()), "{e_ft}");
            assert!(e_off > 1.0, "{e_off}");
            // And the brute force agrees that the solver's answer is optimal.
            let (brute, _) = brute_force(&ft, &box_, &tau_d, 7 + j as u64);
            assert!(ft.weighted_error(&a.tau, &tau_d) <= brute + TOL);
        }
    }
}

#[test]
fn a_degraded_thruster_stays_inside_its_reduced_limits() {
    let model = builtin::bluerov2();
    let c = axis_force_limits(&model).unwrap();
    let mut ft = ThrustAllocator::new(&model, AllocatorParams::default()).unwrap();
    ft.set_health(2, ThrusterHealth::Degraded { fraction: 0.4 })
        .unwrap();
    let box_ = ranges(&model, ft.health());
    for tau_d in [
        Vector4::new(1.2 * c[0], 0.0, 0.0, 0.0),
        Vector4::new(0.5 * c[0], 0.6 * c[1], 0.0, 0.6 * c[3]),
    ] {
        let a = ft.allocate(&tau_d);
        let (lo, hi) = box_[2];
        assert!(a.forces[2] >= lo - 1e-12 && a.forces[2] <= hi + 1e-12);
        let (brute, _) = brute_force(&ft, &box_, &tau_d, 11);
        assert!(ft.weighted_error(&a.tau, &tau_d) <= brute + TOL * (1.0 + brute));
    }
}

#[test]
fn envelope_is_tight_against_the_brute_force() {
    // The envelope's max on each axis is produced; 0.1 % more is not (the
    // brute force cannot bring the error to zero there).
    for model in [builtin::argus_mini(), builtin::bluerov2()] {
        for dead in [None, Some(0), Some(model.thrusters.len() - 1)] {
            let mut ft = ThrustAllocator::new(&model, AllocatorParams::default()).unwrap();
            if let Some(d) = dead {
                ft.set_health(d, ThrusterHealth::Dead).unwrap();
            }
            let env = *ft.envelope();
            let box_ = ranges(&model, ft.health());
            for axis in 0..4 {
                for s in [env.max[axis], env.min[axis]] {
                    let mut tau_d = Vector4::zeros();
                    tau_d[axis] = s;
                    let a = ft.allocate(&tau_d);
                    assert!(
                        (a.tau - tau_d).amax() < 1e-4 * (1.0 + s.abs()),
                        "{} dead {dead:?} axis {axis}: {s} gives {}",
                        model.name,
                        a.tau
                    );
                    tau_d[axis] = 1.001 * s;
                    let (brute, _) = brute_force(&ft, &box_, &tau_d, 3 + axis as u64);
                    let w = ft.weighted_error(
                        &Vector4::zeros(),
                        &Vector4::from_fn(|i, _| if i == axis { 1e-3 * s } else { 0.0 }),
                    );
                    // At least a tenth of the overshoot remains as error.
                    assert!(
                        brute > 0.1 * w,
                        "{} dead {dead:?} axis {axis}: 1.001 × {s} reached (error {brute:e})",
                        model.name
                    );
                }
            }
        }
    }
}

#[test]
fn envelope_hand_values_for_the_argus_mini() {
    let model = builtin::argus_mini();
    let mut ft = ThrustAllocator::new(&model, AllocatorParams::default()).unwrap();
    let env = *ft.envelope();
    let cos35 = 35f64.to_radians().cos();
    // Surge: at most all four horizontal thrusters at ±35° at f_max
    // (117.5 N) forward, at f_min (−85 N) in reverse. Their yaw lever arms
    // differ (App. A's B: 0.293, −0.061, 0.105, −0.329 m), so all four at a
    // limit leave a yaw moment and the true capacity is a little lower.
    assert!(env.max[0] <= 4.0 * cos35 * 117.5 && env.max[0] > 0.98 * 4.0 * cos35 * 117.5);
    assert!(-env.min[0] <= 4.0 * cos35 * 85.0 && -env.min[0] > 0.98 * 4.0 * cos35 * 85.0);
    // Heave (z down): two vertical thrusters pushing down at 117.5 N each,
    // up at 85 N each.
    assert!((env.max[2] - 235.0).abs() < 1e-3 && (env.min[2] + 170.0).abs() < 1e-3);
    // At least what the pseudo-inverse with clipping guarantees on each axis.
    let pinv = axis_force_limits(&model).unwrap();
    for i in 0..4 {
        assert!(env.max[i] >= pinv[i] - 1e-6 && -env.min[i] >= pinv[i] - 1e-6);
    }
    // A vertical thruster dead: the heave capacity halves (issue 16 §3).
    ft.set_health(4, ThrusterHealth::Dead).unwrap();
    let env1 = *ft.envelope();
    assert!((env1.max[2] - 117.5).abs() < 1e-3 && (env1.min[2] + 85.0).abs() < 1e-3);
    assert_eq!(env1.max[0], env.max[0]);
    // A horizontal one dead: surge shrinks, and so does the steady speed.
    ft.reset_health();
    ft.set_health(0, ThrusterHealth::Dead).unwrap();
    let env2 = *ft.envelope();
    assert!(env2.max[0] < env.max[0] - 1.0);
    let healthy = SpeedEnvelope::new(&model, &env);
    let lost = SpeedEnvelope::new(&model, &env2);
    assert!(lost.surge_forward_m_s < healthy.surge_forward_m_s);
    let expected = steady_speed(model.d_linear[0], model.d_quadratic[0], env.max[0]);
    assert_eq!(healthy.surge_forward_m_s, expected);
    println!(
        "Argus surge capacity {:.1} N → {:.1} N with thruster 0 dead; steady surge \
         {:.3} → {:.3} m/s",
        env.max[0], env2.max[0], healthy.surge_forward_m_s, lost.surge_forward_m_s
    );
}

#[test]
fn fault_tolerant_is_never_worse_than_clipping_and_respects_every_range() {
    let mut rng = Rng(0xdead_beef);
    for model in [builtin::argus_mini(), builtin::bluerov2()] {
        let c = axis_force_limits(&model).unwrap();
        let m = model.thrusters.len();
        let mut ft = ThrustAllocator::new(&model, AllocatorParams::default()).unwrap();
        let mut out = ft.allocate(&Vector4::zeros());
        for trial in 0..400 {
            ft.reset_health();
            let j = (rng.uniform() * m as f64) as usize % m;
            let h = match trial % 4 {
                0 => ThrusterHealth::Healthy,
                1 => ThrusterHealth::Dead,
                2 => ThrusterHealth::Degraded {
                    fraction: rng.uniform(),
                },
                _ => ThrusterHealth::Stuck {
                    force_n: 0.3 * model.thrusters[j].f_max * (2.0 * rng.uniform() - 1.0),
                },
            };
            ft.set_health(j, h).unwrap();
            let tau_d = Vector4::from_fn(|i, _| 2.0 * c[i] * (2.0 * rng.uniform() - 1.0));
            ft.set_mode(AllocationMode::FaultTolerant);
            ft.allocate_into(&tau_d, &mut out);
            assert!(
                out.converged && out.iterations <= 4 * m as u32 + 4,
                "{}",
                out.iterations
            );
            assert_eq!(out, ft.allocate(&tau_d));
            let box_ = ranges(&model, ft.health());
            for (k, &(lo, hi)) in box_.iter().enumerate() {
                assert!(out.produced[k] >= lo && out.produced[k] <= hi);
            }
            let e_ft = ft.weighted_error(&out.tau, &tau_d);
            ft.set_mode(AllocationMode::PseudoInverse);
            let off = ft.allocate(&tau_d);
            let e_off = ft.weighted_error(&off.tau, &tau_d);
            assert!(e_ft <= e_off + TOL, "{e_ft} > {e_off}");
        }
    }
}
