//! From a thruster command to its steady-state force, as the simulator plugins
//! of the vehicle file define it (gz-sim `Thruster`, uuv_simulator
//! `ThrusterPlugin` with its conversion functions).
//!
//! The model itself works with forces ([`crate::Thruster`] `f_min`, `f_max`);
//! these conversions are what a file says about commands. The loader uses
//! them once, to turn command limits into force limits
//! ([`ThrustCommand::force_range_n`]), and returns them with the model
//! ([`crate::LoadedVehicle::thrust_commands`]) for a driver that must send
//! commands. Rotor dynamics (uuv `FirstOrder`, gz's PID on the propeller
//! joint) are not modelled: the force is the steady state.
//!
//! ```text
//! f = clamp(η_t · c(g · clamp(u, u_min, u_max)), f_lo, f_hi)
//! ```
//!
//! with `u` the command, `g` the input gain (uuv `gain · propeller_efficiency`),
//! `c` the conversion, `η_t` the output gain (uuv `thrust_efficiency`) and
//! `[f_lo, f_hi]` the force clamp (uuv `thrustMin`, `thrustMax`).

/// The conversion `c(x)` from the (scaled) command to thrust (N).
#[derive(Debug, Clone, PartialEq)]
pub enum ThrustConversion {
    /// The command is the force: `c(x) = x` (N). gz-sim's default mode.
    Force,
    /// `c(x) = k x |x|`: gz-sim with `<use_angvel_cmd>` (`x` = ω in rad/s,
    /// `k = K_T ρ D⁴`), uuv `Basic` (`k` = `rotorConstant`).
    Quadratic {
        /// `k` (N per command unit squared; N·s²/rad² for ω).
        k: f64,
    },
    /// uuv `Bessa` dead zone (Bessa et al. 2006), with `b = x |x|`:
    /// `c = k_l (b − δ_l)` for `b ≤ δ_l`, `c = k_r (b − δ_r)` for `b ≥ δ_r`,
    /// 0 between.
    DeadZone {
        /// `rotorConstantL` (≥ 0).
        k_left: f64,
        /// `rotorConstantR` (≥ 0).
        k_right: f64,
        /// `deltaL` (≤ 0).
        delta_left: f64,
        /// `deltaR` (≥ 0).
        delta_right: f64,
    },
    /// uuv `LinearInterp`: linear interpolation in a table sorted by input,
    /// constant beyond its ends.
    Table {
        /// Inputs, strictly increasing.
        input: Vec<f64>,
        /// Thrust at each input (N).
        force_n: Vec<f64>,
    },
}

impl ThrustConversion {
    /// `c(x)` (N). Never NaN for a finite or infinite `x` (a zero coefficient
    /// times an infinite command is 0).
    pub fn convert(&self, x: f64) -> f64 {
        match self {
            Self::Force => x,
            Self::Quadratic { k } => mul(*k, x * x.abs()),
            Self::DeadZone {
                k_left,
                k_right,
                delta_left,
                delta_right,
            } => {
                let b = x * x.abs();
                if b <= *delta_left {
                    mul(*k_left, b - delta_left)
                } else if b >= *delta_right {
                    mul(*k_right, b - delta_right)
                } else {
                    0.0
                }
            }
            Self::Table { input, force_n } => table(input, force_n, x),
        }
    }

    /// Inputs inside `(lo, hi)` where `c` may have an extremum (table breakpoints).
    fn breakpoints(&self, lo: f64, hi: f64) -> Vec<f64> {
        match self {
            Self::Table { input, .. } => input
                .iter()
                .copied()
                .filter(|&x| x > lo && x < hi)
                .collect(),
            _ => Vec::new(),
        }
    }
}

/// `a · b`, with `0 · ∞ = 0` (a zero gain silences an unbounded command).
fn mul(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 { 0.0 } else { a * b }
}

/// Linear interpolation in a table sorted by input (as the loader builds it);
/// for a hand-made table, extra entries of the longer list are ignored and a
/// repeated input takes the later output, so it never panics nor divides by 0.
fn table(input: &[f64], out: &[f64], x: f64) -> f64 {
    let n = input.len().min(out.len());
    let (input, out) = (&input[..n], &out[..n]);
    let (Some(&first), Some(&last)) = (input.first(), input.last()) else {
        return 0.0;
    };
    if x <= first {
        return out[0];
    }
    if x >= last {
        return out[n - 1];
    }
    // First index with input > x; x lies in [input[i−1], input[i]).
    let i = input.partition_point(|&v| v <= x).clamp(1, n - 1);
    let (x0, x1, y0, y1) = (input[i - 1], input[i], out[i - 1], out[i]);
    if x1 <= x0 {
        return y1;
    }
    y0 + (y1 - y0) * (x - x0) / (x1 - x0)
}

/// A thruster's command interface, as its plugin defines it.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrustCommand {
    /// The conversion `c`.
    pub conversion: ThrustConversion,
    /// Smallest command (command units; `−∞` when unclamped).
    pub command_min: f64,
    /// Largest command (command units; `+∞` when unclamped).
    pub command_max: f64,
    /// Gain on the clamped command before the conversion (uuv
    /// `gain × propeller_efficiency`; 1 for gz-sim).
    pub input_gain: f64,
    /// Gain on the converted force (uuv `thrust_efficiency`; 1 for gz-sim).
    pub output_gain: f64,
    /// Force clamp after the conversion (N; uuv `thrustMin`, `−∞` when absent).
    pub force_min_n: f64,
    /// Force clamp after the conversion (N; uuv `thrustMax`, `+∞` when absent).
    pub force_max_n: f64,
}

impl ThrustCommand {
    /// A command that is the force, limited to `[min_n, max_n]` (gz-sim's default mode).
    pub fn force(min_n: f64, max_n: f64) -> Self {
        Self {
            conversion: ThrustConversion::Force,
            command_min: min_n,
            command_max: max_n,
            input_gain: 1.0,
            output_gain: 1.0,
            force_min_n: f64::NEG_INFINITY,
            force_max_n: f64::INFINITY,
        }
    }

    /// Steady-state force (N) for `command`; a NaN command gives 0 N (gz-sim
    /// and uuv treat NaN commands as 0 as well).
    pub fn force_n(&self, command: f64) -> f64 {
        let u = if command.is_nan() { 0.0 } else { command };
        // max/min, not clamp: clamp panics on an inverted range.
        let u = u.max(self.command_min).min(self.command_max);
        self.clamp_force(mul(
            self.output_gain,
            self.conversion.convert(mul(self.input_gain, u)),
        ))
    }

    fn clamp_force(&self, f: f64) -> f64 {
        f.max(self.force_min_n).min(self.force_max_n)
    }

    /// The force range `[f_min, f_max]` (N) over all commands: the extremes of
    /// the chain at the command limits and at the table breakpoints between
    /// them. Bounds may be infinite (an unclamped quadratic conversion).
    pub fn force_range_n(&self) -> (f64, f64) {
        let a = mul(self.input_gain, self.command_min);
        let b = mul(self.input_gain, self.command_max);
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        let mut xs = vec![lo, hi];
        xs.extend(self.conversion.breakpoints(lo, hi));
        let fs = xs
            .iter()
            .map(|&x| self.clamp_force(mul(self.output_gain, self.conversion.convert(x))));
        let (mut f_min, mut f_max) = (f64::INFINITY, f64::NEG_INFINITY);
        for f in fs {
            f_min = f_min.min(f);
            f_max = f_max.max(f);
        }
        (f_min, f_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uuv(conversion: ThrustConversion) -> ThrustCommand {
        ThrustCommand {
            conversion,
            command_min: f64::NEG_INFINITY,
            command_max: f64::INFINITY,
            input_gain: 1.0,
            output_gain: 1.0,
            force_min_n: f64::NEG_INFINITY,
            force_max_n: f64::INFINITY,
        }
    }

    #[test]
    fn basic_conversion_is_k_x_abs_x_and_clamps() {
        let mut c = uuv(ThrustConversion::Quadratic { k: 0.00031 });
        assert_eq!(c.force_n(100.0), 3.1);
        assert_eq!(c.force_n(-100.0), -3.1);
        assert_eq!(c.force_range_n(), (f64::NEG_INFINITY, f64::INFINITY));
        c.command_min = -200.0;
        c.command_max = 300.0;
        c.input_gain = 0.5;
        c.output_gain = 0.8;
        // f = 0.8 · 0.00031 · (0.5 u)².
        assert!((c.force_n(1000.0) - 0.8 * 0.00031 * 150.0 * 150.0).abs() < 1e-12);
        let (lo, hi) = c.force_range_n();
        assert!((lo + 0.8 * 0.00031 * 100.0 * 100.0).abs() < 1e-12);
        assert!((hi - 0.8 * 0.00031 * 150.0 * 150.0).abs() < 1e-12);
        c.force_max_n = 4.0;
        assert_eq!(c.force_range_n().1, 4.0);
        assert_eq!(c.force_n(f64::NAN), 0.0);
    }

    #[test]
    fn negative_coefficient_flips_the_range() {
        // gz-sim use_angvel_cmd with a negative thrust coefficient.
        let c = ThrustCommand {
            conversion: ThrustConversion::Quadratic { k: -2.0 },
            command_min: -1.0,
            command_max: 3.0,
            ..uuv(ThrustConversion::Force)
        };
        assert_eq!(c.force_range_n(), (-18.0, 2.0));
    }

    #[test]
    fn dead_zone_is_zero_inside_and_shifted_outside() {
        let c = uuv(ThrustConversion::DeadZone {
            k_left: 2.0,
            k_right: 3.0,
            delta_left: -1.0,
            delta_right: 4.0,
        });
        assert_eq!(c.force_n(1.5), 0.0); // b = 2.25 < 4
        assert_eq!(c.force_n(3.0), 3.0 * (9.0 - 4.0));
        assert_eq!(c.force_n(-2.0), 2.0 * (-4.0 + 1.0));
        assert_eq!(c.force_n(-0.5), 0.0);
    }

    #[test]
    fn hand_made_commands_never_panic_nor_make_nan() {
        let c = ThrustCommand {
            command_min: 5.0,
            command_max: -5.0, // inverted
            ..uuv(ThrustConversion::Table {
                input: vec![0.0, 0.0, 1.0],
                force_n: vec![1.0, 2.0], // shorter, repeated input
            })
        };
        for u in [-10.0, 0.0, 0.5, 10.0, f64::INFINITY, f64::NAN] {
            assert!(!c.force_n(u).is_nan(), "{u}");
        }
        let (lo, hi) = c.force_range_n();
        assert!(!lo.is_nan() && !hi.is_nan());
    }

    #[test]
    fn table_interpolates_and_its_range_sees_interior_extremes() {
        let c = ThrustCommand {
            command_min: -10.0,
            command_max: 10.0,
            ..uuv(ThrustConversion::Table {
                input: vec![-5.0, 0.0, 2.0, 5.0],
                force_n: vec![-40.0, 0.0, 60.0, 50.0],
            })
        };
        assert_eq!(c.force_n(1.0), 30.0);
        assert_eq!(c.force_n(3.5), 55.0);
        assert_eq!(c.force_n(-100.0), -40.0);
        assert_eq!(c.force_n(100.0), 50.0);
        // The maximum is at the breakpoint 2.0, not at a command limit.
        assert_eq!(c.force_range_n(), (-40.0, 60.0));
    }
}
