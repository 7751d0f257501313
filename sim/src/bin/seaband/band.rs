//! `--band paper|default`: which elastic band every world runs with.
//!
//! A world chooses its band with `[planner] discretization`, `step_rule` and
//! `max_iterations` (`seaband_planner::BandParams`); `--band` overrides those three for one
//! run of `seaband run` or `seaband test` (every other parameter stays the world's), so the
//! paper's cases can be run side by side with the band as printed
//! ([`BandParams::as_printed`]) and with our default ([`BandParams::with_default_band`]).

use seaband_planner::BandParams;
use seaband_sim::build::BuiltWorld;

/// The band a run uses, overriding the world's `[planner] discretization`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BandChoice {
    /// The band as printed: Eq. (10) springs of rest length `r_min`, the full Eq. (18) force
    /// on every bubble, one Gauss–Seidel pass of Algorithm 1 lines 10–14 per update
    /// (`BandParams::as_printed`).
    Paper,
    /// seaband's default band (`Discretization::LengthWeighted`, `StepRule::Chain`, up to 100
    /// iterations per update; `BandParams::with_default_band`).
    Default,
}

impl BandChoice {
    /// `params` with this band.
    pub fn apply_to(self, params: BandParams) -> BandParams {
        match self {
            BandChoice::Paper => params.as_printed(),
            BandChoice::Default => params.with_default_band(),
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
        built.band = c.apply_to(built.band.clone());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use seaband_planner::Discretization;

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
        assert_eq!(b.band, before.clone().as_printed());
        assert_eq!(b.band.discretization, Discretization::Paper);
        // Only the band changes: back to the default band is the world as loaded.
        apply(Some(BandChoice::Default), &mut b);
        assert_eq!(b.band, before);
    }

    #[test]
    fn default_overrides_a_paper_world_and_none_keeps_it() {
        let mut b = world("lab", "preset = \"lab\"\ndiscretization = \"paper\"");
        assert_eq!(b.band.discretization, Discretization::Paper);
        apply(None, &mut b);
        assert_eq!(b.band.discretization, Discretization::Paper);
        let k_seafloor = b.band.k_seafloor;
        apply(Some(BandChoice::Default), &mut b);
        assert_eq!(b.band.discretization, Discretization::LengthWeighted);
        assert_eq!(b.band.max_iterations, BandParams::default().max_iterations);
        assert_eq!(b.band.k_seafloor, k_seafloor);
    }
}
