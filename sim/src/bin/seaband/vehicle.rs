//! `seaband vehicle show FILE`: the parsed vehicle model as JSON (URDF, gz SDF,
//! uuv_simulator URDF, or a built-in name), with what the loader dropped or assumed.

use std::path::PathBuf;
use std::process::ExitCode;

use serde::Serialize;

/// Arguments of `seaband vehicle`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: VehicleCommand,
}

#[derive(Debug, clap::Subcommand)]
enum VehicleCommand {
    /// Print the model read from a vehicle file (or `argus_mini` / `bluerov2`) as JSON;
    /// the loader's warnings also go to stderr.
    Show {
        /// URDF or SDF file, or a built-in name.
        file: PathBuf,
    },
}

#[derive(Serialize)]
struct ThrusterOut {
    name: String,
    position_body_frd_m: [f64; 3],
    direction_body_frd: [f64; 3],
    f_min_n: f64,
    f_max_n: f64,
    rate_limit_n_per_s: Option<f64>,
}

#[derive(Serialize)]
struct VehicleOut {
    name: String,
    format: String,
    frames: &'static str,
    m_rb_diag: [f64; 4],
    m_a_diag: [f64; 4],
    m_diag: [f64; 4],
    d_linear: [f64; 4],
    d_quadratic: [f64; 4],
    weight_n: f64,
    buoyancy_n: f64,
    restoring_g: [f64; 4],
    thrusters: Vec<ThrusterOut>,
    allocation_matrix_b: Vec<Vec<f64>>,
    /// gz-sim `<default_current>` (NED, m/s); not applied by the simulator.
    default_current_ned_m_s: Option<[f64; 3]>,
    warnings: Vec<String>,
}

fn diag(m: &nalgebra::Matrix4<f64>) -> [f64; 4] {
    [m[(0, 0)], m[(1, 1)], m[(2, 2)], m[(3, 3)]]
}

pub fn main(args: Args) -> anyhow::Result<ExitCode> {
    let VehicleCommand::Show { file } = args.command;
    let text = file.to_string_lossy();
    let loaded = match seaband_sim::build::load_vehicle(&text, std::path::Path::new(".")) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let model = &loaded.model;
    let b = model.allocation_matrix();
    let out = VehicleOut {
        name: model.name.clone(),
        format: loaded.format.clone(),
        frames: "body FRD, world NED; [u, v, w, r]",
        m_rb_diag: diag(&model.m_rb),
        m_a_diag: diag(&model.m_a),
        m_diag: diag(&model.mass_matrix()),
        d_linear: model.d_linear.into(),
        d_quadratic: model.d_quadratic.into(),
        weight_n: model.weight_n,
        buoyancy_n: model.buoyancy_n,
        restoring_g: model.restoring().into(),
        thrusters: model
            .thrusters
            .iter()
            .map(|t| ThrusterOut {
                name: t.name.clone(),
                position_body_frd_m: t.position_body.into(),
                direction_body_frd: t.direction_body.into(),
                f_min_n: t.f_min,
                f_max_n: t.f_max,
                rate_limit_n_per_s: t.rate_limit_n_per_s,
            })
            .collect(),
        allocation_matrix_b: (0..b.nrows())
            .map(|i| (0..b.ncols()).map(|j| b[(i, j)]).collect())
            .collect(),
        default_current_ned_m_s: loaded.default_current_ned_m_s,
        warnings: loaded.warnings.clone(),
    };
    crate::emit_stdout(&serde_json::to_string_pretty(&out)?);
    Ok(ExitCode::SUCCESS)
}
