//! Tables built by scripts: rows of cells, written as CSV or Markdown.

use rhai::Dynamic;

use super::convert::cell;

/// A table with named columns.
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows, already formatted.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// Empty table.
    pub fn new(columns: Vec<String>) -> Table {
        Table {
            columns,
            rows: Vec::new(),
        }
    }

    /// Append a row (numbers are formatted with [`cell`]).
    pub fn push(&mut self, row: &[Dynamic]) -> Result<(), String> {
        if row.len() != self.columns.len() {
            return Err(format!(
                "row has {} cells, the table has {} columns ({})",
                row.len(),
                self.columns.len(),
                self.columns.join(", ")
            ));
        }
        self.rows.push(row.iter().map(cell).collect());
        Ok(())
    }

    /// GitHub-flavoured Markdown.
    pub fn markdown(&self) -> String {
        let esc = |s: &str| s.replace('|', "\\|");
        let mut s = String::new();
        s.push_str("| ");
        s.push_str(
            &self
                .columns
                .iter()
                .map(|c| esc(c))
                .collect::<Vec<_>>()
                .join(" | "),
        );
        s.push_str(" |\n|");
        for _ in &self.columns {
            s.push_str("---|");
        }
        s.push('\n');
        for r in &self.rows {
            s.push_str("| ");
            s.push_str(&r.iter().map(|c| esc(c)).collect::<Vec<_>>().join(" | "));
            s.push_str(" |\n");
        }
        s
    }
}
