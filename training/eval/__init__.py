"""Evaluation: people on a real camera (people-v1 boxes, :mod:`training.eval.people_eval`)."""
