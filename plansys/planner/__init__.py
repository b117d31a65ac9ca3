"""Planning: unified-planning engines behind one wrapper, and the ``auto`` portfolio."""
