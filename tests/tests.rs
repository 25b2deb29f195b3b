//! The binary's integration tests, one module per topic (a single test binary links once).

mod cli;
mod common;
mod contracts;
mod house;
mod integrity;
mod nhtsa;
mod optimise;
mod report;
mod side;
mod study;
