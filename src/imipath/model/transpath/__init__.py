"""TransPath's CF and PPM networks (Kirilenko et al., AAAI 2023): the network, its checkpoints and
export in torch (``network``), the input encoding and ONNX Runtime inference (``onnx``). Network
kind ``"transpath"``.
"""
