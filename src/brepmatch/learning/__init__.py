"""Learning: the SB-GCN encoder, match-conditioned GAT, pair scoring, training and inference.

Importing it sets PyTorch's thread count first (:mod:`brepmatch.threads`)."""

from brepmatch.threads import configure as _configure_threads

_configure_threads()
