//! End-to-end and cross-crate tests: closed loops of the control core (`rehab-physics`) on the
//! simulated robots (`rehab-device`), and, with later issues, tests across processes. The tests
//! are under `tests/tests/`; this library holds nothing but this description.
