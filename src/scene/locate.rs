//! A forgiving outline of a RON text, used to turn dotted field paths into
//! line:column positions and back.
//!
//! The tokenizer knows just enough RON to follow nesting: identifiers, `(`, `[`,
//! `{`, `,`, `:`, literals, `//` and nested `/* */` comments, strings and raw
//! strings. It never fails: on text it cannot follow, the items still open are
//! treated as extending to the end, so a position inside them still finds a path.

/// A 1-based line and column (columns counted in characters, as ron does).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Pos {
    /// Line, from 1.
    pub line: usize,
    /// Column in characters, from 1.
    pub col: usize,
}

impl Pos {
    const END: Pos = Pos {
        line: usize::MAX,
        col: usize::MAX,
    };
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Punct(char),
    Literal,
}

fn tokenize(src: &str) -> Vec<(Tok, Pos, Pos)> {
    let chars: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line, mut col) = (0usize, 1usize, 1usize);
    // Advances over `n` characters, tracking line and column.
    let adv = |i: &mut usize, line: &mut usize, col: &mut usize, n: usize| {
        for _ in 0..n {
            if *i < chars.len() {
                if chars[*i] == '\n' {
                    *line += 1;
                    *col = 1;
                } else {
                    *col += 1;
                }
                *i += 1;
            }
        }
    };
    while i < chars.len() {
        let c = chars[i];
        let pos = Pos { line, col };
        let next = chars.get(i + 1).copied();
        if c.is_whitespace() {
            adv(&mut i, &mut line, &mut col, 1);
        } else if c == '/' && next == Some('/') {
            while i < chars.len() && chars[i] != '\n' {
                adv(&mut i, &mut line, &mut col, 1);
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0usize;
            while i < chars.len() {
                if chars[i] == '/' && chars.get(i + 1) == Some(&'*') {
                    depth += 1;
                    adv(&mut i, &mut line, &mut col, 2);
                } else if chars[i] == '*' && chars.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    adv(&mut i, &mut line, &mut col, 2);
                    if depth == 0 {
                        break;
                    }
                } else {
                    adv(&mut i, &mut line, &mut col, 1);
                }
            }
        } else if c == '"' || c == '\'' {
            adv(&mut i, &mut line, &mut col, 1);
            while i < chars.len() && chars[i] != c {
                let n = if chars[i] == '\\' { 2 } else { 1 };
                adv(&mut i, &mut line, &mut col, n);
            }
            adv(&mut i, &mut line, &mut col, 1);
            out.push((
                Tok::Literal,
                pos,
                Pos {
                    line,
                    col: col.saturating_sub(1).max(1),
                },
            ));
        } else if (c == 'r' || c == 'b') && matches!(next, Some('#') | Some('"')) && {
            // Raw string r"..." / r#"..."# (and byte variants br"...").
            let mut j = i + 1;
            while chars.get(j) == Some(&'#') {
                j += 1;
            }
            chars.get(j) == Some(&'"') && (c == 'r' || chars.get(i + 1) == Some(&'"'))
        } {
            if c == 'b' && next == Some('"') {
                // b"..." byte string: same as a string.
                adv(&mut i, &mut line, &mut col, 1);
                continue;
            }
            adv(&mut i, &mut line, &mut col, 1);
            let mut hashes = 0;
            while i < chars.len() && chars[i] == '#' {
                hashes += 1;
                adv(&mut i, &mut line, &mut col, 1);
            }
            adv(&mut i, &mut line, &mut col, 1);
            loop {
                if i >= chars.len() {
                    break;
                }
                if chars[i] == '"' && (1..=hashes).all(|h| chars.get(i + h) == Some(&'#')) {
                    adv(&mut i, &mut line, &mut col, 1 + hashes);
                    break;
                }
                adv(&mut i, &mut line, &mut col, 1);
            }
            out.push((
                Tok::Literal,
                pos,
                Pos {
                    line,
                    col: col.saturating_sub(1).max(1),
                },
            ));
        } else if c.is_alphabetic() || c == '_' {
            let mut s = String::new();
            if c == 'r' && next == Some('#') {
                adv(&mut i, &mut line, &mut col, 2);
            }
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                s.push(chars[i]);
                adv(&mut i, &mut line, &mut col, 1);
            }
            if s == "inf" || s == "NaN" {
                out.push((
                    Tok::Literal,
                    pos,
                    Pos {
                        line,
                        col: col.saturating_sub(1).max(1),
                    },
                ));
            } else {
                out.push((
                    Tok::Ident(s),
                    pos,
                    Pos {
                        line,
                        col: col.saturating_sub(1).max(1),
                    },
                ));
            }
        } else if c.is_ascii_digit() || c == '.' {
            while i < chars.len()
                && (chars[i].is_alphanumeric()
                    || chars[i] == '.'
                    || chars[i] == '_'
                    || ((chars[i] == '-' || chars[i] == '+') && matches!(chars[i - 1], 'e' | 'E')))
            {
                adv(&mut i, &mut line, &mut col, 1);
            }
            out.push((
                Tok::Literal,
                pos,
                Pos {
                    line,
                    col: col.saturating_sub(1).max(1),
                },
            ));
        } else {
            adv(&mut i, &mut line, &mut col, 1);
            out.push((
                Tok::Punct(c),
                pos,
                Pos {
                    line,
                    col: col.saturating_sub(1).max(1),
                },
            ));
        }
    }
    out
}

#[derive(Clone, Debug)]
enum Kind {
    /// `Name(field: value, ...)` or `(field: value, ...)`.
    Fields(Vec<Field>),
    /// `Name(a, b)`, `(a, b)` or `[a, b]`.
    Elems(Vec<Item>),
    /// Anything without addressable parts.
    Scalar,
}

#[derive(Clone, Debug)]
struct Field {
    name: String,
    name_pos: Pos,
    value: Item,
}

#[derive(Clone, Debug)]
struct Item {
    /// The identifier before `(` (struct or enum variant name, `Some`), if any.
    tag: Option<String>,
    start: Pos,
    end: Pos,
    kind: Kind,
}

struct Parser {
    toks: Vec<(Tok, Pos, Pos)>,
    i: usize,
    failed: bool,
    depth: usize,
}

/// Deeper nesting than this is not followed (ron refuses it anyway).
const MAX_DEPTH: usize = 200;

impl Parser {
    fn peek(&self, k: usize) -> Option<&Tok> {
        self.toks.get(self.i + k).map(|t| &t.0)
    }

    fn pos(&self) -> Pos {
        self.toks.get(self.i).map_or(Pos::END, |t| t.1)
    }

    fn is_punct(&self, k: usize, c: char) -> bool {
        self.peek(k) == Some(&Tok::Punct(c))
    }

    /// The position of the last character of the previous token.
    fn prev_pos(&self) -> Pos {
        if self.i == 0 {
            Pos { line: 1, col: 1 }
        } else {
            self.toks[self.i - 1].2
        }
    }

    fn value(&mut self) -> Item {
        self.depth += 1;
        let item = self.value_inner();
        self.depth -= 1;
        item
    }

    fn value_inner(&mut self) -> Item {
        let start = self.pos();
        if self.depth > MAX_DEPTH {
            self.failed = true;
            return Item {
                tag: None,
                start,
                end: Pos::END,
                kind: Kind::Scalar,
            };
        }
        let scalar = |end: Pos| Item {
            tag: None,
            start,
            end,
            kind: Kind::Scalar,
        };
        let tok_end = self.toks.get(self.i).map_or(Pos::END, |t| t.2);
        match self.peek(0).cloned() {
            Some(Tok::Ident(name)) => {
                self.i += 1;
                if self.is_punct(0, '(') {
                    let mut item = self.paren();
                    item.tag = Some(name);
                    item.start = start;
                    item
                } else {
                    scalar(tok_end)
                }
            }
            Some(Tok::Punct('(')) => self.paren(),
            Some(Tok::Punct('[')) => self.list('[', ']'),
            Some(Tok::Punct('{')) => {
                let mut item = self.list('{', '}');
                item.kind = Kind::Scalar;
                item
            }
            Some(Tok::Punct('-')) | Some(Tok::Punct('+')) => {
                self.i += 1;
                let mut item = self.value();
                item.start = start;
                item
            }
            Some(Tok::Literal) => {
                self.i += 1;
                scalar(tok_end)
            }
            _ => {
                self.failed = true;
                scalar(start)
            }
        }
    }

    /// `(` already peeked: fields or elements up to `)`.
    fn paren(&mut self) -> Item {
        let start = self.pos();
        self.i += 1;
        let named = matches!(self.peek(0), Some(Tok::Ident(_))) && self.is_punct(1, ':');
        let mut fields = Vec::new();
        let mut elems = Vec::new();
        loop {
            if self.failed {
                break;
            }
            if self.is_punct(0, ')') {
                self.i += 1;
                break;
            }
            if named {
                let (name, name_pos) = match self.peek(0).cloned() {
                    Some(Tok::Ident(n)) if self.is_punct(1, ':') => (n, self.pos()),
                    _ => {
                        self.failed = true;
                        break;
                    }
                };
                self.i += 2;
                let value = self.value();
                fields.push(Field {
                    name,
                    name_pos,
                    value,
                });
            } else {
                elems.push(self.value());
            }
            if self.failed {
                break;
            }
            if self.is_punct(0, ',') {
                self.i += 1;
            } else if !self.is_punct(0, ')') {
                self.failed = true;
            }
        }
        let end = if self.failed {
            Pos::END
        } else {
            self.prev_pos()
        };
        Item {
            tag: None,
            start,
            end,
            kind: if named {
                Kind::Fields(fields)
            } else {
                Kind::Elems(elems)
            },
        }
    }

    /// `open` already peeked: comma separated values (maps: `k: v`) up to `close`.
    fn list(&mut self, open: char, close: char) -> Item {
        let start = self.pos();
        debug_assert!(self.is_punct(0, open));
        self.i += 1;
        let mut elems = Vec::new();
        loop {
            if self.failed {
                break;
            }
            if self.is_punct(0, close) {
                self.i += 1;
                break;
            }
            let v = self.value();
            if self.failed {
                elems.push(v);
                break;
            }
            if self.is_punct(0, ':') {
                self.i += 1;
                let v = self.value();
                elems.push(v);
            } else {
                elems.push(v);
            }
            if self.failed {
                break;
            }
            if self.is_punct(0, ',') {
                self.i += 1;
            } else if !self.is_punct(0, close) {
                self.failed = true;
            }
        }
        let end = if self.failed {
            Pos::END
        } else {
            self.prev_pos()
        };
        Item {
            tag: None,
            start,
            end,
            kind: Kind::Elems(elems),
        }
    }
}

/// The position of the first character at or after `pos` that is not whitespace
/// or inside a comment (ron reports some errors before the whitespace that
/// precedes the offending token).
pub fn skip_blank(src: &str, pos: Pos) -> Pos {
    let chars: Vec<char> = src.chars().collect();
    // Find the index of pos.
    let (mut i, mut line, mut col) = (0usize, 1usize, 1usize);
    while i < chars.len() && (line, col) < (pos.line, pos.col) {
        if chars[i] == '\n' {
            line += 1;
            col = 1;
        } else {
            col += 1;
        }
        i += 1;
    }
    let start = Pos { line, col };
    loop {
        let c = chars.get(i).copied();
        let next = chars.get(i + 1).copied();
        let skip = match (c, next) {
            (Some(c), _) if c.is_whitespace() => 1,
            (Some('/'), Some('/')) => chars[i..]
                .iter()
                .position(|&c| c == '\n')
                .unwrap_or(chars.len() - i),
            (Some('/'), Some('*')) => match chars[i + 2..].windows(2).position(|w| w == ['*', '/'])
            {
                Some(k) => k + 4,
                None => return start,
            },
            _ => break,
        };
        for _ in 0..skip {
            if chars[i] == '\n' {
                line += 1;
                col = 1;
            } else {
                col += 1;
            }
            i += 1;
        }
    }
    if i >= chars.len() {
        start
    } else {
        Pos { line, col }
    }
}

/// One step of a dotted path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PathStep {
    /// `.name`
    Field(String),
    /// `[index]`
    Index(usize),
}

/// Splits `a.b[2].c` into steps; `None` if the syntax is wrong.
pub fn split_path(path: &str) -> Option<Vec<PathStep>> {
    let mut steps = Vec::new();
    if path.is_empty() {
        return Some(steps);
    }
    for part in path.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(k) => (&part[..k], &part[k..]),
            None => (part, ""),
        };
        if name.is_empty() {
            return None;
        }
        steps.push(PathStep::Field(name.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']')?;
            let idx: usize = rest.get(1..close)?.trim().parse().ok()?;
            steps.push(PathStep::Index(idx));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return None;
            }
        }
    }
    Some(steps)
}

/// The outline of a RON text: which dotted path sits at which position.
pub struct SourceMap {
    root: Option<Item>,
}

impl SourceMap {
    /// Outlines `src`. Never fails; unreadable parts are simply not addressable.
    pub fn parse(src: &str) -> Self {
        let toks = tokenize(src);
        let mut p = Parser {
            toks,
            i: 0,
            failed: false,
            depth: 0,
        };
        // Skip `#![enable(...)]` attributes.
        while p.is_punct(0, '#') {
            p.i += 1;
            if p.is_punct(0, '!') {
                p.i += 1;
            }
            if p.is_punct(0, '[') {
                let _ = p.list('[', ']');
            }
            if p.failed {
                return Self { root: None };
            }
        }
        if p.peek(0).is_none() {
            return Self { root: None };
        }
        let root = p.value();
        Self { root: Some(root) }
    }

    /// Position of the field or element named by `path` (the field name for a
    /// field, the value for a list element). When the path is not written out in
    /// full, the position of the deepest enclosing item that is; `None` only when
    /// the text has no readable root.
    pub fn locate(&self, path: &str) -> Option<Pos> {
        let root = self.root.as_ref()?;
        let steps = split_path(path).unwrap_or_default();
        let mut item = root;
        let mut pos = root.start;
        'steps: for step in &steps {
            loop {
                match (&item.kind, step) {
                    // A variant or struct name written out in the path.
                    (_, PathStep::Field(name)) if item.tag.as_deref() == Some(name.as_str()) => {
                        continue 'steps;
                    }
                    (Kind::Fields(fields), PathStep::Field(name)) => {
                        match fields.iter().find(|f| &f.name == name) {
                            Some(f) => {
                                pos = f.name_pos;
                                item = &f.value;
                                continue 'steps;
                            }
                            None => break 'steps,
                        }
                    }
                    (Kind::Elems(elems), PathStep::Index(k)) => match elems.get(*k) {
                        Some(e) => {
                            pos = e.start;
                            item = e;
                            continue 'steps;
                        }
                        None => break 'steps,
                    },
                    // `Some(x)`, a newtype: look through the wrapper.
                    (Kind::Elems(elems), PathStep::Field(_)) if elems.len() == 1 => {
                        item = &elems[0];
                    }
                    _ => break 'steps,
                }
            }
        }
        Some(pos)
    }

    /// The dotted path of the deepest item containing `pos` (by a field name or
    /// an element index); empty if none.
    pub fn path_at(&self, pos: Pos) -> String {
        let Some(root) = &self.root else {
            return String::new();
        };
        let mut path = String::new();
        let mut item = root;
        // Within an item that contains `pos`, descend into the part containing it
        // (for a field: from its name to the end of its value).
        let inside = |it: &Item| it.start <= pos && pos <= it.end;
        loop {
            match &item.kind {
                Kind::Fields(fields) => match fields.iter().rev().find(|f| f.name_pos <= pos) {
                    Some(f) if f.value.start > pos || inside(&f.value) => {
                        if !path.is_empty() {
                            path.push('.');
                        }
                        path.push_str(&f.name);
                        item = &f.value;
                    }
                    _ => break,
                },
                Kind::Elems(elems) => {
                    if elems.len() == 1 && item.tag.is_some() {
                        // Some(x) / newtype: transparent.
                        if elems[0].start <= pos && inside(&elems[0]) {
                            item = &elems[0];
                            continue;
                        }
                        break;
                    }
                    match elems.iter().enumerate().rev().find(|(_, e)| e.start <= pos) {
                        Some((k, e)) if inside(e) => {
                            path.push_str(&format!("[{k}]"));
                            item = e;
                        }
                        _ => break,
                    }
                }
                Kind::Scalar => break,
            }
        }
        path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRC: &str = "// comment (with parens\n(\n  version: 1,\n  params: (mu: 0.1, k: -1.0),\n  tension: Polar(gamma0: 1.0, a: 0.1),\n  walls: Some((d: 0.7)),\n  name: \"a(b\",\n  geometry: Explicit(\n    nodes: [(0, 0.0, 0.0), (1, 1.0, 0.0)],\n    cells: [(id: 0, nodes: [0, 1, 2])],\n  ),\n)\n";

    #[test]
    fn locates_paths() {
        let m = SourceMap::parse(SRC);
        let p = |s: &str| m.locate(s).map(|p| (p.line, p.col));
        assert_eq!(p("version"), Some((3, 3)));
        assert_eq!(p("params.k"), Some((4, 21)));
        assert_eq!(p("tension.a"), Some((5, 31)));
        assert_eq!(p("tension.Polar.a"), Some((5, 31)));
        assert_eq!(p("walls.d"), Some((6, 16)));
        assert_eq!(p("geometry.cells[0].nodes[2]"), Some((10, 35)));
        assert_eq!(p("geometry.nodes[1]"), Some((9, 28)));
        // Not written: falls back to the enclosing item.
        assert_eq!(p("params.kappa"), Some((4, 3)));
        assert_eq!(p("remesh.l_long"), Some((2, 1)));
    }

    #[test]
    fn paths_at_positions() {
        let m = SourceMap::parse(SRC);
        assert_eq!(m.path_at(Pos { line: 4, col: 24 }), "params.k");
        assert_eq!(
            m.path_at(Pos { line: 10, col: 21 }),
            "geometry.cells[0].nodes"
        );
        assert_eq!(
            m.path_at(Pos { line: 10, col: 35 }),
            "geometry.cells[0].nodes[2]"
        );
        assert_eq!(m.path_at(Pos { line: 6, col: 19 }), "walls.d");
    }

    #[test]
    fn survives_deep_nesting_and_garbage() {
        let deep = "(".repeat(100_000);
        let m = SourceMap::parse(&deep);
        assert!(m.locate("a.b").is_some());
        let _ = m.path_at(Pos { line: 1, col: 500 });
        for src in [
            "",
            ")",
            "(a: [1, 2",
            "(a: \"unterminated",
            "/* open",
            "(a: r#\"x",
        ] {
            let m = SourceMap::parse(src);
            let _ = m.locate("a[1]");
            let _ = m.path_at(Pos { line: 1, col: 4 });
            let _ = skip_blank(src, Pos { line: 1, col: 1 });
        }
    }

    #[test]
    fn splits_paths() {
        assert_eq!(
            split_path("cells[2].nodes"),
            Some(vec![
                PathStep::Field("cells".into()),
                PathStep::Index(2),
                PathStep::Field("nodes".into())
            ])
        );
        assert_eq!(split_path("a[x]"), None);
    }
}
