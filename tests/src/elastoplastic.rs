//! The exact solution of the uniaxial-strain piston problem in an
//! elastic-perfectly-plastic solid with a constant shear modulus and any equation of
//! state of the material library: an elastic precursor at the Hugoniot elastic limit,
//! then a plastic shock to the piston's velocity.
//!
//! Frame: the undisturbed material at rest, the piston at `x < 0` moving in `+x`.
//! Jump conditions across each wave (Rankine-Hugoniot with the Cauchy stress
//! `sigma = -p + S_xx`): `m = rho (U - u)` continuous, `sigma_b - sigma_a = -m^2 (v_a -
//! v_b)` and `e_b - e_a = -(sigma_a + sigma_b) (v_a - v_b) / 2` (`v = 1 / rho`).
//! Deviatoric stress: on the elastic path of the hypo-elastic model, `dS_xx/dt = 4/3 G
//! du/dx = -4/3 G d(ln rho)/dt`, so `S_xx = -4/3 G ln(rho / rho0)` up to the yield
//! surface `|S_xx| = 2 Y / 3` (von Mises in uniaxial strain is `3/2 |S_xx|`); beyond it
//! `S_xx` stays at `-2 Y / 3`.

use physics::materials::eos::Eos;
use physics::materials::numerics::brent;
use physics::materials::strength::YieldModel;
use physics::materials::Material;

/// A uniform state of the solution.
#[derive(Clone, Copy, Debug)]
pub struct UniaxialState {
    pub rho: f64,
    /// Particle velocity, m/s.
    pub u: f64,
    pub p: f64,
    /// Specific internal energy, J/kg.
    pub e: f64,
    pub s_xx: f64,
    /// Cauchy normal stress `-p + S_xx`.
    pub sigma_xx: f64,
}

/// A wave: its speed in the frame of the undisturbed material and the state behind it.
#[derive(Clone, Copy, Debug)]
pub struct Wave {
    pub speed: f64,
    pub behind: UniaxialState,
}

/// Ambient state, elastic precursor and plastic shock.
#[derive(Clone, Copy, Debug)]
pub struct PistonSolution {
    pub ambient: UniaxialState,
    pub precursor: Wave,
    pub plastic: Wave,
}

impl PistonSolution {
    /// The solution for `material` (elastic-perfectly-plastic, constant `G`) driven by a
    /// piston at `piston_speed` above the Hugoniot elastic limit's particle velocity.
    pub fn new(material: &Material, piston_speed: f64) -> Self {
        let eos = &material.eos;
        let strength = material.strength.as_ref().expect("a solid");
        let YieldModel::PerfectlyPlastic(y) = strength.yield_model else {
            panic!("the two-wave solution is for a perfectly plastic material");
        };
        let (rho0, e0) = (eos.reference_density(), eos.reference_energy());
        let p0 = eos.pressure(rho0, e0);
        let g = strength.shear_modulus_at(p0);
        let ambient = UniaxialState {
            rho: rho0,
            u: 0.0,
            p: p0,
            e: e0,
            s_xx: 0.0,
            sigma_xx: -p0,
        };
        let s_hel = -2.0 * y / 3.0;
        let shock = |a: &UniaxialState, rho: f64| -> (UniaxialState, f64) {
            let dv = 1.0 / a.rho - 1.0 / rho;
            // The energy jump condition at density rho, solved for e.
            let residual = |e: f64| e - a.e + 0.5 * (a.sigma_xx - eos.pressure(rho, e) + s_hel) * dv;
            let scale = 1e3 * (a.sigma_xx.abs() + y) * dv.abs() + 1e3;
            let e = brent(residual, a.e - scale, a.e + scale, 1e-12 * scale, 200).expect("energy bracketed");
            let p = eos.pressure(rho, e);
            let sigma_xx = -p + s_hel;
            let m = ((a.sigma_xx - sigma_xx) / dv).sqrt();
            let state = UniaxialState {
                rho,
                u: a.u + m * dv,
                p,
                e,
                s_xx: s_hel,
                sigma_xx,
            };
            (state, a.u + m / a.rho)
        };
        let rho1 = rho0 * (y / (2.0 * g)).exp();
        let (hel, speed1) = shock(&ambient, rho1);
        assert!(piston_speed > hel.u, "the piston does not drive the solid plastic");
        let rho2 = brent(
            |rho| shock(&hel, rho).0.u - piston_speed,
            rho1 * (1.0 + 1e-12),
            // Plastic shocks of metals below ~10 GPa compress by a few percent.
            (1.3 * rho1).min(eos.max_shock_density() * (1.0 - 1e-9)),
            1e-12 * rho1,
            200,
        )
        .expect("a plastic shock state exists");
        let (plastic, speed2) = shock(&hel, rho2);
        PistonSolution {
            ambient,
            precursor: Wave {
                speed: speed1,
                behind: hel,
            },
            plastic: Wave {
                speed: speed2,
                behind: plastic,
            },
        }
    }
}
