"""Evaluation: depth metrics, people-level errors, and prediction with a checkpoint.

``metrics`` and ``people`` are numpy only; ``inference`` (``Predictor``,
``evaluate``) imports torch.
"""
