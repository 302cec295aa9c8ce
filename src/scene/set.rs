//! `--set path=value` overrides of single values by dotted path.
//!
//! The scene is turned into a JSON value, the path is walked (looking through the
//! one-key object of the active enum variant when the path does not name it), the
//! value is replaced and the scene is read back, so every type rule of the format
//! still applies.

use serde_json::Value;

use super::error::SceneError;
use super::format::Scene;
use super::locate::{PathStep, split_path};

const LABEL: &str = "--set";

fn err(path: &str, message: impl Into<String>) -> SceneError {
    SceneError::at(path, message).in_file(LABEL)
}

/// Whether `obj` is the one-key object of an externally tagged enum variant.
fn variant_tag(obj: &serde_json::Map<String, Value>) -> Option<&str> {
    if obj.len() == 1 {
        let k = obj.keys().next()?;
        if k.chars().next().is_some_and(|c| c.is_ascii_uppercase()) {
            return Some(k);
        }
    }
    None
}

fn keys_of(v: &Value) -> String {
    match v {
        Value::Object(o) => {
            let o = match variant_tag(o).and_then(|t| o.get(t)) {
                Some(Value::Object(inner)) => inner,
                _ => o,
            };
            o.keys().cloned().collect::<Vec<_>>().join(", ")
        }
        Value::Array(a) => format!("indices 0..{}", a.len()),
        _ => String::new(),
    }
}

/// Parses `text` as a JSON scalar shaped like `old`.
fn parse_like(old: &Value, text: &str, path: &str) -> Result<Value, SceneError> {
    let t = text.trim();
    let number = |t: &str| -> Result<Value, SceneError> {
        let v: f64 = t.parse().map_err(|_| {
            err(path, format!("`{t}` is not a number")).help(format!("write e.g. `{path}=0.5`"))
        })?;
        serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| {
                err(path, format!("`{t}` is not a finite number"))
                    .help(format!("write e.g. `{path}=0.5`"))
            })
    };
    match old {
        Value::Number(n) if n.is_f64() => number(t),
        Value::Number(_) => t
            .parse::<u64>()
            .map(|v| Value::Number(v.into()))
            .or_else(|_| t.parse::<i64>().map(|v| Value::Number(v.into())))
            .map_err(|_| {
                err(path, format!("`{t}` is not a whole number"))
                    .help(format!("write e.g. `{path}=4`"))
            }),
        Value::Bool(_) => t.parse::<bool>().map(Value::Bool).map_err(|_| {
            err(path, format!("`{t}` is not true or false")).help(format!("write `{path}=true`"))
        }),
        Value::String(_) => Ok(Value::String(text.to_string())),
        _ => {
            if let Ok(v) = t.parse::<u64>() {
                Ok(Value::Number(v.into()))
            } else if let Ok(v) = t.parse::<bool>() {
                Ok(Value::Bool(v))
            } else if t == "None" || t == "null" {
                Ok(Value::Null)
            } else if t.parse::<f64>().is_ok() {
                number(t)
            } else {
                Ok(Value::String(text.to_string()))
            }
        }
    }
}

/// The field names serde lists in "unknown field `x`, expected one of `a`, `b`".
fn expected_names(msg: &str) -> Option<String> {
    let rest = msg.split_once("expected")?.1;
    let names: Vec<&str> = rest
        .split('`')
        .enumerate()
        .filter(|(i, _)| i % 2 == 1)
        .map(|(_, t)| t)
        .collect();
    (!names.is_empty()).then(|| names.join(", "))
}

impl Scene {
    /// Sets the scalar at dotted `path` (e.g. `params.mu`, `tension.a`,
    /// `geometry.segment_length`, `cells[0].polarity`) from its text `value`.
    /// Enum variants are looked through without being named; list elements are
    /// addressed by position. The scene is left unchanged on error. Values are not
    /// validated here: call [`Scene::validate`] after the last `set`.
    pub fn set(&mut self, path: &str, value: &str) -> Result<(), SceneError> {
        let steps = split_path(path).filter(|s| !s.is_empty()).ok_or_else(|| {
            err(path, "not a dotted path")
                .help("write e.g. `params.mu=0.1` or `cells[0].polarity=1.5`")
        })?;
        let mut root = serde_json::to_value(&*self).map_err(|e| {
            err(path, format!("the scene cannot be edited by path: {e}"))
                .help("a value is not finite; fix it in the file")
        })?;
        let mut cur = &mut root;
        let mut walked = String::new();
        let last = steps.len() - 1;
        let mut i = 0;
        while i <= last {
            let step = &steps[i];
            let here = if walked.is_empty() {
                "the scene".to_string()
            } else {
                format!("`{walked}`")
            };
            let (next, advance) = match (step, cur) {
                (PathStep::Field(name), Value::Object(obj)) => {
                    if obj.contains_key(name) {
                        (obj.get_mut(name).expect("key checked above"), true)
                    } else if let Some(tag) = variant_tag(obj).map(str::to_string) {
                        let inner = obj.get_mut(&tag).expect("tag is a key");
                        if &tag == name {
                            (inner, true)
                        } else if inner.is_object() {
                            // Look through the active variant and retry this step.
                            (inner, false)
                        } else {
                            return Err(err(
                                path,
                                format!("{here} is `{tag}`, which has no field `{name}`"),
                            )
                            .help("this variant has no fields to set"));
                        }
                    } else if i == last {
                        // A field left out because it is unset (e.g. a cell
                        // override): try it, and let the type say whether it exists.
                        let v = parse_like(&Value::Null, value, path)?;
                        obj.insert(name.clone(), v);
                        return self.read_back(root, path);
                    } else {
                        let keys = obj.keys().cloned().collect::<Vec<_>>().join(", ");
                        return Err(err(path, format!("{here} has no key `{name}`"))
                            .help(format!("keys available in {here}: {keys}")));
                    }
                }
                (PathStep::Field(name), v @ Value::Null) => {
                    let what = walked.clone();
                    if i < last {
                        return Err(err(path, format!("`{what}` is None in this scene"))
                            .help(format!("give `{what}` a value in the scene file first")));
                    }
                    // An unset optional group: try creating it with just this field.
                    let mut obj = serde_json::Map::new();
                    obj.insert(name.clone(), parse_like(&Value::Null, value, path)?);
                    *v = Value::Object(obj);
                    return self.read_back(root, path).map_err(|mut e| {
                        e.message = format!(
                            "`{what}` is None in this scene and cannot be created from `{name}` alone ({})",
                            e.message
                        );
                        e.help = Some(format!("give `{what}` a value in the scene file first"));
                        e
                    });
                }
                (PathStep::Index(k), Value::Array(arr)) => {
                    let len = arr.len();
                    match arr.get_mut(*k) {
                        Some(v) => (v, true),
                        None => {
                            return Err(err(path, format!("{here} has {len} elements, no [{k}]"))
                                .help(if len == 0 {
                                    format!("{here} is empty; add an entry in the file first")
                                } else {
                                    format!("use an index from 0 to {}", len - 1)
                                }));
                        }
                    }
                }
                (step, v) => {
                    let what = match step {
                        PathStep::Field(n) => format!("field `{n}`"),
                        PathStep::Index(k) => format!("element [{k}]"),
                    };
                    let keys = keys_of(v);
                    let e = err(path, format!("{here} has no {what}"));
                    return Err(if keys.is_empty() {
                        e.help(format!("{here} is a single value; set `{walked}` itself"))
                    } else {
                        e.help(format!("keys available in {here}: {keys}"))
                    });
                }
            };
            cur = next;
            if advance {
                match step {
                    PathStep::Field(n) => {
                        if !walked.is_empty() {
                            walked.push('.');
                        }
                        walked.push_str(n);
                    }
                    PathStep::Index(k) => walked.push_str(&format!("[{k}]")),
                }
                i += 1;
            }
        }
        if matches!(cur, Value::Object(_) | Value::Array(_)) {
            let is_ident = value.chars().next().is_some_and(|c| c.is_ascii_uppercase())
                && value.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            let group = err(
                path,
                format!("`{path}` is a group of values, not a single value"),
            )
            .help(format!("set one of its keys: {}", keys_of(cur)));
            if !is_ident {
                return Err(group);
            }
            // A variant without fields, e.g. `inner_tension=SumOfRules`.
            *cur = Value::String(value.to_string());
            return self.read_back(root, path).map_err(|_| group);
        }
        *cur = parse_like(cur, value, path)?;
        self.read_back(root, path)
    }

    fn read_back(&mut self, root: Value, path: &str) -> Result<(), SceneError> {
        match serde_json::from_value::<Scene>(root) {
            Ok(s) => {
                *self = s;
                Ok(())
            }
            Err(e) => {
                let msg = e.to_string();
                let mut error = err(path, format!("cannot set `{path}`: {msg}"));
                if msg.contains("unknown field") {
                    error.message = format!("unknown key in `{path}`");
                    if let Some(names) = expected_names(&msg) {
                        error = error.help(format!("keys available there: {names}"));
                    }
                } else {
                    error =
                        error.help("write a value of the field's type (see docs/scene-format.md)");
                }
                Err(error)
            }
        }
    }
}
