//! The intrinsic curves (spec section 1): values, slopes, monotonicity, extrapolation,
//! continuity, exact integral, TOML loading and rejection of invalid curves.

use approx::assert_relative_eq;
use muscle::curves::{thesis, BezierCurve, CurveSpec, Extrapolation, MuscleCurves};

/// On-curve control points (segment ends) are reproduced exactly.
#[test]
fn values_at_segment_end_points() {
    let fv = thesis::force_velocity();
    let fa = thesis::active_force_length();
    let fp = thesis::passive_force_length();
    for (c, pts) in [
        (&fv, vec![(-1.0, 0.0), (0.0, 1.0), (1.0, 1.6)]),
        (&fa, vec![(0.4, 0.0), (1.0, 1.0), (1.7, 0.0)]),
        (&fp, vec![(0.7, 0.0), (1.65, 1.1)]),
    ] {
        for (x, y) in pts {
            assert_relative_eq!(c.value(x), y, epsilon = 1e-14);
        }
    }
    assert_eq!(fv.value(0.0), 1.0);
    assert_eq!(fa.value(1.0), 1.0);
}

/// Every control point (on- and off-curve) is where the Bezier polygon puts it:
/// `B(0) = P0`, `B(1) = P3`, `B'(0) = 3 (P1 - P0)`, `B'(1) = 3 (P3 - P2)`.
#[test]
fn control_points_define_the_segments() {
    for c in [
        thesis::force_velocity(),
        thesis::active_force_length(),
        thesis::passive_force_length(),
        thesis::tendon(),
    ] {
        let p = c.spec().points.clone();
        for i in 0..c.n_segments() {
            let (p0, p1, p2, p3) = (p[3 * i], p[3 * i + 1], p[3 * i + 2], p[3 * i + 3]);
            let b0 = c.segment_point(i, 0.0).unwrap();
            let b1 = c.segment_point(i, 1.0).unwrap();
            assert_relative_eq!(b0.0, p0[0], epsilon = 1e-15);
            assert_relative_eq!(b0.1, p0[1], epsilon = 1e-15);
            assert_relative_eq!(b1.0, p3[0], epsilon = 1e-14);
            assert_relative_eq!(b1.1, p3[1], epsilon = 1e-14);
            assert_relative_eq!(
                c.segment_dxdt(i, 0.0).unwrap(),
                3.0 * (p1[0] - p0[0]),
                epsilon = 1e-13
            );
            assert_relative_eq!(
                c.segment_dxdt(i, 1.0).unwrap(),
                3.0 * (p3[0] - p2[0]),
                epsilon = 1e-13
            );
        }
    }
}

#[test]
fn segments_are_strictly_monotone_in_x() {
    for c in [
        thesis::force_velocity(),
        thesis::active_force_length(),
        thesis::passive_force_length(),
        thesis::tendon(),
    ] {
        for i in 0..c.n_segments() {
            for k in 0..=1000 {
                let t = k as f64 / 1000.0;
                assert!(
                    c.segment_dxdt(i, t).unwrap() > 0.0,
                    "{} segment {i} t {t}",
                    c.spec().name
                );
            }
        }
    }
}

#[test]
fn extrapolation_rules() {
    let fv = thesis::force_velocity();
    let fa = thesis::active_force_length();
    let fp = thesis::passive_force_length();
    assert_eq!(fv.value(-1.5), 0.0);
    assert_eq!(fv.eval(-1.5).dydx, 0.0);
    assert_eq!(fv.value(3.0), 1.6);
    assert_eq!(fa.value(0.2), 0.0);
    assert_eq!(fa.value(2.0), 0.0);
    assert_eq!(fp.value(0.5), 0.0);
    assert_eq!(fp.value(0.7), 0.0);
    let slope = (1.1 - 0.248418) / (1.65 - 1.29739);
    assert_relative_eq!(fp.value(2.0), 1.1 + slope * 0.35, epsilon = 1e-14);
    assert_relative_eq!(fp.eval(1.9).dydx, slope, epsilon = 1e-14);
    // Tendon: zero when slack, slope 34 beyond the toe, strain at F0 = 0.049.
    let ft = thesis::tendon();
    assert_eq!(ft.value(-0.01), 0.0);
    assert_relative_eq!(ft.eval(0.04).dydx, 34.0, epsilon = 1e-3);
    let e_at_f0 = 0.0294 + (1.0 - 0.3333) / ((0.3333 - 0.1667) / (0.0294 - 0.0245));
    assert_relative_eq!(ft.value(e_at_f0), 1.0, epsilon = 1e-12);
    assert_relative_eq!(e_at_f0, 0.049, epsilon = 1e-4);
}

/// Analytic slope against central differences, everywhere on each curve.
#[test]
fn analytic_slope_matches_finite_difference() {
    for c in [
        thesis::force_velocity(),
        thesis::active_force_length(),
        thesis::passive_force_length(),
        thesis::tendon(),
    ] {
        let (lo, hi) = c.domain();
        let joints: Vec<f64> = c.spec().points.iter().step_by(3).map(|p| p[0]).collect();
        for k in 1..400 {
            let x = lo + (hi - lo) * k as f64 / 400.0 + 1e-4;
            let h = 1e-6 * (hi - lo);
            // Central differences straddling a segment joint see two curvatures.
            if joints.iter().any(|j| (x - j).abs() < 2.0 * h) {
                continue;
            }
            let fd = (c.value(x + h) - c.value(x - h)) / (2.0 * h);
            let an = c.eval(x).dydx;
            assert!(
                (fd - an).abs() <= 1e-6 * (1.0 + an.abs()),
                "{} at {x}: {an} vs {fd}",
                c.spec().name
            );
        }
    }
}

/// C1 where the spec says so: F_V at v^ = 0; F_A at 0.4, 1, 1.7; F_P at 0.7 and 1.65.
#[test]
fn continuity_of_slope() {
    // Relative jump of the slope across x; the published control points have 6
    // significant digits, so "C1" holds to ~1e-5 (F_V at 0: 8.655491 vs 8.655537).
    let slope_jump = |c: &BezierCurve, x: f64| {
        let e = 1e-9;
        let (l, r) = (c.eval(x - e).dydx, c.eval(x + e).dydx);
        (l - r).abs() / (1.0 + l.abs())
    };
    let fv = thesis::force_velocity();
    let fa = thesis::active_force_length();
    let fp = thesis::passive_force_length();
    assert!(
        slope_jump(&fv, 0.0) < 1e-5,
        "F_V not C1 at 0: {}",
        slope_jump(&fv, 0.0)
    );
    // F_V at v^ = 1 has zero slope (plateau at F_max).
    assert!(fv.eval(1.0 - 1e-9).dydx.abs() < 1e-6);
    for x in [0.4, 1.0, 1.7] {
        assert!(slope_jump(&fa, x) < 1e-5, "F_A at {x}");
    }
    for x in [0.7, 1.65] {
        assert!(slope_jump(&fp, x) < 1e-5, "F_P at {x}");
    }
    // The thesis says F_V cannot be C1 at -1 (the kink is real and must stay).
    assert!(slope_jump(&fv, -1.0) > 0.1);
}

#[test]
fn curves_are_monotone_where_expected() {
    let fv = thesis::force_velocity();
    let fp = thesis::passive_force_length();
    let mut prev = -1.0;
    for k in 0..=2000 {
        let x = -1.2 + 2.4 * k as f64 / 2000.0;
        let y = fv.value(x);
        assert!(y >= prev - 1e-15, "F_V decreasing at {x}");
        prev = y;
    }
    let mut prev = -1.0;
    for k in 0..=2000 {
        let x = 0.5 + 1.5 * k as f64 / 2000.0;
        let y = fp.value(x);
        assert!(y >= prev - 1e-15);
        prev = y;
    }
}

/// The exact integral (elastic energy) against composite Simpson quadrature.
#[test]
fn integral_matches_quadrature() {
    for c in [
        thesis::passive_force_length(),
        thesis::tendon(),
        thesis::active_force_length(),
    ] {
        let (lo, hi) = c.domain();
        let x_end = hi + 0.3 * (hi - lo);
        let n = 20000;
        let h = (x_end - lo) / n as f64;
        let mut s = c.value(lo) + c.value(x_end);
        for i in 1..n {
            s += c.value(lo + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        let simpson = s * h / 3.0;
        assert_relative_eq!(c.integral(x_end), simpson, max_relative = 1e-8);
        assert_eq!(c.integral(lo), 0.0);
    }
}

#[test]
fn user_curves_from_toml_and_rejection_of_bad_ones() {
    let text = r#"
        [force_velocity]
        name = "linear_fv"
        points = [[-1.0, 0.0], [-0.5, 0.5], [0.0, 1.0], [0.5, 1.5]]
        below = "constant"
        above = "linear"
    "#;
    let c = MuscleCurves::from_toml(text).unwrap();
    assert_relative_eq!(c.force_velocity.value(-0.25), 0.75, epsilon = 1e-12);
    assert_relative_eq!(c.force_velocity.value(1.0), 2.0, epsilon = 1e-12);
    // Other curves keep the thesis tables.
    assert_eq!(c.active_force_length, thesis::active_force_length());

    // x goes backwards inside a segment: rejected with the curve's name.
    let bad = CurveSpec {
        name: "backwards".into(),
        points: vec![[0.0, 0.0], [1.0, 0.0], [-1.0, 1.0], [0.5, 1.0]],
        below: Extrapolation::Constant,
        above: Extrapolation::Constant,
    };
    let err = BezierCurve::new(bad).unwrap_err().to_string();
    assert!(
        err.contains("backwards") && err.contains("not strictly increasing"),
        "{err}"
    );
    let err = BezierCurve::from_toml("name = \"short\"\npoints = [[0.0, 0.0], [1.0, 1.0]]\nbelow = \"constant\"\nabove = \"constant\"")
        .unwrap_err()
        .to_string();
    assert!(err.contains("3k+1"), "{err}");
    assert!(MuscleCurves::from_toml("[force_velocty]\nname = \"x\"").is_err());
}

/// Largest `|y|` and `|dy/dx|` of the exact curve on `xs`: the scales of the error norm.
fn exact_scales(c: &BezierCurve, xs: &[f64]) -> (f64, f64) {
    xs.iter().fold((0.0_f64, 0.0_f64), |(y, s), &x| {
        let p = c.eval_exact(x);
        (y.max(p.y.abs()), s.max(p.dydx.abs()))
    })
}

/// A dense grid over the domain and a tenth beyond each end, with every knot (segment
/// joint), both curve ends and their floating-point neighbours.
fn dense_grid(c: &BezierCurve, n: usize) -> Vec<f64> {
    let (lo, hi) = c.domain();
    let (a, b) = (lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo));
    let mut xs: Vec<f64> = (0..=n).map(|k| a + (b - a) * k as f64 / n as f64).collect();
    for p in c.spec().points.iter().step_by(3) {
        let x = p[0];
        // The point and (about) its floating-point neighbours.
        let ulp = x.abs().max(f64::MIN_POSITIVE) * f64::EPSILON;
        xs.extend([x, x - ulp, x + ulp]);
        xs.extend([x - 1e-9, x + 1e-9]);
    }
    xs
}

/// The compiled curves agree with the exact inversion to 1e-13 in the scaled norm
/// `|y~ - y| / max(|y|, Y)`, `|y~' - y'| / max(|y'|, S)` (`Y`, `S`: the curve's largest
/// `|y|` and `|dy/dx|`) on a dense grid including every knot and the curve ends; at the
/// knots and ends the values are the exact ones to round-off.
#[test]
fn compiled_curves_match_exact_inversion() {
    for c in [
        thesis::force_velocity(),
        thesis::active_force_length(),
        thesis::passive_force_length(),
        thesis::tendon(),
    ] {
        let xs = dense_grid(&c, 200_000);
        let (ys, ss) = exact_scales(&c, &xs);
        let (mut ey, mut es) = (0.0_f64, 0.0_f64);
        let mut worst = (0.0, 0.0);
        for &x in &xs {
            let (e, a) = (c.eval_exact(x), c.eval_compiled(x));
            let dy = (a.y - e.y).abs() / e.y.abs().max(ys);
            let ds = (a.dydx - e.dydx).abs() / e.dydx.abs().max(ss);
            if dy > ey {
                ey = dy;
                worst.0 = x;
            }
            if ds > es {
                es = ds;
                worst.1 = x;
            }
        }
        let name = &c.spec().name;
        eprintln!(
            "{name}: {} cells ({} bytes), max scaled error value {ey:.2e} at {} slope {es:.2e} at {}",
            c.compiled().n_cells(),
            c.compiled().table_bytes(),
            worst.0,
            worst.1
        );
        assert!(ey <= 1e-13, "{name}: value error {ey:e} at x = {}", worst.0);
        assert!(es <= 1e-13, "{name}: slope error {es:e} at x = {}", worst.1);
        for p in c.spec().points.iter().step_by(3) {
            let (e, a) = (c.eval_exact(p[0]), c.eval_compiled(p[0]));
            assert!(
                (a.y - e.y).abs() <= 4.0 * f64::EPSILON * ys,
                "{name} knot {}: {} vs {}",
                p[0],
                a.y,
                e.y
            );
        }
    }
}

/// The root model's right-hand side has a short path (no scratch arrays, no slopes); with
/// metabolics on, the same model takes the general chain path. Both give the same `dy` and
/// mechanical quadratures, for the compiled and the exact curves, at states across and
/// beyond the curves' domains (lengths 0.3..1.9 l0, velocities -1.3..1.3 v0).
#[test]
fn root_model_short_rhs_matches_general_path() {
    use muscle::chain::{quad, Chain, EndCondition};
    use muscle::curves::CurveEvaluation;
    use muscle::integrate::StiffSystem;
    use muscle::metabolics::MetabolicOptions;
    use muscle::params::{MuscleParams, OscillatorParams};
    for mode in [CurveEvaluation::Compiled, CurveEvaluation::Exact] {
        let p = MuscleParams::preset("fibre_bundle_fast").unwrap();
        assert_eq!(p.n_masses, 0);
        let load = OscillatorParams::default().load(&p);
        let curves = Some(MuscleCurves::default().with_evaluation(mode));
        let mut short = Chain::new(p.clone(), EndCondition::Load(load), curves.clone()).unwrap();
        let mut general = Chain::new(p, EndCondition::Load(load), curves).unwrap();
        general.enable_metabolics(MetabolicOptions::default());
        let l0 = short.derived().l0;
        let v0 = l0 * short.params().max_strain_rate;
        let mut checked = 0;
        for u in [0.0, 0.3, 1.0] {
            short.set_excitation(u).unwrap();
            general.set_excitation(u).unwrap();
            for i in 0..=40 {
                for j in 0..=26 {
                    let y = [
                        0.05 + 0.9 * (i % 5) as f64 / 4.0,
                        l0 * (0.3 + 1.6 * i as f64 / 40.0),
                        v0 * (-1.3 + 2.6 * j as f64 / 26.0),
                    ];
                    let (mut ds, mut dg) = ([0.0; 3], [0.0; 3]);
                    let mut gs = vec![0.0; short.n_quad()];
                    let mut gg = vec![0.0; general.n_quad()];
                    short.rhs(0.0, &y, &mut ds, Some(&mut gs));
                    general.rhs(0.0, &y, &mut dg, Some(&mut gg));
                    assert_eq!(ds, dg, "{mode:?} at {y:?}");
                    assert_eq!(gs[..quad::N], gg[..quad::N], "{mode:?} at {y:?}");
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 3 * 41 * 27);
    }
}

/// A curve with a nearly vertical tangent (`x'(t)` almost 0 inside the segment) cannot be
/// compiled to 1e-13 within the table depth: it is evaluated by inversion, and says so. The
/// thesis curves all compile.
#[test]
fn curves_that_do_not_compile_accurately_are_inverted() {
    use muscle::curves::compiled::ACCURACY;
    use muscle::curves::CurveEvaluation;
    let steep = BezierCurve::new(CurveSpec {
        name: "steep".into(),
        points: vec![[0.0, 0.0], [0.5, 0.2], [-0.3, 0.9], [1.0, 1.0]],
        below: Extrapolation::Constant,
        above: Extrapolation::Constant,
    })
    .unwrap();
    let (ey, es) = steep.compiled().build_error();
    assert!(ey.max(es) > ACCURACY, "{ey:e} {es:e}");
    assert!(!steep.compiled().is_accurate());
    assert_eq!(steep.evaluation(), CurveEvaluation::Exact);
    let forced = steep.clone().with_evaluation(CurveEvaluation::Compiled);
    assert_eq!(forced.evaluation(), CurveEvaluation::Exact);
    for k in 0..=1000 {
        let x = k as f64 / 1000.0;
        assert_eq!(steep.eval(x), steep.eval_exact(x));
    }
    // The same polygon, less steep, compiles.
    let mild = BezierCurve::new(CurveSpec {
        name: "mild".into(),
        points: vec![[0.0, 0.0], [0.5, 0.2], [-0.2, 0.9], [1.0, 1.0]],
        below: Extrapolation::Constant,
        above: Extrapolation::Constant,
    })
    .unwrap();
    assert_eq!(mild.evaluation(), CurveEvaluation::Compiled);
    let set = MuscleCurves::default().with_evaluation(CurveEvaluation::Compiled);
    for c in [
        &set.force_velocity,
        &set.active_force_length,
        &set.passive_force_length,
        &set.tendon,
    ] {
        assert!(c.compiled().is_accurate(), "{}", c.spec().name);
        assert_eq!(c.evaluation(), CurveEvaluation::Compiled);
    }
}
