//! Independent checkers used by `tests/output.rs`: a JSON-schema subset
//! validator and an XML well-formedness check (neither uses the code under test).

use serde_json::Value;

/// A small JSON-schema checker for the subset Foxglove's schemas use: `type`
/// (object, array, number, integer, boolean, string), `properties`, `required`,
/// `items`, `oneOf` of `const`s, `minimum`/`maximum`. Returns the first violation.
pub fn check_schema(schema: &Value, v: &Value, at: &str) -> Result<(), String> {
    if let Some(t) = schema.get("type").and_then(Value::as_str) {
        let ok = match t {
            "object" => v.is_object(),
            "array" => v.is_array(),
            "number" => v.is_number(),
            "integer" => v.is_u64() || v.is_i64(),
            "boolean" => v.is_boolean(),
            "string" => v.is_string(),
            other => return Err(format!("{at}: checker does not know type {other}")),
        };
        if !ok {
            return Err(format!("{at}: expected {t}, got {v}"));
        }
    }
    if let Some(one_of) = schema.get("oneOf").and_then(Value::as_array) {
        if !one_of.iter().any(|alt| alt.get("const") == Some(v)) {
            return Err(format!("{at}: {v} is none of the enum values"));
        }
    }
    if let Some(min) = schema.get("minimum").and_then(Value::as_f64) {
        if v.as_f64().is_some_and(|x| x < min) {
            return Err(format!("{at}: {v} below minimum {min}"));
        }
    }
    if let Some(max) = schema.get("maximum").and_then(Value::as_f64) {
        if v.as_f64().is_some_and(|x| x > max) {
            return Err(format!("{at}: {v} above maximum {max}"));
        }
    }
    if let Some(req) = schema.get("required").and_then(Value::as_array) {
        for k in req {
            let k = k.as_str().unwrap();
            if v.get(k).is_none() {
                return Err(format!("{at}: required field `{k}` missing"));
            }
        }
    }
    if let (Some(props), Some(obj)) = (
        schema.get("properties").and_then(Value::as_object),
        v.as_object(),
    ) {
        for (k, val) in obj {
            let sub = props
                .get(k)
                .ok_or_else(|| format!("{at}: field `{k}` not in schema"))?;
            check_schema(sub, val, &format!("{at}.{k}"))?;
        }
    }
    if let (Some(items), Some(arr)) = (schema.get("items"), v.as_array()) {
        for (i, val) in arr.iter().enumerate() {
            check_schema(items, val, &format!("{at}[{i}]"))?;
        }
    }
    Ok(())
}

/// A strict little XML well-formedness check: one root element, every tag closed
/// in order, attribute values quoted, no raw `<` or `&` outside markup except
/// known entities. Returns the element names in document order.
pub fn check_xml(doc: &str) -> Result<Vec<String>, String> {
    let b = doc.as_bytes();
    let (mut i, mut stack, mut names, mut roots) = (0usize, Vec::<String>::new(), Vec::new(), 0);
    let entity_ok = |rest: &str| {
        ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"]
            .iter()
            .any(|e| rest.starts_with(e))
    };
    while i < b.len() {
        match b[i] {
            b'<' => {
                let end = doc[i..].find('>').ok_or("unterminated tag")? + i;
                let tag = &doc[i + 1..end];
                if let Some(name) = tag.strip_prefix('/') {
                    let open = stack.pop().ok_or(format!("stray </{name}>"))?;
                    if open != name.trim() {
                        return Err(format!("</{name}> closes <{open}>"));
                    }
                } else {
                    let self_closing = tag.ends_with('/');
                    let body = tag.trim_end_matches('/');
                    let name: String = body.chars().take_while(|c| !c.is_whitespace()).collect();
                    if name.is_empty()
                        || !name
                            .chars()
                            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == ':')
                    {
                        return Err(format!("bad tag name in <{tag}>"));
                    }
                    // Attributes: name="value" pairs, values without raw < or unknown &.
                    let mut rest = body[name.len()..].trim();
                    while !rest.is_empty() {
                        let eq = rest
                            .find("=\"")
                            .ok_or(format!("unquoted attribute in <{tag}>"))?;
                        let aname = &rest[..eq];
                        if aname.is_empty() || aname.contains(char::is_whitespace) {
                            return Err(format!("bad attribute name `{aname}` in <{tag}>"));
                        }
                        let vend =
                            rest[eq + 2..].find('"').ok_or("unterminated attribute")? + eq + 2;
                        let value = &rest[eq + 2..vend];
                        if value.contains('<') {
                            return Err(format!("raw < in attribute of <{tag}>"));
                        }
                        for (k, _) in value.match_indices('&') {
                            if !entity_ok(&value[k..]) {
                                return Err(format!("bad entity in attribute of <{tag}>"));
                            }
                        }
                        rest = rest[vend + 1..].trim_start();
                    }
                    if stack.is_empty() {
                        roots += 1;
                    }
                    names.push(name.clone());
                    if !self_closing {
                        stack.push(name);
                    }
                }
                i = end + 1;
            }
            b'&' => {
                if !entity_ok(&doc[i..]) {
                    return Err(format!("bad entity at byte {i}"));
                }
                i += 1;
            }
            c => {
                if stack.is_empty() && !c.is_ascii_whitespace() {
                    return Err(format!("text outside the root at byte {i}"));
                }
                i += 1;
            }
        }
    }
    if !stack.is_empty() {
        return Err(format!("unclosed <{}>", stack.join("> <")));
    }
    if roots != 1 {
        return Err(format!("{roots} root elements"));
    }
    Ok(names)
}
