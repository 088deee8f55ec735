//! The RON text of a deck as a tree of spans: where every value starts and ends and
//! where every field's name is written. One scanner serves both users of deck text:
//! overrides ([`crate::overrides`]) replace a value's span, and error messages name the
//! line of a field ([`field_line`]).

/// A parsed piece of RON text: byte span and, for containers, its entries.
#[derive(Debug)]
pub(crate) struct Node {
    pub start: usize,
    pub end: usize,
    pub kind: Kind,
}

#[derive(Debug)]
pub(crate) enum Kind {
    /// `Name?(field: value, ...)`; `close` is the byte offset of the closing `)`.
    Struct {
        fields: Vec<Field>,
        close: usize,
    },
    /// `[a, b]`.
    List(Vec<Node>),
    /// An unnamed or named tuple `Name?(a, b)`, e.g. a newtype variant `Name((...))`.
    Tuple(Vec<Node>),
    /// `{ key: value }`, keys as written.
    Map(Vec<(String, Node)>),
    Scalar,
}

/// A struct's field: its name, the byte offset where the name is written, its value.
#[derive(Debug)]
pub(crate) struct Field {
    pub name: String,
    pub key: usize,
    pub value: Node,
}

/// The tree of `text` (a deck: `#![enable(...)]` lines first are skipped).
pub(crate) fn parse(text: &str) -> Result<Node, String> {
    let mut parser = Parser {
        src: text.as_bytes(),
        pos: 0,
    };
    parser.skip_attributes();
    parser.value()
}

/// The line of `text` where the field at dotted path `field` is written, if every
/// segment is a struct field or a list index (`amr.criteria.1.criterion`; not a map
/// key) that the text writes. Tuples are looked through, so a newtype variant's fields
/// are found (`eos: MieGruneisen((rho0: ...))` has `eos.rho0`).
pub fn field_line(text: &str, field: &str) -> Option<usize> {
    let mut node = &parse(text).ok()?;
    let mut at = None;
    for segment in field.split('.') {
        if segment.is_empty() {
            return None;
        }
        if let Ok(index) = segment.parse::<usize>() {
            // A list's entries; a tuple's items, or the entries of the one list it
            // holds (`Union([a, b])`).
            let items = match &node.kind {
                Kind::List(items) => items,
                Kind::Tuple(items) => match items.as_slice() {
                    [Node {
                        kind: Kind::List(inner),
                        ..
                    }] => inner,
                    _ => items,
                },
                _ => return None,
            };
            node = items.get(index)?;
            at = Some(node.start);
        } else {
            let found = struct_field(node, segment)?;
            at = Some(found.key);
            node = &found.value;
        }
    }
    at.map(|offset| text[..offset].matches('\n').count() + 1)
}

/// The field `name` of the struct `node` is, or of the first struct in the tuple it is.
fn struct_field<'a>(node: &'a Node, name: &str) -> Option<&'a Field> {
    match &node.kind {
        Kind::Struct { fields, .. } => fields.iter().find(|f| f.name == name),
        Kind::Tuple(items) => items.iter().find_map(|item| struct_field(item, name)),
        _ => None,
    }
}

struct Parser<'a> {
    src: &'a [u8],
    pos: usize,
}

impl Parser<'_> {
    fn peek(&self) -> Option<u8> {
        self.src.get(self.pos).copied()
    }

    fn skip_ws(&mut self) {
        loop {
            match self.peek() {
                Some(c) if c.is_ascii_whitespace() => self.pos += 1,
                Some(b'/') if self.src.get(self.pos + 1) == Some(&b'/') => {
                    while !matches!(self.peek(), None | Some(b'\n')) {
                        self.pos += 1;
                    }
                }
                Some(b'/') if self.src.get(self.pos + 1) == Some(&b'*') => {
                    self.pos += 2;
                    while self.pos < self.src.len() && !self.src[self.pos..].starts_with(b"*/") {
                        self.pos += 1;
                    }
                    self.pos = (self.pos + 2).min(self.src.len());
                }
                _ => return,
            }
        }
    }

    /// Skips `#![enable(...)]` lines.
    fn skip_attributes(&mut self) {
        self.skip_ws();
        while self.src[self.pos..].starts_with(b"#!") {
            while !matches!(self.peek(), None | Some(b'\n')) {
                self.pos += 1;
            }
            self.skip_ws();
        }
    }

    fn ident(&mut self) -> String {
        let start = self.pos;
        while matches!(self.peek(), Some(c) if c.is_ascii_alphanumeric() || c == b'_') {
            self.pos += 1;
        }
        String::from_utf8_lossy(&self.src[start..self.pos]).into_owned()
    }

    fn expect(&mut self, c: u8) -> Result<(), String> {
        self.skip_ws();
        if self.peek() == Some(c) {
            self.pos += 1;
            Ok(())
        } else {
            Err(format!("deck text: expected `{}` at byte {}", c as char, self.pos))
        }
    }

    fn value(&mut self) -> Result<Node, String> {
        self.skip_ws();
        let start = self.pos;
        match self.peek() {
            Some(b'[') => {
                self.pos += 1;
                let items = self.items(b']')?;
                Ok(Node {
                    start,
                    end: self.pos,
                    kind: Kind::List(items),
                })
            }
            Some(b'{') => {
                self.pos += 1;
                let mut entries = Vec::new();
                loop {
                    self.skip_ws();
                    if self.peek() == Some(b'}') {
                        self.pos += 1;
                        break;
                    }
                    let key = self.value()?;
                    let key_text = String::from_utf8_lossy(&self.src[key.start..key.end]).into_owned();
                    self.expect(b':')?;
                    entries.push((key_text, self.value()?));
                    self.skip_ws();
                    if self.peek() == Some(b',') {
                        self.pos += 1;
                    }
                }
                Ok(Node {
                    start,
                    end: self.pos,
                    kind: Kind::Map(entries),
                })
            }
            Some(b'(') => self.parens(start),
            Some(b'"') => {
                self.string();
                Ok(Node {
                    start,
                    end: self.pos,
                    kind: Kind::Scalar,
                })
            }
            Some(b'r') if matches!(self.src.get(self.pos + 1), Some(b'#' | b'"')) => {
                self.raw_string();
                Ok(Node {
                    start,
                    end: self.pos,
                    kind: Kind::Scalar,
                })
            }
            Some(c) if c.is_ascii_alphabetic() || c == b'_' => {
                self.ident();
                let after_name = self.pos;
                self.skip_ws();
                if self.peek() == Some(b'(') {
                    let mut node = self.parens(self.pos)?;
                    node.start = start;
                    Ok(node)
                } else {
                    self.pos = after_name;
                    Ok(Node {
                        start,
                        end: after_name,
                        kind: Kind::Scalar,
                    })
                }
            }
            Some(_) => {
                while matches!(self.peek(), Some(c) if !b",)]}".contains(&c) && !c.is_ascii_whitespace()) {
                    self.pos += 1;
                }
                if self.pos == start {
                    return Err(format!("deck text: unexpected character at byte {start}"));
                }
                Ok(Node {
                    start,
                    end: self.pos,
                    kind: Kind::Scalar,
                })
            }
            None => Err("deck text ends early".into()),
        }
    }

    fn string(&mut self) {
        self.pos += 1;
        while let Some(c) = self.peek() {
            self.pos += 1;
            match c {
                b'\\' => self.pos += 1,
                b'"' => return,
                _ => {}
            }
        }
    }

    /// `r#"..."#`, with any number of `#` (none included): the text needs no escapes,
    /// so overrides holding quotes read well in a study file.
    fn raw_string(&mut self) {
        self.pos += 1;
        let hashes = self.src[self.pos..].iter().take_while(|&&c| c == b'#').count();
        self.pos += hashes + 1;
        let mut close = vec![b'"'];
        close.extend(std::iter::repeat_n(b'#', hashes));
        while self.pos < self.src.len() && !self.src[self.pos..].starts_with(&close) {
            self.pos += 1;
        }
        self.pos = (self.pos + close.len()).min(self.src.len());
    }

    /// `( ... )`: a struct when the first entry is `name:`, a tuple otherwise.
    fn parens(&mut self, start: usize) -> Result<Node, String> {
        self.pos += 1;
        self.skip_ws();
        let save = self.pos;
        let is_struct = if matches!(self.peek(), Some(c) if c.is_ascii_alphabetic() || c == b'_') {
            self.ident();
            self.skip_ws();
            let colon = self.peek() == Some(b':');
            self.pos = save;
            colon
        } else {
            self.peek() == Some(b')')
        };
        if !is_struct {
            let items = self.items(b')')?;
            return Ok(Node {
                start,
                end: self.pos,
                kind: Kind::Tuple(items),
            });
        }
        let mut fields = Vec::new();
        loop {
            self.skip_ws();
            if self.peek() == Some(b')') {
                let close = self.pos;
                self.pos += 1;
                return Ok(Node {
                    start,
                    end: self.pos,
                    kind: Kind::Struct { fields, close },
                });
            }
            let key = self.pos;
            let name = self.ident();
            if name.is_empty() {
                return Err(format!("deck text: expected a field name at byte {}", self.pos));
            }
            self.expect(b':')?;
            let value = self.value()?;
            fields.push(Field { name, key, value });
            self.skip_ws();
            if self.peek() == Some(b',') {
                self.pos += 1;
            }
        }
    }

    fn items(&mut self, close: u8) -> Result<Vec<Node>, String> {
        let mut items = Vec::new();
        loop {
            self.skip_ws();
            if self.peek() == Some(close) {
                self.pos += 1;
                return Ok(items);
            }
            items.push(self.value()?);
            self.skip_ws();
            if self.peek() == Some(b',') {
                self.pos += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::field_line;

    #[test]
    fn field_lines_follow_the_nesting_and_skip_comments_and_strings() {
        let text = "// time: (cfl: 9)\n(\n    title: \"time: cfl:\",\n    time: (final_time: 1.0,\n        cfl: 0.4),\n    physics: Solid(material: (name: \"x\", eos: MieGruneisen((\n        rho0: 1.0)))),\n)";
        assert_eq!(field_line(text, "time"), Some(4));
        assert_eq!(field_line(text, "time.cfl"), Some(5));
        assert_eq!(field_line(text, "physics.material.eos.rho0"), Some(7));
        assert_eq!(field_line(text, "physics.material.name"), Some(6));
        // Absent fields, list entries and keys outside their parent are not found.
        assert_eq!(field_line(text, "time.max_steps"), None);
        assert_eq!(field_line(text, "initial.regions.0.state"), None);
        assert_eq!(field_line(text, "physics.final_time"), None);
        assert_eq!(field_line("(title: \"unterminated", "title.x"), None);
        // List entries by index.
        let text =
            "(\n    amr: (criteria: [\n        (name: \"a\"),\n        (name: \"b\",\n         criterion: X)]),\n)";
        assert_eq!(field_line(text, "amr.criteria.1"), Some(4));
        assert_eq!(field_line(text, "amr.criteria.1.criterion"), Some(5));
        assert_eq!(field_line(text, "amr.criteria.2"), None);
        assert_eq!(field_line(text, "amr.criteria.x"), None);
        // Tuple items, and the entries of a tuple's one list (a shape's Booleans).
        let text = "(\n    shape: Union([\n        Sphere(radius: 1.0),\n        Difference(\n            Box(lo: [0.0]),\n            Sphere(\n                radius: 2.0))]),\n)";
        assert_eq!(field_line(text, "shape.0.radius"), Some(3));
        assert_eq!(field_line(text, "shape.1.0.lo"), Some(5));
        assert_eq!(field_line(text, "shape.1.1.radius"), Some(7));
        assert_eq!(field_line(text, "shape.2"), None);
        // Raw strings hide what they hold.
        let text = "(\n    a: [r#\"x=(b: \"1\")\"#, r\"y\"],\n    b: 2,\n)";
        assert_eq!(field_line(text, "b"), Some(3));
        assert_eq!(field_line(text, "a.1"), Some(2));
    }
}
