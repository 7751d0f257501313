//! The driver's planning step ([`BandNavigator::step`]: obstacle-table sync,
//! band update of Algorithm 1, the global fallback's step, guidance of
//! Eq. 23–26 — the pilot's plan half) on the field case of
//! Sec. 6.2.2 (Eq. 35–36, Table 2), at vehicle positions along the first two
//! legs — the work of one 10 Hz cycle (Sec. 6.1).
//!
//! `cargo bench -p seaband-driver --bench navigator_step`

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use seaband_autopilot::{HeadingReferenceParams, VelocityReferenceParams};
use seaband_driver::band_nav::BandNavigator;
use seaband_driver::feeds::{ObstacleTable, ObstacleUpdate, ShapeMsg, TrackedObstacle};
use seaband_driver::navigator::Navigator;
use seaband_gnc::{ControllerConfig, NavState, PilotConfig};
use seaband_planner::global::FallbackParams;
use seaband_planner::{BandParams, GuidanceParams};

fn ball(x: f64, y: f64, z: f64) -> TrackedObstacle {
    TrackedObstacle {
        shape: ShapeMsg::Ball { radius: 1.0 },
        position: Vector3::new(x, y, z),
        yaw: 0.0,
        velocity: Vector3::zeros(),
        sender_t: 0.0,
        received_s: f64::INFINITY,
        is_virtual: true,
    }
}

fn bench(c: &mut Criterion) {
    let mut table = ObstacleTable::default();
    table.apply(ObstacleUpdate::Upsert("O1".into(), ball(8.0, 19.0, 2.0)));
    table.apply(ObstacleUpdate::Upsert("O2".into(), ball(3.0, 15.0, 4.0)));
    let waypoints = [
        Vector3::new(8.0, 15.0, 3.0),
        Vector3::new(8.0, 22.0, 3.0),
        Vector3::new(2.0, 20.0, 3.0),
        Vector3::new(4.0, 12.0, 3.0),
    ];
    // Positions along w1 → w2 at 0.025 m per cycle (0.25 m/s at 10 Hz), below O1.
    let path: Vec<Vector3<f64>> = (0..280)
        .map(|k| {
            Vector3::new(
                8.0,
                15.2 + 0.025 * k as f64,
                3.0 + 1.5 * (k as f64 / 280.0 * std::f64::consts::PI).sin(),
            )
        })
        .collect();
    c.bench_function("navigator_step/field_6_2_2_leg_w1_w2", |b| {
        let config = PilotConfig {
            band: BandParams::field(),
            guidance: GuidanceParams::field(),
            fallback: Some(FallbackParams::default()),
            controller: ControllerConfig::None,
            velocity_reference: VelocityReferenceParams::default(),
            heading_reference: HeadingReferenceParams::default(),
        };
        let model = seaband_vehicles::builtin::argus_mini();
        let mut nav = BandNavigator::new(config, &model).expect("field pilot");
        let psi = std::f64::consts::FRAC_PI_2;
        nav.set_mission(Vector3::new(8.0, 13.0, 3.0), psi, &waypoints[1..]);
        let mut k = 0;
        b.iter(|| {
            let p = path[k % path.len()];
            k += 1;
            if k % path.len() == 0 {
                nav.set_mission(path[0], psi, &waypoints[1..]);
            }
            let at = NavState {
                eta: nalgebra::Vector4::new(p.x, p.y, p.z, psi),
                nu: nalgebra::Vector4::zeros(),
            };
            std::hint::black_box(nav.step(0.1, &at, &table))
        });
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
