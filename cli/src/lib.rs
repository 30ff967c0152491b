//! attitude-cli: the `attitude` command line over the model core, and what it writes
//! that the core does not need: CSV ([`csv`]), figures ([`plot`], [`plot_modes`]) and
//! the models' reference pages ([`docs`]). The commands themselves, FMU and SSP
//! packaging among them, are the binary's (`src/bin/attitude/`, one file per command).

#![warn(missing_docs)]

pub mod csv;
pub mod docs;
pub mod plot;
pub mod plot_modes;
