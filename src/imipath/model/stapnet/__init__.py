"""STAPNet, the move prior of the paper, and what reads and writes it: its config and the ablation
variants (``network``, ``config``, ``variants``), checkpoints and their metadata (``checkpoint``,
``meta``), inference in torch (``inference``, ``prior``) and through ONNX Runtime (``onnx``), the
export (``export``) and the 9-action prior of dynamic scenes (``action``). Network kind
``"stapnet"``.
"""
