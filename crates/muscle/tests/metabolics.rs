//! Hand-computed checks of the six metabolic cost models (spec section 8).
//!
//! Expected values were computed independently with a short python3 script written from
//! the spec's text (not from the Rust code) and pasted as literals; the comments show the
//! arithmetic. Test muscle: `l0 = 0.1 m`, `F0 = 100 N`, `m_m = 0.5 kg`, `edot0 = 10 1/s`
//! (fast) or `5 1/s` (slow), chosen so the arithmetic is readable.

use muscle::metabolics::{
    all_rates, b04, h06, lw05, ma97, rates, rates_per_kg, u03, u10, B04Params, CostModel,
    FibreType, H06Params, MetabolicOptions, MuscleProps, MuscleState, Rates, UmbergerParams,
    MA97_X_MAX,
};
use muscle::Error;

const OFF: MetabolicOptions = MetabolicOptions {
    heat_floor_1w_per_kg: false,
    no_negative_power: false,
};

fn fast() -> MuscleProps {
    MuscleProps {
        l0: 0.1,
        f0: 100.0,
        mass: 0.5,
        edot0: 10.0,
        fibre: FibreType::Fast,
    }
}

fn slow() -> MuscleProps {
    MuscleProps {
        edot0: 5.0,
        fibre: FibreType::Slow,
        ..fast()
    }
}

/// Isometric at `l0`, `u > a`.
fn iso() -> MuscleState {
    MuscleState {
        a: 0.8,
        u: 1.0,
        l: 0.1,
        v: 0.0,
        force: 80.0,
        f_a: 1.0,
        f_v: 1.0,
        dforce_dt: 50.0,
        t_stim: 0.02,
        t_reset: 0.03,
    }
}

/// Shortening at `l^ = 0.9`, `v = -0.3 m/s` (`Wdot = 34.2 * 0.3 = 10.26 W`).
fn short() -> MuscleState {
    MuscleState {
        a: 0.9,
        u: 1.0,
        l: 0.09,
        v: -0.3,
        force: 34.2,
        f_a: 0.95,
        f_v: 0.4,
        dforce_dt: -200.0,
        t_stim: 0.1,
        t_reset: 0.1,
    }
}

/// Lengthening at `l^ = 1.1` while deactivating (`u = 0 <= a`, so `A = (0 + 0.6)/2 = 0.3`),
/// `v = +0.2 m/s` (`Wdot = -72.2 * 0.2 = -14.44 W`).
fn len() -> MuscleState {
    MuscleState {
        a: 0.6,
        u: 0.0,
        l: 0.11,
        v: 0.2,
        force: 72.2,
        f_a: 0.9,
        f_v: 1.3,
        dforce_dt: 100.0,
        t_stim: 0.5,
        t_reset: 0.5,
    }
}

/// Zero activation and excitation, no force, shortening slowly.
fn zero() -> MuscleState {
    MuscleState {
        a: 0.0,
        u: 0.0,
        l: 0.1,
        v: -0.1,
        force: 0.0,
        f_a: 1.0,
        f_v: 0.7,
        dforce_dt: 0.0,
        t_stim: 0.0,
        t_reset: 0.0,
    }
}

/// Lengthening below `l0` (`l^ = 0.95`), `u = 0.7 > a = 0.5` so `A = 0.7`
/// (`Wdot = -55 * 0.1 = -5.5 W`).
fn len_short_muscle() -> MuscleState {
    MuscleState {
        a: 0.5,
        u: 0.7,
        l: 0.095,
        v: 0.1,
        force: 55.0,
        f_a: 0.98,
        f_v: 1.2,
        dforce_dt: 0.0,
        t_stim: 0.2,
        t_reset: 0.2,
    }
}

/// Shortening above `l0` (`l^ = 1.2`), `v = -0.5 m/s` (`Wdot = 25 * 0.5 = 12.5 W`).
fn short_long_muscle() -> MuscleState {
    MuscleState {
        a: 1.0,
        u: 1.0,
        l: 0.12,
        v: -0.5,
        force: 25.0,
        f_a: 0.8,
        f_v: 0.3,
        dforce_dt: 0.0,
        t_stim: 0.3,
        t_reset: 0.3,
    }
}

fn all_states() -> Vec<MuscleState> {
    vec![
        iso(),
        short(),
        len(),
        zero(),
        len_short_muscle(),
        short_long_muscle(),
    ]
}

#[track_caller]
fn close(actual: f64, expected: f64) {
    let tol = 1e-12 * expected.abs().max(1.0);
    assert!(
        (actual - expected).abs() <= tol,
        "actual {actual:?} != expected {expected:?}"
    );
}

/// Checks `heat`, `e`, `e_abs` against hand values and `wdot` against `-F v`.
#[track_caller]
fn check(r: Rates, state: &MuscleState, heat: f64, e: f64, e_abs: f64) {
    close(r.wdot, -state.force * state.v);
    close(r.heat, heat);
    close(r.e, e);
    close(r.e_abs, e_abs);
}

// ------------------------------------------------------------------------------ B04

#[test]
fn b04_fast_hand_values() {
    // iso: phi = 0.06 + exp(-0.02*1/0.025) = 0.5093289641172216
    //   H_act = phi*0.5*133*1 = 33.87037611379524; H_maint = L(1)=1 * 0.5*111*1 = 55.5
    //   alpha = 0.16*100*0.8*1 + 0.18*80 = 27.2, H_short = -27.2*0 = 0; H_basal = 0.0225*0.5
    //   H = 33.87037611379524 + 55.5 + 0 + 0.01125 = 89.38162611379524, Wdot = 0
    let s = iso();
    check(
        b04(&fast(), &s, &OFF),
        &s,
        89.38162611379524,
        89.38162611379524,
        89.38162611379524,
    );
    // short: phi = 0.06 + exp(-0.1/0.025) = 0.07831563888873418, H_act = 5.207989986100823
    //   H_maint = L(0.9)=0.9 * 0.5*111 = 49.95; alpha = 0.16*100*0.9*0.95 + 0.18*34.2 = 19.836
    //   H_short = 19.836*0.3 = 5.9508; H = 61.120039986100814; E = H + 10.26
    let s = short();
    check(
        b04(&fast(), &s, &OFF),
        &s,
        61.120039986100814,
        71.38003998610081,
        71.38003998610081,
    );
    // len: u = 0 -> H_act = H_maint = 0; alpha = 0.157*72.2 = 11.3354, H_short = -2.26708
    //   H = -2.26708 + 0.01125 = -2.25583; E = H - 14.44; E_abs = H + 14.44
    let s = len();
    check(b04(&fast(), &s, &OFF), &s, -2.25583, -16.69583, 12.18417);
    // zero: only the basal rate 0.0225*0.5 = 0.01125 (alpha = 0)
    let s = zero();
    check(b04(&fast(), &s, &OFF), &s, 0.01125, 0.01125, 0.01125);
}

#[test]
fn b04_slow_hand_values() {
    // iso: phi = 0.06 + exp(-0.02/0.045) = 0.7011803884299546, H_act = phi*0.5*40 =
    //   14.023607768599092, H_maint = 0.5*74 = 37, H = 51.03485776859909
    let s = iso();
    check(
        b04(&slow(), &s, &OFF),
        &s,
        51.03485776859909,
        51.03485776859909,
        51.03485776859909,
    );
    // short: phi = 0.06 + exp(-0.1/0.045) = 0.16836802322189587, H_act = 3.367360464437917
    //   H_maint = 0.9*0.5*74 = 33.3, H_short = 5.9508 (as fast), H = 42.62941046443791
    let s = short();
    check(
        b04(&slow(), &s, &OFF),
        &s,
        42.62941046443791,
        52.88941046443791,
        52.88941046443791,
    );
    // len: the fibre type only enters through u (= 0 here): same as fast
    let s = len();
    check(b04(&slow(), &s, &OFF), &s, -2.25583, -16.69583, 12.18417);
}

// ------------------------------------------------------------------------------ H06

#[test]
fn h06_fast_hand_values() {
    // iso: poly = -1.0662*0.8^3 + 2.1257*0.8^2 - 0.0586*0.8 = 0.7676736
    //   gbar = 0.45*150 = 67.5, H_act = 0.5*67.5*poly = 25.908984
    //   H_maint = 0.5*0.8*150*(1 - 0.45) = 33, H_short = 0 (v = 0), H = 58.908984
    let s = iso();
    check(h06(&fast(), &s, &OFF), &s, 58.908984, 58.908984, 58.908984);
    // short: poly(0.9) = 0.8918172, H_act = 30.0988305; H_maint = 0.5*0.9*150*(0.95-0.45)
    //   = 33.75; H_short = 0.28*100*0.9*0.95*0.3 = 7.182; H = 71.0308305
    let s = short();
    check(
        h06(&fast(), &s, &OFF),
        &s,
        71.0308305,
        81.2908305,
        81.2908305,
    );
    // len: poly(0.6) = 0.4997928, H_act = 16.868007; H_maint = 0.5*0.6*150*0.45 = 20.25;
    //   H_short = 0 (lengthening); H = 37.118007
    let s = len();
    check(h06(&fast(), &s, &OFF), &s, 37.118007, 22.678007, 51.558007);
    // zero activation: every term has a factor a
    let s = zero();
    check(h06(&fast(), &s, &OFF), &s, 0.0, 0.0, 0.0);
}

#[test]
fn h06_slow_hand_values() {
    // iso: poly = -0.4920*0.512 + 1.5307*0.64 - 0.0191*0.8 = 0.712464
    //   gbar = 0.35*24.4 = 8.54, H_act = 0.5*8.54*poly = 3.04222128
    //   H_maint = 0.5*0.8*24.4*(1 - 0.35) = 6.344, H = 9.38622128
    let s = iso();
    check(
        h06(&slow(), &s, &OFF),
        &s,
        9.38622128,
        9.38622128,
        9.38622128,
    );
    // short: poly(0.9) = 0.864009, H_act = 3.68931843; H_maint = 0.5*0.9*24.4*0.6 = 6.588;
    //   H_short = 0.16*100*0.9*0.95*0.3 = 4.104; H = 14.38131843
    let s = short();
    check(
        h06(&slow(), &s, &OFF),
        &s,
        14.38131843,
        24.64131843,
        24.64131843,
    );
    // len: poly(0.6) = 0.43332, H_act = 1.8502764; H_maint = 0.5*0.6*24.4*0.55 = 4.026
    let s = len();
    check(
        h06(&slow(), &s, &OFF),
        &s,
        5.8762764,
        -8.5637236,
        20.3162764,
    );
}

#[test]
fn h06_zero_heat_at_zero_activation_even_with_passive_force_and_motion() {
    for v in [-0.4, 0.0, 0.3] {
        let s = MuscleState {
            a: 0.0,
            u: 0.0,
            v,
            force: 12.0, // passive force only
            f_a: 0.7,
            ..iso()
        };
        for p in [fast(), slow()] {
            let r = h06(&p, &s, &OFF);
            assert_eq!(r.heat, 0.0);
            close(r.e, -12.0 * v);
        }
    }
}

// ----------------------------------------------------------------------------- LW05

#[test]
fn lw05_fast_hand_values() {
    // iso: H_stable = 0.8*1*10/4^2 = 0.5; labile factor 0.8 e^{-0.72*0.03} + 0.175
    //   e^{-0.022*0.03} = 0.9577898256385241; H_short = 0; H_thermo = -0.014*50/100 = -0.007
    //   H = 100*0.1*(0.5 + 0.5*0.95778982563852 - 0.007) = 9.718949128192621
    let s = iso();
    check(
        lw05(&fast(), &s, &OFF),
        &s,
        9.718949128192621,
        9.718949128192621,
        9.718949128192621,
    );
    // short: H_stable = 0.9*0.95*10/16 = 0.534375; labile factor(0.1) = 0.9190401398385687
    //   H_short = 0.9*0.95*(0.3/0.1)/4 = 0.64125; H_thermo = -0.014*(-200)/100 = 0.028
    //   H = 10*(0.534375*(1 + 0.91904013983857) + 0.64125 + 0.028) = 16.94737074726235
    let s = short();
    check(
        lw05(&fast(), &s, &OFF),
        &s,
        16.94737074726235,
        27.207370747262352,
        27.207370747262352,
    );
    // len: H_stable = 0.6*0.9*10/16 = 0.3375; 0.3*H_stable = 0.10125;
    //   0.7*H_stable*exp(-8*(1.3*0.9 - 1)) = 0.06063610855527749; F^ v/l0 = 0.722*2 = 1.444
    //   H = 10*(0.10125 + 0.0606361085552775 + 1.444) = 16.058861085552774
    //   E = H - 14.44 = 10*(stable part) = 1.6188610855527727
    let s = len();
    check(
        lw05(&fast(), &s, &OFF),
        &s,
        16.058861085552774,
        1.6188610855527727,
        30.498861085552775,
    );
    let s = zero();
    check(lw05(&fast(), &s, &OFF), &s, 0.0, 0.0, 0.0);
}

#[test]
fn lw05_slow_hand_values() {
    // iso: H_stable = 0.8*5/16 = 0.25, H = 10*(0.25*1.9577898256385241 - 0.007)
    let s = iso();
    check(
        lw05(&slow(), &s, &OFF),
        &s,
        4.8244745640963105,
        4.8244745640963105,
        4.8244745640963105,
    );
    // short: H_stable = 0.2671875 (H_short does not depend on edot0: 0.64125)
    let s = short();
    check(
        lw05(&slow(), &s, &OFF),
        &s,
        11.819935373631175,
        22.079935373631173,
        22.079935373631173,
    );
    // len: 10*(0.050625 + 0.030318054277638746 + 1.444)
    let s = len();
    check(
        lw05(&slow(), &s, &OFF),
        &s,
        15.249430542776388,
        0.8094305427763864,
        29.68943054277639,
    );
}

#[test]
fn lw05_lengthening_heat_includes_absorbed_work() {
    // With the spec's sign, E = H + Wdot is the stable-heat part only:
    // E = F0 l0 (0.3 H_s + 0.7 H_s exp(-8 (F_V F_A - 1))), independent of F v.
    let mut s = len();
    let r1 = lw05(&fast(), &s, &OFF);
    s.force *= 2.0;
    let r2 = lw05(&fast(), &s, &OFF);
    close(r1.e, r2.e);
    close(r2.heat - r1.heat, 72.2 * 0.2);
}

// ----------------------------------------------------------------------------- MA97

#[test]
fn ma97_hand_values() {
    // fast iso: x = 0 -> E = 0.8*100*10*0.1*0.054/1 = 4.32
    let s = iso();
    check(ma97(&fast(), &s, &OFF), &s, 4.32, 4.32, 4.32);
    // fast short: x = 0.3/(10*0.1) = 0.3; num = 0.054 + 0.1518 + 0.2214 = 0.4272;
    //   den = 1 - 0.339 + 1.152 - 0.04428 = 1.76872; E = 0.9*100*1*0.4272/1.76872
    let s = short();
    check(
        ma97(&fast(), &s, &OFF),
        &s,
        21.73775385589579 - 10.26,
        21.73775385589579,
        21.73775385589579,
    );
    // fast len: x = -0.2; num = 0.054 - 0.1012 + 0.0984 = 0.0512;
    //   den = 1 + 0.226 + 0.512 + 0.013120 = 1.75112; E = 60*0.0512/1.75112
    let s = len();
    check(
        ma97(&fast(), &s, &OFF),
        &s,
        1.7543058157065188 + 14.44,
        1.7543058157065188,
        1.7543058157065188,
    );
    // slow short: x = 0.3/(5*0.1) = 0.6; num = 1.2432, den = 4.57576; E = 45*num/den
    let s = short();
    check(
        ma97(&slow(), &s, &OFF),
        &s,
        12.226165707991678 - 10.26,
        12.226165707991678,
        12.226165707991678,
    );
    // slow, x = 1: num = 3.02, den = 11.03, E = 1*100*5*0.1*3.02/11.03
    let s = short_long_muscle();
    check(
        ma97(&slow(), &s, &OFF),
        &s,
        13.68993653671804 - 12.5,
        13.68993653671804,
        13.68993653671804,
    );
    // zero activation: E = 0 at any speed
    let s = zero();
    check(ma97(&fast(), &s, &OFF), &s, 0.0, 0.0, 0.0);
}

#[test]
fn ma97_stays_finite_beyond_the_pole() {
    // x = 100 would be past the denominator's root (x = 7.726): x is capped at 5.
    let s = MuscleState {
        v: -10.0,
        ..short()
    };
    let r = ma97(&fast(), &s, &OFF);
    let x = MA97_X_MAX;
    let expected = 0.9 * 100.0 * 10.0 * 0.1 * (0.054 + 0.506 * x + 2.46 * x * x)
        / (1.0 - 1.13 * x + 12.8 * x * x - 1.64 * x * x * x);
    close(r.e, expected);
    assert!(r.e.is_finite() && r.e > 0.0);
    // and very fast lengthening is fine too
    let s = MuscleState { v: 50.0, ..len() };
    let r = ma97(&fast(), &s, &OFF);
    assert!(r.e.is_finite() && r.e > 0.0);
}

// ------------------------------------------------------------------------ U03 / U10

#[test]
fn u03_fast_hand_values() {
    // iso (l <= l0, v <= 0): A = u = 1; H* = (153*1 + 0)*1 = 153 W/kg, H = 76.5 W
    let s = iso();
    check(u03(&fast(), &s, &OFF), &s, 76.5, 76.5, 76.5);
    // short: H*_S = -15.3*(-3) = 45.9; H* = 153 + 45.9 = 198.9, H = 99.45
    let s = short();
    check(u03(&fast(), &s, &OFF), &s, 99.45, 109.71, 109.71);
    // len (l > l0, v > 0): A = 0.3, A^0.6 = 0.4855933748302038; H*_L = 80*2 = 160
    //   H* = (0.4 + 0.6*0.9)*153*0.48559337 + 160*0.9*0.3 = 113.03803916807990
    let s = len();
    check(
        u03(&fast(), &s, &OFF),
        &s,
        56.51901958403995,
        42.079019584039955,
        70.95901958403995,
    );
    // l <= l0, v > 0: A = 0.7, A^0.6 = 0.8073443754472972; H*_L = 80*1 = 80
    //   H* = 153*0.80734437544730 + 80*0.7 = 179.52368944343646
    let s = len_short_muscle();
    check(
        u03(&fast(), &s, &OFF),
        &s,
        89.76184472171823,
        84.26184472171823,
        95.26184472171823,
    );
    // l > l0, v <= 0: H* = (0.4 + 0.48)*153 + 15.3*5*0.8*1 = 134.64 + 61.2 = 195.84
    let s = short_long_muscle();
    check(u03(&fast(), &s, &OFF), &s, 97.92, 110.42, 110.42);
    let s = zero();
    check(u03(&fast(), &s, &OFF), &s, 0.0, 0.0, 0.0);
}

#[test]
fn u03_slow_hand_values() {
    // iso: H* = 25*1*1.5 = 37.5, H = 18.75
    let s = iso();
    check(u03(&slow(), &s, &OFF), &s, 18.75, 18.75, 18.75);
    // short: H*_S = -20*(-3) = 60; H* = (25 + 60)*1.5 = 127.5, H = 63.75
    let s = short();
    check(u03(&slow(), &s, &OFF), &s, 63.75, 74.01, 74.01);
    // len: H* = ((0.94)*25*0.48559337483020 + 160*0.9*0.3)*1.5 = 81.91716646276468
    let s = len();
    check(
        u03(&slow(), &s, &OFF),
        &s,
        40.95858323138234,
        26.51858323138234,
        55.39858323138235,
    );
    // l > l0, v <= 0: H* = (0.88*25 + 20*5*0.8)*1.5 = (22 + 80)*1.5 = 153, H = 76.5
    let s = short_long_muscle();
    check(u03(&slow(), &s, &OFF), &s, 76.5, 89.0, 89.0);
}

#[test]
fn u10_hand_values() {
    // shortening / isometric: identical to U03 (alpha_L only matters while lengthening)
    for (p, s) in [
        (fast(), iso()),
        (fast(), short()),
        (fast(), short_long_muscle()),
        (slow(), short()),
    ] {
        let r03 = u03(&p, &s, &OFF);
        let r10 = u10(&p, &s, &OFF);
        close(r10.heat, r03.heat);
        close(r10.e, r03.e);
        close(r10.e_abs, r03.e);
    }
    // fast len: H*_L = 0.3*20*2 = 12; H* = 0.94*153*0.48559337483020 + 12*0.9*0.3
    //   = 73.07803916807991, H = 36.539019584039956; E = H (no Wdot), E_abs = E
    let s = len();
    check(
        u10(&fast(), &s, &OFF),
        &s,
        36.539019584039956,
        36.539019584039956,
        36.539019584039956,
    );
    // slow len: H* = (0.94*25*0.48559337483020 + 3.24)*1.5 = 21.977166462764686
    check(
        u10(&slow(), &s, &OFF),
        &s,
        10.988583231382343,
        10.988583231382343,
        10.988583231382343,
    );
    // fast, l <= l0 lengthening: H* = 153*0.80734437544730 + 6*1*0.7 = 127.72368944343647
    let s = len_short_muscle();
    check(
        u10(&fast(), &s, &OFF),
        &s,
        63.861844721718235,
        63.861844721718235,
        63.861844721718235,
    );
}

#[test]
fn u10_has_no_wdot_while_lengthening() {
    for p in [fast(), slow()] {
        for s in [len(), len_short_muscle()] {
            let r = u10(&p, &s, &OFF);
            assert!(r.wdot < 0.0, "the state does negative work");
            close(r.wdot, -s.force * s.v);
            assert_eq!(r.e, r.heat);
            assert_eq!(r.e_abs, r.e);
        }
    }
}

#[test]
fn umberger_constants() {
    let f = UmbergerParams::new(FibreType::Fast, false);
    let s = UmbergerParams::new(FibreType::Slow, false);
    close(f.h_act_maint(), 153.0);
    close(s.h_act_maint(), 25.0);
    close(f.alpha_s_st, 20.0);
    close(f.alpha_s_ft, 15.3);
    close(f.alpha_l, 80.0);
    close(UmbergerParams::new(FibreType::Fast, true).alpha_l, 6.0);
    assert_eq!((f.s, s.s), (1.0, 1.5));
    assert_eq!((f.percent_ft, s.percent_ft), (100.0, 0.0));
}

#[test]
fn u03_mass_specific_isometric_maximum_is_mass_independent() {
    // Root geometry of the thesis (spec section 3): F0 = 7.069e-3 N, m_m = 6.66e-7 kg.
    // Fully excited, isometric at l0: H* = H*_AM * S = 153 (fast) and 25*1.5 = 37.5 (slow).
    for (fibre, expected) in [(FibreType::Fast, 153.0), (FibreType::Slow, 37.5)] {
        let p = MuscleProps {
            l0: 0.02,
            f0: 7.069e-3,
            mass: 6.66e-7,
            edot0: 10.0,
            fibre,
        };
        let s = MuscleState {
            a: 1.0,
            u: 1.0,
            l: 0.02,
            force: 7.069e-3,
            ..iso()
        };
        let r = rates_per_kg(CostModel::U03, &p, &s, &OFF);
        close(r.heat, expected);
        close(r.e, expected);
    }
}

// ----------------------------------------------------------------- cross-model rules

#[test]
fn heat_models_obey_e_equals_h_plus_wdot() {
    for p in [fast(), slow()] {
        for s in all_states() {
            for m in [
                CostModel::B04,
                CostModel::H06,
                CostModel::LW05,
                CostModel::U03,
            ] {
                let r = rates(m, &p, &s, &OFF);
                let w = -s.force * s.v;
                close(r.wdot, w);
                close(r.e, r.heat + w);
                close(r.e_abs, r.heat + w.abs());
            }
        }
    }
}

#[test]
fn ma97_and_u10_have_e_abs_equal_e() {
    for p in [fast(), slow()] {
        for s in all_states() {
            for m in [CostModel::MA97, CostModel::U10] {
                assert!(m.gives_e_directly());
                let r = rates(m, &p, &s, &OFF);
                assert_eq!(r.e_abs, r.e, "{m} at {s:?}");
            }
        }
    }
}

#[test]
fn fast_and_slow_constants_differ() {
    assert_ne!(
        B04Params::new(FibreType::Fast),
        B04Params::new(FibreType::Slow)
    );
    let (bf, bs) = (
        B04Params::new(FibreType::Fast),
        B04Params::new(FibreType::Slow),
    );
    assert_eq!(
        (bf.activation_constant, bf.maintenance_constant),
        (133.0, 111.0)
    );
    assert_eq!(
        (bs.activation_constant, bs.maintenance_constant),
        (40.0, 74.0)
    );
    assert_eq!((bf.tau_phi, bs.tau_phi), (0.025, 0.045));
    let (hf, hs) = (
        H06Params::new(FibreType::Fast),
        H06Params::new(FibreType::Slow),
    );
    assert_eq!((hf.g_plus_h, hf.phi, hf.abar_per_f0), (150.0, 0.45, 0.28));
    assert_eq!((hs.g_plus_h, hs.phi, hs.abar_per_f0), (24.4, 0.35, 0.16));
    assert_ne!(hf.c, hs.c);
    assert_ne!(
        UmbergerParams::new(FibreType::Fast, false),
        UmbergerParams::new(FibreType::Slow, false)
    );
    // B04, H06, U03 and U10 give different heat rates for the two fibre types even at the
    // same edot0 (only their fibre constants differ); LW05 and MA97 see the fibre type
    // only through edot0, so they are compared with the fast and slow edot0 (10 vs 5 1/s)
    let slow_same_edot0 = MuscleProps {
        fibre: FibreType::Slow,
        ..fast()
    };
    for m in [
        CostModel::B04,
        CostModel::H06,
        CostModel::U03,
        CostModel::U10,
    ] {
        let rf = rates(m, &fast(), &short(), &OFF);
        let rs = rates(m, &slow_same_edot0, &short(), &OFF);
        assert!((rf.heat - rs.heat).abs() > 1.0, "{m}: {rf:?} vs {rs:?}");
    }
    for m in [CostModel::LW05, CostModel::MA97] {
        let rf = rates(m, &fast(), &short(), &OFF);
        let rs = rates(m, &slow(), &short(), &OFF);
        assert!((rf.e - rs.e).abs() > 1.0, "{m}: {rf:?} vs {rs:?}");
    }
}

#[test]
fn degenerate_states_are_finite() {
    let zeros = MuscleState::default();
    let cases = [
        zeros,
        MuscleState { l: 0.1, ..zeros },
        MuscleState {
            l: 0.1,
            u: 1.0,
            ..zeros
        },
        MuscleState {
            l: 0.1,
            a: 1.0,
            ..zeros
        },
        MuscleState {
            l: 0.1,
            v: 0.3,
            ..zeros
        },
        MuscleState {
            l: 0.1,
            v: -0.3,
            ..zeros
        },
        MuscleState {
            l: 0.1,
            force: 50.0,
            ..zeros
        },
        // clocks negative (treated as 0) and excitation slightly negative
        MuscleState {
            t_stim: -1.0,
            t_reset: -1.0,
            u: -1e-3,
            a: 0.0,
            ..iso()
        },
    ];
    for opts in [
        OFF,
        MetabolicOptions {
            heat_floor_1w_per_kg: true,
            no_negative_power: true,
        },
    ] {
        for p in [fast(), slow()] {
            for s in &cases {
                for (m, r) in all_rates(&p, s, &opts) {
                    for x in [r.heat, r.wdot, r.e, r.e_abs] {
                        assert!(x.is_finite(), "{m} at {s:?}: {r:?}");
                    }
                }
            }
        }
    }
    // all-zero state with l = l0: only B04's basal rate remains
    let s = MuscleState { l: 0.1, ..zeros };
    for (m, r) in all_rates(&fast(), &s, &OFF) {
        let expected = if m == CostModel::B04 { 0.01125 } else { 0.0 };
        close(r.heat, expected);
        close(r.e, expected);
    }
}

// ------------------------------------------------------------------------- options

#[test]
fn heat_floor_and_no_negative_power() {
    let s = len(); // B04 fast: H = -2.25583, Wdot = -14.44, E = -16.69583
    let floor = MetabolicOptions {
        heat_floor_1w_per_kg: true,
        no_negative_power: false,
    };
    let noneg = MetabolicOptions {
        heat_floor_1w_per_kg: false,
        no_negative_power: true,
    };
    let both = MetabolicOptions {
        heat_floor_1w_per_kg: true,
        no_negative_power: true,
    };
    // B04's clamps act on the muscle heat H - H_basal = -2.26708 and the basal rate
    // 0.0225 W/kg * 0.5 kg = 0.01125 W is added afterwards (OpenSim's placement).
    // floor: H = max(-2.26708, 1 W/kg * 0.5 kg) + 0.01125 = 0.51125; E = H - 14.44
    check(b04(&fast(), &s, &floor), &s, 0.51125, -13.92875, 14.95125);
    // no negative power: muscle heat raised to -Wdot = 14.44, then + basal
    check(b04(&fast(), &s, &noneg), &s, 14.45125, 0.01125, 28.89125);
    check(b04(&fast(), &s, &both), &s, 14.45125, 0.01125, 28.89125);
    // positive E: untouched by no_negative_power
    let r = b04(&fast(), &short(), &noneg);
    close(r.e, 71.38003998610081);
    // zero activation: floor lifts every heat model to 0.5 W (U10 E_abs = E = 0.5), and
    // B04 adds its basal rate on top
    let z = zero();
    for m in [
        CostModel::B04,
        CostModel::H06,
        CostModel::LW05,
        CostModel::U03,
        CostModel::U10,
    ] {
        let r = rates(m, &fast(), &z, &floor);
        let h = if m == CostModel::B04 { 0.51125 } else { 0.5 };
        close(r.heat, h);
        close(r.e, h);
        close(r.e_abs, h);
    }
    // U10 while lengthening: the work does not enter E, so no_negative_power has nothing
    // to do (H > 0)
    let r = u10(&fast(), &s, &both);
    close(r.e, 36.539019584039956);
    // H06 slow len: E = 5.8762764 - 14.44 < 0 -> H = 14.44, E = 0
    check(h06(&slow(), &s, &noneg), &s, 14.44, 0.0, 28.88);
    // MA97 ignores both options
    for st in all_states() {
        assert_eq!(
            ma97(&fast(), &st, &both),
            ma97(&fast(), &st, &OFF),
            "{st:?}"
        );
    }
    assert_eq!(MetabolicOptions::default(), OFF);
}

#[test]
fn per_kg_divides_by_muscle_mass() {
    let r = rates(CostModel::H06, &fast(), &short(), &OFF);
    let k = rates_per_kg(CostModel::H06, &fast(), &short(), &OFF);
    close(k.heat, 71.0308305 / 0.5);
    close(k.wdot, 10.26 / 0.5);
    close(k.e, r.e / 0.5);
    close(k.e_abs, r.e_abs / 0.5);
}

// --------------------------------------------------------------- names and serde

#[test]
fn cost_model_names() {
    let names: Vec<&str> = CostModel::ALL.iter().map(|m| m.name()).collect();
    assert_eq!(names, ["b04", "h06", "lw05", "ma97", "u03", "u10"]);
    assert_eq!("ma97".parse::<CostModel>().unwrap(), CostModel::MA97);
    assert_eq!("U10".parse::<CostModel>().unwrap(), CostModel::U10);
    let err = "umberger".parse::<CostModel>().unwrap_err();
    assert!(matches!(err, Error::InvalidParameter { ref field, .. } if field == "cost_model"));
    let msg = err.to_string();
    assert!(msg.contains("umberger") && msg.contains("b04, h06, lw05, ma97, u03, u10"));
}

#[test]
fn serde_names() {
    #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
    struct Cfg {
        model: CostModel,
        props: MuscleProps,
        options: MetabolicOptions,
    }
    let cfg = Cfg {
        model: CostModel::LW05,
        props: slow(),
        options: MetabolicOptions {
            heat_floor_1w_per_kg: true,
            no_negative_power: false,
        },
    };
    let text = toml::to_string(&cfg).unwrap();
    assert!(text.contains("model = \"lw05\""), "{text}");
    assert!(text.contains("fibre = \"slow\""), "{text}");
    let back: Cfg = toml::from_str(&text).unwrap();
    assert_eq!(back, cfg);
    // options default to off when omitted
    let o: MetabolicOptions = toml::from_str("").unwrap();
    assert_eq!(o, OFF);
    assert!(toml::from_str::<MetabolicOptions>("heat_floor = true").is_err());
    assert!(toml::from_str::<Cfg>(&text.replace("\"slow\"", "\"medium\"")).is_err());
}

#[test]
fn props_validation() {
    assert!(fast().validate().is_ok());
    let bad = MuscleProps {
        mass: 0.0,
        ..fast()
    };
    assert!(matches!(
        bad.validate(),
        Err(Error::InvalidParameter { ref field, .. }) if field == "muscle_mass"
    ));
    let bad = MuscleProps {
        l0: f64::NAN,
        ..fast()
    };
    assert!(bad.validate().is_err());
}
