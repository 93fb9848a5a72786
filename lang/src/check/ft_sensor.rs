//! The settings of an `ft_sensor` source (admittance, thesis Alg. 4 and Sec. 4.1): each known
//! key once, with its unit and range; every default filled ([`ir::Admittance::DEFAULT`]).
//!
//! | key | unit | range | level |
//! |---|---|---|---|
//! | `level` | `velocity` or `acceleration` | | |
//! | `force_deadband` | `N` | 0 ≤ f ≤ 100 N | both |
//! | `torque_deadband` | `Nm` | 0 ≤ τ ≤ 10 N·m | both |
//! | `force_admittance` | `m/Ns` | 0 < A ≤ 1 m/(N·s) | velocity |
//! | `torque_admittance` | `rad/Nms` | 0 < A ≤ 10 rad/(N·m·s) | velocity |
//! | `mass` | `kg` | 0 < M ≤ 1000 kg | acceleration |
//! | `inertia` | `kgm^2` | 0 < I ≤ 100 kg·m² | acceleration |
//! | `force_damping` | `Ns/m` | 0 < D ≤ 10⁴ N·s/m | acceleration |
//! | `torque_damping` | `Nms/rad` | 0 < D ≤ 1000 N·m·s/rad | acceleration |

use super::Checker;
use super::names;
use super::ranges::{
    MAX_APPARENT_DAMPING, MAX_APPARENT_INERTIA, MAX_FORCE_ADMITTANCE, MAX_FORCE_DEADBAND_N,
    MAX_TORQUE_ADMITTANCE, MAX_TORQUE_DEADBAND_NM, num,
};
use super::units::{Dim, Slot, qspan};
use crate::Diagnostic;
use crate::ast::{FtArg, FtValue};
use crate::ir::{Admittance, AdmittanceLevel};

/// The keys `ft_sensor(…)` takes.
pub const KEYS: [&str; 9] = [
    "level",
    "force_deadband",
    "torque_deadband",
    "force_admittance",
    "torque_admittance",
    "mass",
    "inertia",
    "force_damping",
    "torque_damping",
];

/// A numeric setting: its key, unit, whether zero is allowed, its upper bound, the level it
/// belongs to (`None`: both).
struct Setting {
    key: &'static str,
    dim: Dim,
    zero_ok: bool,
    max: f64,
    unit: &'static str,
    level: Option<AdmittanceLevel>,
}

const SETTINGS: [Setting; 8] = [
    Setting {
        key: "force_deadband",
        dim: Dim::Force,
        zero_ok: true,
        max: MAX_FORCE_DEADBAND_N,
        unit: "N",
        level: None,
    },
    Setting {
        key: "torque_deadband",
        dim: Dim::Torque,
        zero_ok: true,
        max: MAX_TORQUE_DEADBAND_NM,
        unit: "Nm",
        level: None,
    },
    Setting {
        key: "force_admittance",
        dim: Dim::LinAdmittance,
        zero_ok: false,
        max: MAX_FORCE_ADMITTANCE,
        unit: "m/Ns",
        level: Some(AdmittanceLevel::Velocity),
    },
    Setting {
        key: "torque_admittance",
        dim: Dim::AngAdmittance,
        zero_ok: false,
        max: MAX_TORQUE_ADMITTANCE,
        unit: "rad/Nms",
        level: Some(AdmittanceLevel::Velocity),
    },
    Setting {
        key: "mass",
        dim: Dim::Mass,
        zero_ok: false,
        max: MAX_APPARENT_INERTIA[0],
        unit: "kg",
        level: Some(AdmittanceLevel::Acceleration),
    },
    Setting {
        key: "inertia",
        dim: Dim::RotInertia,
        zero_ok: false,
        max: MAX_APPARENT_INERTIA[1],
        unit: "kgm^2",
        level: Some(AdmittanceLevel::Acceleration),
    },
    Setting {
        key: "force_damping",
        dim: Dim::LinDamping,
        zero_ok: false,
        max: MAX_APPARENT_DAMPING[0],
        unit: "Ns/m",
        level: Some(AdmittanceLevel::Acceleration),
    },
    Setting {
        key: "torque_damping",
        dim: Dim::AngDamping,
        zero_ok: false,
        max: MAX_APPARENT_DAMPING[1],
        unit: "Nms/rad",
        level: Some(AdmittanceLevel::Acceleration),
    },
];

fn level_name(level: AdmittanceLevel) -> &'static str {
    match level {
        AdmittanceLevel::Velocity => "velocity",
        AdmittanceLevel::Acceleration => "acceleration",
    }
}

impl Checker<'_> {
    /// The settings of `ft_sensor(args…)`, defaults filled; a wrong setting is reported and
    /// keeps its default.
    pub(crate) fn ft_sensor(&mut self, args: &[FtArg]) -> Admittance {
        let mut a = Admittance::DEFAULT;
        let mut seen: Vec<&str> = Vec::new();
        // The level first: which settings apply depends on it.
        for arg in args.iter().filter(|arg| arg.key.name == "level") {
            if seen.contains(&"level") {
                self.duplicate("level", arg.key.span);
                continue;
            }
            seen.push("level");
            match &arg.value {
                FtValue::Word(w) if w.name == "velocity" => a.level = AdmittanceLevel::Velocity,
                FtValue::Word(w) if w.name == "acceleration" => {
                    a.level = AdmittanceLevel::Acceleration;
                }
                FtValue::Word(w) => {
                    self.push(names::unknown("level", w, &["velocity", "acceleration"]));
                }
                FtValue::Quantity(q) => self.push(
                    Diagnostic::error(
                        "task::ir::wrong_unit",
                        "`level` is a word, not a quantity",
                        qspan(q),
                    )
                    .with_label("a quantity")
                    .with_help("write `level: velocity` or `level: acceleration`"),
                ),
            }
        }
        for arg in args.iter().filter(|arg| arg.key.name != "level") {
            let Some(setting) = SETTINGS.iter().find(|s| s.key == arg.key.name) else {
                self.push(names::unknown("argument", &arg.key, &KEYS));
                continue;
            };
            if seen.contains(&setting.key) {
                self.duplicate(setting.key, arg.key.span);
                continue;
            }
            seen.push(setting.key);
            let q = match &arg.value {
                FtValue::Quantity(q) => q,
                FtValue::Word(w) => {
                    self.push(
                        Diagnostic::error(
                            "task::ir::missing_unit",
                            format!("`{}` needs a value with a unit", setting.key),
                            w.span,
                        )
                        .with_label("a word")
                        .with_help(format!("write a number in `{}`", setting.unit)),
                    );
                    continue;
                }
            };
            if let Some(level) = setting.level
                && level != a.level
            {
                self.push(
                    Diagnostic::error(
                        "task::ir::ft_sensor_level",
                        format!(
                            "`{}` is a setting of `level: {}`, but this source runs at `level: {}`",
                            setting.key,
                            level_name(level),
                            level_name(a.level)
                        ),
                        arg.span,
                    )
                    .with_label("not used at this level")
                    .with_help(format!(
                        "write `level: {}`, or drop `{}`",
                        level_name(level),
                        setting.key
                    )),
                );
                continue;
            }
            let what = format!("`{}`", setting.key);
            let slot = Slot {
                what: &what,
                dims: &[setting.dim],
                required: true,
            };
            let Some(v) = self.scalar(q, &slot) else {
                continue;
            };
            let ok = v <= setting.max && (v > 0.0 || (setting.zero_ok && v == 0.0));
            let range = if setting.zero_ok {
                format!("from 0 to {} {}", num(setting.max), setting.unit)
            } else {
                format!("positive and at most {} {}", num(setting.max), setting.unit)
            };
            let shown = format!("{} {}", num(v), setting.unit);
            if !self.in_range(ok, &what, &shown, &range, qspan(q)) {
                continue;
            }
            let target = match setting.key {
                "force_deadband" => &mut a.deadband[0],
                "torque_deadband" => &mut a.deadband[1],
                "force_admittance" => &mut a.admittance[0],
                "torque_admittance" => &mut a.admittance[1],
                "mass" => &mut a.inertia[0],
                "inertia" => &mut a.inertia[1],
                "force_damping" => &mut a.damping[0],
                _ => &mut a.damping[1],
            };
            *target = v;
        }
        a
    }
}
