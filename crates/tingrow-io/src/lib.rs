//! Placeholder: the readers and writers land here.
