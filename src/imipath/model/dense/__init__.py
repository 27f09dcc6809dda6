"""The dense seen-map networks: ``(B, 5, H, W)`` features to ``(B, outputs, H, W)`` logits at every
cell. One body and file format (``network``, ``onnx``), two networks: FieldNet, the move field of
ImiPath+ (``fieldnet``, ``fieldnet_onnx``; network kind ``"fieldnet"``), and OccNet, the occupancy
prior (``occnet``, ``occnet_onnx``; network kind ``"occnet"``).
"""
