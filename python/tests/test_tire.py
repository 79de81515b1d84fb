"""The tyre: vectorised Magic Formula against the independent pure-Python reference
(tools/mf_reference.py, written from shared/tires/MF_EQUATIONS.md), broadcasting, dtypes and
the .tir error paths."""

from __future__ import annotations

import math
import pathlib
import sys

import numpy as np
import pytest

import dekf

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))
import mf_reference as ref  # noqa: E402

TIRS = {
    "thesis": REPO / "data" / "tires" / "thesis_van_205_60R15_MF62.tir",
    "sedan": REPO / "data" / "tires" / "sedan_245_40R18_PAC2002.tir",
}


def grid():
    kappa = np.array([-0.3, -0.1, 0.0, 0.02, 0.05, 0.2, 0.6])
    alpha = np.deg2rad(np.array([-12.0, -3.0, 0.0, 1.0, 4.0, 15.0]))
    fz = np.array([1500.0, 4000.0, 7000.0])
    gamma = np.array([-0.03, 0.0, 0.03])
    return np.meshgrid(kappa, alpha, fz, gamma, indexing="ij")


@pytest.mark.parametrize("name", sorted(TIRS))
@pytest.mark.parametrize("combined", [False, True])
def test_against_reference(name: str, combined: bool) -> None:
    path = TIRS[name]
    tire = dekf.Tire.from_tir(path)
    tyre = ref.Tyre(ref.read_tir(path), name)
    k, a, f, g = grid()
    fx = tire.fx(k, a, f, g, combined=combined)
    fy = tire.fy(k, a, f, g, combined=combined)
    mz = tire.mz(k, a, f, g, combined=combined)
    assert fx.shape == k.shape and fx.dtype == np.float64
    for idx in np.ndindex(k.shape):
        pure, comb = ref.evaluate(tyre, k[idx], math.tan(a[idx]), g[idx], f[idx], 20.0)
        want = comb if combined else pure
        got = (fx[idx], fy[idx], mz[idx])
        for w, v in zip(want, got):
            assert v == pytest.approx(w, rel=1e-9, abs=1e-6), (idx, want, got)


def test_thesis_builtin_equals_file() -> None:
    a = dekf.Tire.thesis()
    b = dekf.Tire.from_tir(TIRS["thesis"])
    k, al, f, g = grid()
    np.testing.assert_allclose(a.fy(k, al, f, g), b.fy(k, al, f, g), rtol=1e-12, atol=1e-9)
    assert a.version == "MF6.x" and b.version == "MF6.x"
    assert dekf.Tire.from_tir(TIRS["sedan"]).version == "MF5.2"
    assert a.side in ("left", "right")
    assert a.coefficient("FNOMIN") > 0 and a.coefficient("pky1") < 0
    assert "built-in" in a.source and "thesis_van" in b.source
    with pytest.raises(ValueError, match="unknown"):
        a.coefficient("NOPE")


def test_broadcasting_and_scalars() -> None:
    t = dekf.Tire.thesis()
    alpha = np.linspace(-0.2, 0.2, 9)
    fz = np.array([[2000.0], [4000.0], [6000.0]])  # (3, 1) x (9,) -> (3, 9)
    fy = t.fy(0.0, alpha, fz)
    assert fy.shape == (3, 9)
    for i in range(3):
        np.testing.assert_array_equal(fy[i], t.fy(np.zeros(9), alpha, np.full(9, fz[i, 0])))
    # Scalars give 0-d arrays; ISO-W signs: alpha > 0 gives Fy < 0, kappa > 0 gives Fx > 0.
    s = t.fy(0.0, 0.05, 4000.0)
    assert s.shape == () and float(s) < 0
    assert float(t.fx(0.1, 0.0, 4000.0)) > 0
    # Lists, integers and float32 are converted (an array-like in, float64 out).
    f32 = t.fy(np.zeros(9, np.float32), alpha.astype(np.float32), np.float32(4000.0))
    assert f32.dtype == np.float64
    np.testing.assert_allclose(f32, t.fy(0.0, alpha.astype(np.float32).astype(np.float64), 4000.0))
    assert t.fy([0, 0], [0.1, 0.2], 4000).shape == (2,)
    # Non-contiguous views.
    big = np.linspace(-0.2, 0.2, 18)
    np.testing.assert_array_equal(t.fy(0.0, big[::2], 4000.0), t.fy(0.0, big[::2].copy(), 4000.0))
    # Pure and combined differ under combined slip only.
    assert float(t.fy(0.0, 0.05, 4000.0, combined=False)) == pytest.approx(
        float(t.fy(0.0, 0.05, 4000.0, combined=True)), rel=1e-3)
    assert abs(float(t.fy(0.2, 0.05, 4000.0, combined=True))) < abs(
        float(t.fy(0.2, 0.05, 4000.0, combined=False)))
    # Zero load: no force; low speed fades the offsets.
    assert float(t.fy(0.0, 0.0, 0.0)) == 0.0
    assert float(t.fy(0.0, 0.0, 4000.0, vcx=0.0)) == pytest.approx(0.0, abs=1e-9)
    assert float(t.mz(0.0, 0.05, 4000.0, gamma=0.02)) != float(t.mz(0.0, 0.05, 4000.0))


def test_shape_and_type_errors() -> None:
    t = dekf.Tire.thesis()
    with pytest.raises(ValueError, match="broadcast"):
        t.fy(np.zeros(3), np.zeros(4), 4000.0)
    with pytest.raises(ValueError, match="kappa"):
        t.fy("a", 0.0, 4000.0)


def test_tir_errors(tmp_path: pathlib.Path) -> None:
    with pytest.raises(dekf.TireFileError):
        dekf.Tire.from_tir(tmp_path / "missing.tir")
    bad = tmp_path / "bad.tir"
    text = TIRS["thesis"].read_text(encoding="latin-1")
    bad.write_text("\n".join(l for l in text.splitlines() if not l.strip().startswith("PKY1")))
    with pytest.raises(dekf.TireFileError, match="PKY1"):
        dekf.Tire.from_tir(bad)
    bad.write_text("[MODEL]\nFITTYP = 'x\n")
    with pytest.raises(dekf.TireFileError):
        dekf.Tire.from_tir(bad)


def test_effective_rolling_radius(tmp_path: pathlib.Path) -> None:
    """Pacejka 2012 (A3.1) and (A3.6) typed out here from the .tir's coefficients (the
    vehicle reference model's formula, tools/vehicle_reference.py, is a third copy): R0 (Q_RE0
    + Q_V1 (R0 omega / LONGVL)^2) - (FNOMIN / Cz) (FREFF x + DREFF atan(BREFF x)), x = Fz /
    FNOMIN; 1e-14 relative, broadcasting like the forces; the thesis tyre's 0.33988 m at the
    unladen van's static load (the Rust test's number); a tyre without VERTICAL_STIFFNESS has
    none."""
    t = dekf.Tire.thesis()
    c = t.coefficient
    fz = np.array([[0.0], [2000.0], [5396.4], [9000.0]])
    omega = np.array([0.0, 30.0, -60.0])
    x = fz / c("FNOMIN")
    r0 = c("UNLOADED_RADIUS")
    want = r0 * (c("Q_RE0") + c("Q_V1") * (r0 * omega / c("LONGVL")) ** 2) - (
        c("FNOMIN") / c("VERTICAL_STIFFNESS")) * (c("FREFF") * x + c("DREFF") * np.arctan(c("BREFF") * x))
    got = t.effective_rolling_radius(fz, omega)
    assert got.shape == (4, 3) and got.dtype == np.float64
    np.testing.assert_allclose(got, want, rtol=1e-14, atol=0.0)
    assert float(t.effective_rolling_radius(5396.4)) == pytest.approx(0.3398786178103533, rel=1e-14)
    # Heavier loads roll on smaller radii; spin grows the free radius.
    assert np.all(np.diff(got[:, 0]) < 0.0) and got[2, 2] > got[2, 0]
    text = TIRS["thesis"].read_text(encoding="latin-1")
    bare = tmp_path / "no_cz.tir"
    bare.write_text("\n".join(
        line for line in text.splitlines() if not line.strip().startswith("VERTICAL_STIFFNESS")))
    with pytest.raises(ValueError, match="effective rolling radius"):
        dekf.Tire.from_tir(bare).effective_rolling_radius(4000.0)
    with pytest.raises(ValueError, match="broadcast"):
        t.effective_rolling_radius(np.zeros(3), np.zeros(4))
