//! The units table: each unit's dimension and its factor to SI, and checking a quantity's unit
//! against the dimension its slot expects.

use super::Checker;
use super::ranges::{MAX_LENGTH_M, num};
use crate::ast::{Quantity, QuantityValue};
use crate::{Diagnostic, Span};

/// Physical dimensions of the units the language knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Dim {
    Length,
    Angle,
    Time,
    PerTime,
    PerTime2,
    Force,
    Torque,
    LinVel,
    LinAcc,
    AngVel,
    AngAcc,
    ForceRate,
    TorqueRate,
    Mass,
    RotInertia,
    LinDamping,
    AngDamping,
    LinAdmittance,
    AngAdmittance,
    LinStiffness,
    AngStiffness,
}

impl Dim {
    /// The dimension in words.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Dim::Length => "a length",
            Dim::Angle => "an angle",
            Dim::Time => "a time",
            Dim::PerTime => "a frequency (1/time)",
            Dim::PerTime2 => "1/time²",
            Dim::Force => "a force",
            Dim::Torque => "a torque",
            Dim::LinVel => "a linear velocity",
            Dim::LinAcc => "a linear acceleration",
            Dim::AngVel => "an angular velocity",
            Dim::AngAcc => "an angular acceleration",
            Dim::ForceRate => "a force rate",
            Dim::TorqueRate => "a torque rate",
            Dim::Mass => "a mass",
            Dim::RotInertia => "a moment of inertia",
            Dim::LinDamping => "a linear damping (force per velocity)",
            Dim::AngDamping => "an angular damping (torque per angular velocity)",
            Dim::LinAdmittance => "a linear admittance (velocity per force)",
            Dim::AngAdmittance => "an angular admittance (angular velocity per torque)",
            Dim::LinStiffness => "a linear stiffness (force per length)",
            Dim::AngStiffness => "an angular stiffness (torque per angle)",
        }
    }
}

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Every unit: its text, dimension and factor to SI.
pub(crate) const UNITS: &[(&str, Dim, f64)] = &[
    ("m", Dim::Length, 1.0),
    ("rad", Dim::Angle, 1.0),
    ("deg", Dim::Angle, DEG),
    ("s", Dim::Time, 1.0),
    ("ms", Dim::Time, 1e-3),
    ("Hz", Dim::PerTime, 1.0),
    ("N", Dim::Force, 1.0),
    ("Nm", Dim::Torque, 1.0),
    ("m/s", Dim::LinVel, 1.0),
    ("m/s^2", Dim::LinAcc, 1.0),
    ("rad/s", Dim::AngVel, 1.0),
    ("rad/s^2", Dim::AngAcc, 1.0),
    ("deg/s", Dim::AngVel, DEG),
    ("deg/s^2", Dim::AngAcc, DEG),
    ("N/s", Dim::ForceRate, 1.0),
    ("Nm/s", Dim::TorqueRate, 1.0),
    ("1/s", Dim::PerTime, 1.0),
    ("1/s^2", Dim::PerTime2, 1.0),
    ("1/ms", Dim::PerTime, 1e3),
    ("kg", Dim::Mass, 1.0),
    ("kgm^2", Dim::RotInertia, 1.0),
    ("Ns/m", Dim::LinDamping, 1.0),
    ("Nms/rad", Dim::AngDamping, 1.0),
    ("m/Ns", Dim::LinAdmittance, 1.0),
    ("rad/Nms", Dim::AngAdmittance, 1.0),
    ("N/m", Dim::LinStiffness, 1.0),
    ("Nm/rad", Dim::AngStiffness, 1.0),
];

/// The dimension and SI factor of a unit, `None` for a unit the table does not know (the
/// parser has reported it already).
pub(crate) fn lookup(text: &str) -> Option<(Dim, f64)> {
    UNITS
        .iter()
        .find(|(t, _, _)| *t == text)
        .map(|(_, d, f)| (*d, *f))
}

/// The units that have one of `dims`, as "`m`, `ms`".
pub(crate) fn units_of(dims: &[Dim]) -> String {
    let names: Vec<String> = UNITS
        .iter()
        .filter(|(_, d, _)| dims.contains(d))
        .map(|(t, _, _)| format!("`{t}`"))
        .collect();
    names.join(", ")
}

/// The text of a quantity without trailing blanks: its value and, if written, its unit.
pub(crate) fn qspan(q: &Quantity) -> Span {
    let value = match &q.value {
        QuantityValue::Scalar(n) => n.span,
        QuantityValue::Vector(v) => v.span,
    };
    let end = q.unit.as_ref().map_or(value.end, |u| u.span.end);
    Span::new(value.file, value.start, end)
}

/// What a slot expects of a quantity.
pub(crate) struct Slot<'a> {
    /// The slot in words: "`rate`", "a position bound".
    pub what: &'a str,
    /// The allowed dimensions; empty means the value takes no unit.
    pub dims: &'a [Dim],
    /// Whether the value must have a unit.
    pub required: bool,
}

impl Checker<'_> {
    /// The quantity's values in SI (one for a scalar), or `None` after reporting a wrong or
    /// missing unit. An unknown unit (reported by the parser) is taken as SI.
    pub(crate) fn quantity(&mut self, q: &Quantity, slot: &Slot) -> Option<Vec<f64>> {
        let values: Vec<f64> = match &q.value {
            QuantityValue::Scalar(n) => vec![n.value],
            QuantityValue::Vector(v) => v.elements.iter().map(|n| n.value).collect(),
        };
        let factor = match &q.unit {
            None if slot.required => {
                self.push(
                    Diagnostic::error(
                        "task::ir::missing_unit",
                        format!("{} needs a unit", slot.what),
                        qspan(q),
                    )
                    .with_label("no unit")
                    .with_help(format!(
                        "write one of {} after the value",
                        units_of(slot.dims)
                    )),
                );
                return None;
            }
            None => 1.0,
            Some(unit) => match lookup(&unit.text) {
                None => 1.0,
                Some((dim, factor)) if slot.dims.contains(&dim) => factor,
                Some((dim, _)) => {
                    let help = if slot.dims.is_empty() {
                        "drop the unit: this value is a plain number".to_string()
                    } else {
                        format!("write one of {}", units_of(slot.dims))
                    };
                    let wants = if slot.dims.is_empty() {
                        "takes no unit".to_string()
                    } else {
                        let names: Vec<&str> = slot.dims.iter().map(|d| d.name()).collect();
                        format!("wants {}", names.join(" or "))
                    };
                    self.push(
                        Diagnostic::error(
                            "task::ir::wrong_unit",
                            format!(
                                "{} {wants}, but `{}` is {}",
                                slot.what,
                                unit.text,
                                dim.name()
                            ),
                            unit.span,
                        )
                        .with_label(format!("{} here", dim.name()))
                        .with_help(help),
                    );
                    return None;
                }
            },
        };
        let dim = match &q.unit {
            Some(unit) => lookup(&unit.text).map(|(d, _)| d),
            None => slot.dims.first().copied().filter(|_| slot.dims.len() == 1),
        };
        let si: Vec<f64> = values.into_iter().map(|v| v * factor).collect();
        let spans: Vec<Span> = match &q.value {
            QuantityValue::Vector(v) if v.elements.len() == si.len() => {
                v.elements.iter().map(|n| n.span).collect()
            }
            _ => vec![qspan(q); si.len()],
        };
        let mut ok = true;
        for (v, span) in si.iter().zip(spans) {
            if !v.is_finite() {
                ok &= self.in_range(
                    false,
                    slot.what,
                    "not a finite number in SI",
                    "finite",
                    span,
                );
            } else if dim == Some(Dim::Length) && v.abs() > MAX_LENGTH_M {
                let range = format!("at most {MAX_LENGTH_M} m in magnitude");
                ok &= self.in_range(false, slot.what, &format!("{} m", num(*v)), &range, span);
            }
        }
        ok.then_some(si)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_converts_to_si() {
        assert_eq!(lookup("ms"), Some((Dim::Time, 1e-3)));
        assert_eq!(lookup("1/ms"), Some((Dim::PerTime, 1e3)));
        let (d, f) = lookup("deg/s").unwrap();
        assert_eq!(d, Dim::AngVel);
        assert!((f * 180.0 - std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(lookup("furlong"), None);
        assert_eq!(UNITS.len(), 27);
    }

    #[test]
    fn lists_units_of_a_dimension() {
        assert_eq!(units_of(&[Dim::Time]), "`s`, `ms`");
        assert_eq!(units_of(&[Dim::PerTime]), "`Hz`, `1/s`, `1/ms`");
    }
}
