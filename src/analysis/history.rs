//! [`History`]: a time series of named measurements, one row per output step.

use super::column::ColumnInfo;
use crate::protocol::Stage;

/// Name of the stage column of a protocol's history: the stage's index in the rows, its name
/// in files.
pub const STAGE: &str = "stage";

/// Columns (each described by its [`ColumnInfo`]) and one row of values per output step. A
/// history of a protocol with stages also knows the stage of each row (its [`STAGE`] column is
/// written as the stage's name).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct History {
    columns: Vec<ColumnInfo>,
    rows: Vec<Vec<f64>>,
    stages: Vec<Option<Stage>>,
}

impl History {
    /// An empty history with these columns (from a table, e.g.
    /// [`super::record::columns`]).
    pub fn new(columns: Vec<ColumnInfo>) -> Self {
        Self {
            columns,
            ..Self::default()
        }
    }

    /// Appends a row (one value per column) and the stage it was measured in, if any.
    pub fn push(&mut self, row: Vec<f64>, stage: Option<Stage>) {
        debug_assert_eq!(row.len(), self.columns.len());
        self.rows.push(row);
        self.stages.push(stage);
    }

    /// This history's columns with `rows` and their `stages` instead of its own (a saved
    /// record of the same table, `export::checkpoint::load`); an error if a row has not
    /// one value per column or the stages do not match the rows.
    pub fn with_rows(
        self,
        rows: Vec<Vec<f64>>,
        stages: Vec<Option<Stage>>,
    ) -> Result<Self, String> {
        if stages.len() != rows.len() {
            return Err(format!("{} rows but {} stages", rows.len(), stages.len()));
        }
        if let Some(k) = rows.iter().position(|r| r.len() != self.columns.len()) {
            return Err(format!(
                "row {k} has {} values for {} columns",
                rows[k].len(),
                self.columns.len()
            ));
        }
        Ok(Self {
            columns: self.columns,
            rows,
            stages,
        })
    }

    /// The stage of every row, for a protocol with stages.
    pub fn stages(&self) -> &[Option<Stage>] {
        &self.stages
    }

    /// The stage of row `index`, for a protocol with stages.
    pub fn stage(&self, index: usize) -> Option<Stage> {
        self.stages.get(index).copied().flatten()
    }

    /// The columns.
    pub fn columns(&self) -> &[ColumnInfo] {
        &self.columns
    }

    /// Where column `name` is, if the history has it.
    pub fn position(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c.name == name)
    }

    /// The rows, oldest first.
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// The values of column `name`, if it exists.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let index = self.position(name)?;
        Some(self.rows.iter().map(|row| row[index]).collect())
    }
}
