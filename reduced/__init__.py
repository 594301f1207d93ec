"""The discrete trimer model (eq:trimereom) and its analyses."""
