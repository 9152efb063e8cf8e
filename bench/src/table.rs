//! The one Markdown table helper of the reports, and the numbers they all derive: [`median`]
//! and the machine's [`load_average`].

/// A Markdown table: a header, one alignment per column (the separator line is made from
/// them), and rows that must have one cell per column.
pub struct Table {
    head: Vec<String>,
    right: Vec<bool>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column headers: the first column left-aligned (names), the others
    /// right-aligned (numbers).
    pub fn new<S: Into<String>>(head: impl IntoIterator<Item = S>) -> Table {
        let head: Vec<String> = head.into_iter().map(Into::into).collect();
        let right = (0..head.len()).map(|i| i > 0).collect();
        Table {
            head,
            right,
            rows: Vec::new(),
        }
    }

    /// Makes these columns left-aligned (text among numbers).
    pub fn left(mut self, columns: &[usize]) -> Table {
        for &c in columns {
            self.right[c] = false;
        }
        self
    }

    /// Makes every column right-aligned.
    pub fn all_right(mut self) -> Table {
        self.right.iter_mut().for_each(|r| *r = true);
        self
    }

    /// Adds a row (one cell per column: a wrong count is a bug in the report, caught here).
    pub fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) {
        let cells: Vec<String> = cells.into_iter().map(Into::into).collect();
        assert_eq!(
            cells.len(),
            self.head.len(),
            "a row of {} cells in a table of {} columns ({:?})",
            cells.len(),
            self.head.len(),
            self.head
        );
        self.rows.push(cells);
    }

    /// The table's lines, each ending in a newline.
    pub fn render(&self) -> String {
        // "| a | b |", an empty cell as "| |".
        let line = |cells: &[String]| {
            let mut l = String::from("|");
            for c in cells {
                if !c.is_empty() {
                    l.push(' ');
                    l.push_str(c);
                }
                l.push_str(" |");
            }
            l.push('\n');
            l
        };
        let mut out = line(&self.head);
        let separator: Vec<&str> = self
            .right
            .iter()
            .map(|&r| if r { "---:" } else { "---" })
            .collect();
        out.push_str(&format!("|{}|\n", separator.join("|")));
        for row in &self.rows {
            out.push_str(&line(row));
        }
        out
    }
}

/// Median of a list (NaN for an empty one).
pub fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// `/proc/loadavg`'s three averages ("" where there is none).
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_lists() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(Vec::new()).is_nan());
    }

    #[test]
    fn separator_follows_the_alignments() {
        let mut t = Table::new(["input", "n", "note"]).left(&[2]);
        t.row(["a", "1", "x"]);
        t.row(["b", "2", ""]);
        assert_eq!(
            t.render(),
            "| input | n | note |\n|---|---:|---|\n| a | 1 | x |\n| b | 2 | |\n"
        );
        assert_eq!(
            Table::new(["a", "b"]).all_right().render(),
            "| a | b |\n|---:|---:|\n"
        );
    }

    #[test]
    #[should_panic(expected = "a row of 1 cells in a table of 2 columns")]
    fn a_short_row_is_refused() {
        Table::new(["a", "b"]).row(["x"]);
    }
}
