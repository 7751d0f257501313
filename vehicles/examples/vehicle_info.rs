//! Prints what the loader reads from a vehicle file (URDF, SDF, uuv-style
//! URDF), with its warnings:
//!
//! ```text
//! cargo run -p seaband-vehicles --example vehicle_info -- vehicles/bluerov2.sdf
//! ```

use std::process::ExitCode;

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: vehicle_info FILE");
        return ExitCode::from(2);
    };
    let v = match seaband_vehicles::load_vehicle(&path) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let m = &v.model;
    println!(
        "{path}: {:?}, hydrodynamics {:?}",
        v.format, v.hydrodynamics
    );
    println!("name            {}", m.name);
    println!("frames          body FRD, world NED; [u, v, w, r]");
    println!("M_RB            {:?}", m.m_rb.as_slice());
    println!("M_A             {:?}", m.m_a.as_slice());
    println!("C_A from        {:?}", m.added_mass_coriolis);
    println!("d_linear        {:?}", m.d_linear.as_slice());
    println!("d_quadratic     {:?}", m.d_quadratic.as_slice());
    println!("W, B (N)        {} {}", m.weight_n, m.buoyancy_n);
    if let Some(c) = v.default_current_ned_m_s {
        println!("default current {:?} m/s NED (the world's)", c.as_slice());
    }
    for (t, c) in m.thrusters.iter().zip(&v.thrust_commands) {
        println!(
            "thruster {:28} at {:?} along {:?}, [{}, {}] N, rate {:?}, {:?}",
            t.name,
            t.position_body.as_slice(),
            t.direction_body.as_slice(),
            t.f_min,
            t.f_max,
            t.rate_limit_n_per_s,
            c.conversion
        );
    }
    for w in &v.warnings {
        println!("warning: {w}");
    }
    ExitCode::SUCCESS
}
