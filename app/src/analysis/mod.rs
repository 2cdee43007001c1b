//! Movement indicators computed after the fact: of one reach in a CSV file ([`reach`], the
//! `rehab analyze FILE.csv` command) and of every reach of a recorded session ([`session`]).
//!
//! May use: `recording` (to read a session). Nothing else of the app.

pub mod reach;
pub mod session;
