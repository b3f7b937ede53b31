//! Co-simulation of our muscle FMU with our oscillator FMU at the Chapter 3 control
//! condition against the physics library's monolithic solution (`muscle::analysis`).

mod common;

use common::{dist, run, scratch};
use muscle::analysis::{run_cycles, CycleOptions};
use muscle::chain::{Chain, EndCondition};
use muscle::excitation::SquareWave;
use muscle::integrate::Tolerances;
use muscle::params::{MuscleParams, OscillatorParams};
use muscle::simulation::Simulation;
use musclesim::cycles::{run_steady, CycleSpec};
use musclesim::fmu::Fmu;
use musclesim::system::Algorithm;
use musclesim::thesis::{MuscleOscillator, ThesisData};

fn monolithic_p_star() -> f64 {
    let p = MuscleParams {
        n_masses: 0,
        ..MuscleParams::preset("fibre_bundle_fast").unwrap()
    };
    let load = OscillatorParams::default().load(&p);
    let chain = Chain::new(p, EndCondition::Load(load), None).unwrap();
    let mut sim = Simulation::new(chain, 0.0, 0.0, Tolerances::default());
    run_cycles(
        &mut sim,
        &SquareWave::chapter3_control(),
        &CycleOptions::default(),
    )
    .unwrap()
    .last
    .p_star
}

#[test]
fn chapter3_control_cosimulation_matches_the_monolithic_solution() {
    let p_ref = monolithic_p_star();
    assert!(
        (p_ref - 41.64).abs() < 0.01,
        "library reference moved: {p_ref}"
    );
    let mtu = Fmu::load(&dist("mtu")).unwrap();
    let osc = Fmu::load(&dist("oscillator")).unwrap();
    let thesis = ThesisData::load(&common::root().join(musclesim::thesis::THESIS_FILE)).unwrap();
    for alg in [
        Algorithm::GaussSeidel,
        Algorithm::Jacobi,
        Algorithm::Iterative,
    ] {
        // Default settings: 1 ms macro step, second-order input derivatives.
        let mut spec = MuscleOscillator::chapter3_control(&thesis, 0, 1.0)
            .unwrap()
            .build(&mtu, &osc)
            .unwrap();
        spec.algorithm = alg;
        let mut cyc = CycleSpec::new(1.0, "mtu.force", "osc.position", 1.0);
        cyc.work = Some("mtu.work".into());
        let mass = {
            let mut s = musclesim::system::Simulation::new(&spec, &[]).unwrap();
            match s.read_variable("mtu.muscle_mass").unwrap() {
                musclesim::fmu::Value::Real(m) => m,
                v => panic!("{v:?}"),
            }
        };
        cyc.mass = mass;
        let r = run_steady(&spec, &cyc).unwrap();
        assert!(r.ok && r.steady, "{alg}: {:?}", r.error);
        let err = (r.p_star / p_ref - 1.0).abs();
        assert!(
            err < 5e-4 * 0.1,
            "{alg}: P* {} vs {p_ref}: {:.4} %",
            r.p_star,
            100.0 * err
        );
        // The work output agrees with the loop integral of the recorded samples.
        let w_loop = musclesim::cycles::loop_work(
            r.trace.column("mtu.force").unwrap(),
            r.trace.column("osc.position").unwrap(),
        );
        assert!(
            (w_loop / r.work - 1.0).abs() < 1e-3,
            "{alg}: {w_loop} vs {}",
            r.work
        );
        if alg == Algorithm::Iterative {
            assert!(r.stats.repetitions > 0 && r.stats.unconverged_steps == 0);
        }
    }
}

#[test]
fn chapter3_control_from_a_script() {
    let out = scratch("ch3-script");
    let src = format!(
        r#"
let mtu = fmu("{}");
let osc = fmu("{}");
let s = muscle_oscillator(mtu, osc, #{{ preset: "fibre_bundle_fast", n_masses: 0, scale: 1.0 }});
let c = steady(s, #{{ force: "mtu.force", length: "osc.position", work: "mtu.work", mass: "mtu.muscle_mass" }});
write_text("p.txt", `${{c.p_star}} ${{c.cycles}} ${{c.steady}}`);
"#,
        dist("mtu").display(),
        dist("oscillator").display()
    );
    run("ch3.rhai", &src, &out).unwrap();
    let t = std::fs::read_to_string(out.join("p.txt")).unwrap();
    let p: f64 = t.split(' ').next().unwrap().parse().unwrap();
    assert!((p - 41.64).abs() < 0.02, "{t}");
    assert!(t.ends_with(" true"), "{t}");
}
