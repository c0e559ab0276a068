//! Means with standard errors from block averages (Flyvbjerg & Petersen 1989): a correlated
//! series is cut into blocks longer than its correlation time; the blocks' means are then
//! independent and their spread gives the standard error.

use crate::error::{Error, Result};

/// A mean and its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockAverage {
    /// Mean of all samples.
    pub mean: f64,
    /// Standard error of the mean, from the spread of the block means.
    pub error: f64,
}

/// Mean and standard error of `samples` cut into `blocks` equal blocks (the remainder at the
/// end is dropped). Refuses fewer than two blocks or fewer samples than blocks.
///
/// ```
/// use lbmd::observables::block_average;
/// let b = block_average(&[1.0, 2.0, 3.0, 4.0], 2).unwrap();
/// assert_eq!(b.mean, 2.5);
/// assert_eq!(b.error, 1.0);
/// assert!(block_average(&[1.0], 2).is_err());
/// ```
pub fn block_average(samples: &[f64], blocks: usize) -> Result<BlockAverage> {
    if blocks < 2 {
        return Err(Error::invalid("blocks", blocks, ">= 2 (the error comes from the spread of block means)"));
    }
    if samples.len() < blocks {
        return Err(Error::invalid("samples", samples.len(), format!(">= {blocks}, one per block at least")));
    }
    let len = samples.len() / blocks;
    let means: Vec<f64> = samples.chunks_exact(len).take(blocks).map(|b| b.iter().sum::<f64>() / len as f64).collect();
    let mean = means.iter().sum::<f64>() / blocks as f64;
    let var = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (blocks - 1) as f64;
    Ok(BlockAverage { mean, error: (var / blocks as f64).sqrt() })
}
