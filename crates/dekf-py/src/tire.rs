//! `Tire`: the Magic Formula tyre, vectorised over NumPy arrays with broadcasting.

use crate::error::{BindError, BindResult};
use dekf_core::tire::{MagicFormula, MfVersion, SlipMode, TireInput, TireSide};
use numpy::ndarray::{ArrayD, ArrayViewD, IxDyn, Zip};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayDyn, PyArrayLikeDyn};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A Magic Formula tyre (MF 5.2 / PAC2002 or MF 6.1 / 6.2), evaluated in its ISO-W axes.
#[pyclass(module = "dekf._dekf", name = "Tire", from_py_object)]
#[derive(Clone, Debug)]
pub struct PyTire {
    /// The coefficients and equations.
    pub mf: MagicFormula<f64>,
    source: String,
}

type Arg<'py> = PyArrayLikeDyn<'py, f64, AllowTypeChange>;

/// The arguments' views broadcast to their common shape (NumPy rules), with that shape.
fn broadcast<'a>(
    views: &'a [ArrayViewD<'a, f64>],
) -> BindResult<(IxDyn, Vec<ArrayViewD<'a, f64>>)> {
    let shapes: Vec<&[usize]> = views.iter().map(|v| v.shape()).collect();
    let dim = IxDyn(&broadcast_shape(&shapes)?);
    let b = views
        .iter()
        .map(|v| {
            v.broadcast(dim.clone())
                .ok_or_else(|| BindError::Value("operands could not be broadcast".into()))
        })
        .collect::<BindResult<_>>()?;
    Ok((dim, b))
}

/// The broadcast shape of several shapes (NumPy rules), or an error naming them.
fn broadcast_shape(shapes: &[&[usize]]) -> BindResult<Vec<usize>> {
    let nd = shapes.iter().map(|s| s.len()).max().unwrap_or(0);
    let mut out = vec![1usize; nd];
    for s in shapes {
        for (k, &d) in s.iter().rev().enumerate() {
            let o = &mut out[nd - 1 - k];
            if *o == 1 {
                *o = d;
            } else if d != 1 && d != *o {
                return Err(BindError::Value(format!(
                    "operands could not be broadcast together with shapes {:?}",
                    shapes
                )));
            }
        }
    }
    Ok(out)
}

impl PyTire {
    /// The built-in thesis tyre.
    pub fn thesis_tire() -> Self {
        Self { mf: dekf_core::tire::thesis_van(), source: "built-in thesis tyre".into() }
    }

    /// A tyre of a loaded model.
    pub fn from_model(mf: MagicFormula<f64>, source: String) -> Self {
        Self { mf, source }
    }

    fn which<'py>(
        &self,
        py: Python<'py>,
        args: [&Arg<'py>; 5],
        combined: bool,
        pick: fn(f64, f64, f64) -> f64,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let views: Vec<_> = args.iter().map(|a| a.as_array()).collect();
        let (dim, b) = broadcast(&views)?;
        let mode = if combined { SlipMode::Combined } else { SlipMode::Pure };
        let mf = &self.mf;
        let mut out = ArrayD::<f64>::zeros(dim);
        py.detach(|| {
            Zip::from(&mut out).and(&b[0]).and(&b[1]).and(&b[2]).and(&b[3]).and(&b[4]).for_each(
                |o, &kappa, &alpha, &fz, &gamma, &vcx| {
                    let inp = TireInput {
                        kappa,
                        tan_alpha: alpha.tan() * if vcx < 0.0 { -1.0 } else { 1.0 },
                        gamma,
                        fz,
                        vcx,
                    };
                    let f = mf.eval(&inp, mode);
                    *o = pick(f.fx, f.fy, f.mz);
                },
            );
        });
        Ok(out.into_pyarray(py))
    }
}

#[pymethods]
impl PyTire {
    /// Reads a `.tir` tyre property file (TireFileError when it cannot be used).
    #[staticmethod]
    fn from_tir(path: PathBuf) -> PyResult<Self> {
        let mf = dekf_core::tire::read_tir::<f64>(&path).map_err(BindError::from)?;
        Ok(Self { mf, source: path.display().to_string() })
    }

    /// The thesis tyre (205/60 R15, TNO MF 6.2 example set with R0 = 0.35 m), built in.
    #[staticmethod]
    fn thesis() -> Self {
        Self::thesis_tire()
    }

    /// Longitudinal force Fx [N]. `kappa` [-] (positive driving), `alpha` slip angle [rad]
    /// (positive: the contact point slides to the left, giving Fy < 0), `fz` load [N],
    /// `gamma` inclination [rad], `vcx` wheel-centre speed [m/s] (below the file's VXLOW the
    /// shifts fade out). Array-likes broadcast; returns float64 arrays.
    #[pyo3(
        signature = (kappa, alpha, fz, gamma=None, combined=true, vcx=None),
        text_signature = "(self, kappa, alpha, fz, gamma=0.0, combined=True, vcx=20.0)"
    )]
    fn fx<'py>(
        &self,
        py: Python<'py>,
        kappa: Arg<'py>,
        alpha: Arg<'py>,
        fz: Arg<'py>,
        gamma: Option<Arg<'py>>,
        combined: bool,
        vcx: Option<Arg<'py>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (g, v) = defaults(py, gamma, vcx)?;
        self.which(py, [&kappa, &alpha, &fz, &g, &v], combined, |x, _, _| x)
    }

    /// Lateral force Fy [N] (arguments as `fx`).
    #[pyo3(
        signature = (kappa, alpha, fz, gamma=None, combined=true, vcx=None),
        text_signature = "(self, kappa, alpha, fz, gamma=0.0, combined=True, vcx=20.0)"
    )]
    fn fy<'py>(
        &self,
        py: Python<'py>,
        kappa: Arg<'py>,
        alpha: Arg<'py>,
        fz: Arg<'py>,
        gamma: Option<Arg<'py>>,
        combined: bool,
        vcx: Option<Arg<'py>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (g, v) = defaults(py, gamma, vcx)?;
        self.which(py, [&kappa, &alpha, &fz, &g, &v], combined, |_, y, _| y)
    }

    /// Aligning moment Mz [N m] (arguments as `fx`).
    #[pyo3(
        signature = (kappa, alpha, fz, gamma=None, combined=true, vcx=None),
        text_signature = "(self, kappa, alpha, fz, gamma=0.0, combined=True, vcx=20.0)"
    )]
    fn mz<'py>(
        &self,
        py: Python<'py>,
        kappa: Arg<'py>,
        alpha: Arg<'py>,
        fz: Arg<'py>,
        gamma: Option<Arg<'py>>,
        combined: bool,
        vcx: Option<Arg<'py>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (g, v) = defaults(py, gamma, vcx)?;
        self.which(py, [&kappa, &alpha, &fz, &g, &v], combined, |_, _, m| m)
    }

    /// The MF 6.2 effective rolling radius `Re` [m] at load `fz` [N] and spin `omega`
    /// [rad/s] (Pacejka 2012 A3.1, A3.6; `dekf_core`'s `MagicFormula::effective_rolling_radius`):
    /// the radius whose `Re omega` is a free-rolling wheel's speed. ValueError when the tyre
    /// has none (no `VERTICAL_STIFFNESS`). Array-likes broadcast.
    #[pyo3(signature = (fz, omega=None), text_signature = "(self, fz, omega=0.0)")]
    fn effective_rolling_radius<'py>(
        &self,
        py: Python<'py>,
        fz: Arg<'py>,
        omega: Option<Arg<'py>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        if !self.mf.has_effective_rolling_radius() {
            return Err(BindError::Value(format!(
                "the tyre ({}) has no effective rolling radius (VERTICAL_STIFFNESS and Q_RE0 > 0 \
                 needed)",
                self.source
            ))
            .into());
        }
        let omega = match omega {
            Some(w) => w,
            None => scalar(py, 0.0)?,
        };
        let views = [fz.as_array(), omega.as_array()];
        let (dim, b) = broadcast(&views)?;
        let mut out = ArrayD::<f64>::zeros(dim);
        let mf = &self.mf;
        Zip::from(&mut out).and(&b[0]).and(&b[1]).for_each(|o, &fz, &w| {
            *o = mf.effective_rolling_radius(fz, w);
        });
        Ok(out.into_pyarray(py))
    }

    /// A coefficient by its `.tir` name (upper case, SI units), e.g. `"FNOMIN"`.
    fn coefficient(&self, name: &str) -> PyResult<f64> {
        self.mf.coeffs.get(&name.to_ascii_uppercase()).ok_or_else(|| {
            BindError::Value(format!("unknown Magic Formula coefficient {name:?}")).into()
        })
    }

    /// `"MF5.2"` or `"MF6.x"`.
    #[getter]
    fn version(&self) -> &'static str {
        match self.mf.version {
            MfVersion::Mf52 => "MF5.2",
            MfVersion::Mf6x => "MF6.x",
        }
    }

    /// The side the coefficients were fitted for: `"left"` or `"right"`.
    #[getter]
    fn side(&self) -> &'static str {
        match self.mf.side {
            TireSide::Left => "left",
            TireSide::Right => "right",
        }
    }

    /// Where the coefficients came from (a path or the built-in tyre).
    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }

    fn __repr__(&self) -> String {
        format!("Tire({}, {}, {})", self.version(), self.side(), self.source)
    }
}

/// Default wheel-centre speed of the vectorised tyre functions [m/s] (above any VXLOW).
pub const DEFAULT_VCX: f64 = 20.0;

/// A 0-d array of `v`, as an argument.
fn scalar<'py>(py: Python<'py>, v: f64) -> PyResult<Arg<'py>> {
    let a = PyArrayDyn::from_owned_array(py, numpy::ndarray::arr0(v).into_dyn());
    a.into_any().extract::<Arg<'py>>()
}

fn defaults<'py>(
    py: Python<'py>,
    gamma: Option<Arg<'py>>,
    vcx: Option<Arg<'py>>,
) -> PyResult<(Arg<'py>, Arg<'py>)> {
    let g = match gamma {
        Some(g) => g,
        None => scalar(py, 0.0)?,
    };
    let v = match vcx {
        Some(v) => v,
        None => scalar(py, DEFAULT_VCX)?,
    };
    Ok((g, v))
}
