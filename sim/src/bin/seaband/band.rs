//! `--band paper|default`: which discretisation of the elastic band every world runs with.
//!
//! A world chooses its band with `[planner] discretization = "paper" | "length_weighted"`
//! (`seaband_planner::Discretization`); `--band` overrides that choice for one run of
//! `seaband run` or `seaband test`, so the paper's cases can be run side by side with the
//! band as printed (Eq. 10 and 18 per bubble) and with our default.

use seaband_planner::Discretization;
use seaband_sim::build::BuiltWorld;

/// The band a run uses, overriding the world's `[planner] discretization`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BandChoice {
    /// The band as printed: Eq. (10) springs of rest length `r_min` and the full Eq. (18)
    /// force on every bubble (`Discretization::Paper`).
    Paper,
    /// seaband's default band (`Discretization::LengthWeighted`).
    Default,
}

impl BandChoice {
    /// The planner's discretisation for this choice.
    pub fn discretization(self) -> Discretization {
        match self {
            BandChoice::Paper => Discretization::Paper,
            BandChoice::Default => Discretization::default(),
        }
    }

    /// Name used in reports (`paper` / `default`).
    pub fn name(self) -> &'static str {
        match self {
            BandChoice::Paper => "paper",
            BandChoice::Default => "default",
        }
    }
}

/// Applies `choice` (if any) to a built world; nothing else in the world changes.
pub fn apply(choice: Option<BandChoice>, built: &mut BuiltWorld) {
    if let Some(c) = choice {
        built.band.discretization = c.discretization();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world(name: &str, planner: &str) -> BuiltWorld {
        let dir = std::env::temp_dir().join(format!("seaband-band-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(
            &path,
            format!(
                "[world]\nduration_s = 1\n\n[vehicle]\nurdf = \"argus_mini\"\nstart = [0, 0, 3]\n\n\
                 [planner]\n{planner}\n\n[mission]\nwaypoints = [[5, 0, 3]]\n"
            ),
        )
        .unwrap();
        let (_, built) = seaband_sim::build::load(&path).unwrap_or_else(|e| panic!("{e}"));
        built
    }

    #[test]
    fn paper_overrides_a_default_world() {
        let mut b = world("field", "preset = \"field\"");
        assert_eq!(b.band.discretization, Discretization::LengthWeighted);
        let before = b.band.clone();
        apply(Some(BandChoice::Paper), &mut b);
        assert_eq!(b.band.discretization, Discretization::Paper);
        // Only the discretisation changes.
        let mut back = b.band.clone();
        back.discretization = before.discretization;
        assert_eq!(back, before);
    }

    #[test]
    fn default_overrides_a_paper_world_and_none_keeps_it() {
        let mut b = world("lab", "preset = \"lab\"\ndiscretization = \"paper\"");
        assert_eq!(b.band.discretization, Discretization::Paper);
        apply(None, &mut b);
        assert_eq!(b.band.discretization, Discretization::Paper);
        apply(Some(BandChoice::Default), &mut b);
        assert_eq!(b.band.discretization, Discretization::LengthWeighted);
        assert_eq!(
            BandChoice::Default.discretization(),
            Discretization::default()
        );
    }
}
