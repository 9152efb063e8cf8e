//! Growth over a subset of the points, and which of its triangles are final for the whole set.
//! (Filled in below.)
