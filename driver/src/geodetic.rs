//! WGS-84 latitude/longitude → the driver's local NED frame, for missions
//! from QGroundControl (`MAV_FRAME_GLOBAL*`: lat/lon × 10⁷, altitude up).
//!
//! The local frame is the tangent plane at a configured origin on the sea
//! surface (`mission.origin`): `x` north and `y` east exactly as in the
//! ECEF → NED rotation at the origin, and `z` the **depth** below the surface.
//!
//! * Horizontal — exact, no series: the point's Earth-centred Earth-fixed
//!   position (geodetic → ECEF closed form on the WGS-84 ellipsoid,
//!   `a = 6 378 137 m`, `f = 1/298.257 223 563`, with
//!   `N(φ) = a / √(1 − e² sin²φ)`, `X = (N + h) cos φ cos λ`,
//!   `Y = (N + h) cos φ sin λ`, `Z = (N(1 − e²) + h) sin φ`) minus the
//!   origin's, rotated by the origin's NED basis. The point's height is
//!   `h = h₀ − depth`, so a deep waypoint's slight horizontal shift along its
//!   own vertical (depth · distance / R, 1.6 cm at 100 m depth and 1 km) is
//!   included.
//! * Vertical — the depth itself, `z = alt₀ − alt` (`MAV_FRAME_GLOBAL`,
//!   altitudes above mean sea level, `alt₀` the surface's at the origin) or
//!   `z = −alt` (`MAV_FRAME_GLOBAL_RELATIVE_ALT`, relative to the origin), the
//!   quantity a pressure sensor and ArduSub's local `z` measure. It is *not*
//!   the tangent plane's "down", which for a point at constant depth grows by
//!   about `d²/2R` with the distance `d` (7.8 cm at 1 km): the sea surface
//!   curves away from the plane.
//! * Datum: the origin's `alt_m` serves as its ellipsoidal height `h₀`. The
//!   geoid undulation `N` (MSL above the ellipsoid, −106…+85 m on Earth) is
//!   left out; it scales horizontal distances by `1 + N/R`, at most 1.7·10⁻⁵
//!   (1.7 cm at 1 km, 0.4 cm where |N| < 25 m).
//!
//! `MISSION_ITEM_INT` carries lat/lon in 10⁻⁷ degree, about 1.1 cm of
//! latitude: the conversion is far finer than the input.

use nalgebra::{Matrix3, Vector3};

/// WGS-84 semi-major axis `a` (m).
pub const WGS84_A_M: f64 = 6_378_137.0;
/// WGS-84 flattening `f`.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
/// First eccentricity squared `e² = f (2 − f)`.
pub const WGS84_E2: f64 = WGS84_F * (2.0 - WGS84_F);

/// Errors of a geodetic position.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum GeodeticError {
    /// Latitude outside [−90°, 90°] or not finite.
    #[error("latitude {0}° is outside [-90, 90]")]
    Latitude(f64),
    /// Longitude outside [−180°, 180°] or not finite.
    #[error("longitude {0}° is outside [-180, 180]")]
    Longitude(f64),
    /// A height or depth that is not finite.
    #[error("height {0} m is not finite")]
    Height(f64),
}

fn check(lat_deg: f64, lon_deg: f64, h: f64) -> Result<(), GeodeticError> {
    if !(lat_deg.is_finite() && lat_deg.abs() <= 90.0) {
        return Err(GeodeticError::Latitude(lat_deg));
    }
    if !(lon_deg.is_finite() && lon_deg.abs() <= 180.0) {
        return Err(GeodeticError::Longitude(lon_deg));
    }
    if !h.is_finite() {
        return Err(GeodeticError::Height(h));
    }
    Ok(())
}

/// Geodetic (latitude, longitude in degrees, ellipsoidal height in m) → ECEF (m).
pub fn ecef(lat_deg: f64, lon_deg: f64, h_m: f64) -> Vector3<f64> {
    let (sp, cp) = lat_deg.to_radians().sin_cos();
    let (sl, cl) = lon_deg.to_radians().sin_cos();
    let n = WGS84_A_M / (1.0 - WGS84_E2 * sp * sp).sqrt();
    Vector3::new(
        (n + h_m) * cp * cl,
        (n + h_m) * cp * sl,
        (n * (1.0 - WGS84_E2) + h_m) * sp,
    )
}

/// The local frame at an origin on the surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    origin_ecef: Vector3<f64>,
    ned_from_ecef: Matrix3<f64>,
    surface_alt_m: f64,
}

impl LocalFrame {
    /// The frame at (`lat_deg`, `lon_deg`) with the sea surface at altitude
    /// `surface_alt_m` there.
    pub fn new(lat_deg: f64, lon_deg: f64, surface_alt_m: f64) -> Result<Self, GeodeticError> {
        check(lat_deg, lon_deg, surface_alt_m)?;
        let (sp, cp) = lat_deg.to_radians().sin_cos();
        let (sl, cl) = lon_deg.to_radians().sin_cos();
        #[rustfmt::skip]
        let ned_from_ecef = Matrix3::new(
            -sp * cl, -sp * sl,  cp,
            -sl,       cl,       0.0,
            -cp * cl, -cp * sl, -sp,
        );
        Ok(Self {
            origin_ecef: ecef(lat_deg, lon_deg, surface_alt_m),
            ned_from_ecef,
            surface_alt_m,
        })
    }

    /// The altitude of the sea surface at the origin (m).
    pub fn surface_alt_m(&self) -> f64 {
        self.surface_alt_m
    }

    /// The local position `[north, east, depth]` (m) of the point at
    /// (`lat_deg`, `lon_deg`) and `depth_m` below the surface.
    pub fn to_local(
        &self,
        lat_deg: f64,
        lon_deg: f64,
        depth_m: f64,
    ) -> Result<Vector3<f64>, GeodeticError> {
        check(lat_deg, lon_deg, depth_m)?;
        let p = ecef(lat_deg, lon_deg, self.surface_alt_m - depth_m);
        let ned = self.ned_from_ecef * (p - self.origin_ecef);
        Ok(Vector3::new(ned.x, ned.y, depth_m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An independent route to the same geometry, for reference values: the
    /// ellipsoid point from the *reduced* latitude β (`tan β = (b/a) tan φ`,
    /// `X = a cos β cos λ`, `Z = b sin β`), moved by `h` along the normal
    /// taken as the normalised gradient of `(X² + Y²)/a² + Z²/b²`, and the
    /// local basis built from that normal by cross products (east = ẑ × up,
    /// north = up × east) — no prime-vertical radius, no rotation matrix
    /// written out.
    fn reference_ned(o: (f64, f64, f64), p: (f64, f64, f64)) -> Vector3<f64> {
        let a = WGS84_A_M;
        let b = a * (1.0 - WGS84_F);
        let point = |lat: f64, lon: f64, h: f64| {
            let (phi, lam) = (lat.to_radians(), lon.to_radians());
            let beta = ((b / a) * phi.tan()).atan();
            let s = Vector3::new(
                a * beta.cos() * lam.cos(),
                a * beta.cos() * lam.sin(),
                b * beta.sin(),
            );
            let grad = Vector3::new(s.x / (a * a), s.y / (a * a), s.z / (b * b)).normalize();
            (s + h * grad, grad)
        };
        let (po, up) = point(o.0, o.1, o.2);
        let (pp, _) = point(p.0, p.1, p.2);
        let east = Vector3::z().cross(&up).normalize();
        let north = up.cross(&east);
        let d = pp - po;
        Vector3::new(d.dot(&north), d.dot(&east), -d.dot(&up))
    }

    /// Points 1e-7 degree apart on the MAVLink grid, up to about 1 km from the
    /// origin, at several latitudes and depths.
    #[test]
    fn within_a_centimetre_of_an_independent_reference_within_1_km() {
        let origins = [
            (63.44, 10.40, 0.0), // Trondheimsfjord (the paper's field trials)
            (0.0, 0.0, 0.0),     // equator
            (-45.0, 170.5, 2.0), // southern hemisphere, surface 2 m above MSL
            (78.2, 15.6, 0.0),   // Svalbard: close to the pole
            (36.8, -121.9, 0.0), // Monterey Bay: west of Greenwich
        ];
        let mut worst: f64 = 0.0;
        for (lat0, lon0, alt0) in origins {
            let frame = LocalFrame::new(lat0, lon0, alt0).unwrap();
            // Offsets in 1e-7 degree: up to ±0.009° of latitude (±1 km).
            for (dlat, dlon, depth) in [
                (0, 0, 0.0),
                (89_000, 0, 5.0),
                (-89_000, 0, 40.0),
                (0, 90_000, 10.0),
                (63_000, -63_000, 100.0),
                (-60_000, 60_000, 25.0),
                (12_345, -6_789, 3.3),
            ] {
                let lat = lat0 + f64::from(dlat) * 1e-7;
                let lon = lon0 + f64::from(dlon) * 1e-7 / lat0.to_radians().cos().max(0.2);
                let got = frame.to_local(lat, lon, depth).unwrap();
                let r = reference_ned((lat0, lon0, alt0), (lat, lon, alt0 - depth));
                let horizontal = (got.x.powi(2) + got.y.powi(2)).sqrt();
                assert!(horizontal < 1_010.0, "{horizontal} m: keep within ~1 km");
                let err = ((got.x - r.x).powi(2) + (got.y - r.y).powi(2)).sqrt();
                worst = worst.max(err);
                assert!(err <= 0.01, "({lat}, {lon}): {got:?} vs {r:?}");
                // Depth is the depth, not the tangent plane's down ...
                assert_eq!(got.z, depth);
                // ... which the reference shows curving away by about d²/2R.
                let curvature = r.z - depth;
                let expect = horizontal * horizontal / (2.0 * 6.371e6);
                assert!(
                    (curvature - expect).abs() <= 0.2 * expect + 1e-6,
                    "{curvature} vs {expect}"
                );
            }
        }
        // In fact both routes agree far below the MAVLink grid (1.1 cm).
        assert!(worst < 1e-6, "worst {worst} m");
    }

    /// Hand-checkable values: at the equator one 1e-7 degree of longitude is
    /// `a · 1e-7 · π/180` = 1.113 195 cm east; north of an origin, a small step
    /// in latitude is the meridian radius of curvature
    /// `M = a (1 − e²) / (1 − e² sin²φ)^{3/2}` times the angle (at 45°:
    /// M = 6 367 381.8 m).
    #[test]
    fn published_radii() {
        let f = LocalFrame::new(0.0, 0.0, 0.0).unwrap();
        let p = f.to_local(0.0, 1e-7, 0.0).unwrap();
        assert!((p.y - WGS84_A_M * 1e-7f64.to_radians()).abs() < 1e-9, "{p}");
        assert!((p.y - 0.011_131_949).abs() < 1e-8);
        assert!(p.x.abs() < 1e-12);
        let f = LocalFrame::new(45.0, 7.0, 0.0).unwrap();
        let m45 = WGS84_A_M * (1.0 - WGS84_E2) / (1.0 - WGS84_E2 * 0.5f64).powf(1.5);
        assert!((m45 - 6_367_381.816).abs() < 1e-2, "{m45}");
        let step = 1e-5; // degrees: 1.1 m
        let p = f.to_local(45.0 + step, 7.0, 0.0).unwrap();
        assert!((p.x - m45 * step.to_radians()).abs() < 1e-6, "{}", p.x);
        assert!(p.y.abs() < 1e-9);
    }

    #[test]
    fn bad_coordinates_are_errors() {
        assert!(matches!(
            LocalFrame::new(91.0, 0.0, 0.0),
            Err(GeodeticError::Latitude(_))
        ));
        let f = LocalFrame::new(10.0, 10.0, 0.0).unwrap();
        assert!(matches!(
            f.to_local(10.0, 181.0, 1.0),
            Err(GeodeticError::Longitude(_))
        ));
        assert!(matches!(
            f.to_local(f64::NAN, 10.0, 1.0),
            Err(GeodeticError::Latitude(_))
        ));
        assert!(matches!(
            f.to_local(10.0, 10.0, f64::INFINITY),
            Err(GeodeticError::Height(_))
        ));
    }
}
