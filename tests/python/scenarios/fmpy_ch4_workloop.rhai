// Rust-master side of tests/python/test_fmpy_mtu.py: the Chapter 4 work loop through dist/mtu.fmu.
//
// rat_plantaris, N = 16; mtu_length from the input table that the Python test writes to
// <out>/input.csv (the same table fmpy gets); excitation the Chapter 4 square wave
// (2 Hz, duty 0.4, onset 25 ms before shortening, which starts at t = 0), u_max = 1.
// Jacobi, 1 ms communication steps, no input derivatives (input_order 0): like fmpy's
// default input handling, only values are set at each communication point.
let sys = system();
sys.add("mtu", fmu("dist/mtu.fmu"), #{ preset: "rat_plantaris", n_masses: 16 });
sys.table("len", out_dir() + "/input.csv", "time", "mtu_length");
sys.square("u", #{ frequency: 2.0, duty: 0.4, amplitude: 1.0, phase: -0.05 });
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
