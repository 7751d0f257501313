//! Cases: the expansion of a spec into runs with stable ids and seeds.
//!
//! Case number `i` counts in mixed radix, worlds slowest, then the grid axes in file
//! order, then the draw, then the seed (fastest):
//! `i = ((w · n₁ + g₁) · n₂ + g₂ …) · D + d) · S + s`.
//! Its id names the same coordinates by value, e.g.
//! `field-virtual-obstacles/current_speed=0.1/current_dir=90/s3` (with `/dK` before the
//! seed when the spec has random draws): adding a value to an axis renumbers cases but
//! keeps the ids, and so the seeds, of the others.

use crate::hash::{case_seed, unit_draw};
use crate::path::PathError;
use crate::spec::{AxisValues, Spec, set_seed, value_label};

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Case number in the whole sweep (0-based).
    pub index: u64,
    /// Stable id.
    pub id: String,
    /// Index of the world in [`Spec::worlds`].
    pub world: usize,
    /// The value of each axis, in [`Spec::axes`] order.
    pub values: Vec<toml::Value>,
    /// Random draw number, if the spec has random axes.
    pub draw: Option<u32>,
    /// Seed number within the setting (0-based).
    pub seed_index: u32,
    /// The world seed this case runs with.
    pub seed: u64,
}

impl Spec {
    /// Number of cases.
    pub fn case_count(&self) -> u64 {
        let grid: u64 = self.axes.iter().map(|a| a.grid_len() as u64).product();
        self.worlds.len() as u64 * grid * u64::from(self.draws.max(1)) * u64::from(self.seeds)
    }

    /// Case number `index`, if it is below [`Spec::case_count`].
    pub fn case(&self, index: u64) -> Option<Case> {
        if index >= self.case_count() {
            return None;
        }
        let mut rest = index;
        let seed_index = (rest % u64::from(self.seeds)) as u32;
        rest /= u64::from(self.seeds);
        let draw = if self.draws > 0 {
            let d = (rest % u64::from(self.draws)) as u32;
            rest /= u64::from(self.draws);
            Some(d)
        } else {
            None
        };
        let mut grid = vec![0usize; self.axes.len()];
        for (i, a) in self.axes.iter().enumerate().rev() {
            let n = a.grid_len() as u64;
            grid[i] = (rest % n) as usize;
            rest /= n;
        }
        let world = rest as usize;
        let hash = self.hash();
        let mut id = self.worlds[world].key.clone();
        let mut values = Vec::with_capacity(self.axes.len());
        for (a, &g) in self.axes.iter().zip(&grid) {
            match &a.values {
                AxisValues::Grid(vs) => {
                    id.push_str(&format!("/{}={}", a.name, value_label(&vs[g])));
                    values.push(vs[g].clone());
                }
                AxisValues::Uniform { low, high } => {
                    let u = unit_draw(&hash, &a.name, draw.unwrap_or(0));
                    values.push(toml::Value::Float(low + (high - low) * u));
                }
            }
        }
        if let Some(d) = draw {
            id.push_str(&format!("/d{d}"));
        }
        id.push_str(&format!("/s{seed_index}"));
        let seed = case_seed(&hash, &id);
        Some(Case {
            index,
            id,
            world,
            values,
            draw,
            seed_index,
            seed,
        })
    }

    /// Every case, in order.
    pub fn cases(&self) -> impl Iterator<Item = Case> + '_ {
        (0..self.case_count()).filter_map(|i| self.case(i))
    }

    /// The case with id `id`.
    pub fn case_by_id(&self, id: &str) -> Option<Case> {
        self.cases().find(|c| c.id == id)
    }

    /// The world table of `case`: the world file with `[set]`, the case's axis values
    /// and its seed (`[world] seed`) applied.
    pub fn case_world(&self, case: &Case) -> Result<toml::Table, PathError> {
        let mut t = self.worlds[case.world].table.clone();
        for (p, v) in &self.set {
            p.set(&mut t, v.clone())?;
        }
        for (a, v) in self.axes.iter().zip(&case.values) {
            a.path.set(&mut t, v.clone())?;
        }
        set_seed(&mut t, case.seed);
        Ok(t)
    }
}
