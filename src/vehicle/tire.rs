//! Pacejka Magic Formula tire layer (MF 5.2 structure, no camber, no shifts).
//!
//! Pure slip (Pacejka, "Tire and Vehicle Dynamics", 3rd ed., 2012, §4.3.2):
//!   Fx0 = Dx·sin(Cx·atan(Bx·κ − Ex·(Bx·κ − atan(Bx·κ))))
//!   Dx  = μ_s·pDx1·(1 + pDx2·dfz)·Fz,  Kx = pKx1·Fz,  Bx = Kx/(Cx·Dx),  Cx = pCx1,  Ex = pEx1
//!   Fy0 = Dy·sin(Cy·atan(By·α − Ey·(By·α − atan(By·α))))
//!   Dy  = μ_s·pDy1·(1 + pDy2·dfz)·Fz,  Ky = pKy1·Fz0·sin(2·atan(Fz/(pKy2·Fz0))),  By = Ky/(Cy·Dy)
//! with dfz = (Fz − Fz0)/Fz0 (load sensitivity) and μ_s the surface friction scale.
//! Combined slip by the MF 5.2 weighting functions (§4.3.2, eq. 4.E50–4.E64, shifts zero):
//!   Fx = Fx0·cos(rCx1·atan(Bxα·α)),  Bxα = rBx1·cos(atan(rBx2·κ))
//!   Fy = Fy0·cos(rCy1·atan(Byκ·κ)),  Byκ = rBy1·cos(atan(rBy2·α))
//! and the resultant capped on the ellipse (Fx/Dx)² + (Fy/Dy)² ≤ 1 of the pure-slip peaks.
//!
//! Sign conventions (ISO 8855 wheel frame): κ = (ω·r − vx)/max(|vx|, v_low) is positive when driving;
//! α = atan(vy / max(|vx|, v_low)) is the direction of the lateral slip velocity; the returned Fy
//! opposes it. The speed floor `v_low` keeps both slips finite at standstill, where the forces
//! become viscous (proportional to the slip velocity) so the car comes to rest.

use serde::Deserialize;

/// Magic Formula coefficients (dimensionless unless the name has a unit).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PacejkaCoefficients {
    /// Nominal load Fz0, N.
    pub nominal_load_n: f64,
    pub pcx1: f64,
    pub pdx1: f64,
    pub pdx2: f64,
    pub pex1: f64,
    pub pkx1: f64,
    pub pcy1: f64,
    pub pdy1: f64,
    pub pdy2: f64,
    pub pey1: f64,
    pub pky1: f64,
    pub pky2: f64,
    pub rbx1: f64,
    pub rbx2: f64,
    pub rcx1: f64,
    pub rby1: f64,
    pub rby2: f64,
    pub rcy1: f64,
}

/// Tire forces in the wheel's ground plane, N.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TireForce {
    /// Longitudinal force along the wheel heading (positive forward).
    pub fx_n: f64,
    /// Lateral force (positive to the wheel's left).
    pub fy_n: f64,
}

#[inline]
fn mf(b: f64, c: f64, d: f64, e: f64, x: f64) -> f64 {
    let bx = b * x;
    d * (c * (bx - e * (bx - bx.atan())).atan()).sin()
}

/// The slip curves of one tire at one load, slip angle and surface: everything of the Magic
/// Formula that does not depend on the longitudinal slip κ, so that several κ can be evaluated
/// (the car's implicit spin update needs Fx at three) at the cost of the κ-dependent terms only.
/// [`SlipCurves::force`] gives exactly what [`PacejkaCoefficients::force`] gives.
#[derive(Debug, Clone, Copy)]
pub struct SlipCurves<'a> {
    p: &'a PacejkaCoefficients,
    /// Peak longitudinal force Dx, N (0 when the tire carries no load).
    dx: f64,
    bx: f64,
    /// Peak lateral force Dy, N.
    dy: f64,
    /// Pure-slip lateral force Fy0, N.
    fy0: f64,
    /// Slip angle, rad.
    alpha_rad: f64,
    /// Combined-slip stiffness of Fy's weighting function, Byκ.
    byk: f64,
    loaded: bool,
}

impl SlipCurves<'_> {
    /// Forces at longitudinal slip `kappa`.
    #[inline]
    pub fn force(&self, kappa: f64) -> TireForce {
        if !self.loaded {
            return TireForce::default();
        }
        let p = self.p;
        let fx0 = mf(self.bx, p.pcx1, self.dx, p.pex1, kappa);
        // combined slip weighting
        let bxa = p.rbx1 * (p.rbx2 * kappa).atan().cos();
        let gxa = (p.rcx1 * (bxa * self.alpha_rad).atan()).cos();
        let gyk = (p.rcy1 * (self.byk * kappa).atan()).cos();
        let (mut fx, mut fy) = (fx0 * gxa, self.fy0 * gyk);
        // MF 5.2's weighting functions can overshoot the ellipse of the pure-slip peaks by ~10 %
        // with race-tire stiffnesses; cap the resultant on that ellipse so the tire never gives more
        // than the friction available.
        let e = (fx / self.dx).powi(2) + (fy / self.dy).powi(2);
        if e > 1.0 {
            let k = 1.0 / e.sqrt();
            fx *= k;
            fy *= k;
        }
        TireForce { fx_n: fx, fy_n: -fy }
    }
}

impl PacejkaCoefficients {
    /// Forces for load `fz_n` (N), longitudinal slip `kappa`, slip angle `alpha_rad`, surface
    /// friction scale `mu_scale`.
    pub fn force(&self, fz_n: f64, kappa: f64, alpha_rad: f64, mu_scale: f64) -> TireForce {
        self.curves(fz_n, alpha_rad, mu_scale).force(kappa)
    }

    /// The κ-independent part of the Magic Formula for load `fz_n` (N), slip angle `alpha_rad`
    /// and surface friction scale `mu_scale`.
    pub fn curves(&self, fz_n: f64, alpha_rad: f64, mu_scale: f64) -> SlipCurves<'_> {
        let mut c = SlipCurves {
            p: self,
            dx: 0.0,
            bx: 0.0,
            dy: 0.0,
            fy0: 0.0,
            alpha_rad,
            byk: 0.0,
            loaded: fz_n > 0.0,
        };
        if !c.loaded {
            return c;
        }
        let fz0 = self.nominal_load_n;
        let dfz = (fz_n - fz0) / fz0;
        // longitudinal, pure slip
        c.dx = mu_scale * self.pdx1 * (1.0 + self.pdx2 * dfz) * fz_n;
        let kx = self.pkx1 * fz_n;
        c.bx = kx / (self.pcx1 * c.dx).max(1e-9);
        // lateral, pure slip
        c.dy = mu_scale * self.pdy1 * (1.0 + self.pdy2 * dfz) * fz_n;
        let ky = self.pky1 * fz0 * (2.0 * (fz_n / (self.pky2 * fz0)).atan()).sin();
        let by = ky / (self.pcy1 * c.dy).max(1e-9);
        c.fy0 = mf(by, self.pcy1, c.dy, self.pey1, alpha_rad);
        c.byk = self.rby1 * (self.rby2 * alpha_rad).atan().cos();
        c
    }

    /// Peak longitudinal friction coefficient (pure slip) at load `fz_n` on a surface of scale `mu_scale`.
    pub fn peak_mu_x(&self, fz_n: f64, mu_scale: f64) -> f64 {
        mu_scale
            * self.pdx1
            * (1.0 + self.pdx2 * (fz_n - self.nominal_load_n) / self.nominal_load_n)
    }

    /// Peak lateral friction coefficient (pure slip) at load `fz_n`.
    pub fn peak_mu_y(&self, fz_n: f64, mu_scale: f64) -> f64 {
        mu_scale
            * self.pdy1
            * (1.0 + self.pdy2 * (fz_n - self.nominal_load_n) / self.nominal_load_n)
    }

    /// Cornering stiffness dFy/dα at zero slip, N/rad.
    pub fn cornering_stiffness(&self, fz_n: f64) -> f64 {
        self.pky1
            * self.nominal_load_n
            * (2.0 * (fz_n / (self.pky2 * self.nominal_load_n)).atan()).sin()
    }
}
