//! Movement indicators computed after the fact: of one reach in a CSV file ([`reach`], the
//! `rehab analyze FILE.csv` command), of every reach of a recorded session ([`session`]), and of
//! a session's surface EMG ([`emg`]).
//!
//! May use: `recording` (to read a session). Nothing else of the app.

pub mod emg;
pub mod joints;
pub mod reach;
pub mod session;
