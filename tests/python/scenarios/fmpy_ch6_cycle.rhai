// Rust-master side of tests/python/test_fmpy_mtu.py: a Chapter 6 sinusoidal cycle through
// dist/mtu.fmu.
//
// fibre_bundle_fast, N = 16, s = 100, damping d = 0.08; mtu_length from the input table
// <out>/input.csv (1 Hz, +-10 % of the scaled L0, shortening from t = 0); excitation 1 Hz,
// duty D = 0.46, onset 2.6 % of the cycle before shortening, u_max = 1.
// Jacobi, 1 ms communication steps, no input derivatives (input_order 0).
let sys = system();
sys.add("mtu", fmu("dist/mtu.fmu"), #{ preset: "fibre_bundle_fast", n_masses: 16, scale: 100.0, damping: 0.08 });
sys.table("len", out_dir() + "/input.csv", "time", "mtu_length");
sys.square("u", #{ frequency: 1.0, duty: 0.46, amplitude: 1.0, phase: -0.026 });
sys.connect("len", "mtu.mtu_length");
sys.connect("u", "mtu.excitation");
sys.algorithm("jacobi");
sys.step(0.001);
sys.input_order(0);
let rec = ["mtu.force", "mtu.work", "mtu.activation", "mtu.muscle_length", "mtu.ce_work"];
for m in ["b04", "h06", "lw05", "ma97", "u03", "u10"] {
    for q in ["heat_rate_", "metabolic_rate_", "metabolic_energy_"] {
        rec.push("mtu." + q + m);
    }
}
let r = simulate(sys, 1.0, rec);
write_csv("master.csv", r);
