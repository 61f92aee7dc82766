"""Data: every RGB-D source as one sample structure, and the torch ``Dataset`` over it.

``registry`` (the data kinds, :func:`~training.data.registry.open_source`,
:func:`~training.data.registry.detect_kind`), ``sample`` (``DepthSample``, the
source protocol), ``checks``, ``decode``, ``overlap``, ``resize``: numpy only.  One
module per source: ``synthgen``, ``nyu_mat``, ``nyu_labeled``, ``lidar``,
``nyu_mini``, ``pairs``.  ``dataset`` (``DepthDataset``) imports torch.
"""
