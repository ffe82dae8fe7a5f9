//! Point kernels (to be written).
