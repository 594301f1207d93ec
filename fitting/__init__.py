"""From centroid traces to discrete-model parameters and predictions (app:comsolfit)."""
from .fit import FitResult, fit_traces
from .predict import predict_steady_amplitude
from .traces import CentroidTraces, TraceError, load_traces

__all__ = ["CentroidTraces", "TraceError", "load_traces", "fit_traces", "FitResult",
           "predict_steady_amplitude"]
