//! One-value FMI calls on a [`Slave`] that its methods do not cover (Integer and String
//! access), and the instantiate-and-initialize sequence the FMU crates' tests share.

use std::ffi::{c_char, CStr, CString};

use crate::{errors, Fmu, Slave, Status, Vr, OK};

/// `fmi2SetInteger` of one value.
pub fn set_int(s: &Slave, r: Vr, v: i32) -> Status {
    // SAFETY: live component, one value reference, one value.
    unsafe { (s.fmu.fmi2SetInteger)(s.c, &r, 1, &v) }
}

/// `fmi2GetInteger` of one value: (status, value; -7 when nothing was written).
pub fn get_int(s: &Slave, r: Vr) -> (Status, i32) {
    let mut v = -7;
    // SAFETY: live component, one value reference, room for one value.
    let st = unsafe { (s.fmu.fmi2GetInteger)(s.c, &r, 1, &mut v) };
    (st, v)
}

/// `fmi2SetString` of one value.
pub fn set_str(s: &Slave, r: Vr, v: &str) -> Status {
    let c = CString::new(v).expect("string without NUL");
    let p = c.as_ptr();
    // SAFETY: live component, one value reference, one NUL-terminated string.
    unsafe { (s.fmu.fmi2SetString)(s.c, &r, 1, &p) }
}

/// `fmi2GetString` of one value: (status, value; empty when the FMU returned NULL).
pub fn get_str(s: &Slave, r: Vr) -> (Status, String) {
    let mut p: *const c_char = std::ptr::null();
    // SAFETY: live component, one value reference, room for one pointer.
    let st = unsafe { (s.fmu.fmi2GetString)(s.c, &r, 1, &mut p) };
    let v = if p.is_null() {
        String::new()
    } else {
        // SAFETY: the FMU returns a NUL-terminated string valid until the next call.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    };
    (st, v)
}

/// `fmi2GetReal` of one value, asserting fmi2OK (the logged errors in the panic message).
pub fn get(s: &Slave, r: Vr) -> f64 {
    let (st, v) = s.get_real(&[r]);
    assert_eq!(st, OK, "fmi2GetReal(vr {r}): {}", errors(&s.take_logs()));
    v[0]
}

/// A new instance of `fmu` (logging off), panicking with the logged reasons if
/// `fmi2Instantiate` returns NULL.
pub fn fresh<'a>(fmu: &'a Fmu, name: &str, guid: &str, resource_uri: Option<&str>) -> Slave<'a> {
    Slave::instantiate(fmu, name, guid, resource_uri, false)
        .unwrap_or_else(|logs| panic!("fmi2Instantiate returned NULL: {}", errors(&logs)))
}

/// `fmi2SetupExperiment(0)`, `fmi2EnterInitializationMode`, `fmi2ExitInitializationMode`:
/// the three statuses.
pub fn init(s: &Slave) -> (Status, Status, Status) {
    (s.setup(0.0, None), s.enter_init(), s.exit_init())
}
