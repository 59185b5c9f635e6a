//! The `tire` study: the Magic Formula layer on its own.

use super::Report;
use super::rows::{TireCombinedRow, TireFxRow, TireFyRow};
use crate::plot::{Panel, Series, save};
use crate::telemetry::CsvF64 as F;
use crate::vehicle::CarSpec;

/// Loads at which the curves are drawn, N.
pub const LOADS_N: [f64; 4] = [1500.0, 3000.0, 4500.0, 6000.0];

pub fn run(
    car: &CarSpec,
    road_friction: f64,
    out: &std::path::Path,
) -> anyhow::Result<std::path::PathBuf> {
    let t = &car.tire.pacejka;
    let mut rep =
        Report::new(out, &format!("Tire layer of {} (Pacejka MF 5.2 structure)", car.name))?;
    let mut fx_rows = Vec::new();
    let mut fy_rows = Vec::new();
    let mut fx_panel = Panel::new("Longitudinal force, pure slip", "slip ratio κ (-)", "Fx (N)");
    let mut fy_panel = Panel::new("Lateral force, pure slip", "slip angle α (deg)", "Fy (N)");
    let mut table = Vec::new();
    for (c, &fz) in LOADS_N.iter().enumerate() {
        let kx: Vec<(f64, f64)> = (-100..=100)
            .map(|i| i as f64 * 0.005)
            .map(|k| (k, t.force(fz, k, 0.0, road_friction).fx_n))
            .collect();
        let ay: Vec<(f64, f64)> = (-100..=100)
            .map(|i| i as f64 * 0.2)
            .map(|a| (a, -t.force(fz, 0.0, a.to_radians(), road_friction).fy_n))
            .collect();
        for (&(k, fx), &(a, fy)) in kx.iter().zip(&ay) {
            fx_rows.push(TireFxRow { fz_n: F(fz), kappa: F(k), fx_n: F(fx) });
            fy_rows.push(TireFyRow { fz_n: F(fz), alpha_deg: F(a), fy_n: F(fy) });
        }
        let (kp, fxp) = kx.iter().copied().fold((0.0, 0.0), |m, p| if p.1 > m.1 { p } else { m });
        let (ap, fyp) = ay.iter().copied().fold((0.0, 0.0), |m, p| if p.1 > m.1 { p } else { m });
        table.push(vec![
            format!("{fz:.0}"),
            format!("{:.3}", fxp / fz),
            format!("{kp:.3}"),
            format!("{:.3}", fyp / fz),
            format!("{ap:.1}"),
            format!("{:.1}", t.cornering_stiffness(fz) / fz),
        ]);
        fx_panel.series.push(Series::line(format!("Fz = {fz:.0} N"), c, kx));
        fy_panel.series.push(Series::line(format!("Fz = {fz:.0} N"), c, ay));
    }
    // combined slip at the nominal load: curves of constant α swept over κ
    let fz = t.nominal_load_n;
    let mut ellipse = Panel::new(format!("Combined slip at Fz = {fz:.0} N"), "Fx (N)", "Fy (N)");
    ellipse.equal_aspect = true;
    let mut comb_rows = Vec::new();
    for (c, a_deg) in [0.0f64, 2.0, 4.0, 7.0, 12.0].iter().enumerate() {
        let pts: Vec<(f64, f64)> = (-60..=60)
            .map(|i| i as f64 * 0.01)
            .map(|k| {
                let f = t.force(fz, k, a_deg.to_radians(), road_friction);
                comb_rows.push(TireCombinedRow {
                    alpha_deg: F(*a_deg),
                    kappa: F(k),
                    fx_n: F(f.fx_n),
                    fy_n: F(-f.fy_n),
                });
                (f.fx_n, -f.fy_n)
            })
            .collect();
        ellipse.series.push(Series::line(format!("α = {a_deg}°"), c, pts));
    }
    let (mx, my) = (t.peak_mu_x(fz, road_friction) * fz, t.peak_mu_y(fz, road_friction) * fz);
    ellipse.series.push(Series::line(
        "peak ellipse",
        6,
        (0..=100)
            .map(|i| i as f64 / 100.0 * std::f64::consts::PI)
            .map(|th| (mx * th.cos(), my * th.sin()))
            .collect(),
    ));
    rep.csv("tire_fx.csv", &fx_rows)?;
    rep.csv("tire_fy.csv", &fy_rows)?;
    rep.csv("tire_combined.csv", &comb_rows)?;
    save(&out.join("tire.png"), 1500, 500, 1, 3, &[fx_panel, fy_panel, ellipse])?;
    rep.line(format!("Surface friction scale {road_friction} (road). Coefficients from `[tire.pacejka]` of the car file."));
    rep.line("");
    rep.table(
        &["Fz (N)", "peak μx", "at κ", "peak μy", "at α (deg)", "cornering stiffness / Fz (1/rad)"],
        &table,
    );
    rep.line("Files: `tire_fx.csv`, `tire_fy.csv`, `tire_combined.csv`, `tire.png`.");
    Ok(rep.finish()?)
}
