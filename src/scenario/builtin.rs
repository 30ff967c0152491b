//! The chapter's examples that ship as built-in scenarios.

/// (name, TOML text) of every built-in scenario.
pub static BUILTIN: &[(&str, &str)] = &[
    ("ex13_1", include_str!("builtin/ex13_1.toml")),
    ("ex13_2", include_str!("builtin/ex13_2.toml")),
    ("ex13_3", include_str!("builtin/ex13_3.toml")),
    ("ex13_3a", include_str!("builtin/ex13_3a.toml")),
    ("ex13_4", include_str!("builtin/ex13_4.toml")),
    ("ex13_5", include_str!("builtin/ex13_5.toml")),
    ("ex13_5_400", include_str!("builtin/ex13_5_400.toml")),
    ("ex13_5_text", include_str!("builtin/ex13_5_text.toml")),
    ("ex13_5_text_400", include_str!("builtin/ex13_5_text_400.toml")),
    ("explorer1", include_str!("builtin/explorer1.toml")),
    (
        "dualspin_oblate_rotor",
        include_str!("builtin/dualspin_oblate_rotor.toml"),
    ),
    (
        "dualspin_prolate_rotor_platform_damped",
        include_str!("builtin/dualspin_prolate_rotor_platform_damped.toml"),
    ),
    (
        "dualspin_prolate_rotor_rotor_damped",
        include_str!("builtin/dualspin_prolate_rotor_rotor_damped.toml"),
    ),
    ("ex13_6", include_str!("builtin/ex13_6.toml")),
    ("ex13_6_full_tensor", include_str!("builtin/ex13_6_full_tensor.toml")),
    ("rw_spinup", include_str!("builtin/rw_spinup.toml")),
    ("ex13_7a", include_str!("builtin/ex13_7a.toml")),
    ("ex13_7b", include_str!("builtin/ex13_7b.toml")),
    ("ex13_8", include_str!("builtin/ex13_8.toml")),
    ("ex13_9", include_str!("builtin/ex13_9.toml")),
    ("ex13_10", include_str!("builtin/ex13_10.toml")),
    ("ex13_11", include_str!("builtin/ex13_11.toml")),
    ("ex13_12", include_str!("builtin/ex13_12.toml")),
];

/// The TOML text of a built-in scenario.
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, text)| *text)
}
