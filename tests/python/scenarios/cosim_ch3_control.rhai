// Rust-master side of tests/python/test_libcosim_chapter3.py: the Chapter 3 control
// condition (root fast fibre bundle, N = 0, Table 2.3 oscillator, f = 1 Hz, u_max = 1) with
// dist/mtu.fmu and dist/oscillator.fmu, Jacobi coupling at a 1 ms macro step.
//
// Same system as ssp/chapter3_control/SystemStructure.ssd: mtu.force -> osc.force,
// osc.position -> mtu.mtu_length. The excitation is the table <out>/excitation.csv that
// the Python test writes: the Table 2.3 square wave sampled on the 1 ms grid (what
// libcosim, a fixed-step master, can apply), so both masters feed identical values.
// No input derivatives (input_order 0): libcosim sets values only.
let sys = system();
sys.add("mtu", fmu("dist/mtu.fmu"), #{ preset: "fibre_bundle_fast", n_masses: 0 });
sys.add("osc", fmu("dist/oscillator.fmu"), #{
    use_scaling: true, scale: 1.0, c1: 1.0941, c2: 0.789365, c3: 1.30615, f_d: 0.859938,
    optimal_length: 0.02, max_isometric_force: 0.007068583470577035, initial_position: 0.02,
});
sys.table("u", out_dir() + "/excitation.csv", "time", "u");
sys.connect("mtu.force", "osc.force");
sys.connect("osc.position", "mtu.mtu_length");
sys.connect("u", "mtu.excitation");
sys.algorithm("jacobi");
sys.step(0.001);
sys.input_order(0);
let r = simulate(sys, 10.0, ["mtu.force", "mtu.work", "mtu.activation", "osc.position", "osc.velocity"]);
write_csv("master.csv", r);
write_text("muscle_mass.txt", sci(sys.initial("mtu.muscle_mass"), 17));
