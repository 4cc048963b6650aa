//! The layout the keyframe file is written in: JSON indented by two spaces,
//! what fits on a line and holds no object kept on one line (transforms,
//! colours, parameters), every number in its f32's shortest form.

use serde_json::Value;

/// `value` laid out, with a newline at the end.
pub(super) fn layout(value: &Value) -> String {
    let mut out = String::new();
    write_value(&mut out, value, 0, 0);
    out.push('\n');
    out
}

/// Every float in the file comes from an f32; give it the f32's shortest
/// decimal form, so that 0.1 is saved as 0.1 and not 0.10000000149011612.
/// Parsing it back gives the same f32.
pub(super) fn shorten_floats(value: &mut Value) {
    match value {
        Value::Number(n) if n.is_f64() => {
            let x = n.as_f64().unwrap_or_default() as f32;
            if let Some(tidy) = x
                .to_string()
                .parse::<f64>()
                .ok()
                .and_then(serde_json::Number::from_f64)
            {
                *n = tidy;
            }
        }
        Value::Array(items) => items.iter_mut().for_each(shorten_floats),
        Value::Object(map) => map.values_mut().for_each(shorten_floats),
        _ => {}
    }
}

fn one_line(value: &Value) -> String {
    match value {
        Value::Array(items) => {
            let parts: Vec<_> = items.iter().map(one_line).collect();
            format!("[{}]", parts.join(", "))
        }
        Value::Object(map) if map.is_empty() => "{}".to_string(),
        Value::Object(map) => {
            let parts: Vec<_> = map
                .iter()
                .map(|(k, v)| format!("{}: {}", Value::String(k.clone()), one_line(v)))
                .collect();
            format!("{{ {} }}", parts.join(", "))
        }
        scalar => scalar.to_string(),
    }
}

/// Lines are kept within this many bytes where they can be.
const WIDTH: usize = 120;

/// Writes `value` starting at byte `column` of a line whose items are
/// indented `indent` levels.
fn write_value(out: &mut String, value: &Value, indent: usize, column: usize) {
    // Inline what fits on the line and holds no object: transforms, colours,
    // parameter lists. Lists of nodes and keyframes are always expanded.
    let holds_object = match value {
        Value::Array(items) => items.iter().any(Value::is_object),
        Value::Object(map) => map
            .values()
            .any(|v| v.is_object() || v.as_array().is_some_and(|a| a.iter().any(Value::is_object))),
        _ => false,
    };
    if !holds_object {
        let flat = one_line(value);
        if column + flat.len() <= WIDTH || !(value.is_array() || value.is_object()) {
            out.push_str(&flat);
            return;
        }
    }
    let pad = "  ".repeat(indent + 1);
    match value {
        Value::Array(items) => {
            out.push_str("[\n");
            for (i, item) in items.iter().enumerate() {
                out.push_str(&pad);
                write_value(out, item, indent + 1, pad.len());
                out.push_str(if i + 1 < items.len() { ",\n" } else { "\n" });
            }
            out.push_str(&"  ".repeat(indent));
            out.push(']');
        }
        Value::Object(map) => {
            out.push_str("{\n");
            for (i, (k, v)) in map.iter().enumerate() {
                let key = Value::String(k.clone()).to_string();
                out.push_str(&pad);
                out.push_str(&key);
                out.push_str(": ");
                write_value(out, v, indent + 1, pad.len() + key.len() + 2);
                out.push_str(if i + 1 < map.len() { ",\n" } else { "\n" });
            }
            out.push_str(&"  ".repeat(indent));
            out.push('}');
        }
        _ => unreachable!("scalars are written inline above"),
    }
}
