"""From centroid traces to discrete-model parameters and predictions."""
