//! Tools for calling an FMU the way a hostile master would: a wall-clock limit per call (a
//! hang is a failure, not a stuck test run), the variable table of the model description,
//! forged serialized states (valid envelope, corrupted payload) and message checks.

use std::io::Write;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

/// Calls being timed: id, deadline, description.
type Watched = Mutex<Vec<(u64, Instant, Duration, String)>>;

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
                        .find(|(_, d, _, _)| now > *d)
                        .map(|(_, _, l, what)| (*l, what.clone()))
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
        v.push((id, Instant::now() + limit, limit, what.to_owned()));
    }
    let out = f();
    if let Ok(mut v) = w.lock() {
        v.retain(|e| e.0 != id);
    }
    out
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
