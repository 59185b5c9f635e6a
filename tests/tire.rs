//! The Pacejka layer on its own.

use griplimit::config::Validate;
use griplimit::vehicle::CarSpec;
use std::path::Path;

fn tire() -> griplimit::vehicle::PacejkaCoefficients {
    CarSpec::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/cars/155-dtm.toml")))
        .unwrap()
        .tire
        .pacejka
}

#[test]
fn zero_slip_gives_zero_force_and_signs_follow_iso() {
    let t = tire();
    let f = t.force(3000.0, 0.0, 0.0, 1.0);
    assert_eq!((f.fx_n, f.fy_n), (0.0, 0.0));
    assert!(t.force(3000.0, 0.05, 0.0, 1.0).fx_n > 0.0, "driving slip pushes forward");
    assert!(t.force(3000.0, -0.05, 0.0, 1.0).fx_n < 0.0);
    assert!(t.force(3000.0, 0.0, 0.05, 1.0).fy_n < 0.0, "lateral force opposes the slip");
    assert_eq!(t.force(0.0, 0.1, 0.1, 1.0).fx_n, 0.0);
}

#[test]
fn peak_friction_and_load_sensitivity() {
    let t = tire();
    for (fz, mu) in [(1500.0, 1.1), (3000.0, 1.1), (6000.0, 1.0)] {
        let peak_x =
            (0..400).map(|i| t.force(fz, i as f64 * 0.001, 0.0, mu).fx_n).fold(0.0, f64::max);
        let peak_y =
            (0..400).map(|i| -t.force(fz, 0.0, i as f64 * 0.001, mu).fy_n).fold(0.0, f64::max);
        let want_x = t.peak_mu_x(fz, mu) * fz;
        let want_y = t.peak_mu_y(fz, mu) * fz;
        assert!((peak_x - want_x).abs() / want_x < 0.002, "fz {fz}: {peak_x} vs {want_x}");
        assert!((peak_y - want_y).abs() / want_y < 0.002, "fz {fz}: {peak_y} vs {want_y}");
    }
    // friction coefficient falls with load
    assert!(t.peak_mu_y(6000.0, 1.0) < t.peak_mu_y(3000.0, 1.0));
}

#[test]
fn peak_slips_are_those_of_a_race_slick() {
    let t = tire();
    let argmax = |f: &dyn Fn(f64) -> f64| {
        (1..600)
            .map(|i| i as f64 * 0.0005)
            .max_by(|a, b| f(*a).partial_cmp(&f(*b)).unwrap())
            .unwrap()
    };
    let kappa = argmax(&|k| t.force(3000.0, k, 0.0, 1.1).fx_n);
    let alpha = argmax(&|a| -t.force(3000.0, 0.0, a, 1.1).fy_n);
    assert!(kappa > 0.06 && kappa < 0.16, "peak kappa {kappa}");
    assert!(
        alpha.to_degrees() > 4.0 && alpha.to_degrees() < 9.0,
        "peak alpha {}°",
        alpha.to_degrees()
    );
    // a locked wheel still slides with a good part of the peak
    let locked = -t.force(3000.0, -1.0, 0.0, 1.1).fx_n / (t.peak_mu_x(3000.0, 1.1) * 3000.0);
    assert!(locked > 0.6 && locked < 0.9, "sliding/peak {locked}");
}

#[test]
fn combined_slip_stays_inside_the_friction_ellipse() {
    let t = tire();
    let fz = 3000.0;
    let (mx, my) = (t.peak_mu_x(fz, 1.1) * fz, t.peak_mu_y(fz, 1.1) * fz);
    for i in 0..30 {
        for j in 0..30 {
            let (k, a) = (-0.3 + 0.02 * i as f64, -0.25 + 0.017 * j as f64);
            let f = t.force(fz, k, a, 1.1);
            let e = (f.fx_n / mx).powi(2) + (f.fy_n / my).powi(2);
            assert!(e <= 1.0 + 1e-9, "kappa {k} alpha {a}: ellipse {e}");
        }
    }
    // adding slip angle reduces the longitudinal force
    assert!(t.force(fz, 0.1, 0.1, 1.1).fx_n < t.force(fz, 0.1, 0.0, 1.1).fx_n);
}
