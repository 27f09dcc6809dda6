"""Demonstration datasets: experts, (observation, target) samples, D4 augmentation, storage.

- :mod:`imipath.data.experts`: the expert planners on the full map (A*_Global, PFACO).
- :mod:`imipath.data.sources`: crops of the public datasets' train, val and test splits.
- :mod:`imipath.data.demonstrations`: one expert trajectory -> its samples.
- :mod:`imipath.data.augment`: the 8 rotations/reflections of observations and move labels.
- :mod:`imipath.data.shards`: memory-mappable shards and the manifest (the format);
- :mod:`imipath.data.dataset`: :func:`open_dataset`, the reader.
- :mod:`imipath.data.generate`: the seed rule, the config and the (parallel, resumable) generator.

No torch here: datasets are numpy arrays; a torch ``Dataset`` wraps :class:`Dataset` elsewhere.
"""

from imipath.data.dataset import Batch, Dataset, open_dataset

__all__ = ["Batch", "Dataset", "open_dataset"]
