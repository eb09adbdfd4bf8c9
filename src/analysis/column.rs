//! History columns as one table: each column is one [`Column`] — its name in files, its unit,
//! what it means, and how its value is read from a sample of the measurements — so that the
//! CSV header, the summary, the viewer's plots and the reports all read the same entry.
//!
//! A protocol's table is a list of columns over its sample type (the world's own columns are
//! [`super::record::world_columns`], a biaxial test's [`super::biaxial::columns`]); the
//! [`History`](super::History) keeps each column's [`ColumnInfo`] beside the rows.

use std::borrow::Cow;
use std::fmt;

use crate::sim::BreakMode;

/// What a column is: its name (the CSV header), its unit and its meaning.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColumnInfo {
    /// The name in files, e.g. `sin_phi` or `wall_top_stress`.
    pub name: Cow<'static, str>,
    /// The unit of its values (`""` for a number without one, `"deg"` for degrees).
    pub unit: &'static str,
    /// What the value is, in a sentence.
    pub doc: Cow<'static, str>,
}

/// How a column reads its value from a sample.
enum Read<S> {
    /// A quantity of the whole sample.
    Of(fn(&S) -> f64),
    /// A quantity of the wall with this index.
    OfWall(fn(&S, usize) -> f64, usize),
    /// A quantity of this failure mode of the bonds.
    OfMode(fn(&S, BreakMode) -> f64, BreakMode),
}

impl<S> Clone for Read<S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S> Copy for Read<S> {}

/// One column of a history table over samples of type `S`: what it is and how to read it.
pub struct Column<S> {
    /// Name, unit and meaning.
    pub info: ColumnInfo,
    read: Read<S>,
}

impl<S> Clone for Column<S> {
    fn clone(&self) -> Self {
        Self {
            info: self.info.clone(),
            read: self.read,
        }
    }
}

impl<S> fmt::Debug for Column<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_tuple("Column").field(&self.info.name).finish()
    }
}

impl<S> Column<S> {
    /// A column named `name` (unit `unit`, meaning `doc`) whose value is `read` of the sample.
    pub fn new(
        name: &'static str,
        unit: &'static str,
        doc: &'static str,
        read: fn(&S) -> f64,
    ) -> Self {
        Self::with(
            Cow::Borrowed(name),
            unit,
            Cow::Borrowed(doc),
            Read::Of(read),
        )
    }

    /// The column `name` of wall `index`, whose value is `read(sample, index)`.
    pub fn of_wall(
        index: usize,
        name: String,
        unit: &'static str,
        doc: String,
        read: fn(&S, usize) -> f64,
    ) -> Self {
        Self::with(name.into(), unit, doc.into(), Read::OfWall(read, index))
    }

    /// The column `name` of failure mode `mode`, whose value is `read(sample, mode)`.
    pub fn of_mode(
        mode: BreakMode,
        name: String,
        unit: &'static str,
        doc: String,
        read: fn(&S, BreakMode) -> f64,
    ) -> Self {
        Self::with(name.into(), unit, doc.into(), Read::OfMode(read, mode))
    }

    fn with(
        name: Cow<'static, str>,
        unit: &'static str,
        doc: Cow<'static, str>,
        read: Read<S>,
    ) -> Self {
        Self {
            info: ColumnInfo { name, unit, doc },
            read,
        }
    }

    /// The column's value in `sample`.
    pub fn value(&self, sample: &S) -> f64 {
        match self.read {
            Read::Of(read) => read(sample),
            Read::OfWall(read, index) => read(sample, index),
            Read::OfMode(read, mode) => read(sample, mode),
        }
    }
}

/// One row of `columns`: each column's value in `sample`, in order.
pub fn row_of<S>(columns: &[Column<S>], sample: &S) -> Vec<f64> {
    columns.iter().map(|column| column.value(sample)).collect()
}

/// The [`ColumnInfo`] of each of `columns`.
pub fn infos<S>(columns: &[Column<S>]) -> Vec<ColumnInfo> {
    columns.iter().map(|column| column.info.clone()).collect()
}
