//! The library's module layers (issue 32): no import circle among sibling modules, and no
//! top-level module importing one of a higher layer.
//!
//! Every `src/**/*.rs` but `main.rs` (the binary, its own crate) is read as text: comments,
//! strings and character literals are dropped, and every path that starts with `crate::`,
//! `super::` or `self::` (in a `use` tree with its `{…}` groups expanded, or anywhere in the
//! code) is resolved to the deepest module it names. Inline `mod name { … }` blocks are modules
//! too (so `super::` inside `mod tests` is the file's module).
//!
//! `#[cfg(test)]` items (the attribute through the item's `;` or closing `}`) are skipped, of
//! necessity: the unit tests of `pareto` and `indicators` draw their points from the
//! optimiser's random stream (`crate::mopso::SwarmRng`), an upward import, and a circle with
//! `mopso`'s use of `pareto`, that only test builds have. The library's layers are those of the
//! code that ships.
//!
//! An import of `a::x::…` from `a::y::…` is the sibling edge `x → y` of the parent `a`, whatever
//! the depth below `x` and `y`; (a) every parent's sibling graph is acyclic. (b) The top-level
//! modules (the crate root's children) come in [`LAYERS`], lowest first: a module may import
//! its own layer's and lower layers' modules, never a higher one's. The checker's own test
//! feeds it a synthetic circle and a synthetic upward import.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The top-level modules, lowest layer first: a module may import its own layer's and the
/// ones before it, never a later one's. Derived from the code (`MODULE_LAYERS_PRINT=1` prints
/// the top-level imports): the shared leaves, the robot and its trajectories at the bottom, the
/// front's tools, the problems and their evaluators, the optimisers and the planner, the
/// scenario files, and the application (reports, checkpoints, command line) on top.
const LAYERS: &[&[&str]] = &[
    // shared leaves
    &["error", "f64_bits", "stats", "maxima"],
    // atomic files and staged output folders
    &["output_dir"],
    // the robot and its trajectories
    &["robot"],
    &["trajectory"],
    // the front's tools (`problem::zdt` and `dtlz` use `pareto` for their true fronts)
    &["indicators", "pareto"],
    // the optimisation problems and their evaluation
    &["problem"],
    &["eval"],
    // the optimisers and the planner over them
    &["mopso"],
    &["refine"],
    &["planner"],
    // what a run is read from and written to
    &["scenario", "front_file", "run_files", "checkpoint"],
    // the application
    &["report"],
    &["cli"],
];

/// One import: module `from` names module `to` (the deepest module of the path `text`) at
/// `file:line`.
#[derive(Clone, Debug)]
struct Import {
    from: Vec<String>,
    to: Vec<String>,
    text: String,
    file: String,
    line: usize,
}

impl Import {
    fn site(&self) -> String {
        format!("{}:{} `{}`", self.file, self.line, self.text)
    }
}

/// A token of the stripped source: an identifier or keyword, or one punctuation character
/// (`::` is one token), with its line.
#[derive(Clone, Debug, PartialEq)]
struct Token {
    text: String,
    line: usize,
}

/// The tokens of `src` without comments, strings and character literals.
fn tokens(src: &str) -> Vec<Token> {
    let c: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    let newlines = |s: &[char]| s.iter().filter(|&&ch| ch == '\n').count();
    while i < c.len() {
        let ch = c[i];
        let next = c.get(i + 1).copied();
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && next == Some('*') {
            let (start, mut depth) = (i, 0);
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            line += newlines(&c[start..i.min(c.len())]);
        } else if ch == '"' || ((ch == 'r' || ch == 'b') && starts_raw_or_byte_string(&c, i)) {
            let start = i;
            i = skip_string(&c, i);
            line += newlines(&c[start..i.min(c.len())]);
        } else if ch == '\'' {
            // a character literal ('x', '\n', '\u{..}') or a lifetime / label ('a)
            if next == Some('\\') {
                i += 3; // the quote, the backslash and the escaped character

                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
            }
        } else if ch.is_alphanumeric() || ch == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push(Token {
                text: c[start..i].iter().collect(),
                line,
            });
        } else if ch == ':' && next == Some(':') {
            out.push(Token {
                text: "::".into(),
                line,
            });
            i += 2;
        } else {
            out.push(Token {
                text: ch.to_string(),
                line,
            });
            i += 1;
        }
    }
    out
}

/// Whether `c[i..]` starts a raw or byte string (`r"`, `r#"`, `b"`, `br"`, `br#"`), not an
/// identifier such as `radius` or a byte literal `b'x'`.
fn starts_raw_or_byte_string(c: &[char], i: usize) -> bool {
    if i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_') {
        return false;
    }
    let mut j = i;
    if c[j] == 'b' {
        j += 1;
    }
    if c.get(j) == Some(&'r') {
        j += 1;
        while c.get(j) == Some(&'#') {
            j += 1;
        }
    }
    j > i && c.get(j) == Some(&'"')
}

/// The index after the string literal that starts at `i` (plain, byte or raw).
fn skip_string(c: &[char], mut i: usize) -> usize {
    if c[i] == 'b' {
        i += 1;
    }
    if c[i] == 'r' {
        i += 1;
        let mut hashes = 0;
        while c[i] == '#' {
            hashes += 1;
            i += 1;
        }
        i += 1; // the opening quote
        while i < c.len() {
            if c[i] == '"' && (1..=hashes).all(|k| c.get(i + k) == Some(&'#')) {
                return i + 1 + hashes;
            }
            i += 1;
        }
        return i;
    }
    i += 1; // the opening quote
    while i < c.len() {
        match c[i] {
            '\\' => i += 2,
            '"' => return i + 1,
            _ => i += 1,
        }
    }
    i
}

/// The module path of a file under `src/` (`robot/ik/mod.rs` → `robot::ik`, `lib.rs` → ``).
fn module_of(rel: &str) -> Vec<String> {
    let rel = rel.strip_suffix(".rs").unwrap_or(rel);
    let mut segs: Vec<String> = rel.split('/').map(str::to_string).collect();
    if matches!(segs.last().map(String::as_str), Some("mod" | "lib")) {
        segs.pop();
    }
    segs
}

/// Parses the path tree at `t[i..]` (segments joined by `::`, possibly ending in a `{…}`
/// group or `*`) and pushes every full path of it onto `out`, each prefixed by `prefix`.
/// Returns the index after the tree.
fn path_tree(
    t: &[Token],
    mut i: usize,
    prefix: &[String],
    out: &mut Vec<(Vec<String>, usize)>,
) -> usize {
    let mut path = prefix.to_vec();
    let line = t[i].line;
    loop {
        match t.get(i).map(|x| x.text.as_str()) {
            Some("{") => {
                i += 1;
                while i < t.len() && t[i].text != "}" {
                    if t[i].text == "," {
                        i += 1;
                        continue;
                    }
                    i = path_tree(t, i, &path, out);
                }
                return i + 1;
            }
            Some("*") => {
                out.push((path, line));
                return i + 1;
            }
            Some(s) if is_ident(s) => {
                if s != "self" || path.is_empty() {
                    path.push(s.to_string());
                }
                i += 1;
                if t.get(i).map(|x| x.text.as_str()) == Some("::") {
                    i += 1;
                } else {
                    out.push((path, line));
                    return i;
                }
            }
            _ => {
                out.push((path, line));
                return i;
            }
        }
    }
}

fn is_ident(s: &str) -> bool {
    s.chars()
        .next()
        .is_some_and(|c| c.is_alphabetic() || c == '_')
}

/// `rel`'s (a path under `src/`) imports of other modules, resolved against `modules` (every
/// module of the crate); inline modules found in the file are added to `modules` first.
fn imports_of(rel: &str, src: &str, modules: &mut BTreeSet<Vec<String>>) -> Vec<Import> {
    let file_module = module_of(rel);
    let t = tokens(src);
    // The module of each token: the file's, or an inline `mod name { … }` inside it.
    let mut scope: Vec<Vec<String>> = Vec::with_capacity(t.len());
    let mut stack: Vec<(usize, Vec<String>)> = Vec::new(); // (brace depth at open, module)
    let mut depth = 0usize;
    let mut current = file_module.clone();
    for (k, tok) in t.iter().enumerate() {
        scope.push(current.clone());
        match tok.text.as_str() {
            "{" => {
                depth += 1;
                if k >= 2 && t[k - 2].text == "mod" && is_ident(&t[k - 1].text) {
                    stack.push((depth, current.clone()));
                    current.push(t[k - 1].text.clone());
                    modules.insert(current.clone());
                }
            }
            "}" => {
                if stack.last().is_some_and(|(d, _)| *d == depth) {
                    current = stack.pop().unwrap().1;
                }
                depth = depth.saturating_sub(1);
            }
            _ => {}
        }
    }
    let test_only = cfg_test_mask(&t);
    let mut paths: Vec<(Vec<String>, Vec<String>, usize)> = Vec::new(); // (from, absolute, line)
    let mut k = 0;
    while k < t.len() {
        let s = t[k].text.as_str();
        let starts = !test_only[k]
            && matches!(s, "crate" | "super" | "self")
            && t.get(k + 1).is_some_and(|x| x.text == "::")
            && (k == 0 || t[k - 1].text != "::");
        if !starts {
            k += 1;
            continue;
        }
        let from = scope[k].clone();
        let mut found = Vec::new();
        let end = path_tree(&t, k, &[], &mut found);
        for (p, line) in found {
            if let Some(abs) = absolute(&from, &p) {
                paths.push((from.clone(), abs, line));
            }
        }
        k = end.max(k + 1);
    }
    paths
        .into_iter()
        .map(|(from, abs, line)| {
            let to = (0..=abs.len())
                .rev()
                .map(|n| abs[..n].to_vec())
                .find(|m| modules.contains(m))
                .unwrap_or_default();
            Import {
                from,
                to,
                text: abs.join("::"),
                file: format!("src/{rel}"),
                line,
            }
        })
        .collect()
}

/// Which tokens belong to a `#[cfg(test)]` item (the attribute through the item's `;` or its
/// closing `}`).
fn cfg_test_mask(t: &[Token]) -> Vec<bool> {
    let mut mask = vec![false; t.len()];
    let texts: Vec<&str> = t.iter().map(|x| x.text.as_str()).collect();
    let attribute = ["#", "[", "cfg", "(", "test", ")", "]"];
    let mut k = 0;
    while k + attribute.len() <= t.len() {
        if texts[k..k + attribute.len()] != attribute {
            k += 1;
            continue;
        }
        let mut j = k + attribute.len();
        let mut nesting = 0usize; // ( and [ (attributes, types, arguments)
        while j < t.len() {
            match texts[j] {
                "(" | "[" => nesting += 1,
                ")" | "]" => nesting = nesting.saturating_sub(1),
                ";" if nesting == 0 => break,
                "{" if nesting == 0 => {
                    let mut depth = 0usize;
                    while j < t.len() {
                        match texts[j] {
                            "{" => depth += 1,
                            "}" => {
                                depth -= 1;
                                if depth == 0 {
                                    break;
                                }
                            }
                            _ => {}
                        }
                        j += 1;
                    }
                    break;
                }
                _ => {}
            }
            j += 1;
        }
        let end = j.min(t.len() - 1);
        mask[k..=end].iter_mut().for_each(|m| *m = true);
        k = end + 1;
    }
    mask
}

/// The absolute path (from the crate root) of `path` written in module `from`; `None` for a
/// `super` above the root.
fn absolute(from: &[String], path: &[String]) -> Option<Vec<String>> {
    let mut base = from.to_vec();
    let mut rest = path;
    match rest.first().map(String::as_str) {
        Some("crate") => {
            base.clear();
            rest = &rest[1..];
        }
        Some("self") => rest = &rest[1..],
        _ => {}
    }
    while rest.first().map(String::as_str) == Some("super") {
        base.pop()?;
        rest = &rest[1..];
    }
    base.extend(rest.iter().cloned());
    Some(base)
}

/// The sibling edge of an import: the children of the deepest common ancestor on the importing
/// and the imported side, `None` when one module contains the other.
fn sibling_edge(i: &Import) -> Option<(Vec<String>, String, String)> {
    let common = i.from.iter().zip(&i.to).take_while(|(a, b)| a == b).count();
    if common == i.from.len() || common == i.to.len() {
        return None;
    }
    Some((
        i.from[..common].to_vec(),
        i.from[common].clone(),
        i.to[common].clone(),
    ))
}

/// Every circle among siblings: one line per circle, naming the parent, the modules and an
/// import site of each edge.
fn sibling_cycles(imports: &[Import]) -> Vec<String> {
    // parent -> from -> to -> first import
    let mut graphs: BTreeMap<Vec<String>, BTreeMap<String, BTreeMap<String, &Import>>> =
        BTreeMap::new();
    for i in imports {
        if let Some((parent, a, b)) = sibling_edge(i) {
            graphs
                .entry(parent)
                .or_default()
                .entry(a)
                .or_default()
                .entry(b)
                .or_insert(i);
        }
    }
    let mut out = Vec::new();
    for (parent, g) in &graphs {
        let mut reported: BTreeSet<String> = BTreeSet::new();
        for start in g.keys() {
            if reported.contains(start) {
                continue;
            }
            if let Some(cycle) = cycle_through(g, start) {
                let parent_name = if parent.is_empty() {
                    "crate".to_string()
                } else {
                    format!("crate::{}", parent.join("::"))
                };
                let mut steps = Vec::new();
                for w in cycle.windows(2) {
                    steps.push(format!("{} -> {} ({})", w[0], w[1], g[&w[0]][&w[1]].site()));
                }
                out.push(format!(
                    "import circle among the children of {parent_name}: {}",
                    steps.join(", ")
                ));
                reported.extend(cycle);
            }
        }
    }
    out
}

/// A path `start -> … -> start` in `g`, if there is one (breadth first: a shortest one).
fn cycle_through(
    g: &BTreeMap<String, BTreeMap<String, &Import>>,
    start: &str,
) -> Option<Vec<String>> {
    let mut previous: BTreeMap<String, String> = BTreeMap::new();
    let mut queue = std::collections::VecDeque::from([start.to_string()]);
    while let Some(u) = queue.pop_front() {
        for v in g.get(&u).into_iter().flat_map(|e| e.keys()) {
            if v == start {
                // start -> … -> u by the predecessors, then back to start
                let mut path = vec![u.clone()];
                while path.last().unwrap() != start {
                    path.push(previous[path.last().unwrap()].clone());
                }
                path.reverse();
                path.push(start.to_string());
                return Some(path);
            }
            if !previous.contains_key(v) {
                previous.insert(v.clone(), u.clone());
                queue.push_back(v.clone());
            }
        }
    }
    None
}

/// Every import of a top-level module from a higher layer's (or one of a module that `layers`
/// does not list), one line each.
fn upward_imports(imports: &[Import], layers: &[&[&str]]) -> Vec<String> {
    let layer_of = |m: &str| layers.iter().position(|l| l.contains(&m));
    let mut out = Vec::new();
    let mut seen = BTreeSet::new();
    for i in imports {
        let (Some(a), Some(b)) = (i.from.first(), i.to.first()) else {
            continue; // the crate root, or a path into it
        };
        if a == b || !seen.insert((a.clone(), b.clone())) {
            continue;
        }
        match (layer_of(a), layer_of(b)) {
            (Some(la), Some(lb)) if la >= lb => {}
            (Some(la), Some(lb)) => out.push(format!(
                "upward import: {a} (layer {la}) imports {b} (layer {lb}) at {}",
                i.site()
            )),
            _ => out.push(format!(
                "{} is in no layer of LAYERS (import {a} -> {b} at {})",
                if layer_of(a).is_none() { a } else { b },
                i.site()
            )),
        }
    }
    out
}

/// The imports of a crate given as `(path under src/, text)` pairs.
fn crate_imports(files: &[(String, String)]) -> Vec<Import> {
    let mut modules: BTreeSet<Vec<String>> = files.iter().map(|(rel, _)| module_of(rel)).collect();
    // inline modules first, so that a path into one resolves to it from any file
    for (rel, src) in files {
        imports_of(rel, src, &mut modules);
    }
    files
        .iter()
        .flat_map(|(rel, src)| imports_of(rel, src, &mut modules))
        .collect()
}

fn source_files(dir: &Path, root: &Path, out: &mut Vec<(String, String)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            source_files(&p, root, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            let rel = p
                .strip_prefix(root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            if rel != "main.rs" {
                out.push((rel, std::fs::read_to_string(&p).unwrap()));
            }
        }
    }
}

#[test]
fn modules_keep_their_layers() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    source_files(&root, &root, &mut files);
    assert!(files.len() > 50, "read {} files under src/", files.len());
    let imports = crate_imports(&files);
    // the checker sees the imports it must (a cheap guard against a parser that sees nothing)
    assert!(
        imports
            .iter()
            .any(|i| i.from == ["trajectory", "bspline"] && i.to == ["trajectory", "fit"]),
        "bspline's import of fit not found"
    );
    let tops: BTreeSet<String> = files
        .iter()
        .filter_map(|(rel, _)| module_of(rel).first().cloned())
        .collect();
    let listed: BTreeSet<String> = LAYERS
        .iter()
        .flat_map(|l| l.iter().map(|m| m.to_string()))
        .collect();
    assert_eq!(tops, listed, "LAYERS lists exactly the top-level modules");
    if std::env::var_os("MODULE_LAYERS_PRINT").is_some() {
        let edges: BTreeSet<(String, String)> = imports
            .iter()
            .filter(|i| !i.from.is_empty() && !i.to.is_empty() && i.from[0] != i.to[0])
            .map(|i| (i.from[0].clone(), i.to[0].clone()))
            .collect();
        for (a, b) in edges {
            println!("{a} -> {b}");
        }
    }
    let mut problems = sibling_cycles(&imports);
    problems.extend(upward_imports(&imports, LAYERS));
    assert!(
        problems.is_empty(),
        "module layers broken:\n{}",
        problems.join("\n")
    );
}

#[test]
fn the_checker_reports_a_circle_and_an_upward_import() {
    let file = |rel: &str, src: &str| (rel.to_string(), src.to_string());
    let files = vec![
        file("lib.rs", "pub mod low;\npub mod high;\n"),
        file("low/mod.rs", "mod a;\nmod b;\nmod c;\n"),
        // a -> b by `super::` in a `use` group, b -> c by a plain `crate::` path in code
        file("low/a.rs", "use super::{b::{self, Thing}, a_helper};\n"),
        file(
            "low/b.rs",
            "// crate::low::a in a comment is no import\nfn f() { let _ = \"crate::high\"; crate::low::c::g(); }\n",
        ),
        // c -> a from an inline module: `super::super` is `low`; the `#[cfg(test)]` items
        // (c -> d, c -> high) are skipped
        file(
            "low/c.rs",
            "pub fn g() {}\n#[cfg(test)]\nuse crate::low::d;\nmod inner {\n    use super::super::a::*;\n}\n#[cfg(test)]\nmod tests {\n    use crate::high::H;\n}\n",
        ),
        // the upward import
        file("high.rs", "use crate::low::a;\n"),
        file("low/d.rs", "use crate::high::H;\n"),
    ];
    let imports = crate_imports(&files);
    assert!(
        !imports
            .iter()
            .any(|i| i.file == "src/low/c.rs" && (i.to == ["low", "d"] || i.to == ["high"])),
        "#[cfg(test)] items are skipped: {imports:?}"
    );
    // the circle a -> b -> c -> a inside `low`, and high <-> low at the top (the upward import)
    let cycles = sibling_cycles(&imports);
    assert_eq!(cycles.len(), 2, "{cycles:?}");
    assert_eq!(
        cycles[0],
        "import circle among the children of crate: high -> low (src/high.rs:1 `low::a`), \
         low -> high (src/low/d.rs:1 `high::H`)"
    );
    assert_eq!(
        cycles[1],
        "import circle among the children of crate::low: a -> b (src/low/a.rs:1 `low::b`), \
         b -> c (src/low/b.rs:2 `low::c::g`), c -> a (src/low/c.rs:5 `low::a`)"
    );
    let layers: &[&[&str]] = &[&["low"], &["high"]];
    let up = upward_imports(&imports, layers);
    assert_eq!(
        up,
        ["upward import: low (layer 0) imports high (layer 1) at src/low/d.rs:1 `high::H`"],
        "{up:?}"
    );
    // with the layers the other way round only high -> low is upward
    let up = upward_imports(&imports, &[&["high"], &["low"]]);
    assert_eq!(up.len(), 1, "{up:?}");
    assert!(
        up[0].contains("high (layer 0) imports low (layer 1)"),
        "{up:?}"
    );
    // an acyclic crate with the layers right is clean
    let clean = crate_imports(
        &files[..2]
            .iter()
            .cloned()
            .chain([file("high.rs", "use crate::low::X;\n")])
            .collect::<Vec<_>>(),
    );
    assert!(sibling_cycles(&clean).is_empty());
    assert!(upward_imports(&clean, layers).is_empty());
}
