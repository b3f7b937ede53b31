//! Tools for calling an FMU the way a hostile master would: a wall-clock limit per call (a
//! hang is a failure, not a stuck test run), the variable table of the model description,
//! forged serialized states (valid envelope, corrupted payload) and message checks.

use std::io::Write;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

/// Calls being timed: id, deadline, description.
type Watched = Mutex<Vec<(u64, Instant, Duration, String, std::thread::ThreadId)>>;

fn watched() -> &'static Watched {
    static W: OnceLock<Watched> = OnceLock::new();
    W.get_or_init(|| {
        std::thread::Builder::new()
            .name("fmi2-testkit watchdog".into())
            .spawn(|| loop {
                std::thread::sleep(Duration::from_millis(20));
                let now = Instant::now();
                let late = watched().lock().ok().and_then(|w| {
                    w.iter()
                        .find(|(_, d, _, _, _)| now > *d)
                        .map(|(_, _, l, what, _)| (*l, what.clone()))
                });
                if let Some((limit, what)) = late {
                    // A hung FFI call cannot be interrupted: end the test process with a
                    // message (the test run fails instead of hanging).
                    // Written to the process's stderr directly: the test harness captures
                    // the print macros of test threads and of threads they spawn.
                    let _ = writeln!(
                        std::io::stderr().lock(),
                        "HANG: {what} still running after {limit:?}"
                    );
                    std::process::exit(101);
                }
            })
            .expect("spawn the watchdog thread");
        Mutex::new(Vec::new())
    })
}

/// Runs `f` (typically one FMI call) and ends the whole process with exit code 101 and a
/// message naming `what` if it has not returned after `limit`.
pub fn within<T>(limit: Duration, what: &str, f: impl FnOnce() -> T) -> T {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let id = NEXT.fetch_add(1, Ordering::Relaxed);
    let w = watched();
    if let Ok(mut v) = w.lock() {
        v.push((
            id,
            Instant::now() + limit,
            limit,
            what.to_owned(),
            std::thread::current().id(),
        ));
    }
    let out = f();
    if let Ok(mut v) = w.lock() {
        v.retain(|e| e.0 != id);
    }
    out
}

/// Replaces the description of the calls this thread is timing with [`within`] (so a hang
/// names the exact call).
pub fn describe(what: &str) {
    let me = std::thread::current().id();
    if let Ok(mut v) = watched().lock() {
        for e in v.iter_mut().filter(|e| e.4 == me) {
            e.3 = what.to_owned();
        }
    }
}

/// One `ScalarVariable` of a model description (the attributes a hostile caller needs).
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarVar {
    /// `name`.
    pub name: String,
    /// `valueReference`.
    pub vr: u32,
    /// `Real`, `Integer`, `Boolean` or `String`.
    pub var_type: String,
    /// `causality` (`local` when absent).
    pub causality: String,
    /// `variability` (`continuous` when absent).
    pub variability: String,
    /// `min`, if declared.
    pub min: Option<f64>,
    /// `max`, if declared.
    pub max: Option<f64>,
    /// `start`, as written.
    pub start: Option<String>,
}

/// The scalar variables of a model description, in order.
pub fn variables(xml: &str) -> Vec<ScalarVar> {
    let mut out = Vec::new();
    for part in xml.split("<ScalarVariable").skip(1) {
        let end = part.find("</ScalarVariable>").unwrap_or(part.len());
        let part = &part[..end];
        let attr = |key: &str| -> Option<String> {
            let k = format!(" {key}=\"");
            let s = part.find(&k)? + k.len();
            let e = part[s..].find('"')? + s;
            Some(part[s..e].to_owned())
        };
        let var_type = ["Real", "Integer", "Boolean", "String"]
            .into_iter()
            .find(|t| part.contains(&format!("<{t}")))
            .unwrap_or("Real")
            .to_owned();
        let (Some(name), Some(vr)) = (attr("name"), attr("valueReference")) else {
            continue;
        };
        let Ok(vr) = vr.parse() else { continue };
        out.push(ScalarVar {
            name,
            vr,
            var_type,
            causality: attr("causality").unwrap_or_else(|| "local".into()),
            variability: attr("variability").unwrap_or_else(|| "continuous".into()),
            min: attr("min").and_then(|x| x.parse().ok()),
            max: attr("max").and_then(|x| x.parse().ok()),
            start: attr("start"),
        });
    }
    out
}

/// 64-bit FNV-1a (the checksum of the `fmi2-slave` state envelope), written from its
/// definition so the forged buffers do not depend on the slave crate.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Offset of the model payload in a serialized state of `fmi2-slave` (see its `state`
/// module: magic, version, length, GUID hash, phase, times, flags, payload length).
pub const PAYLOAD_OFFSET: usize = 60;

/// A forged state: `patch` edits the model payload of the serialized `state` (it may change
/// its length); the envelope's lengths and checksum are then made valid again, so only the
/// model's own checks can reject the buffer.
pub fn forge(state: &[u8], patch: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    assert!(state.len() >= PAYLOAD_OFFSET + 8, "not a serialized state");
    let n = u64::from_le_bytes(state[52..60].try_into().expect("8 bytes")) as usize;
    let mut payload = state[PAYLOAD_OFFSET..PAYLOAD_OFFSET + n].to_vec();
    patch(&mut payload);
    let mut out = state[..52].to_vec();
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    let total = (out.len() + 8) as u64;
    out[9..17].copy_from_slice(&total.to_le_bytes());
    let sum = fnv1a64(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// Overwrites the little-endian f64 at `offset` of a payload.
pub fn put_f64(payload: &mut [u8], offset: usize, x: f64) {
    payload[offset..offset + 8].copy_from_slice(&x.to_le_bytes());
}

/// The longest run of decimal digits in `msg` (a number printed as hundreds of digits is a
/// bug: large and small magnitudes belong in exponent notation).
pub fn longest_digit_run(msg: &str) -> usize {
    let mut best = 0;
    let mut run = 0;
    for c in msg.chars() {
        if c.is_ascii_digit() {
            run += 1;
            best = best.max(run);
        } else {
            run = 0;
        }
    }
    best
}

/// A value just outside a declared bound (below `min` when `below`, else above `max`).
pub fn beyond(bound: f64, below: bool) -> f64 {
    let d = if bound == 0.0 {
        1e-3
    } else {
        bound.abs() * 0.01
    };
    if below {
        bound - d
    } else {
        bound + d
    }
}

/// Checks that the declared `min` / `max` of every Real and Integer parameter tell the truth:
/// on a fresh instance (`fresh`, instantiated, nothing set), the bound itself is accepted by
/// `fmi2SetXXX` and by `fmi2ExitInitializationMode`, and a value beyond it is refused by
/// `fmi2SetXXX` with a message naming the variable. Variables in `exempt` (name, why) are
/// skipped. Returns the violations, one line each.
pub fn declared_bounds_violations<'a>(
    vars: &[ScalarVar],
    fresh: impl Fn() -> crate::Slave<'a>,
    exempt: &[(&str, &str)],
) -> Vec<String> {
    use crate::{errors, Slave, ERROR, OK};
    let set = |s: &Slave, v: &ScalarVar, x: f64| -> i32 {
        if v.var_type == "Integer" {
            let i = x as i32;
            // SAFETY: live component, one value reference, one value.
            unsafe { (s.fmu.fmi2SetInteger)(s.c, &v.vr, 1, &i) }
        } else {
            s.set_real(&[v.vr], &[x])
        }
    };
    let mut bad = Vec::new();
    for v in vars {
        if v.causality != "parameter"
            || !(v.var_type == "Real" || v.var_type == "Integer")
            || exempt.iter().any(|(n, _)| *n == v.name)
        {
            continue;
        }
        for (bound, below) in [(v.min, true), (v.max, false)] {
            let Some(b) = bound else { continue };
            let s = fresh();
            let st = set(&s, v, b);
            if st != OK {
                bad.push(format!(
                    "{} = {b:e} (declared bound) refused by set: {}",
                    v.name,
                    errors(&s.take_logs())
                ));
                continue;
            }
            let init = within(
                Duration::from_secs(60),
                &format!("exit init with {} = {b:e}", v.name),
                || (s.setup(0.0, None), s.enter_init(), s.exit_init()),
            );
            if init != (OK, OK, OK) {
                bad.push(format!(
                    "{} = {b:e} (declared bound) refused at initialization: {}",
                    v.name,
                    errors(&s.take_logs())
                ));
            }
            let s = fresh();
            let x = if v.var_type == "Integer" {
                if below {
                    b - 1.0
                } else {
                    b + 1.0
                }
            } else {
                beyond(b, below)
            };
            let st = set(&s, v, x);
            let log = errors(&s.take_logs());
            if st != ERROR || !log.contains(&v.name) {
                bad.push(format!("{} = {x:e} (beyond the declared bound) not refused at set time with its name (status {st}): {log}", v.name));
            }
        }
    }
    bad
}

/// A small xorshift generator (deterministic per seed; no dependency).
#[derive(Clone, Debug)]
pub struct Rng(pub u64);

impl Rng {
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Uniform in `0..n` (`n > 0`).
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n.max(1)
    }
    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// One element of a non-empty slice.
    pub fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len() as u64) as usize]
    }
}

/// Values no variable should get through: NaN, infinities, subnormals, huge magnitudes.
pub const HOSTILE_REALS: [f64; 12] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    5e-324,
    -4e-312,
    1e-310,
    1e-300,
    1e300,
    -1e300,
    f64::MAX,
    f64::MIN_POSITIVE,
    -0.0,
];

/// Communication step sizes of a hostile master.
pub const HOSTILE_STEPS: [f64; 12] = [
    5e-324,
    1e-300,
    1e-200,
    1e-15,
    1e-12,
    1e-9,
    1e-6,
    3600.0,
    3601.0,
    1e6,
    1e300,
    f64::MAX,
];

/// A value for a Real variable: often hostile, often at or beyond a declared bound, else
/// near the start value or inside the bounds.
pub fn real_value(rng: &mut Rng, v: Option<&ScalarVar>) -> f64 {
    let start = v
        .and_then(|v| v.start.as_deref())
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(1.0);
    let (lo, hi) = (v.and_then(|v| v.min), v.and_then(|v| v.max));
    match rng.below(10) {
        0 | 1 => *rng.pick(&HOSTILE_REALS),
        2 => lo.map_or(0.0, |b| {
            if rng.below(2) == 0 {
                b
            } else {
                beyond(b, true)
            }
        }),
        3 => hi.map_or(-1.0, |b| {
            if rng.below(2) == 0 {
                b
            } else {
                beyond(b, false)
            }
        }),
        4 => match (lo, hi) {
            // log-uniform across the declared range when it spans decades
            (Some(a), Some(b)) if a > 0.0 && b / a > 100.0 => {
                (a.ln() + rng.unit() * (b.ln() - a.ln())).exp()
            }
            (Some(a), Some(b)) => a + rng.unit() * (b - a),
            _ => start * 10f64.powf(4.0 * rng.unit() - 2.0),
        },
        _ => start * (0.8 + 0.4 * rng.unit()),
    }
}

/// What a fuzz run saw.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FuzzCounts {
    /// FMI calls made.
    pub calls: u64,
    /// Returned statuses: OK, Warning, Discard, Error, Fatal.
    pub status: [u64; 5],
    /// `fmi2DoStep` calls that returned OK or Warning.
    pub steps_ok: u64,
    /// Steps that returned OK or Warning with a non-finite Real output (must stay 0).
    pub ok_non_finite: u64,
    /// fmi2Error / fmi2Fatal returned without a logged reason (must stay 0).
    pub error_without_reason: u64,
    /// Forged state buffers (valid envelope, corrupted payload) offered.
    pub forged_states: u64,
    /// Forged state buffers accepted by fmi2DeSerializeFMUstate.
    pub forged_accepted: u64,
    /// Longest single call (s).
    pub slowest_call_s: f64,
    /// Which call was the slowest.
    pub slowest_call: String,
}

impl FuzzCounts {
    /// Adds the counts of another run.
    pub fn merge(&mut self, o: &FuzzCounts) {
        self.calls += o.calls;
        for (a, b) in self.status.iter_mut().zip(o.status) {
            *a += b;
        }
        self.steps_ok += o.steps_ok;
        self.ok_non_finite += o.ok_non_finite;
        self.error_without_reason += o.error_without_reason;
        self.forged_states += o.forged_states;
        self.forged_accepted += o.forged_accepted;
        if o.slowest_call_s > self.slowest_call_s {
            self.slowest_call_s = o.slowest_call_s;
            self.slowest_call = o.slowest_call.clone();
        }
    }
}

impl std::fmt::Display for FuzzCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} calls: OK {}, Warning {}, Discard {}, Error {}, Fatal {}; {} successful DoSteps; {} OK steps with non-finite outputs; {} errors without a reason; {} forged states ({} accepted); slowest call {:.3} s ({})",
            self.calls,
            self.status[0],
            self.status[1],
            self.status[2],
            self.status[3],
            self.status[4],
            self.steps_ok,
            self.ok_non_finite,
            self.error_without_reason,
            self.forged_states,
            self.forged_accepted,
            self.slowest_call_s,
            self.slowest_call
        )
    }
}

/// A fuzz run's configuration. The callbacks adapt it to one model.
pub struct Fuzz<'a> {
    /// The loaded FMU.
    pub fmu: &'a crate::Fmu,
    /// A fresh instance (instantiated, logging on or off as the model needs).
    pub fresh: &'a (dyn Fn() -> crate::Slave<'a> + Sync),
    /// Called on each new instance before anything else (e.g. keep meshes small).
    pub prepare: &'a (dyn Fn(&crate::Slave<'a>, &mut Rng) + Sync),
    /// True when a NaN in this Real output is documented for the instance's configuration.
    pub nan_allowed: &'a (dyn Fn(&crate::Slave<'a>, &ScalarVar) -> bool + Sync),
    /// Typical communication steps (s) besides the hostile ones.
    pub steps: &'a [f64],
    /// Values tried for String variables.
    pub strings: &'a [&'a str],
    /// Wall-clock limit per call: past it the process ends (a hang).
    pub limit: Duration,
    /// Names of variables the fuzzer never sets (e.g. a mesh size whose legitimate cost is
    /// minutes).
    pub never_set: &'a [&'a str],
}

impl Fuzz<'_> {
    /// `calls` random FMI calls from `seed` on up to three instances; a hang ends the
    /// process, everything else is counted.
    pub fn run(&self, seed: u64, calls: u64) -> FuzzCounts {
        use crate::{Slave, ERROR, FATAL, OK, WARNING};
        let xml = self
            .fmu
            .helper_string("fmi2slave_model_description")
            .unwrap_or_default();
        let vars = variables(&xml);
        let outputs: Vec<&ScalarVar> = vars
            .iter()
            .filter(|v| v.causality == "output" && v.var_type == "Real")
            .collect();
        let of_type = |t: &str| -> Vec<&ScalarVar> {
            vars.iter()
                .filter(|v| v.var_type == t && !self.never_set.contains(&v.name.as_str()))
                .collect()
        };
        let (reals, ints, bools, strs) = (
            of_type("Real"),
            of_type("Integer"),
            of_type("Boolean"),
            of_type("String"),
        );
        let mut rng = Rng(seed | 1);
        let mut c = FuzzCounts::default();
        let mut slaves: Vec<Slave> = Vec::new();
        let mut states: Vec<crate::FmuState> = Vec::new();
        let mut buffers: Vec<Vec<u8>> = Vec::new();
        let mut last: Vec<i32> = Vec::new();
        const FRESH: i32 = -1;
        let pick_vr = |rng: &mut Rng, pool: &[&ScalarVar]| -> (u32, Option<ScalarVar>) {
            if pool.is_empty() || rng.below(12) == 0 {
                (rng.next_u64() as u32 % 1000, None)
            } else {
                let v = *rng.pick(pool);
                (v.vr, Some(v.clone()))
            }
        };
        while c.calls < calls {
            if slaves.is_empty() || (slaves.len() < 3 && rng.below(80) == 0) {
                let s = (self.fresh)();
                (self.prepare)(&s, &mut rng);
                slaves.push(s);
                last.push(FRESH);
                continue;
            }
            let i = rng.below(slaves.len() as u64) as usize;
            let s = &slaves[i];
            s.take_logs();
            let op = if last[i] == ERROR && rng.below(2) == 0 {
                17
            } else if last[i] == FRESH && rng.below(2) == 0 {
                32
            } else {
                rng.below(42)
            };
            let t0 = Instant::now();
            let mut what = format!("op {op}");
            let mut stepped = false;
            let status = within(self.limit, "a fuzz call", || match op {
                0 => s.setup(
                    0.0,
                    if rng.below(2) == 0 {
                        Some(*rng.pick(&[1.0, 10.0, 1e300]))
                    } else {
                        None
                    },
                ),
                1 | 2 => s.enter_init(),
                3 | 4 => {
                    describe("fmi2ExitInitializationMode");
                    s.exit_init()
                }
                5..=9 | 36..=39 => {
                    let (_, t) = s.last_successful_time();
                    let t = if rng.below(8) == 0 {
                        *rng.pick(&[0.0, -1.0, 1e300, f64::NAN])
                    } else {
                        t
                    };
                    let h = if rng.below(4) == 0 {
                        *rng.pick(&HOSTILE_STEPS)
                    } else {
                        *rng.pick(self.steps)
                    };
                    what = format!("fmi2DoStep({t:e}, {h:e})");
                    describe(&what);
                    stepped = true;
                    s.do_step(t, h)
                }
                10 | 11 => {
                    let n = rng.below(4) as usize;
                    let vrs: Vec<u32> = (0..n).map(|_| pick_vr(&mut rng, &reals).0).collect();
                    s.get_real(&vrs).0
                }
                12..=14 | 40 | 41 => {
                    let n = 1 + rng.below(2) as usize;
                    let picked: Vec<(u32, Option<ScalarVar>)> =
                        (0..n).map(|_| pick_vr(&mut rng, &reals)).collect();
                    let vrs: Vec<u32> = picked.iter().map(|p| p.0).collect();
                    let vals: Vec<f64> = picked
                        .iter()
                        .map(|p| real_value(&mut rng, p.1.as_ref()))
                        .collect();
                    what = format!("fmi2SetReal({vrs:?}, {vals:?})");
                    describe(&what);
                    s.set_real(&vrs, &vals)
                }
                15 => s.set_boolean(&[pick_vr(&mut rng, &bools).0], &[rng.below(3) as i32 - 1]),
                16 => s.get_boolean(&[pick_vr(&mut rng, &bools).0]).0,
                17 => s.reset(),
                18 => s.terminate(),
                19 => {
                    let (st, p) = s.get_state();
                    if !p.is_null() {
                        states.push(p);
                    }
                    st
                }
                20 if !states.is_empty() => {
                    let k = rng.below(states.len() as u64) as usize;
                    s.set_state(states[k])
                }
                21 if !states.is_empty() => {
                    let k = rng.below(states.len() as u64) as usize;
                    let mut p = states.swap_remove(k);
                    s.free_state(&mut p)
                }
                22 if !states.is_empty() => {
                    let k = rng.below(states.len() as u64) as usize;
                    let (st, bytes) = s.serialize(states[k]);
                    if st == OK {
                        buffers.push(bytes);
                        if buffers.len() > 8 {
                            buffers.remove(0);
                        }
                    }
                    st
                }
                23 if !buffers.is_empty() => {
                    // a forged buffer: valid envelope (lengths, GUID, checksum), corrupted payload
                    let k = rng.below(buffers.len() as u64) as usize;
                    let src = buffers[k].clone();
                    let x = *rng.pick(&HOSTILE_REALS);
                    let mode = rng.below(4);
                    let r1 = rng.next_u64();
                    let b = forge(&src, |p| {
                        if p.is_empty() {
                            return;
                        }
                        let j = (r1 % p.len() as u64) as usize;
                        match mode {
                            0 => p[j] ^= 1 << (r1 % 8),
                            1 if p.len() >= 8 => {
                                let j = j.min(p.len() - 8);
                                put_f64(p, j, x)
                            }
                            2 => p.truncate(j),
                            _ => p.push((r1 >> 8) as u8),
                        }
                    });
                    c.forged_states += 1;
                    let (st, p) = s.deserialize(&b);
                    if st == OK {
                        c.forged_accepted += 1;
                    }
                    if !p.is_null() {
                        states.push(p);
                    }
                    st
                }
                24 => {
                    let (r, _) = pick_vr(&mut rng, &reals);
                    let x = if rng.below(3) == 0 {
                        *rng.pick(&HOSTILE_REALS)
                    } else {
                        rng.unit() * 2.0 - 1.0
                    };
                    s.set_input_derivatives(&[r], &[rng.below(4) as i32], &[x])
                }
                25 => {
                    s.get_output_derivatives(&[pick_vr(&mut rng, &reals).0], &[rng.below(3) as i32])
                        .0
                }
                26 => {
                    let (r, _) = pick_vr(&mut rng, &ints);
                    let x = *rng.pick(&[-1, 0, 1, 2, 3, 4, 6, 7, 16, 257, i32::MAX, i32::MIN]);
                    what = format!("fmi2SetInteger({r}, {x})");
                    describe(&what);
                    // SAFETY: live component, one value reference, one value.
                    unsafe { (s.fmu.fmi2SetInteger)(s.c, &r, 1, &x) }
                }
                27 => {
                    let r = pick_vr(&mut rng, &ints).0;
                    let mut x = 0;
                    // SAFETY: live component, one value reference, one out value.
                    unsafe { (s.fmu.fmi2GetInteger)(s.c, &r, 1, &mut x) }
                }
                28 if !self.strings.is_empty() => {
                    let r = pick_vr(&mut rng, &strs).0;
                    let v = std::ffi::CString::new(*rng.pick(self.strings)).unwrap_or_default();
                    let p = v.as_ptr();
                    // SAFETY: live component, one value reference, one NUL-terminated string.
                    unsafe { (s.fmu.fmi2SetString)(s.c, &r, 1, &p) }
                }
                29 => {
                    let r = pick_vr(&mut rng, &strs).0;
                    let mut p: *const std::ffi::c_char = std::ptr::null();
                    // SAFETY: live component, one value reference, one out pointer.
                    unsafe { (s.fmu.fmi2GetString)(s.c, &r, 1, &mut p) }
                }
                30 => {
                    let mut v = 0;
                    // SAFETY: live component, valid out pointer.
                    unsafe { (s.fmu.fmi2GetStatus)(s.c, rng.below(6) as i32 - 1, &mut v) }
                }
                32..=35 => {
                    describe("setup + enter + exit initialization");
                    let a = s.setup(0.0, None);
                    let b = s.enter_init();
                    let c = s.exit_init();
                    a.max(b).max(c)
                }
                _ => i32::MIN,
            });
            if status == i32::MIN {
                if op == 31 && slaves.len() > 1 && rng.below(10) == 0 {
                    let mut gone = slaves.swap_remove(i);
                    last.swap_remove(i);
                    gone.free();
                }
                continue;
            }
            c.calls += 1;
            let took = t0.elapsed().as_secs_f64();
            if took > c.slowest_call_s {
                c.slowest_call_s = took;
                c.slowest_call = what.clone();
            }
            let st = status.clamp(OK, FATAL);
            c.status[st as usize] += 1;
            if status >= ERROR {
                let logs = s.take_logs();
                if !logs
                    .iter()
                    .any(|r| r.status >= ERROR && !r.message.is_empty())
                {
                    c.error_without_reason += 1;
                }
            }
            if stepped && (status == OK || status == WARNING) {
                c.steps_ok += 1;
                let vrs: Vec<u32> = outputs.iter().map(|v| v.vr).collect();
                let (gs, y) = s.get_real(&vrs);
                if gs == OK {
                    let bad = outputs
                        .iter()
                        .zip(&y)
                        .any(|(v, x)| !x.is_finite() && !(self.nan_allowed)(s, v));
                    if bad {
                        c.ok_non_finite += 1;
                        let _ = writeln!(
                            std::io::stderr().lock(),
                            "non-finite output after {what}: {:?}",
                            outputs
                                .iter()
                                .zip(&y)
                                .filter(|(_, x)| !x.is_finite())
                                .map(|(v, _)| v.name.clone())
                                .collect::<Vec<_>>()
                        );
                    }
                }
            }
            last[i] = if op == 17 && status == OK {
                FRESH
            } else {
                status
            };
        }
        if let Some(s) = slaves.first() {
            for mut p in states {
                let _ = s.free_state(&mut p);
            }
        }
        c
    }

    /// [`Fuzz::run`] on `threads` threads at once (each with its own instances and seed):
    /// concurrent instances in one process.
    pub fn run_concurrently(&self, seed: u64, calls: u64, threads: u64) -> FuzzCounts {
        let mut total = FuzzCounts::default();
        std::thread::scope(|sc| {
            let hs: Vec<_> = (0..threads)
                .map(|k| {
                    let per = calls / threads + u64::from(k < calls % threads);
                    sc.spawn(move || self.run(seed.wrapping_add(0x9e37_79b9 * (k + 1)), per))
                })
                .collect();
            for h in hs {
                match h.join() {
                    Ok(c) => total.merge(&c),
                    Err(_) => panic!("a fuzz thread panicked"),
                }
            }
        });
        total
    }
}

/// Number of fuzz calls: `FUZZ_CALLS` from the environment (the on-demand run), else
/// `default` (the size run by the test command).
pub fn fuzz_calls(default: u64) -> u64 {
    std::env::var("FUZZ_CALLS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_variables_and_digit_runs() {
        let xml = r#"<ScalarVariable name="m" valueReference="10" causality="parameter" variability="tunable"><Real start="1.5" min="1e-9" max="1e6"/></ScalarVariable>
<ScalarVariable name="n" valueReference="3" causality="output"><Integer/></ScalarVariable>"#;
        let v = variables(xml);
        assert_eq!(v.len(), 2);
        assert_eq!(v[0].min, Some(1e-9));
        assert_eq!(v[0].max, Some(1e6));
        assert_eq!(v[0].variability, "tunable");
        assert_eq!(v[1].var_type, "Integer");
        assert_eq!(v[1].variability, "continuous");
        assert_eq!(longest_digit_run("x 12345 y 1e300"), 5);
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    }
}
