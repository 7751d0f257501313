//! Parameters deserialize by field name over the defaults and reject unknown fields
//! (`--features serde`).
#![cfg(feature = "serde")]

use seaband_planner::{BandParams, GuidanceParams, Repulsion, SpeedLaw};

#[test]
fn band_params_override_by_name_and_reject_unknown_fields() {
    let p: BandParams = serde_json::from_str(r#"{ "d_safe": 2.0, "repulsion": "r_max" }"#).unwrap();
    assert_eq!(p.d_safe, 2.0);
    assert_eq!(p.repulsion, Repulsion::RMax);
    assert_eq!(p.k_int, BandParams::field().k_int);
    assert!(serde_json::from_str::<BandParams>(r#"{ "d_saf": 2.0 }"#).is_err());
    let round: BandParams =
        serde_json::from_str(&serde_json::to_string(&BandParams::lab()).unwrap()).unwrap();
    assert_eq!(round, BandParams::lab());
}

#[test]
fn guidance_params_override_by_name() {
    let g: GuidanceParams =
        serde_json::from_str(r#"{ "speed_law": { "time_constant": { "t_c": 2.0 } } }"#).unwrap();
    assert_eq!(g.speed_law, SpeedLaw::TimeConstant { t_c: 2.0 });
    assert_eq!(g.u_max, GuidanceParams::field().u_max);
    assert!(serde_json::from_str::<GuidanceParams>(r#"{ "umax": 1.0 }"#).is_err());
}

#[test]
fn fallback_params_override_by_name_and_reject_unknown_fields() {
    use seaband_planner::ProgressParams;
    use seaband_planner::global::FallbackParams;
    let p: FallbackParams =
        serde_json::from_str(r#"{ "enabled": false, "progress": { "window_s": 20.0 } }"#).unwrap();
    assert!(!p.enabled);
    assert_eq!(p.progress.window_s, 20.0);
    assert_eq!(p.progress.blocked_s, ProgressParams::default().blocked_s);
    assert_eq!(p.resolution_m, FallbackParams::default().resolution_m);
    assert!(serde_json::from_str::<FallbackParams>(r#"{ "fallback": true }"#).is_err());
    assert!(serde_json::from_str::<ProgressParams>(r#"{ "window": 1.0 }"#).is_err());
    let round: FallbackParams =
        serde_json::from_str(&serde_json::to_string(&FallbackParams::default()).unwrap()).unwrap();
    assert_eq!(round, FallbackParams::default());
}
