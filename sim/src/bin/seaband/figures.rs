//! `seaband figures`: run the paper's six cases with both bands, keep each run's CSV time
//! series, and draw from those CSVs the figures of `docs/reproduction.md` in the style of the
//! paper's Figs. 5, 7, 13, 15 and 18 (reference against response for `u, v, w, ψ`, and the
//! clearance to the nearest obstacle with `d_safe`), plus a table of what each run measured.
//!
//! ```text
//! seaband figures                      # all six cases × {default, paper} → docs/figures/
//! seaband figures --world field-virtual-obstacles --band paper
//! seaband figures --no-run             # redraw from the CSVs already in runs/figures/
//! ```
//!
//! The runs are the same as `seaband run WORLD --band B --csv runs/figures/WORLD-B.csv`
//! (deterministic: same world and seed, same figure).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use seaband_sim::gnc::{RunOptions, run};

use crate::band::BandChoice;

/// Arguments of `seaband figures`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Directory holding the paper's worlds.
    #[arg(long, default_value = "worlds")]
    worlds: PathBuf,
    /// Where the SVG figures and `outcomes.md` go.
    #[arg(long, default_value = "docs/figures")]
    out: PathBuf,
    /// Where the runs' CSV time series go (and are read back from).
    #[arg(long, default_value = "runs/figures")]
    csv_dir: PathBuf,
    /// Only this world (file stem); repeatable. Default: the six paper cases.
    #[arg(long = "world", value_name = "STEM")]
    only: Vec<String>,
    /// Only this band. Default: both, `default` then `paper`.
    #[arg(long, value_enum, value_name = "BAND")]
    band: Option<BandChoice>,
    /// Do not run: redraw the figures from the CSVs already in `--csv-dir`
    /// (`outcomes.md` is not rewritten).
    #[arg(long)]
    no_run: bool,
}

/// The paper's cases: world file stem, section, and the paper's tracking figure.
pub const CASES: [(&str, &str, &str); 6] = [
    ("sim-dynamic-obstacles", "Sec. 5.1, case 1", "Fig. 5"),
    ("sim-net-pen-docking", "Sec. 5.1, case 2", "Fig. 7"),
    ("lab-obstacle-course", "Sec. 5.2", "Fig. 9 (snapshots only)"),
    ("field-waypoints", "Sec. 6.2.1", "Fig. 13"),
    ("field-virtual-obstacles", "Sec. 6.2.2", "Fig. 15"),
    ("field-intercepting-vehicle", "Sec. 6.2.3", "Fig. 18"),
];

pub fn main(args: Args) -> anyhow::Result<ExitCode> {
    let stems: Vec<&str> = if args.only.is_empty() {
        CASES.iter().map(|c| c.0).collect()
    } else {
        args.only.iter().map(String::as_str).collect()
    };
    let bands: Vec<BandChoice> = match args.band {
        Some(b) => vec![b],
        None => vec![BandChoice::Default, BandChoice::Paper],
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let mut table = String::new();
    let mut details = String::new();
    if !args.no_run {
        let _ = writeln!(
            table,
            "| world | band | waypoints | done at (s) | min clearance (m, at s) | contacts | expectations that did not hold |"
        );
        let _ = writeln!(table, "|---|---|---|---|---|---|---|");
    }
    for stem in &stems {
        let world_path = args.worlds.join(format!("{stem}.toml"));
        for band in &bands {
            let csv = args.csv_dir.join(format!("{stem}-{}.csv", band.name()));
            let mut d_safe = None;
            if !args.no_run {
                let (_world, mut built) =
                    seaband_sim::build::load(&world_path).map_err(|e| anyhow::anyhow!("{e}"))?;
                crate::band::apply(Some(*band), &mut built);
                d_safe = Some(built.band.d_safe);
                eprintln!("running {stem} with the {} band", band.name());
                let options = RunOptions {
                    seed: None,
                    collect_series: true,
                    progress_every_s: None,
                };
                let out = run(&built, &options)
                    .with_context(|| format!("run of {} failed", world_path.display()))?;
                seaband_sim::report::write_csv(&csv, &out.series)
                    .with_context(|| format!("cannot write {}", csv.display()))?;
                outcome_row(&mut table, &mut details, stem, *band, &out.metrics);
            }
            let d_safe = match d_safe {
                Some(d) => d,
                None => {
                    let (_, built) = seaband_sim::build::load(&world_path)
                        .map_err(|e| anyhow::anyhow!("{e}"))?;
                    built.band.d_safe
                }
            };
            let series = Series::read(&csv)?;
            let title = title_of(stem, *band);
            let svg = draw(&series, &title, d_safe)?;
            let path = args.out.join(format!("{stem}-{}.svg", band.name()));
            std::fs::write(&path, svg)
                .with_context(|| format!("cannot write {}", path.display()))?;
            eprintln!("  wrote {} (from {})", path.display(), csv.display());
        }
    }
    if !args.no_run {
        let text = format!(
            "# Measured outcomes (written by `seaband figures`)\n\n\
             Clearances are from the vehicle's centre to each obstacle's surface (minimum over \
             the run). Regenerate with `seaband figures` from the workspace root.\n\n\
             {table}\n## Waypoint times and expectations\n{details}"
        );
        let path = args.out.join("outcomes.md");
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn title_of(stem: &str, band: BandChoice) -> String {
    let (section, figure) = CASES
        .iter()
        .find(|c| c.0 == stem)
        .map_or(("", ""), |c| (c.1, c.2));
    format!(
        "{stem} ({section}, cf. paper {figure}) — {} band",
        band.name()
    )
}

fn outcome_row(
    table: &mut String,
    details: &mut String,
    stem: &str,
    band: BandChoice,
    m: &seaband_sim::metrics::RunMetrics,
) {
    let reached = m
        .waypoints
        .iter()
        .filter(|w| w.reached_at_s.is_some())
        .count();
    let clearances: Vec<String> = m
        .clearances
        .iter()
        .map(|c| format!("{} {:.2} ({:.0})", c.target, c.min_m, c.at_s))
        .collect();
    let failed: Vec<String> = m
        .expectations
        .iter()
        .filter(|e| !e.held)
        .map(|e| {
            let known = if e.known_failure.is_some() {
                " (a known failure of the world)"
            } else {
                ""
            };
            format!("{}: {}{known}", e.expectation, e.measured)
        })
        .collect();
    let _ = writeln!(
        table,
        "| {stem} | {} | {reached}/{} | {} | {} | {} | {} |",
        band.name(),
        m.waypoints.len(),
        m.mission_time_s
            .map_or("—".to_string(), |t| format!("{t:.1}")),
        clearances.join("; "),
        m.collisions.len(),
        if failed.is_empty() {
            "none".to_string()
        } else {
            failed.join("; ").replace('|', "/")
        }
    );
    let times: Vec<String> = m
        .waypoints
        .iter()
        .map(|w| match w.reached_at_s {
            Some(t) => format!("{t:.1}"),
            None => format!("— (closest {:.2} m)", w.closest_m),
        })
        .collect();
    let _ = writeln!(details, "\n### {stem}, {} band\n", band.name());
    let _ = writeln!(details, "- waypoints reached at (s): {}", times.join(", "));
    for e in &m.expectations {
        let verdict = match (e.held, e.known_failure.is_some()) {
            (true, false) => "holds",
            (false, false) => "FAILS",
            (false, true) => "fails as the world states (known failure)",
            (true, true) => "holds although the world states a known failure (XPASS)",
        };
        let _ = writeln!(details, "- {}: {verdict} — {}", e.expectation, e.measured);
    }
}

/// The columns of a run's CSV (`seaband run --csv`) that the figures use.
#[derive(Debug, Default)]
pub struct Series {
    t: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    w: Vec<f64>,
    psi: Vec<f64>,
    u_d: Vec<f64>,
    v_d: Vec<f64>,
    w_d: Vec<f64>,
    psi_d: Vec<f64>,
    clearance: Vec<f64>,
}

impl Series {
    /// Reads the CSV written by `seaband_sim::report::write_csv`.
    pub fn read(path: &Path) -> anyhow::Result<Series> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        Series::parse(&text).with_context(|| format!("in {}", path.display()))
    }

    fn parse(text: &str) -> anyhow::Result<Series> {
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
        let col = |name: &str| -> anyhow::Result<usize> {
            header
                .iter()
                .position(|h| *h == name)
                .with_context(|| format!("no column `{name}`"))
        };
        let idx = [
            col("t_s")?,
            col("u")?,
            col("v")?,
            col("w")?,
            col("psi")?,
            col("u_d")?,
            col("v_d")?,
            col("w_d")?,
            col("psi_d")?,
            col("clearance_m")?,
        ];
        let mut s = Series::default();
        for (n, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').collect();
            let mut vals = [0.0; 10];
            for (k, &i) in idx.iter().enumerate() {
                let Some(cell) = cells.get(i) else {
                    bail!("row {}: {} cells", n + 2, cells.len());
                };
                vals[k] = cell
                    .parse()
                    .with_context(|| format!("row {}: `{cell}` is not a number", n + 2))?;
            }
            let cols = [
                &mut s.t,
                &mut s.u,
                &mut s.v,
                &mut s.w,
                &mut s.psi,
                &mut s.u_d,
                &mut s.v_d,
                &mut s.w_d,
                &mut s.psi_d,
                &mut s.clearance,
            ];
            for (c, v) in cols.into_iter().zip(vals) {
                c.push(v);
            }
        }
        if s.t.is_empty() {
            bail!("no rows");
        }
        Ok(s)
    }

    /// Heading and its reference in degrees, unwrapped: `ψ` continuous, `ψ_d` within 180°
    /// of it (so a reference that crosses ±180° does not draw a jump).
    fn headings_deg(&self) -> (Vec<f64>, Vec<f64>) {
        let wrap = seaband_autopilot::wrap_angle;
        let mut psi = Vec::with_capacity(self.psi.len());
        let mut acc = 0.0;
        for (k, &a) in self.psi.iter().enumerate() {
            acc = if k == 0 {
                a
            } else {
                acc + wrap(a - self.psi[k - 1])
            };
            psi.push(acc);
        }
        let psi_d = psi
            .iter()
            .zip(&self.psi_d)
            .map(|(p, d)| (p + wrap(d - p)).to_degrees())
            .collect();
        (psi.into_iter().map(f64::to_degrees).collect(), psi_d)
    }
}

const W: u32 = 900;
const H: u32 = 1150;
const FONT: &str = "sans-serif";
const RESPONSE: RGBColor = RGBColor(31, 90, 160);
const REFERENCE: RGBColor = RGBColor(200, 50, 40);
/// At most this many points per line (the CSV has one row per GNC step).
const MAX_POINTS: usize = 1500;

fn err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("plotting: {e}")
}

/// Five panels: `u, v, w` (m/s) and `ψ` (deg), reference against response, then the
/// clearance to the nearest obstacle (m) with `d_safe`.
fn draw(s: &Series, title: &str, d_safe: f64) -> anyhow::Result<String> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (W, H)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(title, (FONT, 18)).map_err(err)?;
        let panels = root.split_evenly((5, 1));
        let stride = s.t.len().div_ceil(MAX_POINTS).max(1);
        let (psi, psi_d) = s.headings_deg();
        let rows: [(&str, &[f64], &[f64]); 4] = [
            ("u (m/s)", &s.u, &s.u_d),
            ("v (m/s)", &s.v, &s.v_d),
            ("w (m/s)", &s.w, &s.w_d),
            ("ψ (deg)", &psi, &psi_d),
        ];
        for (area, (label, resp, reference)) in panels.iter().zip(rows) {
            tracking_panel(area, &s.t, resp, reference, label, stride)?;
        }
        clearance_panel(&panels[4], &s.t, &s.clearance, d_safe, stride)?;
        root.present().map_err(err)?;
    }
    Ok(out)
}

fn range_of<'a>(series: impl IntoIterator<Item = &'a [f64]>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &v in s.iter().filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-3);
    (lo - pad, hi + pad)
}

fn tracking_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    t: &[f64],
    response: &[f64],
    reference: &[f64],
    label: &str,
    stride: usize,
) -> anyhow::Result<()> {
    let (lo, hi) = range_of([response, reference]);
    let t_end = t.last().copied().unwrap_or(1.0).max(1e-3);
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(26)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .y_desc(label)
        .x_desc("t (s)")
        .label_style((FONT, 12))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(err)?;
    let pts = |v: &[f64]| -> Vec<(f64, f64)> {
        t.iter()
            .zip(v)
            .step_by(stride)
            .filter(|(_, y)| y.is_finite())
            .map(|(x, y)| (*x, *y))
            .collect()
    };
    chart
        .draw_series(LineSeries::new(pts(response), RESPONSE.stroke_width(1)))
        .map_err(err)?
        .label("response")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RESPONSE));
    chart
        .draw_series(DashedLineSeries::new(
            pts(reference),
            6,
            4,
            REFERENCE.stroke_width(1),
        ))
        .map_err(err)?
        .label("reference")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], REFERENCE));
    legend(&mut chart)
}

/// The legend box of a panel (upper right, half-transparent).
fn legend<'a, 'b>(
    chart: &mut ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
) -> anyhow::Result<()>
where
    'b: 'a,
{
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK.mix(0.3))
        .label_font((FONT, 11))
        .draw()
        .map_err(err)?;
    Ok(())
}

fn clearance_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    t: &[f64],
    clearance: &[f64],
    d_safe: f64,
    stride: usize,
) -> anyhow::Result<()> {
    let t_end = t.last().copied().unwrap_or(1.0).max(1e-3);
    let finite = clearance.iter().any(|c| c.is_finite());
    // Clearances far from any obstacle say nothing; clip the axis at 4 d_safe (≥ 3 m).
    let top = range_of([clearance]).1.min((4.0 * d_safe).max(3.0));
    let lo = range_of([clearance]).0.min(0.0);
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(26)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, lo..top.max(d_safe * 1.2))
        .map_err(err)?;
    chart
        .configure_mesh()
        .y_desc("clearance (m)")
        .x_desc("t (s)")
        .label_style((FONT, 12))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(err)?;
    if finite {
        let pts: Vec<(f64, f64)> = t
            .iter()
            .zip(clearance)
            .step_by(stride)
            .filter(|(_, c)| c.is_finite())
            .map(|(x, c)| (*x, c.min(top)))
            .collect();
        chart
            .draw_series(LineSeries::new(pts, RESPONSE.stroke_width(1)))
            .map_err(err)?
            .label("nearest obstacle")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RESPONSE));
    } else {
        chart
            .draw_series(std::iter::once(Text::new(
                "no obstacles in this world",
                (t_end * 0.4, top * 0.5),
                (FONT, 14),
            )))
            .map_err(err)?;
    }
    chart
        .draw_series(DashedLineSeries::new(
            vec![(0.0, d_safe), (t_end, d_safe)],
            6,
            4,
            REFERENCE.stroke_width(1),
        ))
        .map_err(err)?
        .label(format!("d_safe = {d_safe} m"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], REFERENCE));
    legend(&mut chart)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_simulators_csv_and_unwraps_heading() {
        let text = "t_s,x,y,z,psi,u,v,w,r,u_d,v_d,w_d,psi_d,x_hat,y_hat,z_hat,clearance_m,bubbles\n\
                    0,0,0,0,3.1,0.1,0,0,0,0.2,0,0,-3.1,0,0,0,inf,3\n\
                    0.1,0,0,0,-3.1,0.2,0,0,0,0.2,0,0,3.1,0,0,0,2.5,3\n";
        let s = Series::parse(text).unwrap();
        assert_eq!(s.t, vec![0.0, 0.1]);
        assert_eq!(s.u, vec![0.1, 0.2]);
        assert!(s.clearance[0].is_infinite());
        let (psi, psi_d) = s.headings_deg();
        // 3.1 → −3.1 rad is a step of +0.083 rad across ±π, not −6.2 rad.
        assert!((psi[1] - psi[0] - (std::f64::consts::TAU - 6.2).to_degrees()).abs() < 1e-9);
        assert!(psi_d.iter().zip(&psi).all(|(d, p)| (d - p).abs() <= 180.0));
        let svg = draw(&s, "test", 1.5).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("d_safe = 1.5 m"));
    }

    #[test]
    fn rejects_a_csv_without_the_columns() {
        assert!(Series::parse("t_s,x\n0,1\n").is_err());
        assert!(Series::parse("").is_err());
    }
}
