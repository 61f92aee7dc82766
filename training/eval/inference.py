"""Prediction and evaluation with a trained generator (at each image's native resolution)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Sequence

import cv2
import numpy as np
import torch

from ..camera import DEFAULT_HFOV_DEG, as_intrinsics, focal_from_hfov, from_canonical, hfov_intrinsics, input_focal
from ..data.dataset import rgb_to_tensor
from ..data.resize import resize_nearest, resize_rgb
from ..data.sample import SampleSource, source_intrinsics
from ..data.synthgen import synthgen_frame_labels
from ..model.checkpoints import checkpoint_camera
from ..model.pix2pix import Pix2PixModel
from .metrics import MetricAccumulator


class Predictor:
    """Metric depth from RGB with a checkpoint's generator.

    Parameters
    ----------
    checkpoint : path-like
    device : str, optional
        Overrides the checkpoint's ``device``.

    Attributes
    ----------
    size : int
        Model input size S.
    encoding : DepthEncoding
        The encoding the model was trained with (inverted by :meth:`predict`).
    camera : dict
        The checkpoint's camera (:func:`training.model.checkpoints.checkpoint_camera`):
        ``aware`` and ``canonical_focal`` (pixels at ``size``).
    camera_aware : bool
    """

    def __init__(self, checkpoint: str | os.PathLike, device: str | None = None) -> None:
        self.model, ckpt = Pix2PixModel.load(checkpoint, is_train=False, device=device)
        self.model.eval()
        self.cfg, self.encoding, self.size = self.model.cfg, self.model.encoding, self.model.cfg.size
        self.epoch = int(ckpt.get("epoch", 0))
        self.camera = checkpoint_camera(ckpt, checkpoint)
        self.camera_aware = bool(self.camera["aware"])

    @torch.no_grad()
    def predict(self, rgb: np.ndarray, mask: np.ndarray | None = None,
                previous: Sequence[np.ndarray] | None = None, K: Any = None) -> np.ndarray:
        """Depth in metres for one image of any size.

        The image is resized to S x S, the prediction decoded and resized back
        (bilinear: the predicted depth is finite and smooth).  A camera-aware model
        predicts canonical depth; it is brought back to the metres of this camera
        with ``K`` (:func:`training.camera.from_canonical`).

        Parameters
        ----------
        rgb : (H, W, 3) uint8
        mask : (H, W) bool, optional
            Gate input (synthgen ROI); None -> all ones (real photos).
        previous : sequence of (H, W, 3) uint8, optional
            Temporal model: the k previous frames, nearest first.  None (or
            fewer than k): the current frame (or the last given one) is repeated,
            i.e. single-frame prediction.
        K : (3, 3) array or (fx, fy, cx, cy), optional
            The image's intrinsics in its own pixels (only a camera-aware model uses
            them).  None: the default camera, :data:`training.camera.DEFAULT_HFOV_DEG`.

        Returns
        -------
        (H, W) float32 metres in [encoding.lower, encoding.max_depth] (scaled by
        ``f / canonical_focal`` for a camera-aware model)
        """
        h, w = rgb.shape[:2]
        x = rgb_to_tensor(resize_rgb(rgb, self.size, self.size))[None]
        k = self.cfg.temporal_frames
        if k > 0 and previous:
            prev = [rgb_to_tensor(resize_rgb(p, self.size, self.size))[None] for p in list(previous)[:k]]
            prev += [prev[-1]] * (k - len(prev))
            x = torch.cat([x, *prev], dim=1)
        gate = None
        if mask is not None and self.cfg.use_roi_mask:
            m = resize_nearest(np.asarray(mask, dtype=bool), self.size, self.size)
            gate = torch.from_numpy(m.astype(np.float32))[None, None]
        enc = self.model.predict_encoded(x, gate)[0, 0].float().cpu().numpy()
        depth = self.encoding.decode(enc)
        if self.camera_aware:
            fx = as_intrinsics(K)[0, 0] if K is not None else focal_from_hfov(w, DEFAULT_HFOV_DEG)
            depth = from_canonical(depth, input_focal(fx, w, h, self.size, "squash"), self.camera["canonical_focal"])
        if (h, w) != depth.shape:
            depth = cv2.resize(depth, (w, h), interpolation=cv2.INTER_LINEAR)
        return depth.astype(np.float32)


def evaluate(predictor: Predictor, source: SampleSource, mask_mode: str = "roi", *, eigen_crop: bool = False,
             median_scaling: bool = False, min_depth: float = 1e-3, max_depth: float | None = None,
             limit: int | None = None, progress: bool = True, align: str | Sequence[str] = "none",
             people: bool = False, people_align: str | None = None, K: Any = None,
             hfov: float | None = None) -> dict[str, Any]:
    """Metrics of ``predictor`` on ``source`` at native resolution, valid (ROI) pixels only.

    Parameters
    ----------
    mask_mode : {"roi", "ones"}
        Gate input: the sample's valid mask restricted to depths the model's
        encoding represents (``<= max_depth``; exactly the training mask), or all
        ones (what a real photo gets).  The metric mask is always the valid mask.
    min_depth, max_depth : float
        Metric caps; ``max_depth`` None -> the model's encoding max_depth.
    limit : int, optional
        Evaluate only the first ``limit`` samples.
    align : str or sequence of str
        Per-image alignment(s) of the prediction before the metrics
        (:func:`training.eval.metrics.align_prediction`): ``none`` (metric), ``median``,
        ``lsq`` (MiDaS scale and shift in disparity); ``"all"`` = all three.  The
        first one fills ``metrics`` / ``per_image``; every one is in ``by_align``.
        ``median_scaling`` = True is the same as ``align="median"``.
    people : bool
        Also the people-level evaluation (:func:`training.eval.people.person_errors`):
        synthgen data only (needs the instance pass and the frame metadata).
    people_align : str or sequence of str, optional
        Alignment(s) applied to the depth map before the people-level errors
        (default: the first of ``align``); the first fills ``people`` / ``persons``,
        every one is in ``people_by_align``.
    K, hfov : optional
        The camera of every frame (a camera-aware model only): a (3, 3) ``K`` in the
        frames' pixels, or a horizontal field of view in degrees.  Neither: each
        frame's own intrinsics (:func:`frame_intrinsics`).

    Returns
    -------
    dict with ``metrics`` (means, ``n_images``, ``n_skipped``), ``per_image``
    (``{key: metrics}``), ``by_align`` (``{align: {metrics, per_image}}``), ``settings``
    and, with ``people``, ``people`` (:func:`training.eval.people.summarize_people`).
    """
    from tqdm import tqdm

    from .metrics import ALIGNMENTS

    aligns = list(ALIGNMENTS) if align == "all" else [align] if isinstance(align, str) else list(align)
    if median_scaling and aligns == ["none"]:
        aligns = ["median"]
    for a in aligns:
        if a not in ALIGNMENTS:
            raise ValueError(f"alignment {a!r}: must be one of {', '.join(ALIGNMENTS)}")
    max_depth = predictor.encoding.max_depth if max_depth is None else max_depth
    accs = {a: MetricAccumulator(min_depth=min_depth, max_depth=max_depth, eigen_crop=eigen_crop, align=a)
            for a in aligns}
    n = len(source) if limit is None else min(limit, len(source))
    per_image: dict[str, dict[str, Any]] = {a: {} for a in aligns}
    p_aligns = ([aligns[0]] if people_align is None else [people_align] if isinstance(people_align, str)
                else list(people_align))
    persons: dict[str, list[dict[str, Any]]] = {a: [] for a in p_aligns}
    if people:
        from .people import person_errors
    aware = bool(getattr(predictor, "camera_aware", False))
    for i in tqdm(range(n), desc="evaluate", disable=not progress, leave=False):
        s = source.load(i)
        # the gate gets what it got in training: valid AND representable by the encoding
        gate = (s.valid & predictor.encoding.valid(s.depth)) if mask_mode == "roi" else None
        if aware:
            cam = frame_intrinsics(source, i, s.rgb.shape[1], s.rgb.shape[0], K, hfov)
            pred = predictor.predict(s.rgb, gate, K=cam)
        else:
            pred = predictor.predict(s.rgb, gate)
        key = s.key or str(i)
        for a in aligns:
            per_image[a][key] = accs[a].add(pred, s.depth, s.valid)
        if people:
            instance, meta = synthgen_frame_labels(source, i)
            for a in p_aligns:
                persons[a] += person_errors(pred, s.depth, instance, meta, valid=s.valid, align=a,
                                            min_depth=min_depth, max_depth=max_depth, key=key)
    by_align = {a: {"metrics": accs[a].summary(), "per_image": per_image[a]} for a in aligns}
    out = {"metrics": by_align[aligns[0]]["metrics"], "per_image": per_image[aligns[0]], "by_align": by_align,
           "settings": {"mask": mask_mode, "eigen_crop": eigen_crop, "median_scaling": aligns[0] == "median",
                        "align": aligns, "min_depth": min_depth, "max_depth": max_depth, "size": predictor.size,
                        "encoding": predictor.encoding.to_dict(), "epoch": predictor.epoch,
                        "camera": getattr(predictor, "camera", {"aware": False})
                        | {"K": None if K is None else np.asarray(K).tolist(), "hfov": hfov}}}
    if people:
        from .people import summarize_people

        by = {a: summarize_people(persons[a]) | {"align": a} for a in p_aligns}
        out["people"], out["people_by_align"], out["persons"] = by[p_aligns[0]], by, persons[p_aligns[0]]
    return out


def frame_intrinsics(source: Any, index: int, width: int, height: int, K: Any = None,
                     hfov: float | None = None) -> np.ndarray | None:
    """The camera of frame ``index``: ``K`` if given, else ``hfov``, else the source's own, else None (default).

    Returns
    -------
    (3, 3) float64 in the frame's pixels, or None (no camera known: the predictor
    assumes :data:`training.camera.DEFAULT_HFOV_DEG`).
    """
    if K is not None:
        return as_intrinsics(K)
    if hfov is not None:
        return hfov_intrinsics(width, height, hfov)
    own = source_intrinsics(source, index)
    return None if own is None else as_intrinsics(own)


def read_image(path: str | os.PathLike) -> np.ndarray | None:
    """(H, W, 3) uint8 RGB, or None if unreadable (any format OpenCV decodes)."""
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    return None if img is None else np.ascontiguousarray(img[..., ::-1])


def output_stems(paths: Sequence[str | os.PathLike]) -> list[str]:
    """File stems for outputs, de-duplicated (``a``, ``a_1``, ...)."""
    seen: dict[str, int] = {}
    stems = []
    for p in paths:
        stem = Path(p).stem
        k = seen.get(stem, 0)
        seen[stem] = k + 1
        stems.append(stem if k == 0 else f"{stem}_{k}")
    return stems

