"""The picture of docs/format.md's extra passes: RGB, forward flow (with the colour wheel),
surface normals and the crowd density map of one frame.

    synthgen render --passes flow,normal --crowd 80 --frames 2 --sequences 1 --resolution 320x240 --samples 16 --seed 3 --out /tmp/p
    python scripts/passes_sheet.py /tmp/p docs/images/passes_flow_normal_density.png
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def main(root: str, out: str, frame: int = 0) -> None:
    import cv2

    import synthgen
    from synthgen.tools.colorize import colorize_flow, colorize_normal, flow_wheel
    from synthgen.tools.exports.density import adaptive_sigmas, density_map, head_points

    f = synthgen.open_dataset(root).frames(0)[frame]
    h, w = f.depth.shape
    flow = colorize_flow(f.flow_fw, f.flow_fw_valid)
    wheel = flow_wheel(max(32, h // 4))
    flow[:wheel.shape[0], :wheel.shape[1]] = np.where(wheel.any(-1, keepdims=True), wheel, flow[:wheel.shape[0], :wheel.shape[1]])
    points = head_points(f.meta)
    density = density_map(points, adaptive_sigmas(points), (h, w))
    heat = cv2.applyColorMap(np.clip(255 * np.sqrt(density / max(density.max(), 1e-9)), 0, 255).astype(np.uint8),
                             cv2.COLORMAP_INFERNO)[..., ::-1]
    dens = (0.3 * f.rgb + 0.7 * heat).astype(np.uint8)
    tiles = [(f.rgb, "RGB"), (flow, "flow_fw (valid only)"), (colorize_normal(f.normal), "normal"),
             (dens, f"density: {len(points)} heads, sum {density.sum():.2f}")]
    out_tiles = []
    for image, label in tiles:
        tile = np.ascontiguousarray(image.copy())
        cv2.putText(tile, label, (4, h - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(tile, label, (4, h - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 255, 255), 1, cv2.LINE_AA)
        out_tiles.append(tile)
    sheet = np.vstack([np.hstack(out_tiles[:2]), np.hstack(out_tiles[2:])])
    cv2.imwrite(out, sheet[..., ::-1])
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], *(int(a) for a in sys.argv[3:]))
