//! A `par_map` batch in a batch pass: task ids, stored results, the worker's one task
//! (see [`crate::batch`]).

use std::sync::Arc;

use rhai::{Dynamic, EvalAltResult, FnPtr, Position};

use super::{rt, Ctx, RhaiResult};
use crate::batch::codec;
use crate::batch::store::{sha256_hex, Lookup};
use crate::batch::{BatchRun, Role, WorkerEnd};

/// The error that unwinds a pass that stopped (not catchable by a script's try/catch).
pub(crate) fn stop() -> Box<EvalAltResult> {
    Box::new(EvalAltResult::ErrorTerminated(
        Dynamic::from("batch stage".to_owned()),
        Position::NONE,
    ))
}

/// One task: id and inputs' hash.
struct TaskKey {
    id: String,
    inputs: String,
}

fn task_keys(
    ctx: &Ctx,
    b: &BatchRun,
    site: Position,
    f: &FnPtr,
    items: &[Dynamic],
) -> RhaiResult<Vec<TaskKey>> {
    let mut common = format!(
        "site {}:{}:{}\n",
        ctx.file,
        site.line().unwrap_or(0),
        site.position().unwrap_or(0)
    );
    if !f.is_anonymous() {
        common.push_str(&format!("fn {}\n", f.fn_name()));
    }
    for (i, c) in f.curry().iter().enumerate() {
        let t = codec::identity(c)
            .or_else(|e| rt(format!("par_map in a batch job: captured value {i} is {e}")))?;
        common.push_str(&format!("curry {t}\n"));
    }
    items
        .iter()
        .enumerate()
        .map(|(i, item)| {
            let t = codec::identity(item)
                .or_else(|e| rt(format!("par_map in a batch job: item {i} is {e}")))?;
            let text = format!("{common}item {t}\n");
            let id = sha256_hex(text.as_bytes())[..32].to_owned();
            let inputs = sha256_hex(format!("{}\n{}\n{text}", b.salt, ctx.src_hash).as_bytes());
            Ok(TaskKey { id, inputs })
        })
        .collect()
}

/// Run a batch in a driver or worker pass.
pub(crate) fn batch_call(
    ctx: &Arc<Ctx>,
    b: &BatchRun,
    site: Position,
    f: &FnPtr,
    items: Vec<Dynamic>,
) -> RhaiResult<Vec<Dynamic>> {
    if b.stopped() {
        return Err(stop());
    }
    let keys = task_keys(ctx, b, site, f, &items)?;
    let mut values: Vec<Option<Dynamic>> = Vec::with_capacity(keys.len());
    let mut missing = Vec::new();
    for k in &keys {
        match b.store.get_result(&k.id, &k.inputs) {
            Ok(Lookup::Found(text)) => match codec::decode(&text) {
                Ok(v) => values.push(Some(v)),
                Err(e) => return rt(format!("stored result of task {}: {e}", k.id)),
            },
            Ok(Lookup::Stale(why)) => {
                eprintln!(
                    "musclesim: task {} has a stored result that is not reused: {why}",
                    k.id
                );
                values.push(None);
                missing.push(k.id.clone());
            }
            Ok(Lookup::Missing) => {
                values.push(None);
                missing.push(k.id.clone());
            }
            Err(e) => return rt(e),
        }
    }
    match &b.role {
        Role::Driver => {
            if missing.is_empty() {
                Ok(values.into_iter().flatten().collect())
            } else {
                let mut seen = std::collections::BTreeSet::new();
                missing.retain(|id| seen.insert(id.clone()));
                b.stop_pending(missing);
                Err(stop())
            }
        }
        Role::Worker { task } => {
            if let Some(i) = keys.iter().position(|k| &k.id == task) {
                if values[i].is_some() {
                    b.stop_worker(WorkerEnd::Done);
                    return Err(stop());
                }
                let end = evaluate(ctx, b, f, items[i].clone(), &keys[i]);
                b.stop_worker(end);
                return Err(stop());
            }
            if missing.is_empty() {
                return Ok(values.into_iter().flatten().collect());
            }
            b.stop_worker(WorkerEnd::Failed(format!(
                "task {task} comes after a stage that is not complete ({} task(s) missing at {}:{}, e.g. {})",
                missing.len(),
                ctx.file,
                site.line().unwrap_or(0),
                missing[0]
            )));
            Err(stop())
        }
    }
}

/// The worker's one task: evaluate, encode, store.
fn evaluate(ctx: &Arc<Ctx>, b: &BatchRun, f: &FnPtr, item: Dynamic, key: &TaskKey) -> WorkerEnd {
    let Some(ast) = ctx.ast.get().cloned() else {
        return WorkerEnd::Failed("the script is not compiled".into());
    };
    b.set_in_task(true);
    let r = ctx.pool.install(|| {
        let eng = super::api::engine(ctx);
        f.call::<Dynamic>(&eng, &ast, (item,))
    });
    b.set_in_task(false);
    let value = match r {
        Ok(v) => v,
        Err(e) => return WorkerEnd::Failed(super::script_error(&ctx.file, &e).to_string()),
    };
    let text = match codec::encode(&value) {
        Ok(t) => t,
        Err(e) => {
            return WorkerEnd::Failed(format!(
                "{}: the task's result cannot be stored: {e}",
                ctx.file
            ))
        }
    };
    let fmus: Vec<_> = ctx
        .fmus
        .lock()
        .map(|v| v.iter().map(|(p, _)| p.clone()).collect())
        .unwrap_or_default();
    match b.store.put_result(&key.id, &key.inputs, &fmus, &text) {
        Ok(()) => WorkerEnd::Done,
        Err(e) => WorkerEnd::Failed(format!("cannot store the result: {e}")),
    }
}
