//! SI base-unit exponents of the units models use, for `<UnitDefinitions>`.
//!
//! Units are written in FMI/Modelica notation (`N.m`, `kg.m2`). The dimensionless
//! unit `"1"` gets no `unit` attribute and no definition at all: FMI treats a
//! variable without a unit as dimensionless, and importers then show no unit.

/// Exponents of kg, m, s and rad (the only base units the models need so far).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BaseUnit {
    /// Exponent of kilogram.
    pub kg: i8,
    /// Exponent of metre.
    pub m: i8,
    /// Exponent of second.
    pub s: i8,
    /// Exponent of radian.
    pub rad: i8,
}

/// The unit of a dimensionless variable, which the XML leaves out.
pub const DIMENSIONLESS: &str = "1";

const fn unit(kg: i8, m: i8, s: i8, rad: i8) -> BaseUnit {
    BaseUnit { kg, m, s, rad }
}

/// Every unit this crate knows, with its base-unit exponents.
pub const UNITS: &[(&str, BaseUnit)] = &[
    ("s", unit(0, 0, 1, 0)),
    ("m", unit(0, 1, 0, 0)),
    ("kg", unit(1, 0, 0, 0)),
    ("rad", unit(0, 0, 0, 1)),
    ("rad/s", unit(0, 0, -1, 1)),
    ("rad/s2", unit(0, 0, -2, 1)),
    ("1/s", unit(0, 0, -1, 0)),
    ("m/s", unit(0, 1, -1, 0)),
    ("m/s2", unit(0, 1, -2, 0)),
    ("N", unit(1, 1, -2, 0)),
    ("N.m", unit(1, 2, -2, 0)),
    ("kg.m2", unit(1, 2, 0, 0)),
    ("J", unit(1, 2, -2, 0)),
    ("N.m.s", unit(1, 2, -1, 0)),
];

/// The base-unit exponents of `name`, if this crate knows the unit.
pub fn base_unit(name: &str) -> Option<BaseUnit> {
    UNITS.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
}

impl BaseUnit {
    /// The attributes of `<BaseUnit>`, e.g. ` kg="1" m="2" s="-2"` (zeros left out).
    pub fn xml_attributes(&self) -> String {
        [("kg", self.kg), ("m", self.m), ("s", self.s), ("rad", self.rad)]
            .iter()
            .filter(|(_, e)| *e != 0)
            .map(|(n, e)| format!(" {n}=\"{e}\""))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponents_follow_from_the_definitions() {
        assert_eq!(base_unit("rad/s").unwrap().xml_attributes(), r#" s="-1" rad="1""#);
        assert_eq!(base_unit("N.m").unwrap().xml_attributes(), r#" kg="1" m="2" s="-2""#);
        // Derived units agree with their products: J = N.m, N.m.s = N.m times s.
        assert_eq!(base_unit("J"), base_unit("N.m"));
        let nms = base_unit("N.m.s").unwrap();
        let nm = base_unit("N.m").unwrap();
        assert_eq!((nms.kg, nms.m, nms.s), (nm.kg, nm.m, nm.s + 1));
        assert_eq!(base_unit(DIMENSIONLESS), None);
    }

    #[test]
    fn every_catalog_unit_is_known() {
        for e in crate::catalog::entries() {
            let d = e.description;
            for v in d.parameters.iter().chain(d.inputs).chain(d.states).chain(d.outputs) {
                assert!(v.unit == DIMENSIONLESS || base_unit(v.unit).is_some(), "{}.{} has unknown unit {}", d.name, v.name, v.unit);
            }
        }
    }
}
