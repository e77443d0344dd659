//! Input files read once (filled in below).
