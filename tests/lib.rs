//! Workspace-level integration tests live in `tests/`; this library holds no code. It compiles
//! the README's Rust examples as doctests, so the README cannot drift from the API.

#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
