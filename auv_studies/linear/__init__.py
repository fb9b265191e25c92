"""Linear analysis of the plant at the cruise trim and of the controllers on it (pure)."""
