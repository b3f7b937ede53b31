//! A small test model and an in-process "master" for the glue tests.
#![allow(dead_code)]

use std::ffi::{c_char, CString};

use fmi2_slave::ffi;
use fmi2_slave::state::{ByteReader, ByteWriter};
use fmi2_slave::types::*;
use fmi2_slave::{
    Context, InstanceInfo, Model, ModelError, ModelInfo, ModelResult, Variability, Variable,
};
use fmi2_testkit::{LogEnv, LogRecord};

pub const U: u32 = 0;
pub const Y: u32 = 1;
pub const P_FIXED: u32 = 2;
pub const P_TUNABLE: u32 = 3;
pub const N: u32 = 4;
pub const FLAG: u32 = 5;
pub const LABEL: u32 = 6;
pub const RESOURCE_DIR: u32 = 7;
pub const ACTION: u32 = 8;

/// `action` values interpreted by `do_step`.
pub const ACT_PANIC: i32 = 1;
pub const ACT_WARN: i32 = 2;
pub const ACT_DISCARD: i32 = 3;
pub const ACT_ERROR: i32 = 4;
pub const ACT_TERMINATE: i32 = 5;

#[derive(Clone, Debug, Default)]
pub struct Probe {
    y: f64,
    u: f64,
    p_fixed: f64,
    p_tunable: f64,
    n: i32,
    flag: bool,
    label: String,
    resource_dir: String,
    action: i32,
}

impl Model for Probe {
    fn info() -> ModelInfo {
        let mut i = ModelInfo::new("probe", "probe");
        i.max_input_derivative_order = 1;
        i.max_output_derivative_order = 1;
        i
    }

    fn variables() -> Vec<Variable> {
        vec![
            Variable::real(U, "u")
                .input()
                .start(0.0)
                .min(-10.0)
                .max(10.0),
            Variable::real(Y, "y").output(),
            Variable::real(P_FIXED, "p_fixed")
                .parameter(Variability::Fixed)
                .start(1.0),
            Variable::real(P_TUNABLE, "p_tunable")
                .parameter(Variability::Tunable)
                .start(2.0),
            Variable::integer(N, "n")
                .parameter(Variability::Fixed)
                .start(3)
                .min(0.0)
                .max(10.0),
            Variable::boolean(FLAG, "flag")
                .parameter(Variability::Tunable)
                .start(false),
            Variable::string(LABEL, "label")
                .parameter(Variability::Fixed)
                .start("abc"),
            Variable::string(RESOURCE_DIR, "resource_dir").variability(Variability::Discrete),
            Variable::integer(ACTION, "action").input().start(0),
        ]
    }

    fn instantiate(info: &InstanceInfo, _ctx: &mut Context) -> ModelResult<Self> {
        Ok(Probe {
            p_fixed: 1.0,
            p_tunable: 2.0,
            n: 3,
            label: "abc".into(),
            resource_dir: info
                .resource_dir
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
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
            ACT_ERROR => return Err(ModelError::error("model failure")),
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
            P_FIXED => Ok(self.p_fixed),
            P_TUNABLE => Ok(self.p_tunable),
            _ => Err(ModelError::error("bad vr")),
        }
    }

    fn set_real(&mut self, vr: u32, value: f64, _ctx: &mut Context) -> ModelResult {
        match vr {
            U => self.u = value,
            P_FIXED => self.p_fixed = value,
            P_TUNABLE => self.p_tunable = value,
            _ => return Err(ModelError::error("bad vr")),
        }
        Ok(())
    }

    fn get_integer(&mut self, vr: u32) -> ModelResult<i32> {
        match vr {
            N => Ok(self.n),
            ACTION => Ok(self.action),
            _ => Err(ModelError::error("bad vr")),
        }
    }

    fn set_integer(&mut self, vr: u32, value: i32, _ctx: &mut Context) -> ModelResult {
        match vr {
            N => self.n = value,
            ACTION => self.action = value,
            _ => return Err(ModelError::error("bad vr")),
        }
        Ok(())
    }

    fn get_boolean(&mut self, _vr: u32) -> ModelResult<bool> {
        Ok(self.flag)
    }

    fn set_boolean(&mut self, _vr: u32, value: bool, _ctx: &mut Context) -> ModelResult {
        self.flag = value;
        Ok(())
    }

    fn get_string(&mut self, vr: u32) -> ModelResult<String> {
        match vr {
            LABEL => Ok(self.label.clone()),
            RESOURCE_DIR => Ok(self.resource_dir.clone()),
            _ => Err(ModelError::error("bad vr")),
        }
    }

    fn set_string(&mut self, _vr: u32, value: &str, _ctx: &mut Context) -> ModelResult {
        self.label = value.to_owned();
        Ok(())
    }

    fn set_real_input_derivative(
        &mut self,
        _vr: u32,
        _o: u32,
        _v: f64,
        _c: &mut Context,
    ) -> ModelResult {
        Ok(())
    }

    fn get_real_output_derivative(&mut self, _vr: u32, _order: u32) -> ModelResult<f64> {
        Ok(self.u)
    }

    fn serialize_state(&self, out: &mut Vec<u8>) {
        ByteWriter::new(out)
            .f64(self.y)
            .f64(self.u)
            .f64(self.p_fixed)
            .f64(self.p_tunable)
            .i32(self.n)
            .bool(self.flag)
            .str(&self.label)
            .i32(self.action);
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> ModelResult {
        let e = |e: fmi2_slave::state::StateError| ModelError::error(e.to_string());
        let mut r = ByteReader::new(bytes);
        self.y = r.f64().map_err(e)?;
        self.u = r.f64().map_err(e)?;
        self.p_fixed = r.f64().map_err(e)?;
        self.p_tunable = r.f64().map_err(e)?;
        self.n = r.i32().map_err(e)?;
        self.flag = r.bool().map_err(e)?;
        self.label = r.str().map_err(e)?.to_owned();
        self.action = r.i32().map_err(e)?;
        r.finish().map_err(e)
    }
}

/// Same as Probe with one more variable (so: another GUID).
#[derive(Clone, Debug, Default)]
pub struct Probe2(pub Probe);

impl Model for Probe2 {
    fn info() -> ModelInfo {
        Probe::info()
    }
    fn variables() -> Vec<Variable> {
        let mut v = Probe::variables();
        v.push(Variable::real(99, "extra").output());
        v
    }
    fn instantiate(info: &InstanceInfo, ctx: &mut Context) -> ModelResult<Self> {
        Probe::instantiate(info, ctx).map(Probe2)
    }
    fn exit_initialization_mode(&mut self, ctx: &mut Context) -> ModelResult {
        self.0.exit_initialization_mode(ctx)
    }
    fn do_step(&mut self, t: f64, h: f64, ctx: &mut Context) -> ModelResult {
        self.0.do_step(t, h, ctx)
    }
    fn get_real(&mut self, vr: u32) -> ModelResult<f64> {
        if vr == 99 {
            return Ok(0.0);
        }
        self.0.get_real(vr)
    }
    fn set_real(&mut self, vr: u32, value: f64, ctx: &mut Context) -> ModelResult {
        self.0.set_real(vr, value, ctx)
    }
    fn serialize_state(&self, out: &mut Vec<u8>) {
        self.0.serialize_state(out)
    }
    fn deserialize_state(&mut self, bytes: &[u8]) -> ModelResult {
        self.0.deserialize_state(bytes)
    }
}

/// An in-process instance driven through the generic FFI functions.
pub struct Inst<M: Model> {
    pub c: fmi2Component,
    pub env: Box<LogEnv>,
    _m: std::marker::PhantomData<M>,
}

pub fn callbacks(env: &LogEnv) -> fmi2CallbackFunctions {
    let cb = env.callbacks();
    // SAFETY: both structs mirror fmi2CallbackFunctions field for field.
    unsafe { std::mem::transmute::<fmi2_testkit::CallbackFunctions, fmi2CallbackFunctions>(cb) }
}

pub fn try_instantiate<M: Model>(
    name: Option<&str>,
    fmu_type: i32,
    guid: Option<&str>,
    uri: Option<&str>,
    logging_on: bool,
) -> (Option<Inst<M>>, Vec<LogRecord>) {
    let env = LogEnv::new();
    let cb = callbacks(&env);
    let name = name.map(|n| CString::new(n).unwrap());
    let guid = guid.map(|n| CString::new(n).unwrap());
    let uri = uri.map(|n| CString::new(n).unwrap());
    let p = |s: &Option<CString>| s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr());
    // SAFETY: valid strings and callbacks.
    let c = unsafe {
        ffi::instantiate::<M>(
            p(&name),
            fmu_type,
            p(&guid),
            p(&uri),
            &cb,
            0,
            i32::from(logging_on),
        )
    };
    let logs = env.book().lock().unwrap().clone();
    if c.is_null() {
        (None, logs)
    } else {
        (
            Some(Inst {
                c,
                env,
                _m: Default::default(),
            }),
            logs,
        )
    }
}

impl<M: Model> Inst<M> {
    pub fn new() -> Self {
        Self::with_uri(Some("file:///tmp/probe%20fmu/resources/"))
    }
    pub fn with_uri(uri: Option<&str>) -> Self {
        let guid = fmi2_slave::guid::<M>();
        try_instantiate::<M>(Some("probe"), FMI2_CO_SIMULATION, Some(&guid), uri, true)
            .0
            .expect("instantiate")
    }
    pub fn take_logs(&self) -> Vec<LogRecord> {
        std::mem::take(&mut *self.env.book().lock().unwrap())
    }
    /// The messages logged since the last call, as text.
    pub fn messages(&self) -> String {
        self.take_logs()
            .iter()
            .map(|r| format!("[{}|{}] {}\n", r.status, r.category, r.message))
            .collect()
    }
    pub fn setup(&self) -> i32 {
        unsafe { ffi::setup_experiment::<M>(self.c, 0, 0.0, 0.0, 0, 0.0) }
    }
    pub fn enter(&self) -> i32 {
        unsafe { ffi::enter_initialization_mode::<M>(self.c) }
    }
    pub fn exit(&self) -> i32 {
        unsafe { ffi::exit_initialization_mode::<M>(self.c) }
    }
    pub fn init(&self) {
        assert_eq!(self.setup(), 0);
        assert_eq!(self.enter(), 0);
        assert_eq!(self.exit(), 0);
    }
    pub fn step(&self, t: f64, h: f64) -> i32 {
        unsafe { ffi::do_step::<M>(self.c, t, h, 0) }
    }
    pub fn get_real(&self, vr: u32) -> (i32, f64) {
        let mut v = f64::NAN;
        let s = unsafe { ffi::get_real::<M>(self.c, &vr, 1, &mut v) };
        (s, v)
    }
    pub fn set_real(&self, vr: u32, v: f64) -> i32 {
        unsafe { ffi::set_real::<M>(self.c, &vr, 1, &v) }
    }
    pub fn set_integer(&self, vr: u32, v: i32) -> i32 {
        unsafe { ffi::set_integer::<M>(self.c, &vr, 1, &v) }
    }
    pub fn get_string(&self, vr: u32) -> (i32, String) {
        let mut p: *const c_char = std::ptr::null();
        let s = unsafe { ffi::get_string::<M>(self.c, &vr, 1, &mut p) };
        let text = if p.is_null() {
            String::new()
        } else {
            unsafe { std::ffi::CStr::from_ptr(p) }
                .to_string_lossy()
                .into_owned()
        };
        (s, text)
    }
    pub fn reset(&self) -> i32 {
        unsafe { ffi::reset::<M>(self.c) }
    }
    pub fn get_state(&self) -> (i32, fmi2FMUstate) {
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        let s = unsafe { ffi::get_fmu_state::<M>(self.c, &mut st) };
        (s, st)
    }
    pub fn set_state(&self, st: fmi2FMUstate) -> i32 {
        unsafe { ffi::set_fmu_state::<M>(self.c, st) }
    }
    pub fn free_state(&self, st: &mut fmi2FMUstate) -> i32 {
        unsafe { ffi::free_fmu_state::<M>(self.c, st) }
    }
    pub fn serialize(&self, st: fmi2FMUstate) -> (i32, Vec<u8>) {
        let mut n = 0usize;
        let s = unsafe { ffi::serialized_fmu_state_size::<M>(self.c, st, &mut n) };
        if s != 0 {
            return (s, vec![]);
        }
        let mut buf = vec![0u8; n];
        let s = unsafe {
            ffi::serialize_fmu_state::<M>(self.c, st, buf.as_mut_ptr() as *mut c_char, n)
        };
        (s, buf)
    }
    pub fn deserialize(&self, bytes: &[u8]) -> (i32, fmi2FMUstate) {
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        let s = unsafe {
            ffi::deserialize_fmu_state::<M>(
                self.c,
                bytes.as_ptr() as *const c_char,
                bytes.len(),
                &mut st,
            )
        };
        (s, st)
    }
}

impl<M: Model> Drop for Inst<M> {
    fn drop(&mut self) {
        unsafe { ffi::free_instance::<M>(self.c) }
    }
}
