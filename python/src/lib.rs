//! Placeholder: the PyO3 module lands here.
