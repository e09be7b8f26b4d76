//! Contracts of the SVG chart writer (see the parent module).

use super::*;

/// A strict little XML well-formedness check: one root element, every tag closed
/// in order, attribute values quoted, no raw `<` or `&` outside markup except
/// known entities. Returns the element names in document order.
fn check_xml(doc: &str) -> std::result::Result<Vec<String>, String> {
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

/// Contract: a chart with every series kind, a NaN gap, and text needing escapes
/// (`<`, `&`, quotes) is well-formed XML with an `svg` root; it holds one polyline
/// per NaN-separated piece, one marker per finite point, one rect per cell, a
/// legend entry per named series, and the checker rejects a broken document.
#[test]
fn svg_chart_is_well_formed() {
    let mut c = Chart::new("Boundary <v> & \"angle\"")
        .x_label("θ0 (deg)")
        .y_label("v (km/h)");
    c.cells(
        "derailed",
        "#f5b7b1",
        5.0,
        10.0,
        &[(0.0, 150.0), (5.0, 140.0), (10.0, 130.0)],
    );
    c.line(
        "critical speed",
        "#c0392b",
        &[(0.0, 145.0), (5.0, f64::NAN), (10.0, 125.0), (15.0, 120.0)],
    );
    c.dashed_line("", "gray", &[(0.0, 110.0), (15.0, 110.0)]);
    c.scatter(
        "climbing",
        "#2c3e50",
        Marker::Triangle,
        &[(0.0, 145.0), (10.0, 125.0), (f64::INFINITY, 1.0)],
    );
    c.scatter("jumping", "#27ae60", Marker::Cross, &[(15.0, 120.0)]);
    let svg = c.to_svg();
    let names = check_xml(&svg).unwrap_or_else(|e| panic!("not well-formed: {e}\n{svg}"));
    assert_eq!(names[0], "svg");
    assert!(svg.contains("Boundary &lt;v&gt; &amp; &quot;angle&quot;"));
    // Polylines: the NaN splits the solid line in two, plus the dashed one.
    assert_eq!(names.iter().filter(|n| *n == "polyline").count(), 3);
    // Triangles and the cross: 2 finite climbing points + 1 legend marker each.
    assert_eq!(svg.matches("<polygon").count(), 3);
    assert_eq!(svg.matches("<path").count(), 2);
    for entry in ["derailed", "critical speed", "climbing", "jumping"] {
        assert!(
            svg.contains(&format!(">{entry}</text>")),
            "legend lacks {entry}"
        );
    }
    assert!(check_xml("<svg><g></svg></g>").is_err());
    assert!(check_xml("<svg a=b></svg>").is_err());
    assert!(check_xml("<svg>&nbsp;</svg>").is_err());

    let dir = std::env::temp_dir().join(format!("derail-svg-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    c.write(dir.join("b.svg")).unwrap();
    assert_eq!(std::fs::read_to_string(dir.join("b.svg")).unwrap(), svg);
    assert!(!dir.join("b.svg.partial").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Contract: data map linearly onto the plot area: with fixed ranges x 0..10 and
/// y 0..100 on an 800 × 500 chart (margins left 72, right 24, top 40, bottom 56),
/// (0, 0) is drawn at pixel (72, 444) and (10, 100) at (776, 40).
#[test]
fn svg_maps_data_to_pixels() {
    let mut c = Chart::new("t").x_range(0.0, 10.0).y_range(0.0, 100.0);
    c.line("", "black", &[(0.0, 0.0), (10.0, 100.0)]);
    let svg = c.to_svg();
    assert!(svg.contains(r#"<polyline points="72,444 776,40""#), "{svg}");
}

/// Contract: ticks follow Heckbert's nice-number procedure (Graphics Gems 1990):
/// range = nice_ceil(hi − lo), step = nice_round(range / (n − 1)) with 1-2-5
/// mantissas; ticks are the step's multiples inside [lo, hi]. Worked by hand:
/// 0..45, n = 8 → range 50, 50/7 = 7.1 → step 10; 0..45, n = 10 → 50/9 = 5.6 →
/// step 5; 50..250, n = 6 → range 200, 40 → step 50; 0..1, n = 6 → 0.2 → step
/// 0.2 with clean decimals; −3..3, n = 7 → range 10, 1.67 → step 2. One change
/// (fewer than n/2 ticks → the next smaller step): 45..255, n = 6 → range 500,
/// 100 → ticks 100, 200 only → step 50.
#[test]
fn svg_nice_ticks() {
    assert_eq!(nice_ticks(0.0, 45.0, 8), vec![0.0, 10.0, 20.0, 30.0, 40.0]);
    assert_eq!(
        nice_ticks(0.0, 45.0, 10),
        (0..=9).map(|i| i as f64 * 5.0).collect::<Vec<_>>()
    );
    assert_eq!(
        nice_ticks(50.0, 250.0, 6),
        vec![50.0, 100.0, 150.0, 200.0, 250.0]
    );
    assert_eq!(nice_ticks(0.0, 1.0, 6), vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
    assert_eq!(nice_ticks(-3.0, 3.0, 7), vec![-2.0, 0.0, 2.0]);
    assert_eq!(
        nice_ticks(45.0, 255.0, 6),
        vec![50.0, 100.0, 150.0, 200.0, 250.0]
    );
    assert!(nice_ticks(1.0, 1.0, 5).is_empty());
}
