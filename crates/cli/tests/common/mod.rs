//! Shared by the CLI tests: run the built binary.

use std::process::Command;

/// Runs `granhydro ARGS`; returns (exit code, stdout, stderr).
pub fn granhydro(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_granhydro"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// Runs `granhydro ARGS`, asserts success and parses stdout as one JSON value.
#[allow(dead_code)]
pub fn granhydro_json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = granhydro(args);
    assert_eq!(code, 0, "granhydro {args:?} failed: {err}");
    serde_json::from_str(out.trim()).unwrap_or_else(|e| panic!("not JSON ({e}): {out}"))
}

/// A path in a per-process temporary directory.
#[allow(dead_code)]
pub fn temp_path(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("granhydro-cli-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The opening tags of the SVG groups (`<g ...>`) whose class list holds `class`.
#[allow(dead_code)]
pub fn svg_groups<'a>(svg: &'a str, class: &str) -> Vec<&'a str> {
    svg.match_indices("<g ")
        .filter_map(|(i, _)| {
            let tag = &svg[i..i + svg[i..].find('>')? + 1];
            svg_attr(tag, "class")?
                .split(' ')
                .any(|c| c == class)
                .then_some(tag)
        })
        .collect()
}

/// The value of attribute `name` in an SVG tag.
#[allow(dead_code)]
pub fn svg_attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(&tag[start..start + len])
}

/// The SVG elements inside the first group whose opening tag is `tag`.
#[allow(dead_code)]
pub fn svg_group_body<'a>(svg: &'a str, tag: &str) -> &'a str {
    let start = svg.find(tag).map_or(svg.len(), |i| i + tag.len());
    let end = svg[start..].find("</g>").map_or(svg.len(), |e| start + e);
    &svg[start..end]
}

/// Asserts that an SVG document holds no non-finite number.
#[allow(dead_code)]
pub fn assert_finite_svg(svg: &str) {
    assert!(svg.starts_with("<svg"), "not an SVG document");
    for bad in ["NaN", "inf"] {
        assert!(!svg.contains(bad), "the SVG holds {bad}");
    }
}
