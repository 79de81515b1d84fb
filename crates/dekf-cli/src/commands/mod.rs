//! One module per verb.

pub mod calibrate;
pub mod info;
pub mod replay;
pub mod simulate;
