//! Reference paths: sampled plane curves with arc length, heading and curvature.
//!
//! Two constructions: by integrating a curvature profile (straights, arcs with clothoid
//! transitions, sine-curvature lane changes), and from a lateral profile `y(x)` (the ISO 3888-1
//! track), through a natural cubic spline.

/// One sample of a path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    /// Arc length from the start [m].
    pub s: f64,
    /// Global x [m].
    pub x: f64,
    /// Global y [m].
    pub y: f64,
    /// Heading, positive counter-clockwise from +x [rad].
    pub psi: f64,
    /// Curvature, positive turning left [1/m].
    pub kappa: f64,
}

/// A piece of a curvature-defined path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Segment {
    /// A straight of the given length [m].
    Straight(f64),
    /// A circular arc of signed radius (positive: left turn) [m] turning through `angle`
    /// (magnitude) [rad], entered and left through clothoids of length `transition` [m] whose
    /// turning is part of `angle`.
    Arc {
        /// Signed radius [m], positive turning left.
        radius: f64,
        /// Total heading change (magnitude) [rad].
        angle: f64,
        /// Length of each clothoid transition [m].
        transition: f64,
    },
    /// A lane change: curvature `2 pi d / L^2 sin(2 pi s / L)` over length `L`, shifting the
    /// path laterally by `offset` (signed, positive left) with zero net heading change.
    LaneChange {
        /// Lateral offset [m], positive to the left.
        offset: f64,
        /// Length [m].
        length: f64,
    },
}

impl Segment {
    /// Length [m] and curvature at local arc length `s`.
    fn length(&self) -> f64 {
        match *self {
            Segment::Straight(l) => l,
            Segment::Arc { radius, angle, transition } => {
                let k = 1.0 / radius.abs();
                let lc = transition.min(angle / k);
                (angle - k * lc) / k + 2.0 * lc
            }
            Segment::LaneChange { length, .. } => length,
        }
    }

    fn curvature(&self, s: f64) -> f64 {
        match *self {
            Segment::Straight(_) => 0.0,
            Segment::Arc { radius, angle, transition } => {
                let k = 1.0 / radius;
                let lc = transition.min(angle * radius.abs());
                let len = self.length();
                if lc > 0.0 && s < lc {
                    k * s / lc
                } else if lc > 0.0 && s > len - lc {
                    k * (len - s) / lc
                } else {
                    k
                }
            }
            Segment::LaneChange { offset, length } => {
                let w = 2.0 * core::f64::consts::PI / length;
                offset * w / length * (w * s).sin()
            }
        }
    }
}

/// A sampled reference path.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    /// The samples, by increasing arc length.
    pub points: Vec<PathPoint>,
}

/// Where a position lies relative to a path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// Index of the sample starting the nearest path piece.
    pub index: usize,
    /// Arc length of the foot point [m].
    pub s: f64,
    /// Signed lateral offset of the position, positive left of the path [m].
    pub lateral: f64,
    /// Path heading at the foot point [rad].
    pub psi: f64,
    /// Path curvature at the foot point [1/m].
    pub kappa: f64,
}

impl Path {
    /// Integrates a curvature profile from the pose `(x, y, psi)` with step `ds` [m]
    /// (heading exact for piecewise-linear curvature, position by the midpoint rule).
    pub fn from_segments(start: (f64, f64, f64), segments: &[Segment], ds: f64) -> Self {
        let (mut x, mut y, mut psi) = start;
        let mut s = 0.0;
        let mut points = vec![PathPoint {
            s,
            x,
            y,
            psi,
            kappa: segments.first().map_or(0.0, |g| g.curvature(0.0)),
        }];
        for seg in segments {
            let len = seg.length();
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let n = ((len / ds).ceil() as usize).max(1);
            #[allow(clippy::cast_precision_loss)]
            let h = len / n as f64;
            for j in 0..n {
                #[allow(clippy::cast_precision_loss)]
                let s0 = j as f64 * h;
                let (k0, km, k1) =
                    (seg.curvature(s0), seg.curvature(s0 + 0.5 * h), seg.curvature(s0 + h));
                // Simpson's rule for the heading increment, midpoint heading for the position.
                let dpsi = h * (k0 + 4.0 * km + k1) / 6.0;
                let psi_mid = psi + h * (k0 + km) / 4.0;
                x += h * psi_mid.cos();
                y += h * psi_mid.sin();
                psi += dpsi;
                s += h;
                points.push(PathPoint { s, x, y, psi, kappa: k1 });
            }
        }
        Self { points }
    }

    /// A path `y(x)` through knots `(x0 + k hx, ys[k])` by a natural cubic spline, sampled
    /// every `dx` in x.
    pub fn from_profile(x0: f64, hx: f64, ys: &[f64], dx: f64) -> Self {
        let n = ys.len();
        let m = natural_spline_second_derivatives(hx, ys);
        #[allow(clippy::cast_precision_loss)]
        let x_end = x0 + hx * (n.saturating_sub(1)) as f64;
        let mut points = Vec::new();
        let mut s = 0.0;
        let mut prev: Option<(f64, f64)> = None;
        let mut xq = x0;
        while xq <= x_end + 1e-9 {
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let k = (((xq - x0) / hx).floor() as usize).min(n.saturating_sub(2));
            #[allow(clippy::cast_precision_loss)]
            let xa = x0 + hx * k as f64;
            let (a, b) = ((xa + hx - xq) / hx, (xq - xa) / hx);
            // Standard cubic-spline evaluation (e.g. Press et al., Numerical Recipes sec. 3.3).
            let y = a * ys[k]
                + b * ys[k + 1]
                + ((a * a * a - a) * m[k] + (b * b * b - b) * m[k + 1]) * hx * hx / 6.0;
            let yp = (ys[k + 1] - ys[k]) / hx - (3.0 * a * a - 1.0) / 6.0 * hx * m[k]
                + (3.0 * b * b - 1.0) / 6.0 * hx * m[k + 1];
            let ypp = a * m[k] + b * m[k + 1];
            if let Some((px, py)) = prev {
                s += (xq - px).hypot(y - py);
            }
            prev = Some((xq, y));
            let kappa = ypp / (1.0 + yp * yp).powf(1.5);
            points.push(PathPoint { s, x: xq, y, psi: yp.atan(), kappa });
            xq += dx;
        }
        Self { points }
    }

    /// Total length [m].
    pub fn length(&self) -> f64 {
        self.points.last().map_or(0.0, |p| p.s)
    }

    /// The sample nearest to arc length `s` (clamped to the path), linearly interpolated.
    pub fn at(&self, s: f64) -> PathPoint {
        let pts = &self.points;
        if pts.len() < 2 || s <= pts[0].s {
            return pts.first().copied().unwrap_or(PathPoint {
                s: 0.0,
                x: 0.0,
                y: 0.0,
                psi: 0.0,
                kappa: 0.0,
            });
        }
        let last = pts[pts.len() - 1];
        if s >= last.s {
            // Straight extrapolation beyond the end.
            let d = s - last.s;
            return PathPoint {
                s,
                x: last.x + d * last.psi.cos(),
                y: last.y + d * last.psi.sin(),
                psi: last.psi,
                kappa: 0.0,
            };
        }
        let i = pts.partition_point(|p| p.s <= s).saturating_sub(1).min(pts.len() - 2);
        let (a, b) = (pts[i], pts[i + 1]);
        let w = if b.s > a.s { (s - a.s) / (b.s - a.s) } else { 0.0 };
        PathPoint {
            s,
            x: a.x + w * (b.x - a.x),
            y: a.y + w * (b.y - a.y),
            psi: a.psi + w * wrap(b.psi - a.psi),
            kappa: a.kappa + w * (b.kappa - a.kappa),
        }
    }

    /// Projects `(x, y)` on the path, searching the pieces from `hint - 40` to `hint + 400`
    /// (paths may cross themselves: the search follows the vehicle's progress).
    pub fn project(&self, x: f64, y: f64, hint: usize) -> Projection {
        let pts = &self.points;
        let n = pts.len();
        if n < 2 {
            let p =
                pts.first().copied().unwrap_or(PathPoint { s: 0.0, x, y, psi: 0.0, kappa: 0.0 });
            return Projection { index: 0, s: p.s, lateral: 0.0, psi: p.psi, kappa: p.kappa };
        }
        let lo = hint.saturating_sub(40);
        let hi = (hint + 400).min(n - 1);
        let mut best = (f64::INFINITY, 0usize, 0.0f64);
        for i in lo..hi {
            let (a, b) = (pts[i], pts[i + 1]);
            let (dx, dy) = (b.x - a.x, b.y - a.y);
            let len2 = dx * dx + dy * dy;
            let mut w = if len2 > 0.0 { ((x - a.x) * dx + (y - a.y) * dy) / len2 } else { 0.0 };
            // The first and last pieces extend beyond the path's ends.
            if i > 0 || w > 0.0 {
                w = w.max(0.0);
            }
            if i + 2 < n || w < 1.0 {
                w = w.min(1.0);
            }
            let (fx, fy) = (a.x + w * dx, a.y + w * dy);
            let d2 = (x - fx).powi(2) + (y - fy).powi(2);
            if d2 < best.0 {
                best = (d2, i, w);
            }
        }
        let (_, i, w) = best;
        let (a, b) = (pts[i], pts[i + 1]);
        let psi = a.psi + w * wrap(b.psi - a.psi);
        let (fx, fy) = (a.x + w * (b.x - a.x), a.y + w * (b.y - a.y));
        let lateral = -psi.sin() * (x - fx) + psi.cos() * (y - fy);
        Projection {
            index: i,
            s: a.s + w * (b.s - a.s),
            lateral,
            psi,
            kappa: a.kappa + w * (b.kappa - a.kappa),
        }
    }
}

/// Wraps an angle to `(-pi, pi]` ([`crate::real::wrap_angle`]).
pub use crate::real::wrap_angle as wrap;

/// Second derivatives of the natural cubic spline through equally spaced knots (spacing `h`),
/// by the Thomas algorithm (`M_0 = M_n = 0`).
fn natural_spline_second_derivatives(h: f64, y: &[f64]) -> Vec<f64> {
    let n = y.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    // h/6 M_{k-1} + 2h/3 M_k + h/6 M_{k+1} = (y_{k+1} - 2 y_k + y_{k-1}) / h, k = 1..n-2.
    let k = n - 2;
    let mut c = vec![0.0; k];
    let mut d = vec![0.0; k];
    let (sub, diag, sup) = (h / 6.0, 2.0 * h / 3.0, h / 6.0);
    for j in 0..k {
        let rhs = (y[j + 2] - 2.0 * y[j + 1] + y[j]) / h;
        let den = if j == 0 { diag } else { diag - sub * c[j - 1] };
        c[j] = sup / den;
        d[j] = if j == 0 { rhs / den } else { (rhs - sub * d[j - 1]) / den };
    }
    for j in (0..k).rev() {
        m[j + 1] = if j + 1 == k { d[j] } else { d[j] - c[j] * m[j + 2] };
    }
    m
}

/// Minimises `sum (y_{k-1} - 2 y_k + y_{k+1})^2` subject to `lo_k <= y_k <= hi_k` by
/// accelerated projected gradient (FISTA, Beck & Teboulle 2009): the smoothest knot sequence
/// through a corridor (the discrete analogue of the minimum bending-energy path).
pub fn smoothest_in_corridor(lo: &[f64], hi: &[f64], iterations: usize) -> Vec<f64> {
    let n = lo.len();
    let proj = |v: f64, k: usize| v.max(lo[k]).min(hi[k]);
    let mut y: Vec<f64> = (0..n).map(|k| 0.5 * (lo[k] + hi[k])).collect();
    let mut z = y.clone();
    let mut t = 1.0f64;
    let mut d2 = vec![0.0; n];
    let mut g = vec![0.0; n];
    // Lipschitz constant of the gradient of the sum of squared second differences: <= 16.
    let step = 1.0 / 16.0;
    for _ in 0..iterations {
        for k in 1..n.saturating_sub(1) {
            d2[k] = z[k - 1] - 2.0 * z[k] + z[k + 1];
        }
        for k in 0..n {
            let mut gk = 0.0;
            if k >= 1 && k + 1 < n {
                gk -= 2.0 * d2[k];
            }
            if k >= 2 {
                gk += d2[k - 1];
            }
            if k + 2 < n {
                gk += d2[k + 1];
            }
            g[k] = gk;
        }
        let t_next = 0.5 * (1.0 + (1.0 + 4.0 * t * t).sqrt());
        for k in 0..n {
            let y_new = proj(z[k] - step * g[k], k);
            z[k] = y_new + (t - 1.0) / t_next * (y_new - y[k]);
            y[k] = y_new;
        }
        t = t_next;
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_closes_a_circle_and_lane_change_shifts() {
        let p = Path::from_segments(
            (0.0, 0.0, 0.0),
            &[Segment::Arc { radius: 50.0, angle: 2.0 * core::f64::consts::PI, transition: 0.0 }],
            0.25,
        );
        let e = p.points.last().unwrap();
        assert!(e.x.abs() < 1e-6 && e.y.abs() < 1e-6, "{e:?}");
        assert!((p.length() - 100.0 * core::f64::consts::PI).abs() < 1e-9);
        let q = Path::from_segments(
            (0.0, 0.0, 0.0),
            &[Segment::LaneChange { offset: 3.5, length: 60.0 }],
            0.25,
        );
        let e = q.points.last().unwrap();
        assert!((e.y - 3.5).abs() < 0.05 && e.psi.abs() < 1e-9, "{e:?}");
        let pr = q.project(30.0, 0.0, 0);
        assert!(pr.lateral < 0.0);
    }

    #[test]
    fn corridor_smoothing_respects_bounds() {
        let lo: Vec<f64> =
            (0..40).map(|k| if (15..25).contains(&k) { 2.0 } else { -0.1 }).collect();
        let hi: Vec<f64> = (0..40).map(|k| if (15..25).contains(&k) { 2.2 } else { 0.1 }).collect();
        let y = smoothest_in_corridor(&lo, &hi, 3000);
        for k in 0..40 {
            assert!(y[k] >= lo[k] - 1e-12 && y[k] <= hi[k] + 1e-12);
        }
    }
}
