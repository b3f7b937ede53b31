//! The FMI 3.0 glue driven in process (no shared library): state machine, DoStep outputs,
//! termination, Discard, panics, time variable, type and argument checks, logging, states.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::Mutex;

use fmi2_slave::state::{ByteReader, ByteWriter};
use fmi2_slave::{
    Context, InstanceInfo, Model, ModelError, ModelInfo, ModelResult, Variability, Variable,
};
use fmi3_slave::ffi;
use fmi3_slave::types::*;

const U: u32 = 0;
const Y: u32 = 1;
const P: u32 = 2;
const ACTION: u32 = 3;
const LABEL: u32 = 4;
const FLAG: u32 = 5;

const ACT_PANIC: i32 = 1;
const ACT_WARN: i32 = 2;
const ACT_DISCARD: i32 = 3;
const ACT_TERMINATE: i32 = 5;

#[derive(Clone, Debug, Default)]
struct Probe {
    u: f64,
    y: f64,
    p: f64,
    action: i32,
    label: String,
    flag: bool,
}

impl Model for Probe {
    fn info() -> ModelInfo {
        ModelInfo::new("probe", "probe")
    }
    fn variables() -> Vec<Variable> {
        vec![
            Variable::real(U, "u")
                .input()
                .start(0.0)
                .min(-10.0)
                .max(10.0)
                .unit("m"),
            Variable::real(Y, "y").output().depends_on(&[U]).unit("m"),
            Variable::real(P, "p")
                .parameter(Variability::Tunable)
                .start(2.0)
                .unit("deg"),
            Variable::integer(ACTION, "action").input().start(0),
            Variable::string(LABEL, "label")
                .parameter(Variability::Fixed)
                .start("abc"),
            Variable::boolean(FLAG, "flag")
                .parameter(Variability::Tunable)
                .start(false),
        ]
    }
    fn instantiate(_info: &InstanceInfo, _ctx: &mut Context) -> ModelResult<Self> {
        Ok(Probe {
            p: 2.0,
            label: "abc".into(),
            ..Default::default()
        })
    }
    fn exit_initialization_mode(&mut self, _ctx: &mut Context) -> ModelResult {
        Ok(())
    }
    fn do_step(&mut self, _t: f64, h: f64, ctx: &mut Context) -> ModelResult {
        match self.action {
            ACT_PANIC => panic!("deliberate test panic"),
            ACT_WARN => ctx.warn("100% done, %s %d %n must not be interpreted"),
            ACT_DISCARD => return Err(ModelError::Discard("cannot do this step".into())),
            ACT_TERMINATE => ctx.request_terminate(),
            _ => {}
        }
        self.y += self.u * h;
        Ok(())
    }
    fn get_real(&mut self, vr: u32) -> ModelResult<f64> {
        match vr {
            U => Ok(self.u),
            Y => Ok(self.y),
            P => Ok(self.p),
            _ => Err(ModelError::error("bad vr")),
        }
    }
    fn set_real(&mut self, vr: u32, value: f64, _ctx: &mut Context) -> ModelResult {
        match vr {
            U => self.u = value,
            P => self.p = value,
            _ => return Err(ModelError::error("bad vr")),
        }
        Ok(())
    }
    fn get_integer(&mut self, _vr: u32) -> ModelResult<i32> {
        Ok(self.action)
    }
    fn set_integer(&mut self, _vr: u32, value: i32, _ctx: &mut Context) -> ModelResult {
        self.action = value;
        Ok(())
    }
    fn get_boolean(&mut self, _vr: u32) -> ModelResult<bool> {
        Ok(self.flag)
    }
    fn set_boolean(&mut self, _vr: u32, value: bool, _ctx: &mut Context) -> ModelResult {
        self.flag = value;
        Ok(())
    }
    fn get_string(&mut self, _vr: u32) -> ModelResult<String> {
        Ok(self.label.clone())
    }
    fn set_string(&mut self, _vr: u32, value: &str, _ctx: &mut Context) -> ModelResult {
        self.label = value.to_owned();
        Ok(())
    }
    fn serialize_state(&self, out: &mut Vec<u8>) {
        ByteWriter::new(out)
            .f64(self.u)
            .f64(self.y)
            .f64(self.p)
            .i32(self.action)
            .str(&self.label)
            .bool(self.flag);
    }
    fn deserialize_state(&mut self, bytes: &[u8]) -> ModelResult {
        let e = |e: fmi2_slave::state::StateError| ModelError::error(e.to_string());
        let mut r = ByteReader::new(bytes);
        self.u = r.f64().map_err(e)?;
        self.y = r.f64().map_err(e)?;
        self.p = r.f64().map_err(e)?;
        self.action = r.i32().map_err(e)?;
        self.label = r.str().map_err(e)?.to_owned();
        self.flag = r.bool().map_err(e)?;
        r.finish().map_err(e)
    }
}

type Log = Mutex<Vec<(c_int, String, String)>>;

unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: c_int,
    cat: *const c_char,
    msg: *const c_char,
) {
    // SAFETY: env is the test's Log; the glue passes NUL-terminated strings.
    let (l, c, m) = unsafe {
        (
            &*(env as *const Log),
            CStr::from_ptr(cat).to_string_lossy().into_owned(),
            CStr::from_ptr(msg).to_string_lossy().into_owned(),
        )
    };
    l.lock().expect("log").push((status, c, m));
}

struct I {
    c: fmi3Instance,
    log: Box<Log>,
}

const OK: c_int = 0;
const WARNING: c_int = 1;
const DISCARD: c_int = 2;
const ERROR: c_int = 3;
const FATAL: c_int = 4;

impl I {
    fn new() -> I {
        Self::with(false).expect("instantiate")
    }
    fn with(event_mode: bool) -> Result<I, Vec<(c_int, String, String)>> {
        let log: Box<Log> = Box::default();
        let name = CString::new("probe").expect("name");
        let token = CString::new(fmi3_slave::instantiation_token::<Probe>()).expect("token");
        // SAFETY: valid strings, callback and environment.
        let c = unsafe {
            ffi::instantiate_co_simulation::<Probe>(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                FMI3_FALSE,
                FMI3_TRUE,
                u8::from(event_mode),
                FMI3_TRUE,
                std::ptr::null(),
                0,
                &*log as *const Log as *mut c_void,
                Some(log_message),
                None,
            )
        };
        if c.is_null() {
            return Err(log.lock().expect("log").clone());
        }
        Ok(I { c, log })
    }
    fn errors(&self) -> String {
        let mut l = self.log.lock().expect("log");
        let s = l
            .iter()
            .filter(|r| r.0 >= ERROR)
            .map(|r| r.2.clone())
            .collect::<Vec<_>>()
            .join("\n");
        l.clear();
        s
    }
    fn messages(&self) -> Vec<(c_int, String, String)> {
        std::mem::take(&mut *self.log.lock().expect("log"))
    }
    fn init(&self) -> (c_int, c_int) {
        // SAFETY: live instance.
        unsafe {
            (
                ffi::enter_initialization_mode::<Probe>(self.c, 0, 0.0, 0.0, 0, 0.0),
                ffi::exit_initialization_mode::<Probe>(self.c),
            )
        }
    }
    fn step(&self, t: f64, h: f64) -> (c_int, [u8; 3], f64) {
        let (mut e, mut term, mut early, mut last) = (7u8, 7u8, 7u8, f64::NAN);
        // SAFETY: live instance, valid out pointers.
        let s = unsafe {
            ffi::do_step::<Probe>(self.c, t, h, 0, &mut e, &mut term, &mut early, &mut last)
        };
        (s, [e, term, early], last)
    }
    fn get(&self, vr: u32) -> (c_int, f64) {
        let mut x = f64::NAN;
        // SAFETY: one value reference, one value.
        let s = unsafe { ffi::get_float64::<Probe>(self.c, &vr, 1, &mut x, 1) };
        (s, x)
    }
    fn set(&self, vr: u32, x: f64) -> c_int {
        // SAFETY: one value reference, one value.
        unsafe { ffi::set_float64::<Probe>(self.c, &vr, 1, &x, 1) }
    }
    fn set_int(&self, vr: u32, x: i32) -> c_int {
        // SAFETY: one value reference, one value.
        unsafe { ffi::set_int32::<Probe>(self.c, &vr, 1, &x, 1) }
    }
}

impl Drop for I {
    fn drop(&mut self) {
        // SAFETY: live instance, freed once.
        unsafe { ffi::free_instance::<Probe>(self.c) };
    }
}

fn time_vr() -> u32 {
    fmi3_slave::xml::time_vr(&Probe::variables())
}

#[test]
fn step_mode_outputs_and_time() {
    let i = I::new();
    assert_eq!(i.step(0.0, 0.1).0, ERROR);
    assert!(i
        .errors()
        .contains("illegal call sequence (not allowed in state Instantiated)"));
    assert_eq!(i.set(U, 2.0), OK);
    assert_eq!(i.init(), (OK, OK));
    assert_eq!(i.get(time_vr()), (OK, 0.0));
    let (s, flags, last) = i.step(0.0, 0.25);
    assert_eq!((s, flags, last), (OK, [0, 0, 0], 0.25));
    assert_eq!(i.get(Y), (OK, 0.5));
    assert_eq!(i.get(time_vr()), (OK, 0.25));
    assert_eq!(i.set(time_vr(), 1.0), ERROR);
    assert!(i.errors().contains("'time'"));
}

#[test]
fn termination_request_completes_the_step_and_blocks_the_next() {
    let i = I::new();
    assert_eq!(i.init(), (OK, OK));
    assert_eq!(i.set_int(ACTION, ACT_TERMINATE), OK);
    let (s, flags, last) = i.step(0.0, 0.5);
    assert_eq!((s, flags, last), (OK, [0, 1, 0], 0.5));
    let (s, flags, last) = i.step(0.5, 0.5);
    assert_eq!((s, flags[1], last), (ERROR, 1, 0.5));
    assert!(i.errors().contains("call fmi3Terminate"));
}

#[test]
fn discard_leaves_the_fmu_at_the_start_of_the_step() {
    let i = I::new();
    assert_eq!(i.init(), (OK, OK));
    assert_eq!(i.step(0.0, 0.5).0, OK);
    assert_eq!(i.set_int(ACTION, ACT_DISCARD), OK);
    let (s, flags, last) = i.step(0.5, 0.5);
    assert_eq!((s, flags, last), (DISCARD, [0, 0, 0], 0.5));
    // Step Discarded: no further step, but Terminate is legal
    assert_eq!(i.step(0.5, 0.5).0, ERROR);
    assert!(i.errors().contains("not allowed in state Step Discarded"));
    // (an illegal call sequence leaves the state as it was)
    assert_eq!(i.get(time_vr()), (OK, 0.5));
    // SAFETY: live instance.
    assert_eq!(unsafe { ffi::terminate::<Probe>(i.c) }, OK);
}

#[test]
fn warnings_pass_percent_signs_verbatim() {
    let i = I::new();
    assert_eq!(i.init(), (OK, OK));
    assert_eq!(i.set_int(ACTION, ACT_WARN), OK);
    assert_eq!(i.step(0.0, 0.5).0, WARNING);
    let m = i.messages();
    assert!(
        m.iter().any(|r| r.0 == WARNING
            && r.1 == "logStatusWarning"
            && r.2 == "100% done, %s %d %n must not be interpreted"),
        "{m:?}"
    );
}

#[test]
fn a_panic_is_fatal_and_only_free_remains() {
    let i = I::new();
    assert_eq!(i.init(), (OK, OK));
    assert_eq!(i.set_int(ACTION, ACT_PANIC), OK);
    assert_eq!(i.step(0.0, 0.5).0, FATAL);
    assert!(i
        .messages()
        .iter()
        .any(|r| r.0 == FATAL && r.2.contains("deliberate test panic")));
    assert_eq!(i.get(Y).0, FATAL);
    // SAFETY: live instance.
    assert_eq!(unsafe { ffi::reset::<Probe>(i.c) }, FATAL);
}

#[test]
fn values_are_checked_before_any_is_applied() {
    let i = I::new();
    let vrs = [U, U];
    for bad in [f64::NAN, f64::INFINITY, 11.0, 5e-324] {
        let vals = [1.0, bad];
        // SAFETY: two value references, two values.
        assert_eq!(
            unsafe { ffi::set_float64::<Probe>(i.c, vrs.as_ptr(), 2, vals.as_ptr(), 2) },
            ERROR
        );
        assert!(i.errors().contains("'u'"), "{bad:e}");
        // SAFETY: live instance.
        assert_eq!(unsafe { ffi::reset::<Probe>(i.c) }, OK);
        assert_eq!(i.init(), (OK, OK));
        assert_eq!(i.get(U), (OK, 0.0), "the first value was applied");
        // SAFETY: live instance.
        assert_eq!(unsafe { ffi::reset::<Probe>(i.c) }, OK);
    }
    // nValues must match, types must match
    let x = [1.0, 2.0];
    // SAFETY: arrays of at least the stated lengths.
    assert_eq!(
        unsafe { ffi::set_float64::<Probe>(i.c, &U, 1, x.as_ptr(), 2) },
        ERROR
    );
    assert!(i
        .errors()
        .contains("nValues 2 differs from nValueReferences 1"));
    // SAFETY: live instance.
    assert_eq!(unsafe { ffi::reset::<Probe>(i.c) }, OK);
    let mut f = 0.0f32;
    // SAFETY: one value reference.
    assert_eq!(
        unsafe {
            ffi::absent_type::<Probe>(
                i.c,
                "fmi3GetFloat32",
                "Float32",
                fmi3_slave::instance::masks::GET,
                &U,
                1,
            )
        },
        ERROR
    );
    let _ = &mut f;
    assert!(
        i.errors().contains("illegal call sequence"),
        "Get in Instantiated"
    );
    assert_eq!(i.init(), (OK, OK));
    // SAFETY: one value reference.
    assert_eq!(
        unsafe {
            ffi::absent_type::<Probe>(
                i.c,
                "fmi3GetFloat32",
                "Float32",
                fmi3_slave::instance::masks::GET,
                &U,
                1,
            )
        },
        ERROR
    );
    assert!(i.errors().contains("is of type Float64, not Float32"));
}

#[test]
fn strings_booleans_and_state_round_trip() {
    let i = I::new();
    let s = CString::new("xyz").expect("s");
    let p = s.as_ptr();
    // SAFETY: one value reference, one string.
    assert_eq!(
        unsafe { ffi::set_string::<Probe>(i.c, &LABEL, 1, &p, 1) },
        OK
    );
    let b = 2u8; // any non-zero byte is true
                 // SAFETY: one value reference, one value.
    assert_eq!(
        unsafe { ffi::set_boolean::<Probe>(i.c, &FLAG, 1, &b, 1) },
        OK
    );
    assert_eq!(i.set(U, 1.0), OK);
    assert_eq!(i.init(), (OK, OK));
    assert_eq!(i.step(0.0, 0.5).0, OK);
    let mut out: fmi3String = std::ptr::null();
    let mut flag = 9u8;
    // SAFETY: one value reference and one out value each.
    unsafe {
        assert_eq!(ffi::get_string::<Probe>(i.c, &LABEL, 1, &mut out, 1), OK);
        assert_eq!(CStr::from_ptr(out).to_str(), Ok("xyz"));
        assert_eq!(ffi::get_boolean::<Probe>(i.c, &FLAG, 1, &mut flag, 1), OK);
    }
    assert_eq!(flag, 1);
    let mut st: fmi3FMUState = std::ptr::null_mut();
    let mut n = 0usize;
    // SAFETY: live instance, valid pointers and buffer sizes.
    let bytes = unsafe {
        assert_eq!(ffi::get_fmu_state::<Probe>(i.c, &mut st), OK);
        assert_eq!(ffi::serialized_fmu_state_size::<Probe>(i.c, st, &mut n), OK);
        let mut buf = vec![0u8; n];
        assert_eq!(
            ffi::serialize_fmu_state::<Probe>(i.c, st, buf.as_mut_ptr(), n),
            OK
        );
        assert_eq!(ffi::free_fmu_state::<Probe>(i.c, &mut st), OK);
        assert!(st.is_null());
        buf
    };
    assert_eq!(i.step(0.5, 0.5).0, OK);
    assert_eq!(i.get(Y), (OK, 1.0));
    let j = I::new();
    // SAFETY: live instance, valid buffer and out pointer.
    unsafe {
        assert_eq!(
            ffi::deserialize_fmu_state::<Probe>(j.c, bytes.as_ptr(), bytes.len(), &mut st),
            OK
        );
        assert_eq!(ffi::set_fmu_state::<Probe>(j.c, st), OK);
        assert_eq!(ffi::free_fmu_state::<Probe>(j.c, &mut st), OK);
    }
    assert_eq!(j.get(time_vr()), (OK, 0.5));
    assert_eq!(j.step(0.5, 0.5).0, OK);
    assert_eq!(j.get(Y), (OK, 1.0));
}

#[test]
fn event_mode_and_wrong_tokens_are_refused_at_instantiation() {
    let e = I::with(true).err().expect("eventModeUsed accepted");
    assert!(
        e.iter()
            .any(|r| r.0 == ERROR && r.2.contains("hasEventMode")),
        "{e:?}"
    );
    let i = I::new();
    // SAFETY: live instance.
    assert_eq!(unsafe { ffi::enter_step_mode::<Probe>(i.c) }, ERROR);
    assert!(i.errors().contains("illegal call sequence"));
    // SAFETY: live instance.
    assert_eq!(
        unsafe { ffi::unsupported::<Probe>(i.c, "fmi3SetTime", "Model Exchange is not provided") },
        ERROR
    );
    assert!(i.errors().contains("fmi3SetTime: not supported"));
}

#[test]
fn model_description_is_fmi3() {
    let xml = fmi3_slave::model_description::<Probe>().expect("valid table");
    let t = time_vr();
    assert_eq!(t, FLAG + 1);
    assert!(xml.contains(r#"fmiVersion="3.0""#));
    assert!(xml.contains(&format!(r#"<Float64 name="time" valueReference="{t}" description="Simulation time" causality="independent" variability="continuous" unit="s"/>"#)), "{xml}");
    assert!(xml.contains(r#"<Int32 name="action" valueReference="3" causality="input" variability="discrete" start="0"/>"#), "{xml}");
    assert!(xml.contains(r#"<Start value="abc"/>"#));
    assert!(xml
        .contains(r#"<Output valueReference="1" dependencies="0" dependenciesKind="dependent"/>"#));
    assert!(xml.contains(r#"<InitialUnknown valueReference="1"/>"#));
    assert!(xml.contains(r#"<DisplayUnit name="mm" factor="1000.0"/>"#));
    assert!(xml.contains(r#"<BaseUnit rad="1" factor="0.017453292519943295"/>"#));
    assert!(xml.contains(&format!(
        r#"instantiationToken="{}""#,
        fmi3_slave::instantiation_token::<Probe>()
    )));
    assert_ne!(
        fmi3_slave::instantiation_token::<Probe>(),
        fmi2_slave::guid::<Probe>()
    );
    assert_eq!(fmi3_slave::EXPORTED_FUNCTIONS.len(), 75);
}
