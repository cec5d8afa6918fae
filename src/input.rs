//! Reading typed JSON files with errors that name the file, the field path and the problem.

use serde::de::DeserializeOwned;
use std::path::Path;

/// A bad input file: where and what.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {what}")]
pub struct FileError {
    pub file: String,
    pub what: String,
}

/// Parse `path` as `T`, rejecting unknown fields (the types say `deny_unknown_fields`).
/// Syntax errors carry line and column; type errors carry the field path.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T, FileError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| FileError {
        file: file.clone(),
        what: format!("cannot read: {e}"),
    })?;
    parse_json(&file, &text)
}

/// Parse JSON text (named `file` in errors).
pub fn parse_json<T: DeserializeOwned>(file: &str, text: &str) -> Result<T, FileError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let r: Result<T, _> = serde_path_to_error::deserialize(de);
    match r {
        Ok(v) => Ok(v),
        Err(e) => {
            let path = e.path().to_string();
            let inner = e.into_inner();
            let what = if inner.is_syntax() || inner.is_eof() || path == "." {
                format!("{inner}")
            } else {
                format!("field `{path}`: {inner}")
            };
            Err(FileError {
                file: file.to_string(),
                what,
            })
        }
    }
}

/// Where each value of a JSON text starts: `(path, line, column)`, 1-based, with the path
/// written as field errors write it (`axes.parameters.numerics.cfl[1]`: object keys joined
/// by `.`, list entries as `[k]`). For text that already parsed as JSON; anything else
/// yields what was read before the first surprise.
pub fn value_positions(text: &str) -> Vec<(String, usize, usize)> {
    let mut p = Scan {
        b: text.as_bytes(),
        i: 0,
        line: 1,
        col: 1,
        out: Vec::new(),
    };
    p.value(String::new());
    p.out
}

/// `text`'s position of the value at `path`, as ` at line L column C` (empty if not found).
pub fn position_of(text: &str, path: &str) -> String {
    value_positions(text)
        .into_iter()
        .find(|(p, _, _)| p == path)
        .map(|(_, l, c)| format!(" at line {l} column {c}"))
        .unwrap_or_default()
}

struct Scan<'a> {
    b: &'a [u8],
    i: usize,
    line: usize,
    col: usize,
    out: Vec<(String, usize, usize)>,
}

impl Scan<'_> {
    fn bump(&mut self) {
        if let Some(&c) = self.b.get(self.i) {
            self.i += 1;
            if c == b'\n' {
                self.line += 1;
                self.col = 1;
            } else if c & 0xC0 != 0x80 {
                // One column per character (UTF-8 continuation bytes add none).
                self.col += 1;
            }
        }
    }

    fn ws(&mut self) {
        while matches!(self.b.get(self.i), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.bump();
        }
    }

    /// A string's contents (escapes kept as written but for `\"` and `\\`).
    fn string(&mut self) -> Option<String> {
        if self.b.get(self.i) != Some(&b'"') {
            return None;
        }
        self.bump();
        let mut s = Vec::new();
        while let Some(&c) = self.b.get(self.i) {
            self.bump();
            match c {
                b'"' => return Some(String::from_utf8_lossy(&s).into_owned()),
                b'\\' => {
                    let e = *self.b.get(self.i)?;
                    self.bump();
                    s.push(e);
                }
                c => s.push(c),
            }
        }
        None
    }

    fn value(&mut self, path: String) -> Option<()> {
        self.ws();
        self.out.push((path.clone(), self.line, self.col));
        match *self.b.get(self.i)? {
            b'{' => {
                self.bump();
                loop {
                    self.ws();
                    if self.b.get(self.i) == Some(&b'}') {
                        self.bump();
                        return Some(());
                    }
                    let k = self.string()?;
                    self.ws();
                    if self.b.get(self.i) != Some(&b':') {
                        return None;
                    }
                    self.bump();
                    let sub = if path.is_empty() {
                        k
                    } else {
                        format!("{path}.{k}")
                    };
                    self.value(sub)?;
                    self.ws();
                    match *self.b.get(self.i)? {
                        b',' => self.bump(),
                        b'}' => {
                            self.bump();
                            return Some(());
                        }
                        _ => return None,
                    }
                }
            }
            b'[' => {
                self.bump();
                let mut k = 0;
                loop {
                    self.ws();
                    if self.b.get(self.i) == Some(&b']') {
                        self.bump();
                        return Some(());
                    }
                    self.value(format!("{path}[{k}]"))?;
                    k += 1;
                    self.ws();
                    match *self.b.get(self.i)? {
                        b',' => self.bump(),
                        b']' => {
                            self.bump();
                            return Some(());
                        }
                        _ => return None,
                    }
                }
            }
            b'"' => self.string().map(|_| ()),
            _ => {
                while matches!(self.b.get(self.i), Some(c) if !b",]} \t\r\n".contains(c)) {
                    self.bump();
                }
                Some(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_positions_name_paths_as_field_errors_do() {
        let text = "{ \"name\": \"x\",\n  \"axes\": { \"parameters\": { \"numerics.cfl\": [0.2, -1] } },\n  \"extra_jobs\": [ { \"v\": \"é\", \"w\": 3 } ] }";
        let pos = value_positions(text);
        let at = |p: &str| {
            pos.iter()
                .find(|(q, _, _)| q == p)
                .map(|(_, l, c)| (*l, *c))
        };
        assert_eq!(at("name"), Some((1, 11)));
        assert_eq!(at("axes.parameters.numerics.cfl[1]"), Some((2, 51)));
        assert_eq!(at("extra_jobs[0].w"), Some((3, 36)), "é is one column");
        assert_eq!(at("nope"), None);
        assert_eq!(
            position_of(text, "axes.parameters.numerics.cfl[0]"),
            " at line 2 column 46"
        );
    }
}
