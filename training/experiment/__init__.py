"""The transfer-learning experiment: ``plan`` (arms, budgets, the validated plan), ``run``
(the resumable runs and their evaluations) and ``report`` (intervals, ``results.md``, plots)."""
