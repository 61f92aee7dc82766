"""``python -m training localize``: person boxes and depth -> the anonymous ground-plane record.

:mod:`~training.localize.inputs` (MOTChallenge boxes, frames, intrinsics, pose, oracle depth),
:mod:`~training.localize.pipeline` (placing boxes, the ground-plane fit, headings),
:mod:`~training.localize.outputs` (tracks, scene record, top-down map PNG and GIF),
:mod:`~training.localize.check` (errors against a people-v1 truth file),
:mod:`~training.localize.cli` (the command).
"""
