//! Golden traces: a fingerprint of everything an FMU returns for a fixed call sequence, so
//! that a refactoring can be shown to keep its outputs bit-identical.
//!
//! [`Trace`] hashes (FNV-1a 64) the status and the exact bits of every value read;
//! [`run`] drives a started instance through a fixed step sequence with FMU-state round
//! trips (get/set, serialize/deserialize) and reads every variable after every step;
//! [`check`] compares the trace with the one recorded in a file (written when the
//! environment variable `GOLDEN_RECORD` is set).

use std::path::Path;

use crate::calls::{get_int, get_str};
use crate::{errors, Slave, Status, Vr, OK, WARNING};

/// Running fingerprint of statuses and values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Trace {
    /// FNV-1a 64 of everything pushed.
    pub hash: u64,
    /// Number of items pushed.
    pub count: u64,
}

impl Default for Trace {
    fn default() -> Self {
        Trace {
            hash: 0xcbf2_9ce4_8422_2325,
            count: 0,
        }
    }
}

impl Trace {
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.hash ^= u64::from(x);
            self.hash = self.hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
        self.count += 1;
    }
    /// Adds a status.
    pub fn status(&mut self, st: Status) {
        self.bytes(&st.to_le_bytes());
    }
    /// Adds a Real by its bit pattern.
    pub fn real(&mut self, v: f64) {
        self.bytes(&v.to_bits().to_le_bytes());
    }
    /// Adds an Integer (or Boolean).
    pub fn int(&mut self, v: i32) {
        self.bytes(&v.to_le_bytes());
    }
    /// Adds a String.
    pub fn text(&mut self, v: &str) {
        self.bytes(&(v.len() as u64).to_le_bytes());
        self.bytes(v.as_bytes());
    }
    /// The line stored in a golden file.
    pub fn line(&self) -> String {
        format!("fnv1a64={:016x} items={}", self.hash, self.count)
    }
}

/// The value references of a model, by base type.
#[derive(Clone, Debug, Default)]
pub struct Readable {
    /// Real variables.
    pub reals: Vec<Vr>,
    /// Integer variables.
    pub integers: Vec<Vr>,
    /// Boolean variables.
    pub booleans: Vec<Vr>,
    /// String variables.
    pub strings: Vec<Vr>,
}

/// Reads every variable (one call per variable, so that one refused read does not hide the
/// others) into the trace.
pub fn read_all(s: &Slave, vars: &Readable, tr: &mut Trace) {
    for &r in &vars.reals {
        let (st, v) = s.get_real(&[r]);
        tr.status(st);
        if st == OK {
            tr.real(v[0]);
        }
    }
    for &r in &vars.integers {
        let (st, v) = get_int(s, r);
        tr.status(st);
        tr.int(v);
    }
    for &r in &vars.booleans {
        let (st, v) = s.get_boolean(&[r]);
        tr.status(st);
        tr.int(v[0]);
    }
    for &r in &vars.strings {
        let (st, v) = get_str(s, r);
        tr.status(st);
        tr.text(&v);
    }
}

/// Drives a started instance through `n` steps of size `h` from `t0`, setting the inputs
/// `inputs(t)` before each step and reading every variable after it. At step `n / 4` the
/// FMU state is saved; at step `n / 2` it is serialized, deserialized and restored, and the
/// run continues from the saved time (so the replayed steps are in the trace twice); at step
/// `3 n / 4` the current state is taken and set again (a no-op that must change nothing).
/// Every step must return fmi2OK or fmi2Warning (a trace of refused steps would prove little).
pub fn run(
    s: &Slave,
    vars: &Readable,
    t0: f64,
    h: f64,
    n: usize,
    inputs: &dyn Fn(f64) -> Vec<(Vr, f64)>,
) -> Trace {
    let mut tr = Trace::default();
    read_all(s, vars, &mut tr);
    let mut saved = None;
    let mut k = 0usize;
    let mut replayed = false;
    while k < n {
        let t = t0 + k as f64 * h;
        for (r, v) in inputs(t) {
            tr.status(s.set_real(&[r], &[v]));
        }
        let st = s.do_step(t, h);
        assert!(
            st == OK || st == WARNING,
            "fmi2DoStep({t}, {h}) returned {st}: {}",
            errors(&s.take_logs())
        );
        tr.status(st);
        k += 1;
        read_all(s, vars, &mut tr);
        if k == n / 4 && saved.is_none() {
            let (st, fs) = s.get_state();
            assert_eq!(st, OK, "fmi2GetFMUstate: {}", errors(&s.take_logs()));
            saved = Some((k, fs));
        }
        if k == n / 2 && !replayed {
            replayed = true;
            if let Some((k_saved, mut fs)) = saved.take() {
                let (st, bytes) = s.serialize(fs);
                assert_eq!(st, OK, "fmi2SerializeFMUstate: {}", errors(&s.take_logs()));
                let (st, mut restored) = s.deserialize(&bytes);
                assert_eq!(
                    st,
                    OK,
                    "fmi2DeSerializeFMUstate: {}",
                    errors(&s.take_logs())
                );
                tr.status(s.set_state(restored));
                tr.status(s.free_state(&mut restored));
                tr.status(s.free_state(&mut fs));
                k = k_saved;
                read_all(s, vars, &mut tr);
            }
        }
        if k == 3 * n / 4 {
            let (st, mut fs) = s.get_state();
            tr.status(st);
            tr.status(s.set_state(fs));
            tr.status(s.free_state(&mut fs));
        }
    }
    tr
}

/// Compares `trace` with the line in `file`; with `GOLDEN_RECORD` set, (re)writes the file.
pub fn check(file: &Path, trace: &Trace) {
    if std::env::var_os("GOLDEN_RECORD").is_some() {
        if let Some(dir) = file.parent() {
            std::fs::create_dir_all(dir).expect("create the golden directory");
        }
        std::fs::write(file, format!("{}\n", trace.line())).expect("write the golden file");
        return;
    }
    let want = std::fs::read_to_string(file)
        .unwrap_or_else(|e| panic!("read {}: {e} (record with GOLDEN_RECORD=1)", file.display()));
    assert_eq!(
        want.trim(),
        trace.line(),
        "outputs differ from the golden trace {}",
        file.display()
    );
}
