//! A column of numbers, losslessly: integers as zigzag varints after 0, 1 or 2 rounds of
//! differences (whichever is smallest), floats as the integers `k` of `k × 2⁻places` (the finest
//! binary step every value of the column is on; the protocol's grids make that step coarse) the
//! same way, and a float column that is on no grid (NaN, infinities, −0, subnormals) as its IEEE
//! bits. Trailing zeros are left out: a column of zeros, or of one constant after differences,
//! costs a few bytes.

/// One column of a [`ColumnBlock`] (`rehab.Column`).
#[derive(Clone, PartialEq, prost::Message)]
pub struct Column {
    /// Rounds of differences taken (0, 1 or 2): `numbers` holds the values differenced `order`
    /// times, each round x[i] − x[i−1] with x[−1] = 0 (wrapping, as two's-complement i64).
    #[prost(uint32, tag = "1")]
    pub order: u32,
    /// A float column's step: value = k × 2⁻places (0 for an integer column).
    #[prost(sint32, tag = "2")]
    pub places: i32,
    /// The integers (or the floats' `k`) after differences; missing trailing ones are 0.
    #[prost(sint64, repeated, tag = "3")]
    pub numbers: Vec<i64>,
    /// A float column on no grid: every value's IEEE 754 bits (then `numbers` is empty).
    #[prost(fixed64, repeated, tag = "4")]
    pub bits: Vec<u64>,
}

/// Rows of one stream (`rehab.ColumnBlock`): `count` rows, each column the same field of every
/// row, in the order the channel's `columns` metadata names.
#[derive(Clone, PartialEq, prost::Message)]
pub struct ColumnBlock {
    /// Rows.
    #[prost(uint32, tag = "1")]
    pub count: u32,
    /// Columns.
    #[prost(message, repeated, tag = "2")]
    pub columns: Vec<Column>,
}

/// A column that cannot be read back.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ColumnError {
    /// More numbers or bits than the block has rows, or bits of the wrong count.
    #[error("column {column}: {what}")]
    Malformed {
        /// The column's index.
        column: usize,
        /// What is wrong.
        what: String,
    },
    /// The block has fewer columns than its stream's rows need.
    #[error("the block has {got} columns, its stream needs {needed}")]
    MissingColumns {
        /// Columns present.
        got: usize,
        /// Columns needed.
        needed: usize,
    },
    /// A value does not fit its field (a version above 2³², a negative count).
    #[error("column {column}: {value} does not fit the field")]
    OutOfRange {
        /// The column's index.
        column: usize,
        /// The value.
        value: i64,
    },
}

fn zigzag_len(x: i64) -> usize {
    let z = ((x << 1) ^ (x >> 63)) as u64;
    (64 - (z | 1).leading_zeros() as usize).div_ceil(7)
}

/// The `order`-th differences of `v` (wrapping: any i64 round-trips).
fn differences(v: &[i64], order: u32) -> Vec<i64> {
    let mut d = v.to_vec();
    for _ in 0..order {
        for i in (1..d.len()).rev() {
            d[i] = d[i].wrapping_sub(d[i - 1]);
        }
    }
    d
}

fn undo_differences(d: &mut [i64], order: u32) {
    for _ in 0..order {
        for i in 1..d.len() {
            d[i] = d[i].wrapping_add(d[i - 1]);
        }
    }
}

fn without_trailing_zeros(mut v: Vec<i64>) -> Vec<i64> {
    while v.last() == Some(&0) {
        v.pop();
    }
    v
}

impl Column {
    /// An integer column.
    pub fn of_integers(values: &[i64]) -> Self {
        let (order, numbers) = (0..=2)
            .map(|order| (order, without_trailing_zeros(differences(values, order))))
            .min_by_key(|(_, d)| d.iter().map(|&x| zigzag_len(x)).sum::<usize>())
            .unwrap_or_default();
        Self {
            order,
            places: 0,
            numbers,
            bits: Vec::new(),
        }
    }

    /// A float column: on the finest binary step all its values share, else as bits.
    pub fn of_floats(values: &[f64]) -> Self {
        match grid_integers(values) {
            Some((places, k)) => Self {
                places,
                ..Self::of_integers(&k)
            },
            None => Self {
                order: 0,
                places: 0,
                numbers: Vec::new(),
                bits: values.iter().map(|x| x.to_bits()).collect(),
            },
        }
    }

    /// The integers of an integer column of `count` rows (column `index`, for errors).
    pub fn integers(&self, count: usize, index: usize) -> Result<Vec<i64>, ColumnError> {
        let malformed = |what: String| ColumnError::Malformed {
            column: index,
            what,
        };
        if !self.bits.is_empty() {
            return Err(malformed("an integer column holds float bits".into()));
        }
        if self.numbers.len() > count {
            return Err(malformed(format!(
                "{} numbers in a block of {count} rows",
                self.numbers.len()
            )));
        }
        if self.order > 2 {
            return Err(malformed(format!("differences of order {}", self.order)));
        }
        let mut v = self.numbers.clone();
        v.resize(count, 0);
        undo_differences(&mut v, self.order);
        Ok(v)
    }

    /// The floats of a float column of `count` rows (column `index`, for errors).
    pub fn floats(&self, count: usize, index: usize) -> Result<Vec<f64>, ColumnError> {
        if !self.bits.is_empty() {
            if self.bits.len() != count {
                return Err(ColumnError::Malformed {
                    column: index,
                    what: format!(
                        "{} values' bits in a block of {count} rows",
                        self.bits.len()
                    ),
                });
            }
            return Ok(self.bits.iter().map(|&b| f64::from_bits(b)).collect());
        }
        if !(-MAX_PLACES..=MAX_PLACES).contains(&self.places) {
            return Err(ColumnError::Malformed {
                column: index,
                what: format!("a step of 2^-{}", self.places),
            });
        }
        let step = pow2(-self.places);
        Ok(self
            .integers(count, index)?
            .into_iter()
            .map(|k| k as f64 * step)
            .collect())
    }
}

/// The steps a float column may use: 2^±1000 (beyond, its values go as bits).
const MAX_PLACES: i32 = 1000;

/// 2^e for |e| ≤ 1022, exactly.
fn pow2(e: i32) -> f64 {
    f64::from_bits(((1023 + i64::from(e)) as u64) << 52)
}

/// The finest binary step all `values` are on, and each value's count of it; `None` where a value
/// is NaN, infinite, −0 or subnormal, or a count would not fit 62 bits.
fn grid_integers(values: &[f64]) -> Option<(i32, Vec<i64>)> {
    // Each nonzero value is m × 2^lsb with m odd; the column's step is the smallest lsb.
    let mut places = i32::MIN;
    for &x in values {
        if x == 0.0 {
            if x.is_sign_negative() {
                return None;
            }
            continue;
        }
        let (_, lsb, _) = decompose(x)?;
        places = places.max(-lsb);
    }
    if places == i32::MIN {
        return Some((0, vec![0; values.len()]));
    }
    if !(-MAX_PLACES..=MAX_PLACES).contains(&places) {
        return None;
    }
    let mut k = Vec::with_capacity(values.len());
    for &x in values {
        if x == 0.0 {
            k.push(0);
            continue;
        }
        let (m, lsb, negative) = decompose(x)?;
        let shift = u32::try_from(lsb + places).ok()?;
        if 64 - m.leading_zeros() + shift > 62 {
            return None;
        }
        let magnitude = i64::try_from(m << shift).ok()?;
        k.push(if negative { -magnitude } else { magnitude });
    }
    Some((places, k))
}

/// A finite, normal, nonzero float as (odd m, lsb, sign) with |x| = m × 2^lsb.
fn decompose(x: f64) -> Option<(u64, i32, bool)> {
    let bits = x.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as i32;
    if exponent == 0 || exponent == 0x7ff {
        return None;
    }
    let mantissa = (bits & ((1 << 52) - 1)) | (1 << 52);
    let tz = mantissa.trailing_zeros();
    Some((
        mantissa >> tz,
        exponent - 1075 + tz as i32,
        x.is_sign_negative(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip(values: &[f64]) -> Column {
        let c = Column::of_floats(values);
        let back = c.floats(values.len(), 0).unwrap_or_default();
        assert_eq!(
            back.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            values.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            "{values:?} came back as {back:?}"
        );
        c
    }

    #[test]
    fn floats_come_back_bit_for_bit_whatever_they_are() {
        round_trip(&[]);
        round_trip(&[0.0, 0.0, 0.0]);
        round_trip(&[0.1, 0.2, 0.30000000000000004, -7.5, 1e300, 1e-300]);
        round_trip(&[1e9, 1e9, 2e9]);
        round_trip(&[f64::MAX, f64::MIN_POSITIVE]);
        let odd = round_trip(&[1.0, f64::NAN, -0.0, 5e-324, f64::INFINITY]);
        assert_eq!(odd.bits.len(), 5, "NaN, −0 and subnormals go as bits");
        let noise: Vec<f64> = (0..1000).map(|i| (f64::from(i) * 0.731).sin()).collect();
        round_trip(&noise);
    }

    #[test]
    fn values_on_a_grid_take_a_byte_or_two() {
        use prost::Message;
        let step = 2f64.powi(-20);
        let ramp: Vec<f64> = (0..1000)
            .map(|i| 0.1 + f64::from(i) * 37.0 * step)
            .collect();
        let on_grid: Vec<f64> = ramp.iter().map(|x| (x / step).round() * step).collect();
        let c = round_trip(&on_grid);
        assert_eq!(c.places, 20);
        assert!(c.encoded_len() < 50, "a ramp: {} bytes", c.encoded_len());
        let constant = round_trip(&[3.25; 1000]);
        assert!(
            constant.encoded_len() < 10,
            "{} bytes",
            constant.encoded_len()
        );
    }

    #[test]
    fn integers_come_back_and_malformed_columns_are_refused() {
        let v = [0, 1, 2, 3, i64::MAX, i64::MIN, -5];
        let c = Column::of_integers(&v);
        assert_eq!(c.integers(v.len(), 3), Ok(v.to_vec()));
        assert!(matches!(
            c.integers(2, 3),
            Err(ColumnError::Malformed { column: 3, .. })
        ));
        let bits = Column::of_floats(&[f64::NAN, 1.0]);
        assert!(bits.floats(3, 0).is_err(), "bits of the wrong count");
        assert!(bits.integers(2, 0).is_err());
        let bad_order = Column {
            order: 7,
            ..Column::of_integers(&[1, 2])
        };
        assert!(bad_order.integers(2, 0).is_err());
        let far = Column {
            places: 5000,
            ..Column::of_floats(&[1.5])
        };
        assert!(far.floats(1, 0).is_err());
    }
}
