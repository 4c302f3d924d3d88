"""Learning: the SB-GCN encoder, match-conditioned GAT, pair scoring, training and inference."""
