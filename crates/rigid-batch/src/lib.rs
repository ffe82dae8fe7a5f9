//! # rigid-batch: structure-of-arrays kernels (to be written)
#![warn(missing_docs)]
