"""The dataset on disk: its format (shared by writer and reader), the reader and the verifier."""

from synthgen.dataset.reader import Dataset, Frame, open_dataset

__all__ = ["Dataset", "Frame", "open_dataset"]
