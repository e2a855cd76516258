"""Word vectors, their similarity (Eq. 2), the MDS projection and the Mantel test of shared structure."""
