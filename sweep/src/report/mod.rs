//! The sweep report: one self-contained HTML page (inline SVG plots, inline CSS, no
//! external resource) with
//!
//! * the success rate per value of each axis, with 95 % Wilson intervals;
//! * a heatmap of the success rate over two axes;
//! * the distributions of the smallest clearance and of the time to goal;
//! * the worst cases, each with the one line that replays it in the Rerun viewer;
//!
//! and the same numbers as Markdown tables ([`markdown`]) for documents. A small
//! script at the end of the page writes, once the page is laid out, how many plots it
//! holds and their rendered sizes into attributes of `<body>` (`data-plots-expected`,
//! `data-plots`, `data-plots-drawn`, `data-plot-sizes`), so a headless browser can check
//! that they render (`scripts/check-report.sh`).

pub mod plots;
pub mod stats;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::SweepError;
use crate::table::{Role, Table};
use stats::{Groups, Rate};

/// Options of the report.
#[derive(Debug, Clone, Default)]
pub struct ReportOptions {
    /// The spec path in replay commands (default: the one the table records).
    pub spec: Option<String>,
    /// Worst cases to list (default: the spec's, 10).
    pub worst: Option<usize>,
    /// Also write each plot as an SVG file into this directory.
    pub svg_dir: Option<PathBuf>,
}

/// A drawn report.
#[derive(Debug, Clone)]
pub struct Report {
    /// The page.
    pub html: String,
    /// The plots: file name and SVG text.
    pub plots: Vec<(String, String)>,
    /// The summary tables as Markdown.
    pub markdown: String,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Quotes `s` for a POSIX shell when it needs it.
fn shell_quote(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-=:+,".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The command that replays case `case_id` of the spec at `spec` in the Rerun viewer.
pub fn replay_command(spec: &str, case_id: &str, spec_hash: &str) -> String {
    let spec = if spec.is_empty() { "SPEC.toml" } else { spec };
    let mut s = format!(
        "seaband sweep replay {} {}",
        shell_quote(spec),
        shell_quote(case_id)
    );
    if spec_hash.len() >= 12 {
        s.push_str(&format!(" --hash {}", &spec_hash[..12]));
    }
    s.push_str(" --rerun spawn");
    s
}

fn slug(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect::<String>()
        .split('-')
        .filter(|p| !p.is_empty())
        .collect::<Vec<_>>()
        .join("-")
}

fn pct(r: &Rate) -> String {
    let (lo, hi) = r.wilson();
    format!(
        "{:.0} % ({}/{}; {:.0}–{:.0} %)",
        r.value() * 100.0,
        r.k,
        r.n,
        lo * 100.0,
        hi * 100.0
    )
}

fn fmt_opt(x: Option<f64>, unit: &str) -> String {
    x.map_or("–".into(), |v| format!("{v:.2}{unit}"))
}

/// Draws the report of `table`.
pub fn render(table: &Table, options: &ReportOptions) -> Result<Report, SweepError> {
    let meta = &table.meta;
    let spec = options.spec.clone().unwrap_or_else(|| meta.spec.clone());
    let n = table.rows.len();
    let succeeded = table
        .rows
        .iter()
        .filter(|r| stats::success(table, r))
        .count();
    let errors = table.column("status").map_or(0, |c| {
        c.iter().filter(|x| x.as_str() == Some("error")).count()
    });
    let total = Rate { n, k: succeeded };

    let mut plots: Vec<(String, String, String)> = Vec::new(); // (file, title, svg)
    let mut md = String::new();
    let _ = writeln!(
        md,
        "**{}**: {} cases, {} succeeded, {} failed, {} with an error; success rate {}.\n",
        meta.sweep,
        n,
        succeeded,
        n - succeeded - errors,
        errors,
        pct(&total)
    );

    // Per axis.
    let axes: Vec<usize> = (0..meta.columns.len())
        .filter(|&i| meta.columns[i].role == Role::Axis)
        .collect();
    let mut axis_tables = String::new();
    for &a in &axes {
        let g = stats::groups(table, a);
        let r = stats::rates(table, &g);
        let name = &meta.columns[a].name;
        plots.push((
            format!("success-per-{}.svg", slug(name)),
            format!("Success rate per {name}"),
            plots::success_per_value(&g, &r)?,
        ));
        let _ = writeln!(md, "| {name} | success rate (95 % interval) |\n|---|---|");
        let _ = writeln!(
            axis_tables,
            "<table><tr><th>{}</th><th>success rate (95 % interval)</th></tr>",
            esc(name)
        );
        for (l, x) in g.labels.iter().zip(&r) {
            let _ = writeln!(md, "| {l} | {} |", pct(x));
            let _ = writeln!(
                axis_tables,
                "<tr><td>{}</td><td>{}</td></tr>",
                esc(l),
                pct(x)
            );
        }
        md.push('\n');
        axis_tables.push_str("</table>\n");
    }

    // Heatmap.
    let mut heat_note = String::new();
    if let Some((x, y)) = stats::heatmap_axes(table) {
        let (gx, gy) = (stats::groups(table, x), stats::groups(table, y));
        let r2 = stats::rates2(table, &gx, &gy);
        plots.push((
            "heatmap.svg".into(),
            format!("Success rate over {} × {}", gx.axis, gy.axis),
            plots::heatmap(&gx, &gy, &r2)?,
        ));
        md.push_str(&markdown_grid(&gx, &gy, &r2));
    } else {
        heat_note = "<p class=\"note\">No heatmap: the sweep has fewer than two axes with more than one value.</p>".into();
    }

    // Distributions.
    let mut dist_md = String::from(
        "| metric | cases | min | 5 % | median | 95 % | max |\n|---|---|---|---|---|---|---|\n",
    );
    for (col, title, desc) in [
        (
            "min_clearance_m",
            "Smallest clearance to any obstacle",
            "min clearance (m)",
        ),
        (
            "time_to_goal_s",
            "Time to goal (cases that reached it)",
            "time to goal (s)",
        ),
    ] {
        if let Some((ok, bad)) = stats::split_values(table, col) {
            plots.push((
                format!("distribution-{}.svg", slug(col)),
                title.into(),
                plots::histogram(title, desc, &ok, &bad)?,
            ));
            let mut all: Vec<f64> = ok.iter().chain(&bad).copied().collect();
            all.sort_by(f64::total_cmp);
            let q = |p| fmt_opt(stats::quantile(&all, p), "");
            let _ = writeln!(
                dist_md,
                "| {col} | {} | {} | {} | {} | {} | {} |",
                all.len(),
                q(0.0),
                q(0.05),
                q(0.5),
                q(0.95),
                q(1.0)
            );
        }
    }
    md.push_str(&dist_md);
    md.push('\n');

    // Worst cases.
    let worst_n = options.worst.unwrap_or(meta.worst);
    let worst = stats::worst(table, worst_n);
    let col = |name: &str| meta.column(name);
    let (c_id, c_status, c_err, c_fail, c_clear, c_time, c_seed) = (
        col("case_id"),
        col("status"),
        col("error"),
        col("failed_expectations"),
        col("min_clearance_m"),
        col("time_to_goal_s"),
        col("seed"),
    );
    let cell = |r: &[crate::Cell], c: Option<usize>| c.map(|i| r[i].label()).unwrap_or_default();
    let mut worst_html = String::from(
        "<table class=\"worst\"><tr><th>#</th><th>case</th><th>min clearance (m)</th><th>time to goal (s)</th><th>seed</th></tr>\n",
    );
    let _ = writeln!(
        md,
        "Worst cases:\n\n| case | outcome | min clearance (m) | time to goal (s) | replay |\n|---|---|---|---|---|"
    );
    for (rank, &i) in worst.iter().enumerate() {
        let r = &table.rows[i];
        let id = cell(r, c_id);
        let outcome = if c_status.is_some_and(|s| r[s].as_str() == Some("error")) {
            format!("error: {}", cell(r, c_err))
        } else if stats::success(table, r) {
            "passed".into()
        } else {
            let f = cell(r, c_fail);
            if f.is_empty() {
                "failed".into()
            } else {
                format!("failed: {f}")
            }
        };
        let cmd = replay_command(&spec, &id, &meta.spec_hash);
        // Display only: the table keeps every digit.
        let num = |c: Option<usize>, digits: usize| {
            c.and_then(|i| r[i].as_f64())
                .map_or("–".to_string(), |x| format!("{x:.digits$}"))
        };
        let _ = writeln!(
            worst_html,
            "<tr><td rowspan=\"2\">{}</td><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td></tr>\n\
             <tr class=\"detail\"><td colspan=\"4\">{}<code class=\"cmd\">{}</code></td></tr>",
            rank + 1,
            esc(&id),
            num(c_clear, 3),
            num(c_time, 1),
            esc(&cell(r, c_seed)),
            esc(&outcome),
            esc(&cmd)
        );
        let one_line = outcome.replace('\n', " ").replace('|', "\\|");
        let _ = writeln!(
            md,
            "| `{id}` | {one_line} | {} | {} | `{cmd}` |",
            num(c_clear, 3),
            num(c_time, 1)
        );
    }
    worst_html.push_str("</table>\n");

    // The page.
    let mut html = String::new();
    let title = format!("seaband sweep report: {}", meta.sweep);
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n<style>{}</style></head>\n<body data-plots-expected=\"{}\">\n",
        esc(&title),
        CSS,
        plots.len()
    );
    let _ = writeln!(html, "<h1>{}</h1>", esc(&title));
    if !meta.description.is_empty() {
        let _ = writeln!(html, "<p>{}</p>", esc(&meta.description));
    }
    let _ = writeln!(
        html,
        "<table class=\"summary\"><tr><th>spec</th><td><code>{}</code></td></tr><tr><th>spec hash</th><td><code>{}</code></td></tr>\
         <tr><th>cases</th><td>{n} (of {} in the sweep)</td></tr><tr><th>succeeded</th><td>{}</td></tr>\
         <tr><th>failed</th><td>{}</td></tr><tr><th>error</th><td>{errors}</td></tr></table>",
        esc(if spec.is_empty() {
            "(unknown: a CSV table)"
        } else {
            &spec
        }),
        esc(if meta.spec_hash.is_empty() {
            "–"
        } else {
            &meta.spec_hash
        }),
        meta.cases_total,
        pct(&total),
        n - succeeded - errors,
    );
    html.push_str("<p class=\"note\">A case succeeds when it ran and every expectation of its world held; a case that stopped with an error counts as a failure. Intervals are 95 % Wilson score intervals.</p>\n");
    let figure = |html: &mut String, p: &(String, String, String)| {
        let _ = writeln!(
            html,
            "<figure class=\"plot\" id=\"{}\">{}<figcaption>{}</figcaption></figure>",
            esc(&p.0),
            p.2,
            esc(&p.1)
        );
    };
    html.push_str("<h2>Success rate per axis value</h2>\n<div class=\"row\">\n");
    for p in plots.iter().filter(|p| p.0.starts_with("success-per-")) {
        figure(&mut html, p);
    }
    html.push_str("</div>\n");
    if axes.is_empty() {
        html.push_str("<p class=\"note\">The sweep has no axes.</p>\n");
    }
    html.push_str(&axis_tables);
    html.push_str("<h2>Two axes</h2>\n");
    for p in plots.iter().filter(|p| p.0 == "heatmap.svg") {
        figure(&mut html, p);
    }
    html.push_str(&heat_note);
    html.push_str("<h2>Distributions</h2>\n<div class=\"row\">\n");
    for p in plots.iter().filter(|p| p.0.starts_with("distribution-")) {
        figure(&mut html, p);
    }
    html.push_str("</div>\n");
    let _ = writeln!(
        html,
        "<h2>Worst {} cases</h2>\n<p>Errors first, then failures, by smallest clearance. Each line replays its case in the Rerun viewer.</p>",
        worst.len()
    );
    html.push_str(&worst_html);
    html.push_str(SCRIPT);
    html.push_str("</body></html>\n");

    Ok(Report {
        html,
        plots: plots.into_iter().map(|(f, _, s)| (f, s)).collect(),
        markdown: md,
    })
}

fn markdown_grid(gx: &Groups, gy: &Groups, r: &[Vec<Rate>]) -> String {
    let mut s = format!("| {} \\ {} |", gy.axis, gx.axis);
    for l in &gx.labels {
        s.push_str(&format!(" {l} |"));
    }
    s.push_str("\n|---|");
    s.push_str(&"---|".repeat(gx.labels.len()));
    s.push('\n');
    for (j, ly) in gy.labels.iter().enumerate() {
        s.push_str(&format!("| {ly} |"));
        for row in r {
            let x = row[j];
            if x.n == 0 {
                s.push_str(" – |");
            } else {
                s.push_str(&format!(" {:.0} % ({}/{}) |", x.value() * 100.0, x.k, x.n));
            }
        }
        s.push('\n');
    }
    s.push('\n');
    s
}

/// Draws the report of `table` and writes it to `out` (and the plots to
/// `options.svg_dir`, if given).
pub fn write_report(
    table: &Table,
    out: &Path,
    options: &ReportOptions,
) -> Result<Report, SweepError> {
    let report = render(table, options)?;
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SweepError::Io { path, source }
    };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    crate::store::write_atomically(out, report.html.as_bytes())?;
    if let Some(dir) = &options.svg_dir {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        for (name, svg) in &report.plots {
            let p = dir.join(name);
            std::fs::write(&p, svg).map_err(io(&p))?;
        }
    }
    Ok(report)
}

const CSS: &str = "body{font-family:sans-serif;margin:2em auto;max-width:1340px;color:#222;padding:0 1em}\
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ccc}\
table{border-collapse:collapse;margin:.6em 0 .6em 0;font-size:.9em;display:inline-table;vertical-align:top;margin-right:1.5em}\
td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left}th{background:#f4f4f4}\
.row{display:flex;flex-wrap:wrap;gap:1em}figure.plot{margin:0}figure.plot svg{display:block;border:1px solid #eee}\
figcaption{font-size:.85em;color:#555}.note{color:#555;font-size:.9em}\
table.worst{display:table;width:100%}table.worst td{vertical-align:top}\
tr.detail td{color:#444;padding-bottom:.6em}\
code.cmd{display:block;margin-top:.3em;padding:.3em .5em;background:#f6f6f6;font-size:.85em;white-space:pre;overflow-x:auto;color:#000}";

/// Reports, once laid out, how many plots rendered and at what size.
const SCRIPT: &str = "<script>\n(function () {\n\
  var svgs = document.querySelectorAll('figure.plot > svg');\n\
  var sizes = [], drawn = 0;\n\
  for (var i = 0; i < svgs.length; i++) {\n\
    var b = svgs[i].getBoundingClientRect();\n\
    var marks = svgs[i].querySelectorAll('rect, path, polyline, line, text').length;\n\
    sizes.push(Math.round(b.width) + 'x' + Math.round(b.height) + ':' + marks);\n\
    if (b.width > 0 && b.height > 0 && marks > 0) drawn++;\n\
  }\n\
  document.body.setAttribute('data-plots', String(svgs.length));\n\
  document.body.setAttribute('data-plots-drawn', String(drawn));\n\
  document.body.setAttribute('data-plot-sizes', sizes.join(' '));\n\
})();\n</script>\n";

/// The summary tables of `table` as Markdown (for `docs/`).
pub fn markdown(table: &Table, options: &ReportOptions) -> Result<String, SweepError> {
    render(table, options).map(|r| r.markdown)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replay_commands_are_quoted_for_the_shell() {
        assert_eq!(
            replay_command("sweeps/a.toml", "w/k=1/s0", "0123456789abcdef"),
            "seaband sweep replay sweeps/a.toml w/k=1/s0 --hash 0123456789ab --rerun spawn"
        );
        assert_eq!(
            replay_command("a b.toml", "w/mode=it's/s0", ""),
            "seaband sweep replay 'a b.toml' 'w/mode=it'\\''s/s0' --rerun spawn"
        );
        assert_eq!(slug("clearance.O1"), "clearance-o1");
    }
}
