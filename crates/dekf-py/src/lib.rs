//! Python bindings of dekf: the extension module `dekf._dekf` (built by maturin; the package
//! `python/dekf` re-exports it). A thin layer over `dekf-core` and the `dekf_cli` library:
//! no estimation, model or log logic lives here.
//!
//! - [`params`] provides `VehicleParams`, `Settings`;
//! - [`tire`] provides `Tire` (vectorised Magic Formula);
//! - [`filter`] provides `DualEkf`, `linearize`;
//! - [`sim`] provides `simulate`;
//! - [`log`] provides `read_log`, `replay`, `calibrate_imu`;
//! - [`error`] provides the exception classes and the one conversion into them;
//! - [`arrays`] provides the NumPy boundary.

pub mod arrays;
pub mod error;
pub mod filter;
pub mod log;
pub mod params;
pub mod sim;
pub mod tire;

use pyo3::prelude::*;

/// The extension module `dekf._dekf`.
#[pymodule]
#[pyo3(name = "_dekf")]
fn dekf_py(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    error::register(m)?;
    m.add_class::<params::PyVehicleParams>()?;
    m.add_class::<params::PySettings>()?;
    m.add_class::<tire::PyTire>()?;
    m.add_class::<filter::PyDualEkf>()?;
    m.add_function(wrap_pyfunction!(filter::linearize, m)?)?;
    m.add_function(wrap_pyfunction!(filter::speed_from_wheels, m)?)?;
    m.add_function(wrap_pyfunction!(sim::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sim::validate, m)?)?;
    m.add_function(wrap_pyfunction!(log::read_log, m)?)?;
    m.add_function(wrap_pyfunction!(log::replay, m)?)?;
    m.add_function(wrap_pyfunction!(log::calibrate_imu, m)?)?;
    Ok(())
}
