//! Where a recording goes: the value of the CLI's `--rerun` option.
//!
//! The type and its parser are `seaband_gnc::layout`'s ([`RerunTarget`],
//! [`ParseTargetError`]), the same that read the driver's `[log] rerun`; this module adds
//! the simulator's default file name.

use std::path::Path;

pub use seaband_gnc::layout::{ParseTargetError, RerunTarget};

/// The default of the main job: save `<runs_dir>/<world_name>.rrd`.
///
/// Characters of `world_name` that are awkward in file names (path separators,
/// spaces, control characters) become `_`; an empty name gives `run.rrd`.
pub fn save_under(runs_dir: &Path, world_name: &str) -> RerunTarget {
    let stem: String = world_name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    let stem = if stem.is_empty() {
        "run".to_owned()
    } else {
        stem
    };
    let file = runs_dir.join(format!("{stem}.rrd"));
    RerunTarget::Save(file.to_string_lossy().into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_save_path_is_under_runs() {
        let save = |s: &str| RerunTarget::Save(s.to_owned());
        assert_eq!(
            save_under(Path::new("runs"), "field-virtual-obstacles"),
            save("runs/field-virtual-obstacles.rrd")
        );
        assert_eq!(
            save_under(Path::new("runs"), "a/b c"),
            save("runs/a_b_c.rrd")
        );
        assert_eq!(save_under(Path::new("runs"), ""), save("runs/run.rrd"));
    }
}
