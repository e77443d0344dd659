//! Typed requests (filled in below).
