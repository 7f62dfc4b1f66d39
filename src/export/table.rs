//! A table as typed columns: the one model that both writers (Parquet, CSV) read, so the
//! column names, types and row order are decided once, in `tables.rs`.

/// The values of one column, typed; `Option` where a value can be missing (null in Parquet,
/// an empty field in CSV).
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    Bool(Vec<bool>),
    U8(Vec<u8>),
    U32(Vec<u32>),
    OptU32(Vec<Option<u32>>),
    U64(Vec<u64>),
    OptU64(Vec<Option<u64>>),
    F64(Vec<f64>),
    OptF64(Vec<Option<f64>>),
    Str(Vec<String>),
    OptStr(Vec<Option<String>>),
}

/// A Rust type a column can hold.
pub trait ColumnType: Sized {
    fn values(v: Vec<Self>) -> Values;
}

macro_rules! column_type {
    ($($t:ty => $variant:ident),* $(,)?) => {
        $(impl ColumnType for $t {
            fn values(v: Vec<Self>) -> Values {
                Values::$variant(v)
            }
        })*
    };
}

column_type!(
    bool => Bool,
    u8 => U8,
    u32 => U32,
    Option<u32> => OptU32,
    u64 => U64,
    Option<u64> => OptU64,
    f64 => F64,
    Option<f64> => OptF64,
    String => Str,
    Option<String> => OptStr,
);

impl Values {
    /// Number of rows.
    pub fn len(&self) -> usize {
        match self {
            Values::Bool(v) => v.len(),
            Values::U8(v) => v.len(),
            Values::U32(v) => v.len(),
            Values::OptU32(v) => v.len(),
            Values::U64(v) => v.len(),
            Values::OptU64(v) => v.len(),
            Values::F64(v) => v.len(),
            Values::OptF64(v) => v.len(),
            Values::Str(v) => v.len(),
            Values::OptStr(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Appends `other`'s values; `false` (and nothing appended) if its type differs.
    fn append(&mut self, other: Values) -> bool {
        match (self, other) {
            (Values::Bool(a), Values::Bool(b)) => a.extend(b),
            (Values::U8(a), Values::U8(b)) => a.extend(b),
            (Values::U32(a), Values::U32(b)) => a.extend(b),
            (Values::OptU32(a), Values::OptU32(b)) => a.extend(b),
            (Values::U64(a), Values::U64(b)) => a.extend(b),
            (Values::OptU64(a), Values::OptU64(b)) => a.extend(b),
            (Values::F64(a), Values::F64(b)) => a.extend(b),
            (Values::OptF64(a), Values::OptF64(b)) => a.extend(b),
            (Values::Str(a), Values::Str(b)) => a.extend(b),
            (Values::OptStr(a), Values::OptStr(b)) => a.extend(b),
            _ => return false,
        }
        true
    }

    /// Row `i` as CSV text: numbers in Rust's shortest form that reads back to the same
    /// value, `true`/`false`, and an empty field for a missing value.
    pub fn text(&self, i: usize) -> String {
        fn opt<T: ToString>(v: &Option<T>) -> String {
            v.as_ref().map(|x| x.to_string()).unwrap_or_default()
        }
        match self {
            Values::Bool(v) => v[i].to_string(),
            Values::U8(v) => v[i].to_string(),
            Values::U32(v) => v[i].to_string(),
            Values::OptU32(v) => opt(&v[i]),
            Values::U64(v) => v[i].to_string(),
            Values::OptU64(v) => opt(&v[i]),
            Values::F64(v) => format!("{:?}", v[i]),
            Values::OptF64(v) => v[i].map(|x| format!("{x:?}")).unwrap_or_default(),
            Values::Str(v) => v[i].clone(),
            Values::OptStr(v) => opt(&v[i]),
        }
    }
}

/// One named column.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Name, with the unit at its end (`travel_time_s`, `accel_mps2`).
    pub name: &'static str,
    pub values: Values,
}

/// A column named `name` of the values of `it`.
pub fn col<T: ColumnType>(name: &'static str, it: impl IntoIterator<Item = T>) -> Column {
    Column {
        name,
        values: T::values(it.into_iter().collect()),
    }
}

/// A named table of columns of equal length.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The file stem (`runs` -> `runs.parquet`).
    pub name: &'static str,
    pub columns: Vec<Column>,
}

impl Table {
    /// Number of rows (that of the first column).
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.values.len())
    }

    /// Appends the rows of `other`, a table of the same columns (built by the same
    /// function), in order.
    pub fn append(&mut self, other: Table) {
        debug_assert_eq!(self.name, other.name);
        for (a, b) in self.columns.iter_mut().zip(other.columns) {
            let appended = a.name == b.name && a.values.append(b.values);
            // A bug, not bad input: both tables come from the same builder.
            assert!(appended, "column {} of table {} differs", b.name, self.name);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn append_keeps_types_and_order() {
        let mut a = Table {
            name: "t",
            columns: vec![col("x", [1u32, 2]), col("y", [Some(0.5), None])],
        };
        let b = Table {
            name: "t",
            columns: vec![col("x", [3u32]), col("y", [Some(1.5)])],
        };
        a.append(b);
        assert_eq!(a.rows(), 3);
        assert_eq!(a.columns[0].values, Values::U32(vec![1, 2, 3]));
        assert_eq!(a.columns[1].values.text(1), "");
        assert_eq!(a.columns[1].values.text(2), "1.5");
    }

    /// One column of every type, two rows: a value and (for the optional ones) a missing one.
    fn every_type(k: u8) -> Table {
        let x = u32::from(k);
        Table {
            name: "t",
            columns: vec![
                col("bool", [k == 1, false]),
                col("u8", [k, 0]),
                col("u32", [x, 0]),
                col("opt_u32", [Some(x), None]),
                col("u64", [u64::from(x), 0]),
                col("opt_u64", [Some(u64::from(x)), None]),
                col("f64", [f64::from(x) + 0.5, 0.0]),
                col("opt_f64", [Some(f64::from(x) + 0.25), None]),
                col("str", [format!("s{k}"), String::new()]),
                col("opt_str", [Some(format!("o{k}")), None]),
            ],
        }
    }

    #[test]
    fn every_column_type_appends_and_writes_its_csv_text() {
        let mut a = every_type(1);
        a.append(every_type(2));
        assert_eq!(a.rows(), 4);
        for c in &a.columns {
            assert_eq!(c.values.len(), 4, "{}", c.name);
            assert!(!c.values.is_empty());
        }
        let texts =
            |i: usize| -> Vec<String> { a.columns.iter().map(|c| c.values.text(i)).collect() };
        assert_eq!(
            texts(2),
            ["false", "2", "2", "2", "2", "2", "2.5", "2.25", "s2", "o2"],
            "row 2 is the second table's first"
        );
        assert_eq!(texts(0)[0], "true");
        assert_eq!(
            texts(3),
            ["false", "0", "0", "", "0", "", "0.0", "", "", ""],
            "a missing value is an empty field"
        );
        assert!(Values::U8(Vec::new()).is_empty());
    }

    #[test]
    fn csv_text_reads_back_to_the_same_float() {
        let x = 0.1 + 0.2;
        let v = Values::F64(vec![x]);
        assert_eq!(v.text(0).parse::<f64>().unwrap(), x);
    }
}
