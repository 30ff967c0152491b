//! The units models use, in FMI/Modelica notation (`N.m`, `kg.m2`), with their SI
//! base-unit exponents (for the FMU's `<UnitDefinitions>` and the reference pages).
//!
//! The dimensionless unit `"1"` gets no `unit` attribute and no definition at all:
//! FMI treats a variable without a unit as dimensionless, and importers then show no
//! unit. Radians are kept as a base unit (as FMI does), so `rad/s` and `1/s` differ.

/// Exponents of kg, m, s, K and rad.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BaseUnit {
    /// Exponent of kilogram.
    pub kg: i8,
    /// Exponent of metre.
    pub m: i8,
    /// Exponent of second.
    pub s: i8,
    /// Exponent of kelvin.
    pub kelvin: i8,
    /// Exponent of radian.
    pub rad: i8,
}

/// The unit of a dimensionless variable, which the XML leaves out.
pub const DIMENSIONLESS: &str = "1";

const fn unit(kg: i8, m: i8, s: i8, kelvin: i8, rad: i8) -> BaseUnit {
    BaseUnit { kg, m, s, kelvin, rad }
}

/// Every unit the catalog may use, with its base-unit exponents and what it is.
pub const UNITS: &[(&str, BaseUnit, &str)] = &[
    ("s", unit(0, 0, 1, 0, 0), "time"),
    ("m", unit(0, 1, 0, 0, 0), "length"),
    ("m2", unit(0, 2, 0, 0, 0), "area"),
    ("kg", unit(1, 0, 0, 0, 0), "mass"),
    ("K", unit(0, 0, 0, 1, 0), "temperature"),
    ("rad", unit(0, 0, 0, 0, 1), "angle"),
    ("1/rad", unit(0, 0, 0, 0, -1), "per angle (a stability derivative)"),
    ("rad/s", unit(0, 0, -1, 0, 1), "angular rate"),
    ("rad/s2", unit(0, 0, -2, 0, 1), "angular acceleration"),
    ("1/s", unit(0, 0, -1, 0, 0), "rate"),
    ("1/s2", unit(0, 0, -2, 0, 0), "rate squared"),
    ("m/s", unit(0, 1, -1, 0, 0), "speed"),
    ("m/s2", unit(0, 1, -2, 0, 0), "acceleration"),
    ("m3/s2", unit(0, 3, -2, 0, 0), "gravitational parameter"),
    ("kg/m3", unit(1, -3, 0, 0, 0), "density"),
    ("kg/s", unit(1, 0, -1, 0, 0), "mass flow"),
    ("N", unit(1, 1, -2, 0, 0), "force"),
    ("Pa", unit(1, -1, -2, 0, 0), "pressure"),
    ("N.m", unit(1, 2, -2, 0, 0), "torque"),
    ("N.m/rad", unit(1, 2, -2, 0, -1), "torque per angle"),
    (
        "N.m.s/rad",
        unit(1, 2, -1, 0, -1),
        "torque per angular rate (viscous friction)",
    ),
    ("kg.m2", unit(1, 2, 0, 0, 0), "moment of inertia"),
    ("kg.m2/s", unit(1, 2, -1, 0, 0), "rotational viscosity"),
    ("J", unit(1, 2, -2, 0, 0), "energy"),
    ("W", unit(1, 2, -3, 0, 0), "power"),
    ("N.m.s", unit(1, 2, -1, 0, 0), "angular momentum"),
];

/// The base-unit exponents of `name`, if the table has the unit.
pub fn base_unit(name: &str) -> Option<BaseUnit> {
    UNITS.iter().find(|(n, _, _)| *n == name).map(|(_, b, _)| *b)
}

impl BaseUnit {
    /// The exponents by FMI `<BaseUnit>` attribute name, zeros left out.
    pub fn exponents(&self) -> impl Iterator<Item = (&'static str, i8)> {
        [
            ("kg", self.kg),
            ("m", self.m),
            ("s", self.s),
            ("K", self.kelvin),
            ("rad", self.rad),
        ]
        .into_iter()
        .filter(|(_, e)| *e != 0)
    }

    /// The attributes of `<BaseUnit>`, e.g. ` kg="1" m="2" s="-2"` (zeros left out).
    pub fn xml_attributes(&self) -> String {
        self.exponents().map(|(n, e)| format!(" {n}=\"{e}\"")).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponents_follow_from_the_definitions() {
        assert_eq!(base_unit("rad/s").unwrap().xml_attributes(), r#" s="-1" rad="1""#);
        assert_eq!(base_unit("N.m").unwrap().xml_attributes(), r#" kg="1" m="2" s="-2""#);
        assert_eq!(base_unit("K").unwrap().xml_attributes(), r#" K="1""#);
        // Derived units agree with their products.
        let product =
            |a: BaseUnit, b: BaseUnit| unit(a.kg + b.kg, a.m + b.m, a.s + b.s, a.kelvin + b.kelvin, a.rad + b.rad);
        let u = |n| base_unit(n).unwrap();
        assert_eq!(u("J"), u("N.m"));
        assert_eq!(u("N.m"), product(u("N"), u("m")));
        assert_eq!(u("N.m.s"), product(u("N.m"), u("s")));
        assert_eq!(u("Pa"), product(u("N"), unit(0, -2, 0, 0, 0)));
        assert_eq!(u("W"), product(u("J"), u("1/s")));
        assert_eq!(u("N.m.s/rad"), product(u("N.m"), product(u("s"), u("1/rad"))));
        assert_eq!(u("kg.m2"), product(u("kg"), u("m2")));
        assert_eq!(base_unit(DIMENSIONLESS), None);
    }

    #[test]
    fn names_are_unique() {
        for (i, (a, _, _)) in UNITS.iter().enumerate() {
            assert!(UNITS[i + 1..].iter().all(|(b, _, _)| a != b), "{a} twice");
        }
    }

    #[test]
    fn every_catalog_unit_is_known() {
        for e in crate::models::CATALOG {
            for p in e.description.variables() {
                let v = p.variable;
                assert!(
                    v.unit == DIMENSIONLESS || base_unit(v.unit).is_some(),
                    "{}.{} has unknown unit {}",
                    e.description.name,
                    v.name,
                    v.unit
                );
            }
        }
    }
}
