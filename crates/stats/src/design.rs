//! Categorical factors and treatment-coded fixed-effects design matrices.

use crate::error::{Result, StatsError};
use nalgebra::DMatrix;
use serde::Serialize;

/// A categorical predictor: its level names (the first is the reference level) and, for
/// each observation, the index of its level.
#[derive(Debug, Clone, PartialEq)]
pub struct Factor {
    name: String,
    levels: Vec<String>,
    codes: Vec<usize>,
}

impl Factor {
    /// A factor from explicit levels and per-observation level indices.
    ///
    /// Fails if there are fewer than two levels, duplicate level names, or a code outside
    /// the levels.
    pub fn new(name: impl Into<String>, levels: Vec<String>, codes: Vec<usize>) -> Result<Self> {
        let name = name.into();
        if levels.len() < 2 {
            return Err(StatsError::InvalidData(format!(
                "factor `{name}` needs at least two levels, has {}",
                levels.len()
            )));
        }
        for (i, l) in levels.iter().enumerate() {
            if levels[..i].contains(l) {
                return Err(StatsError::InvalidData(format!(
                    "factor `{name}`: duplicate level `{l}`"
                )));
            }
        }
        if let Some(&bad) = codes.iter().find(|&&c| c >= levels.len()) {
            return Err(StatsError::InvalidData(format!(
                "factor `{name}`: level index {bad} outside {} levels",
                levels.len()
            )));
        }
        Ok(Self {
            name,
            levels,
            codes,
        })
    }

    /// A factor whose levels are the distinct values of a numeric column in ascending order
    /// (as R's `factor()` orders numbers), labelled by `label`.
    pub fn from_numeric(
        name: impl Into<String>,
        values: &[f64],
        label: impl Fn(f64) -> String,
    ) -> Result<Self> {
        let name = name.into();
        if values.iter().any(|v| !v.is_finite()) {
            return Err(StatsError::InvalidData(format!(
                "factor `{name}`: non-finite value"
            )));
        }
        let mut distinct: Vec<f64> = values.to_vec();
        distinct.sort_by(f64::total_cmp);
        distinct.dedup();
        let codes = values
            .iter()
            .map(|v| distinct.iter().position(|d| d == v).unwrap_or(0))
            .collect();
        let levels = distinct.iter().map(|&v| label(v)).collect();
        Self::new(name, levels, codes)
    }

    /// Name of the factor.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Level names; `levels()[0]` is the reference level of the treatment coding.
    pub fn levels(&self) -> &[String] {
        &self.levels
    }

    /// Level index of every observation.
    pub fn codes(&self) -> &[usize] {
        &self.codes
    }
}

/// One model term (a factor) and the design columns that code it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Term {
    /// Factor name.
    pub name: String,
    /// All levels, the reference first.
    pub levels: Vec<String>,
    /// Design column of each non-reference level: `columns[j]` codes `levels[j + 1]`.
    pub columns: Vec<usize>,
}

impl Term {
    /// Design column of `level`, or `None` for the reference level.
    pub fn column_of(&self, level: usize) -> Option<usize> {
        level
            .checked_sub(1)
            .and_then(|j| self.columns.get(j).copied())
    }
}

/// A fixed-effects design: intercept plus treatment-coded (dummy) columns of each factor.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// The `n x p` design matrix.
    pub matrix: DMatrix<f64>,
    /// Column names: `(Intercept)`, then `<factor><level>` (R's naming).
    pub column_names: Vec<String>,
    /// The factor terms and their columns.
    pub terms: Vec<Term>,
}

impl Design {
    /// Intercept plus treatment coding of every factor (R's `contr.treatment`): the
    /// intercept is the mean response at all reference levels, and each dummy column the
    /// difference of one level from its factor's reference.
    pub fn treatment(n_obs: usize, factors: &[Factor]) -> Result<Self> {
        if let Some(f) = factors.iter().find(|f| f.codes.len() != n_obs) {
            return Err(StatsError::InvalidData(format!(
                "factor `{}` has {} values for {n_obs} observations",
                f.name,
                f.codes.len()
            )));
        }
        let p = 1 + factors.iter().map(|f| f.levels.len() - 1).sum::<usize>();
        let mut matrix = DMatrix::zeros(n_obs, p);
        let mut column_names = vec!["(Intercept)".to_string()];
        let mut terms = Vec::with_capacity(factors.len());
        matrix.column_mut(0).fill(1.0);
        let mut col = 1;
        for f in factors {
            let mut columns = Vec::with_capacity(f.levels.len() - 1);
            for (j, level) in f.levels.iter().enumerate().skip(1) {
                for (i, &c) in f.codes.iter().enumerate() {
                    if c == j {
                        matrix[(i, col)] = 1.0;
                    }
                }
                column_names.push(format!("{}{}", f.name, level));
                columns.push(col);
                col += 1;
            }
            terms.push(Term {
                name: f.name.clone(),
                levels: f.levels.clone(),
                columns,
            });
        }
        Ok(Self {
            matrix,
            column_names,
            terms,
        })
    }

    /// The term called `name`.
    pub fn term(&self, name: &str) -> Result<&Term> {
        self.terms
            .iter()
            .find(|t| t.name == name)
            .ok_or_else(|| StatsError::UnknownTerm(name.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn treatment_coding_matches_r() {
        let mass =
            Factor::from_numeric("mass", &[85.0, 0.0, 123.0, 0.0], |v| format!("{v}")).unwrap();
        assert_eq!(mass.levels(), ["0", "85", "123"]);
        assert_eq!(mass.codes(), [1, 0, 2, 0]);
        let strain = Factor::new("strain", vec!["a".into(), "b".into()], vec![0, 1, 1, 0]).unwrap();
        let d = Design::treatment(4, &[mass, strain]).unwrap();
        assert_eq!(
            d.column_names,
            ["(Intercept)", "mass85", "mass123", "strainb"]
        );
        let expected = DMatrix::from_row_slice(
            4,
            4,
            &[
                1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0,
            ],
        );
        assert_eq!(d.matrix, expected);
        assert_eq!(d.term("mass").unwrap().columns, [1, 2]);
        assert_eq!(d.term("mass").unwrap().column_of(0), None);
        assert_eq!(d.term("strain").unwrap().column_of(1), Some(3));
        assert!(d.term("rat").is_err());
    }

    #[test]
    fn rejects_bad_factors() {
        assert!(Factor::new("f", vec!["a".into()], vec![0]).is_err());
        assert!(Factor::new("f", vec!["a".into(), "a".into()], vec![0]).is_err());
        assert!(Factor::new("f", vec!["a".into(), "b".into()], vec![2]).is_err());
        assert!(Factor::from_numeric("f", &[1.0, f64::NAN], |v| format!("{v}")).is_err());
        let f = Factor::new("f", vec!["a".into(), "b".into()], vec![0, 1]).unwrap();
        assert!(Design::treatment(3, &[f]).is_err());
    }
}
