"""The renderer-independent scene model: presets, sampling, crowd placement and motion."""
