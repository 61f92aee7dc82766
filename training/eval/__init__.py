"""Evaluation: depth metrics, people-level errors, and prediction with a checkpoint.

``metrics`` and ``people`` are numpy only; ``inference`` (``Predictor``,
``evaluate``) imports torch.  People on a real camera (people-v1 boxes): ``people_boxes``
(the estimator), ``people_stats`` (summaries, bootstrap CIs, paired tests), ``people_eval``
(the rows and baselines), ``people_report`` (tables) and ``people_cli`` (``evaluate --data
PEOPLE.json``); numpy only except where a checkpoint is loaded.
"""
