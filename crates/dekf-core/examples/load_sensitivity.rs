//! Diagnostic: how much the tyre's load sensitivity lets the wheel forces see the mass.
//!
//! `cargo run --release -p dekf-core --features sim --example load_sensitivity`
//!
//! Without a drive-torque input, the estimator knows a tyre's force only through its slip:
//! `Fx = Kx(Fz) kappa`, `Fy = Ky(Fz) alpha` in the linear range (Pacejka 2012 4.E15, 4.E25).
//! If the slip stiffnesses were proportional to the load, `K(Fz) = k Fz`, the mass would
//! cancel from `m a = sum K(Fz_i) s_i` with `Fz_i` proportional to `m g`: the slips would
//! show the acceleration but not the mass. Only the part of the stiffness that is not
//! proportional to the load carries the mass. With the load elasticity
//! `e = d ln K / d ln Fz`, a mass error `dm/m` changes the force the model predicts at a
//! given slip by `e dm/m`, against `dm/m` in `m a`: the mass is seen through `1 - e`.
//! (For the lateral balance this is exact at the axle level only in steady state; the
//! transients add the yaw and roll inertias, which is what the double lane change uses.)
//!
//! The table prints, at each load case's static front and rear wheel loads, the
//! longitudinal and cornering stiffness per unit load and their elasticities, from the
//! estimator's tyre (the built-in thesis tyre) by central differences.
use dekf_core::sim::LoadCase;
use dekf_core::tire::{SlipMode, TireInput};
use dekf_core::vehicle::params::Inertial;
use dekf_core::vehicle::FourDof;

/// The slip stiffnesses `(Kx, Ky)` [N per unit slip] at load `fz` [N], by central
/// differences over +-1e-4 of slip at 20 m/s.
fn stiffness(model: &FourDof<f64>, fz: f64) -> (f64, f64) {
    let at = |kappa: f64, tan_alpha: f64| {
        let inp = TireInput { kappa, tan_alpha, gamma: 0.0, fz, vcx: 20.0 };
        model.tire.eval(&inp, SlipMode::Pure)
    };
    let h = 1e-4;
    let kx = (at(h, 0.0).fx - at(-h, 0.0).fx) / (2.0 * h);
    let ky = (at(0.0, h).fy - at(0.0, -h).fy) / (2.0 * h);
    (kx, ky)
}

/// `d ln K / d ln Fz` at `fz` for both stiffnesses.
fn elasticity(model: &FourDof<f64>, fz: f64) -> (f64, f64) {
    let r = 1.01;
    let (kx1, ky1) = stiffness(model, fz * r);
    let (kx0, ky0) = stiffness(model, fz / r);
    let d = 2.0 * r.ln();
    ((kx1 / kx0).ln() / d, (ky1.abs() / ky0.abs()).ln() / d)
}

fn main() {
    let model = FourDof::<f64>::thesis_van();
    let v = &model.vehicle;
    let empty = Inertial::<f64>::unladen();
    println!(
        "| load | mass [kg] | axle | Fz per wheel [N] | Kx/Fz | Ky/Fz | e_x | e_y | mass seen through 1 - e_x / 1 - e_y |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (name, load) in
        [("unladen", LoadCase::Unladen), ("load 1", LoadCase::Load1), ("load 2", LoadCase::Load2)]
    {
        let p = load.inertial(&empty);
        let l = v.wheelbase;
        let w = p.mass * v.gravity;
        // Static wheel loads: the front axle carries c / l of the weight.
        for (axle, fz) in [("front", w * (l - p.b) / l / 2.0), ("rear", w * p.b / l / 2.0)] {
            let (kx, ky) = stiffness(&model, fz);
            let (ex, ey) = elasticity(&model, fz);
            println!(
                "| {name} | {:.0} | {axle} | {fz:.0} | {:.1} | {:.1} | {ex:.3} | {ey:.3} | {:.2} / {:.2} |",
                p.mass,
                kx / fz,
                ky.abs() / fz,
                1.0 - ex,
                1.0 - ey
            );
        }
    }
}
