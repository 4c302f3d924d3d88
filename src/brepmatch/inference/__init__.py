"""Inference with a trained model in NumPy alone: the network's forward pass and the iterative
search of :func:`~brepmatch.inference.search.model_match`.

PyTorch is for training (:mod:`brepmatch.learning`); matching reads the same safetensors
weights into NumPy arrays and computes the same functions (``tests/inference/test_network.py``
checks every stage against the PyTorch modules), so a ``match`` process never imports PyTorch,
whose import alone is more than a second of every small job (``benchmarks/speed.py``).
"""
