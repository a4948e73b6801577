//! (being built)
#![warn(missing_docs)]
