"""Controllers of the stand-in package (only the abstract base class)."""
