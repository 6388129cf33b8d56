//! What every class and function of the module builds on: conversions and the exception
//! tree (`convert`), numpy arrays (`arrays`), keyword options and the simulation settings'
//! parsers (`options`), and the sensors' and walks' columns (`columns`).

pub(crate) mod arrays;
pub(crate) mod columns;
pub(crate) mod convert;
pub(crate) mod options;
