//! Scenario keys written as paths (`dead_zone.m_r`, `mechanisms.yaw.stiffness`,
//! `payloads[0].mass`, `controllers[0].params.k_s`), and setting one in a scenario's table:
//! missing tables and the next array entry are created, so a row can set a key the base
//! file leaves out.

pub(crate) enum Seg {
    Key(String),
    Index(usize),
}

/// `a.b[0].c` → segments.
pub(crate) fn parse_key(key: &str) -> Option<Vec<Seg>> {
    let mut out = vec![];
    for part in key.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return None;
        }
        out.push(Seg::Key(name.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']')?;
            if !rest.starts_with('[') {
                return None;
            }
            out.push(Seg::Index(rest[1..close].parse().ok()?));
            rest = &rest[close + 1..];
        }
    }
    Some(out)
}

/// Why a value cannot be set at a key path.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum KeyPathError {
    /// The text is not a key path.
    #[error("'{key}' is not a key path (for example dead_zone.m_r or payloads[0].mass)")]
    NotAPath {
        /// The text given.
        key: String,
    },
    /// An index into something that is not an array.
    #[error("'{key}': the base's value before [{index}] is not an array")]
    NotAnArray {
        /// The key path.
        key: String,
        /// The index.
        index: usize,
    },
    /// An index more than one past the end.
    #[error("'{key}': index {index} is past the end (the base has {len} entries)")]
    PastTheEnd {
        /// The key path.
        key: String,
        /// The index.
        index: usize,
        /// The array's length.
        len: usize,
    },
    /// A key into something that is not a table.
    #[error("'{key}': the base's value before '.{next}' is not a table")]
    NotATable {
        /// The key path.
        key: String,
        /// The key after the value.
        next: String,
    },
}

/// The value at `key` (a path) in `table`, if there is one.
pub fn get_path<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let segs = parse_key(key)?;
    let mut cur: Option<&toml::Value> = None;
    for s in &segs {
        cur = match (s, cur) {
            (Seg::Key(k), None) => table.get(k),
            (Seg::Key(k), Some(v)) => v.as_table()?.get(k),
            (Seg::Index(i), Some(v)) => v.as_array()?.get(*i),
            (Seg::Index(_), None) => None,
        };
        cur?;
    }
    cur
}

/// Sets `key` (a path) in `table` to `value`, creating missing tables and array entries.
pub fn set_path(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), KeyPathError> {
    let segs = parse_key(key).ok_or_else(|| KeyPathError::NotAPath { key: key.into() })?;
    let mut cur = &mut *table;
    let mut i = 0;
    loop {
        let Seg::Key(k) = &segs[i] else {
            unreachable!("paths start with a key")
        };
        let last = i + 1 == segs.len();
        if last {
            cur.insert(k.clone(), value);
            return Ok(());
        }
        let mut slot = cur.entry(k.clone()).or_insert_with(|| match segs[i + 1] {
            Seg::Index(_) => toml::Value::Array(vec![]),
            Seg::Key(_) => toml::Value::Table(toml::Table::new()),
        });
        i += 1;
        while let Seg::Index(ix) = segs[i] {
            let arr = slot.as_array_mut().ok_or_else(|| KeyPathError::NotAnArray {
                key: key.into(),
                index: ix,
            })?;
            if ix == arr.len() {
                arr.push(toml::Value::Table(toml::Table::new()));
            }
            let n = arr.len();
            slot = arr.get_mut(ix).ok_or_else(|| KeyPathError::PastTheEnd {
                key: key.into(),
                index: ix,
                len: n,
            })?;
            if i + 1 == segs.len() {
                *slot = value;
                return Ok(());
            }
            i += 1;
        }
        cur = slot.as_table_mut().ok_or_else(|| KeyPathError::NotATable {
            key: key.into(),
            next: match &segs[i] {
                Seg::Key(k) => k.clone(),
                Seg::Index(_) => String::new(),
            },
        })?;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(s: &str) -> toml::Table {
        toml::from_str(s).unwrap()
    }

    #[test]
    fn key_paths_set_tables_and_array_entries() {
        let mut t = table("[dead_zone]\nm_r = 0.9\n[[payloads]]\ncarriage = \"y\"\nmass = 5.0\n");
        set_path(&mut t, "dead_zone.m_r", toml::Value::Float(0.95)).unwrap();
        set_path(&mut t, "payloads[0].mass", toml::Value::Float(2.5)).unwrap();
        set_path(&mut t, "payloads[1].mass", toml::Value::Float(1.0)).unwrap();
        set_path(&mut t, "mechanisms.yaw.stiffness", toml::Value::Float(1e6)).unwrap();
        set_path(
            &mut t,
            "payloads[0].offset",
            toml::Value::Array(vec![toml::Value::Float(0.0); 3]),
        )
        .unwrap();
        assert_eq!(t["dead_zone"]["m_r"].as_float(), Some(0.95));
        assert_eq!(t["payloads"][0]["mass"].as_float(), Some(2.5));
        assert_eq!(t["payloads"][0]["carriage"].as_str(), Some("y"));
        assert_eq!(t["payloads"][1]["mass"].as_float(), Some(1.0));
        assert_eq!(t["mechanisms"]["yaw"]["stiffness"].as_float(), Some(1e6));
        assert_eq!(get_path(&t, "payloads[1].mass").and_then(|v| v.as_float()), Some(1.0));
        assert_eq!(get_path(&t, "dead_zone.m_r").and_then(|v| v.as_float()), Some(0.95));
        assert!(get_path(&t, "dead_zone.nope").is_none() && get_path(&t, "payloads[7].mass").is_none());
        // A whole array entry, and nested indices.
        let mut t = table("x = [[1, 2], [3]]\n");
        set_path(&mut t, "x[0][1]", toml::Value::Integer(9)).unwrap();
        set_path(&mut t, "x[1]", toml::Value::Integer(7)).unwrap();
        assert_eq!(t["x"][0][1].as_integer(), Some(9));
        assert_eq!(t["x"][1].as_integer(), Some(7));
    }

    #[test]
    fn bad_key_paths_say_why() {
        let mut t = table("[[payloads]]\nmass = 5.0\nname = \"p\"\n");
        assert!(
            set_path(&mut t, "payloads[3].mass", toml::Value::Float(1.0))
                .unwrap_err()
                .to_string()
                .contains("past the end")
        );
        assert!(
            set_path(&mut t, "payloads[0].name.first", toml::Value::Float(1.0))
                .unwrap_err()
                .to_string()
                .contains("not a table")
        );
        assert!(
            set_path(&mut t, "payloads[0].mass[0]", toml::Value::Float(1.0))
                .unwrap_err()
                .to_string()
                .contains("not an array")
        );
        for bad in ["", "a..b", "a[x]", "a[0", "a]0[", "a-b"] {
            assert!(set_path(&mut t, bad, toml::Value::Float(1.0)).is_err(), "{bad:?}");
        }
    }
}
