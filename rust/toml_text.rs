//! TOML text read by one parser, the `toml` crate's, into a tree of values
//! that keeps the line of every key and list element, so that an error found
//! later in a value can name the line the value is written on.
//!
//! Every text is first run through the same parser's event stream with
//! [`MAX_KEY_PARTS`] and [`MAX_DEPTH`] enforced as the events arrive: the
//! parser stops descending at the limit (it never recurses deeper than
//! [`MAX_DEPTH`] + 1 levels), and a refused text is never built into a tree.
//! Reading is linear in the text's length.
//!
//! Integers keep 64 bits ([`Value::Integer`]); a longer one (TOML leaves it to
//! the reader) is kept as its digits ([`Value::BigInteger`]), so that the key
//! it is written at can be named when its value is checked. A date-time is
//! refused, naming its key: no configuration key takes one.

use std::fmt;

use toml::de::{DeTable, DeValue};
use toml::Spanned;
use toml_parser::parser::EventReceiver;
use toml_parser::{ErrorSink, Source, Span};

/// The most dotted parts of a key (`controller.delta.scale` has three).
pub const MAX_KEY_PARTS: usize = 32;

/// The deepest nesting of arrays and tables (`a = [[1]]` nests two deep; a
/// key of `k` parts nests `k - 1` tables under its header's).
pub const MAX_DEPTH: usize = 32;

/// The longest text of a configuration or study (bytes): 1 MiB (the
/// paper's scenario is 1.5 kB; a reference table of ten thousand rows fits).
pub const MAX_BYTES: usize = 1 << 20;

/// The most digits of an integer (Python's own limit on reading a decimal
/// integer).
pub const MAX_INTEGER_DIGITS: usize = 4300;

/// A TOML value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A string.
    String(String),
    /// An integer of 64 bits.
    Integer(i64),
    /// An integer beyond 64 bits: its `digits` (a leading sign included) in
    /// base `radix` (2, 8, 10 or 16).
    BigInteger {
        /// The digits, without a base prefix or underscores.
        digits: String,
        /// The base of `digits`.
        radix: u32,
    },
    /// A float; `inf`, `-inf` and `nan` included.
    Float(f64),
    /// A boolean.
    Boolean(bool),
    /// An array (an array of tables included).
    Array(Vec<Item>),
    /// A table (an inline table included).
    Table(Table),
}

/// An element of an array and its line.
#[derive(Clone, Debug, PartialEq)]
pub struct Item {
    /// The 1-based line the element starts on (for an array of tables, the
    /// line of its `[[header]]`).
    pub line: usize,
    /// The element.
    pub value: Value,
}

/// A key of a table, its line and its value.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// The key's name, unquoted (one part of a dotted key).
    pub key: String,
    /// The 1-based line where the key is first written (in a table header,
    /// a dotted key, or an inline table).
    pub line: usize,
    /// Its value.
    pub value: Value,
}

/// A table: its entries in the order the text first names them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// The entries.
    pub entries: Vec<Entry>,
}

impl Table {
    /// The value of `key`, if the table has it.
    pub fn get(&self, key: &str) -> Option<&Value> {
        self.entries.iter().find(|e| e.key == key).map(|e| &e.value)
    }

    /// The line of the value at `path` (`controller.K[0][1]`: keys joined by
    /// dots, array indices in brackets), or of the nearest enclosing key or
    /// element written in the text; `None` if not even the first key is.
    /// Where a quoted key holds a dot the longest key that fits is taken.
    pub fn line(&self, path: &str) -> Option<usize> {
        let entry = self
            .entries
            .iter()
            .filter(|e| {
                path.starts_with(e.key.as_str())
                    && matches!(path.as_bytes().get(e.key.len()), None | Some(b'.' | b'['))
            })
            .max_by_key(|e| e.key.len())?;
        let rest = &path[entry.key.len()..];
        Some(entry.value.line_within(rest).unwrap_or(entry.line))
    }
}

impl Table {
    /// The table as the configuration's reader takes it
    /// ([`crate::config::Config::from_content`]): keys in the text's order,
    /// an integer beyond 64 bits as its order of magnitude.
    pub fn to_content(&self) -> crate::schema::Content {
        crate::schema::Content::Map(
            self.entries
                .iter()
                .map(|e| (e.key.clone(), e.value.to_content()))
                .collect(),
        )
    }
}

impl Value {
    /// The value as the configuration's reader takes it ([`Table::to_content`]).
    pub fn to_content(&self) -> crate::schema::Content {
        use crate::schema::Content;
        match self {
            Value::String(s) => Content::Str(s.clone()),
            Value::Integer(n) => Content::I64(*n),
            Value::BigInteger { digits, radix } => {
                let negative = digits.starts_with('-');
                let digits = digits
                    .trim_start_matches(['-', '+'])
                    .trim_start_matches('0');
                if let (false, Ok(v)) = (negative, u64::from_str_radix(digits, *radix)) {
                    return Content::U64(v);
                }
                // the leading digits' value, and a power of the radix for the rest
                let lead: String = digits.chars().take(12).collect();
                let lead = u64::from_str_radix(&lead, *radix).unwrap_or(1).max(1) as f64;
                let rest = digits.chars().count().saturating_sub(12) as f64;
                let magnitude = lead.log10() + rest * f64::from(*radix).log10();
                Content::Big {
                    negative,
                    exponent: magnitude.floor() as usize,
                }
            }
            Value::Float(x) => Content::F64(*x),
            Value::Boolean(b) => Content::Bool(*b),
            Value::Array(items) => {
                Content::Seq(items.iter().map(|i| i.value.to_content()).collect())
            }
            Value::Table(t) => t.to_content(),
        }
    }

    /// The line of `rest` (`.key...` or `[i]...`) inside this value.
    fn line_within(&self, rest: &str) -> Option<usize> {
        match self {
            Value::Table(table) => table.line(rest.strip_prefix('.')?),
            Value::Array(items) => {
                let (index, after) = rest.strip_prefix('[')?.split_once(']')?;
                let item = items.get(index.parse::<usize>().ok()?)?;
                Some(item.value.line_within(after).unwrap_or(item.line))
            }
            _ => None,
        }
    }
}

/// What is wrong with a TOML text.
#[derive(Clone, Debug, PartialEq)]
pub enum ErrorKind {
    /// Not TOML; the parser's description.
    Syntax(String),
    /// A key of more than [`MAX_KEY_PARTS`] parts.
    KeyTooLong,
    /// Arrays and tables nested more than [`MAX_DEPTH`] deep.
    TooDeep,
    /// An integer of more than [`MAX_INTEGER_DIGITS`] digits.
    LongInteger,
    /// A date or time, which no configuration key takes.
    Datetime,
}

/// An error reading a TOML text, with where it is.
#[derive(Clone, Debug, PartialEq)]
pub struct TomlError {
    /// What is wrong.
    pub kind: ErrorKind,
    /// The dotted path of the key whose value is at fault (`a.b[2]`), for an
    /// error in a value that is otherwise TOML; `None` for the text itself.
    pub key: Option<String>,
    /// The 1-based line, where known.
    pub line: Option<usize>,
    /// The 1-based column (in characters), where known.
    pub column: Option<usize>,
}

impl TomlError {
    /// An error of the text at `line` and `column`, where known.
    fn in_text(kind: ErrorKind, line: Option<usize>, column: Option<usize>) -> Self {
        TomlError {
            kind,
            key: None,
            line,
            column,
        }
    }

    /// An error of the text at the byte `offset`, with its line and column.
    fn at(kind: ErrorKind, lines: &Lines<'_>, offset: usize) -> Self {
        let (line, column) = lines.at(offset);
        Self::in_text(kind, Some(line), Some(column))
    }

    /// What is wrong, without where.
    pub fn reason(&self) -> String {
        match &self.kind {
            ErrorKind::Syntax(message) => message.clone(),
            ErrorKind::KeyTooLong => format!("a key of more than {MAX_KEY_PARTS} dotted parts"),
            ErrorKind::TooDeep => format!("nested more than {MAX_DEPTH} deep"),
            ErrorKind::LongInteger => {
                format!("an integer of more than {MAX_INTEGER_DIGITS} digits")
            }
            ErrorKind::Datetime => "a date-time, which no configuration key takes".to_string(),
        }
    }
}

impl fmt::Display for TomlError {
    /// `key: reason (line L)` for a value, `line L, column C: reason` for the text.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(key) = &self.key {
            write!(f, "{key}: {}", self.reason())?;
            return match self.line {
                Some(line) => write!(f, " (line {line})"),
                None => Ok(()),
            };
        }
        match (self.line, self.column) {
            (Some(line), Some(column)) => write!(f, "line {line}, column {column}: ")?,
            (Some(line), None) => write!(f, "line {line}: ")?,
            _ => {}
        }
        f.write_str(&self.reason())
    }
}

impl std::error::Error for TomlError {}

impl From<TomlError> for crate::Error {
    /// The error of the key at fault (its reason and line; the key is the
    /// error's field, written once), or of `toml` for the text itself.
    fn from(e: TomlError) -> Self {
        match (&e.key, e.line) {
            (Some(key), Some(line)) => {
                crate::Error::config(key.clone(), format!("{} (line {line})", e.reason()))
            }
            (Some(key), None) => crate::Error::config(key.clone(), e.reason()),
            (None, _) => crate::Error::config("toml", e.to_string()),
        }
    }
}

/// Reads a TOML document.
pub fn parse(text: &str) -> Result<Table, TomlError> {
    let lines = Lines::new(text);
    check_limits(text, &lines)?;
    let doc = DeTable::parse(text).map_err(|e| {
        let kind = ErrorKind::Syntax(e.message().to_string());
        match e.span() {
            Some(span) => TomlError::at(kind, &lines, span.start),
            None => TomlError::in_text(kind, None, None),
        }
    })?;
    table(doc.into_inner(), &lines, 0, None)
}

/// Reads one TOML value written on one line (what may follow `key =`).
pub fn parse_value(text: &str) -> Result<Value, TomlError> {
    if text.contains(['\n', '\r']) {
        return Err(TomlError::in_text(
            ErrorKind::Syntax("a line break in a value of one line".to_string()),
            None,
            None,
        ));
    }
    let mut doc = parse(&format!("v = {text}")).map_err(|mut e| {
        // the value's own path, without the `v` it was read under
        e.key = e.key.map(|k| k.strip_prefix('v').unwrap_or(&k).to_string());
        e
    })?;
    match doc.entries.pop() {
        Some(entry) if doc.entries.is_empty() && entry.key == "v" => Ok(entry.value),
        _ => Err(TomlError::in_text(
            ErrorKind::Syntax("more than one value".to_string()),
            None,
            None,
        )),
    }
}

/// The line and column of byte offsets in a text.
struct Lines<'t> {
    text: &'t str,
    /// The offset of each line's first byte.
    starts: Vec<usize>,
}

impl<'t> Lines<'t> {
    fn new(text: &'t str) -> Self {
        let starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        Lines { text, starts }
    }

    fn line(&self, offset: usize) -> usize {
        self.starts.partition_point(|&s| s <= offset)
    }

    /// 1-based line and column (in characters) of `offset`.
    fn at(&self, offset: usize) -> (usize, usize) {
        let line = self.line(offset);
        let start = self.starts[line - 1];
        let column = match self.text.get(start..offset.min(self.text.len())) {
            Some(head) => head.chars().count() + 1,
            None => offset - start + 1,
        };
        (line, column)
    }
}

/// Enforces [`MAX_KEY_PARTS`] and [`MAX_DEPTH`] on the parser's events.
struct Limits {
    /// Arrays and inline tables open.
    depth: usize,
    /// Parts of the key being read.
    parts: usize,
    /// The first limit broken, and where.
    broken: Option<(ErrorKind, usize)>,
}

impl Limits {
    fn break_at(&mut self, kind: ErrorKind, span: Span) {
        self.broken.get_or_insert((kind, span.start()));
    }

    fn open(&mut self, span: Span) -> bool {
        self.parts = 0;
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            self.break_at(ErrorKind::TooDeep, span);
            // the parser skips to the matching close without descending
            return false;
        }
        true
    }

    fn close(&mut self) {
        self.parts = 0;
        self.depth = self.depth.saturating_sub(1);
    }
}

impl EventReceiver for Limits {
    fn std_table_open(&mut self, _: Span, _: &mut dyn ErrorSink) {
        self.parts = 0;
    }
    fn std_table_close(&mut self, _: Span, _: &mut dyn ErrorSink) {
        self.parts = 0;
    }
    fn array_table_open(&mut self, _: Span, _: &mut dyn ErrorSink) {
        self.parts = 0;
    }
    fn array_table_close(&mut self, _: Span, _: &mut dyn ErrorSink) {
        self.parts = 0;
    }
    fn inline_table_open(&mut self, span: Span, _: &mut dyn ErrorSink) -> bool {
        self.open(span)
    }
    fn inline_table_close(&mut self, _: Span, _: &mut dyn ErrorSink) {
        self.close();
    }
    fn array_open(&mut self, span: Span, _: &mut dyn ErrorSink) -> bool {
        self.open(span)
    }
    fn array_close(&mut self, _: Span, _: &mut dyn ErrorSink) {
        self.close();
    }
    fn simple_key(
        &mut self,
        span: Span,
        _: Option<toml_parser::decoder::Encoding>,
        _: &mut dyn ErrorSink,
    ) {
        self.parts += 1;
        if self.parts > MAX_KEY_PARTS {
            self.break_at(ErrorKind::KeyTooLong, span);
        }
    }
    fn key_val_sep(&mut self, _: Span, _: &mut dyn ErrorSink) {
        self.parts = 0;
    }
    fn scalar(
        &mut self,
        _: Span,
        _: Option<toml_parser::decoder::Encoding>,
        _: &mut dyn ErrorSink,
    ) {
        self.parts = 0;
    }
    fn value_sep(&mut self, _: Span, _: &mut dyn ErrorSink) {
        self.parts = 0;
    }
    fn newline(&mut self, _: Span, _: &mut dyn ErrorSink) {
        self.parts = 0;
    }
}

/// Refuses a text that breaks a limit, at the first place it does.
fn check_limits(text: &str, lines: &Lines<'_>) -> Result<(), TomlError> {
    let source = Source::new(text);
    let tokens = source.lex().into_vec();
    let mut limits = Limits {
        depth: 0,
        parts: 0,
        broken: None,
    };
    // syntax errors are left to the reading proper, which reports them
    toml_parser::parser::parse_document(&tokens, &mut limits, &mut ());
    match limits.broken {
        None => Ok(()),
        Some((kind, offset)) => Err(TomlError::in_text(kind, Some(lines.line(offset)), None)),
    }
}

/// A step of the path to a value, kept as a chain so that the dotted path is
/// written out only for an error.
#[derive(Clone, Copy)]
struct Step<'a> {
    parent: Option<&'a Step<'a>>,
    key: Option<&'a str>,
    index: usize,
}

impl Step<'_> {
    fn path(&self) -> String {
        let mut steps = vec![self];
        while let Some(parent) = steps[steps.len() - 1].parent {
            steps.push(parent);
        }
        let mut out = String::new();
        for step in steps.iter().rev() {
            match step.key {
                Some(key) if out.is_empty() => out.push_str(key),
                Some(key) => {
                    out.push('.');
                    out.push_str(key);
                }
                None => out.push_str(&format!("[{}]", step.index)),
            }
        }
        out
    }
}

fn too_deep(lines: &Lines<'_>, offset: usize) -> TomlError {
    TomlError::in_text(ErrorKind::TooDeep, Some(lines.line(offset)), None)
}

/// `de` as a [`Table`] at `depth` containers below the document.
fn table(
    de: DeTable<'_>,
    lines: &Lines<'_>,
    depth: usize,
    at: Option<&Step<'_>>,
) -> Result<Table, TomlError> {
    let mut entries = Vec::with_capacity(de.len());
    for (key, value) in de {
        let offset = key.span().start;
        let key = key.into_inner().into_owned();
        let step = Step {
            parent: at,
            key: Some(&key),
            index: 0,
        };
        let value = self::value(value, lines, depth, &step)?;
        entries.push(Entry {
            line: lines.line(offset),
            key,
            value,
        });
    }
    Ok(Table { entries })
}

/// `de` as a [`Value`] inside a container at `depth`.
fn value(
    de: Spanned<DeValue<'_>>,
    lines: &Lines<'_>,
    depth: usize,
    at: &Step<'_>,
) -> Result<Value, TomlError> {
    let offset = de.span().start;
    Ok(match de.into_inner() {
        DeValue::String(s) => Value::String(s.into_owned()),
        DeValue::Boolean(b) => Value::Boolean(b),
        DeValue::Integer(i) => {
            let (digits, radix) = (i.as_str(), i.radix());
            match i64::from_str_radix(digits, radix) {
                Ok(n) => Value::Integer(n),
                // `0x` alone: the parser hands over no digits
                Err(e)
                    if !matches!(
                        e.kind(),
                        std::num::IntErrorKind::PosOverflow | std::num::IntErrorKind::NegOverflow
                    ) =>
                {
                    let kind = ErrorKind::Syntax(format!("invalid integer {:?}", i.as_str()));
                    return Err(TomlError::at(kind, lines, offset));
                }
                Err(_) if digits.len() > MAX_INTEGER_DIGITS => {
                    return Err(TomlError::at(ErrorKind::LongInteger, lines, offset));
                }
                Err(_) => Value::BigInteger {
                    digits: digits.to_string(),
                    radix,
                },
            }
        }
        DeValue::Float(x) => match x.as_str().parse::<f64>() {
            Ok(x) => Value::Float(x),
            // the parser checked the literal; this is a float it cannot hold
            Err(e) => {
                let kind = ErrorKind::Syntax(format!("{}: {e}", x.as_str()));
                return Err(TomlError::at(kind, lines, offset));
            }
        },
        DeValue::Datetime(_) => {
            return Err(TomlError {
                kind: ErrorKind::Datetime,
                key: Some(at.path()),
                line: Some(lines.line(offset)),
                column: None,
            })
        }
        DeValue::Array(array) => {
            if depth >= MAX_DEPTH {
                return Err(too_deep(lines, offset));
            }
            let mut items = Vec::with_capacity(array.len());
            for (index, element) in array.into_iter().enumerate() {
                let line = lines.line(element.span().start);
                let step = Step {
                    parent: Some(at),
                    key: None,
                    index,
                };
                let value = self::value(element, lines, depth + 1, &step)?;
                items.push(Item { line, value });
            }
            Value::Array(items)
        }
        DeValue::Table(t) => {
            if depth >= MAX_DEPTH {
                return Err(too_deep(lines, offset));
            }
            Value::Table(table(t, lines, depth + 1, Some(at))?)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn int(n: i64) -> Value {
        Value::Integer(n)
    }

    #[test]
    fn every_key_and_element_has_its_line() {
        let text = "a = 1\n[t]\nb.c = 2\nd = { e = 3 }\nl = [\n  1,\n  [2, 3],\n]\n\
                    [[r]]\nx = 1\n[[r]]\n\"q.k\" = 2\n";
        let doc = parse(text).unwrap();
        for (path, line) in [
            ("a", 1),
            ("t", 2),
            ("t.b", 3),
            ("t.b.c", 3),
            ("t.d.e", 4),
            ("t.l", 5),
            ("t.l[0]", 6),
            ("t.l[1][1]", 7),
            ("t.l[9]", 5),
            ("r", 9),
            ("r[0].x", 10),
            ("r[1]", 11),
            ("r[1].q.k", 12),
            ("t.nothing.here", 2),
        ] {
            assert_eq!(doc.line(path), Some(line), "{path}");
        }
        assert_eq!(doc.line("nothing"), None);
        let t = match doc.get("t") {
            Some(Value::Table(t)) => t,
            other => panic!("{other:?}"),
        };
        let e = Table {
            entries: vec![Entry {
                key: "e".into(),
                line: 4,
                value: int(3),
            }],
        };
        assert_eq!(t.get("d"), Some(&Value::Table(e)));
        let l = t.get("l");
        assert!(
            matches!(l, Some(Value::Array(items)) if items.len() == 2 && items[0].value == int(1))
        );
    }

    #[test]
    fn numbers_keep_their_range() {
        let doc = parse(
            "a = 9223372036854775807\nb = -9223372036854775808\nc = inf\nd = -inf\ne = nan\n\
             f = 9223372036854775808\ng = 0xff\nh = 1_000\n",
        )
        .unwrap();
        assert_eq!(doc.get("a"), Some(&int(i64::MAX)));
        assert_eq!(doc.get("b"), Some(&int(i64::MIN)));
        assert_eq!(doc.get("c"), Some(&Value::Float(f64::INFINITY)));
        assert_eq!(doc.get("d"), Some(&Value::Float(f64::NEG_INFINITY)));
        assert!(matches!(doc.get("e"), Some(Value::Float(x)) if x.is_nan()));
        let big = Value::BigInteger {
            digits: "9223372036854775808".into(),
            radix: 10,
        };
        assert_eq!(doc.get("f"), Some(&big));
        assert_eq!(doc.get("g"), Some(&int(255)));
        assert_eq!(doc.get("h"), Some(&int(1000)));
    }

    #[test]
    fn limits_are_refused_with_their_line() {
        let key = |parts: usize| format!("x = 1\n{}a = 1\n", "a.".repeat(parts - 1));
        assert!(parse(&key(MAX_KEY_PARTS)).is_ok());
        let e = parse(&key(MAX_KEY_PARTS + 1)).unwrap_err();
        assert_eq!((e.kind, e.line), (ErrorKind::KeyTooLong, Some(2)));
        let nested = |n: usize| format!("\na = {}{}\n", "[".repeat(n), "]".repeat(n));
        assert!(parse(&nested(MAX_DEPTH)).is_ok());
        let e = parse(&nested(MAX_DEPTH + 1)).unwrap_err();
        assert_eq!((e.kind, e.line), (ErrorKind::TooDeep, Some(2)));
        // tables under a header count too
        let e = parse(&format!("[{}a]\nb = 1\n", "a.".repeat(MAX_DEPTH))).unwrap_err();
        assert_eq!(e.kind, ErrorKind::KeyTooLong);
        let e = parse(&format!("[{}a]\nb = [1]\n", "a.".repeat(MAX_DEPTH - 1))).unwrap_err();
        assert_eq!((e.kind, e.line), (ErrorKind::TooDeep, Some(2)));
        let e = parse(&format!("a = {}\n", "9".repeat(MAX_INTEGER_DIGITS + 1))).unwrap_err();
        assert_eq!(
            (e.kind, e.line, e.column),
            (ErrorKind::LongInteger, Some(1), Some(5))
        );
    }

    #[test]
    fn a_datetime_is_refused_naming_its_key() {
        let e = parse("[t]\nl = [1, {d = 1979-05-27}]\n").unwrap_err();
        assert_eq!(e.kind, ErrorKind::Datetime);
        assert_eq!((e.key.as_deref(), e.line), (Some("t.l[1].d"), Some(2)));
        let e = parse_value("[1979-05-27]").unwrap_err();
        assert_eq!(e.key.as_deref(), Some("[0]"));
    }

    #[test]
    fn a_syntax_error_has_its_line_and_column() {
        let e = parse("a = 1\nb = [1,\n").unwrap_err();
        assert!(matches!(e.kind, ErrorKind::Syntax(_)), "{e:?}");
        assert_eq!(e.line, Some(2));
        let e = parse("a = 1\nb = é\n").unwrap_err();
        assert_eq!((e.line, e.column), (Some(2), Some(5)), "{e}");
        assert!(parse("a = 1\na = 2\n").is_err());
        assert!(parse_value("sampled").is_err());
        assert!(parse_value("1\nb = 2").is_err());
        assert_eq!(
            parse_value("[1, 2] # two").unwrap(),
            Value::Array(vec![
                Item {
                    line: 1,
                    value: int(1)
                },
                Item {
                    line: 1,
                    value: int(2)
                },
            ])
        );
    }

    #[test]
    fn the_c_interface_reads_through_the_same_limits() {
        let e = crate::config::Config::from_toml(&format!("a = {}", "[".repeat(1000)));
        let message = "line 1: nested more than 32 deep".to_string();
        assert_eq!(e.unwrap_err(), crate::Error::config("toml", message));
        let e = crate::config::Config::from_toml("a = 1979-05-27\n").unwrap_err();
        let message = "a date-time, which no configuration key takes (line 1)";
        assert_eq!(e, crate::Error::config("a", message));
        assert_eq!(e.to_string(), format!("a: {message}"));
        let e = crate::config::Config::from_toml("[t]\nl = [1, {d = 1979-05-27}]\n").unwrap_err();
        assert!(e.to_string().starts_with("t.l[1].d: a date-time"), "{e}");
        let e = crate::config::Config::from_toml("dt = [1\n").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("toml: line 1, column 8: unclosed array"),
            "{e}"
        );
    }

    #[test]
    fn pathological_texts_are_refused_without_recursing() {
        let mib = 1 << 20;
        for text in [
            format!("a = {}", "[".repeat(mib)),
            format!("a = {}{}", "[".repeat(mib / 2), "]".repeat(mib / 2)),
            format!("a = {}", "{a=".repeat(mib / 3)),
            format!("{}a = 1", "a.".repeat(mib / 2)),
            format!("[{}a]", "a.".repeat(mib / 2)),
        ] {
            // a thread of 256 kB: deep recursion would overflow it
            let handle = std::thread::Builder::new()
                .stack_size(256 << 10)
                .spawn(move || parse(&text).map(|_| ()))
                .unwrap();
            let e = handle.join().expect("no overflow").unwrap_err();
            assert!(
                matches!(e.kind, ErrorKind::TooDeep | ErrorKind::KeyTooLong),
                "{e:?}"
            );
        }
        // wide is not deep
        let wide = format!("a = [{}]", "[[]],".repeat(mib / 6));
        assert!(
            matches!(parse(&wide).unwrap().get("a"), Some(Value::Array(v)) if v.len() == mib / 6)
        );
    }
}
