//! Strength against loading rate at a material point (issue 19, point 4).
//!
//! Unconfined uniaxial loading at an imposed strain rate ε̇ (`engine::damage::unconfined_strength`): the intact stress is uniaxial,
//! σ = ±E ε̇ t along y, and the damage model integrates along it; the axial stress the damaged
//! point carries is (1 − D) E ε̇ t (unconfined: a failed point holds nothing), and the strength
//! is its peak. The quasi-static limit must give the solid's σt and σc within 5 %; the dynamic
//! increase factor DIF = strength/quasi-static strength must not fall with the rate. The
//! compressive DIF is set beside the split-Hopkinson-bar data of Rae et al. (2020) for Malsburg
//! granite (`src/engine/damage/rae2020_malsburg_granite_shpb.csv`) and its deviation printed; it is a
//! comparison, not a fit (the model's parameters are the paper's granite and the defaults).

use jetcut::engine::damage::{
    self, DamageModel, FailureLaw, GradyKipp, GradyKippCollins, MohrCoulomb,
};
use jetcut::engine::material::Solid;

struct Curve {
    rates: Vec<f64>,
    dif: Vec<f64>,
}

impl Curve {
    fn at(&self, rate: f64) -> f64 {
        damage::at_rate(&self.rates, &self.dif, rate)
    }
}

/// The quasi-static strength (at 1e-3 1/s) and the DIF curve.
fn curve(model: &dyn DamageModel, g: &Solid, sign: f64) -> (f64, Curve) {
    let target = if sign > 0.0 { g.tensile } else { g.compressive };
    let (rates, dif) = damage::dif_curve(model, g, sign);
    let qs = damage::unconfined_strength(model, g.youngs, rates[0], sign, target / g.youngs);
    (qs, Curve { rates, dif })
}

#[test]
fn quasi_static_strengths_are_the_solids_and_the_dynamic_increase_never_falls() {
    let g = Solid::from_spec(&Default::default());
    let models: [(&str, Box<dyn DamageModel>); 3] = [
        ("mohr_coulomb", Box::new(MohrCoulomb::from_solid(&g))),
        ("grady_kipp", Box::new(GradyKipp::from_solid(&g))),
        // Its damage is Grady–Kipp's; its strength cap (√J2 ≤ Y_i(P), 188 MPa at σc/3 against
        // σc/√3 = 92 MPa) is not reached before failure in unconfined loading.
        (
            "grady_kipp_collins",
            Box::new(GradyKippCollins::from_solid(&g)),
        ),
    ];
    let data = damage::rae2020_malsburg_granite();
    assert_eq!(data.len(), 16);
    for (name, model) in &models {
        for (sign, what, target) in [
            (1.0, "tension", g.tensile),
            (-1.0, "compression", g.compressive),
        ] {
            let (qs, c) = curve(model.as_ref(), &g, sign);
            let rel = qs / target - 1.0;
            eprintln!(
                "{name} {what}: quasi-static {:.2} MPa ({:+.2} % of {:.1}); DIF at 1e1, 1e2, 1e3, \
                 1e4, 1e5 1/s: {:.2} {:.2} {:.2} {:.2} {:.2}",
                qs / 1e6,
                100.0 * rel,
                target / 1e6,
                c.at(1e1),
                c.at(1e2),
                c.at(1e3),
                c.at(1e4),
                c.at(1e5)
            );
            assert!(
                rel.abs() <= 0.05,
                "{name} {what}: quasi-static {qs:e} vs {target:e}"
            );
            for k in 1..c.dif.len() {
                assert!(
                    c.dif[k] >= c.dif[k - 1] - 1e-3,
                    "{name} {what}: DIF falls from {} to {} at {} 1/s",
                    c.dif[k - 1],
                    c.dif[k],
                    c.rates[k]
                );
            }
            if sign < 0.0 {
                let dev: Vec<f64> = data.iter().map(|&(r, dif)| c.at(r) - dif).collect();
                let mean = dev.iter().sum::<f64>() / dev.len() as f64;
                let rms = (dev.iter().map(|x| x * x).sum::<f64>() / dev.len() as f64).sqrt();
                eprintln!(
                    "{name} compression against Rae et al. (2020), 16 SHPB tests at 27–323 1/s: \
                     DIF deviation mean {mean:+.2}, RMS {rms:.2} (the data's own scatter at \
                     40–45 1/s: 0.63–1.27)"
                );
                assert!(mean.is_finite() && rms.is_finite());
            }
        }
    }
    // The strength cap of grady_kipp_collins lies above the unconfined path up to failure
    // (√J2 = σ/√3 at P = σ/3), so its curve is Grady–Kipp's: checked at the largest
    // compressive strength the curve reaches.
    let gkc = GradyKippCollins::from_solid(&g);
    let (qs, c) = curve(&gkc, &g, -1.0);
    let top = qs * c.dif.iter().fold(0.0f64, |m, x| m.max(*x));
    let cap = gkc.yield_strength(top / 3.0, 0.0).unwrap();
    assert!(
        cap > top / 3f64.sqrt(),
        "cap {cap:e} below the path's √J2 {:e}",
        top / 3f64.sqrt()
    );
    // The rate-independent model stays at its static strength.
    let (_, c) = curve(models[0].1.as_ref(), &g, 1.0);
    assert!(c.dif.iter().all(|x| (x - 1.0).abs() < 1e-3), "{:?}", c.dif);
}
