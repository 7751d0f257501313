//! Issue 12: the paper's band (`ObstacleMotion::Static`, the default) is bit-identical to the
//! band before obstacle prediction existed. The digest below was computed by this same file on
//! the commit before the velocity-aware band (main at 2552d4e); any change to the static band's
//! arithmetic changes it.

use seaband_planner::{Band, BandParams, Obstacle, ObstacleSet, Seafloor, Vec3};

/// FNV-1a over 64-bit words.
struct Digest(u64);

impl Digest {
    fn add(&mut self, x: u64) {
        for b in x.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn f(&mut self, x: f64) {
        self.add(x.to_bits());
    }
}

fn world() -> ObstacleSet {
    let mut set = ObstacleSet::new();
    // Moving obstacles: the paper's band ignores their velocities.
    set.insert(
        Obstacle::ball(Vec3::new(12.0, 0.4, 5.0), 1.5).with_velocity(Vec3::new(-0.4, 0.0, 0.0)),
    );
    set.insert(
        Obstacle::capsule(Vec3::new(20.0, -3.0, 4.0), Vec3::new(20.0, -1.0, 6.0), 0.6)
            .with_velocity(Vec3::new(0.0, 0.3, 0.0)),
    );
    set.insert(Obstacle::cuboid(
        Vec3::new(28.0, 1.0, 5.0),
        Vec3::new(1.0, 1.5, 1.0),
        0.3,
    ));
    set.insert(
        Obstacle::convex(&[
            Vec3::new(34.0, -1.0, 4.0),
            Vec3::new(36.0, -1.0, 4.0),
            Vec3::new(35.0, 1.0, 4.0),
            Vec3::new(35.0, 0.0, 6.5),
        ])
        .unwrap(),
    );
    set
}

fn run(params: BandParams) -> u64 {
    let set = world();
    let mut band = Band::new(
        params,
        Vec3::new(0.0, 0.0, 5.0),
        &[Vec3::new(40.0, 0.0, 5.0), Vec3::new(40.0, 10.0, 6.0)],
    )
    .unwrap();
    let mut d = Digest(0xcbf2_9ce4_8422_2325);
    let mut p = Vec3::new(0.0, 0.0, 5.0);
    for _ in 0..120 {
        let r = band.update(p, &set, &Seafloor::Flat { depth: 30.0 });
        d.f(r.min_clearance);
        d.add(r.iterations as u64);
        d.add(r.bubbles as u64);
        d.add(r.insertions as u64 * 1000 + r.removals as u64);
        d.add(format!("{:?}", r.status).len() as u64);
        for (b, c) in band.bubbles().iter().zip(band.bubble_clearances()) {
            d.f(b.center.x);
            d.f(b.center.y);
            d.f(b.center.z);
            d.f(b.radius);
            d.f(*c);
        }
        // Advance 5 cm along the band (0.5 m/s at 10 Hz).
        if let Some(next) = band.bubbles().get(1) {
            let dir = next.center - p;
            if dir.norm() > 1e-9 {
                p += dir / dir.norm() * 0.05_f64.min(dir.norm());
            }
        }
    }
    d.0
}

#[test]
fn static_band_digest_is_unchanged() {
    let field = run(BandParams::field());
    let sim = run(BandParams::simulation());
    let printed = run(BandParams::simulation().as_printed());
    println!("digests: field {field:#x}, simulation {sim:#x}, printed {printed:#x}");
    assert_eq!(
        (field, sim, printed),
        (0x851780f8842b0086, 0x2a32ddd8ca934836, 0xedb6eda93af854cb),
        "the paper's band changed"
    );
}
