//! Rotation kernels (to be written).
