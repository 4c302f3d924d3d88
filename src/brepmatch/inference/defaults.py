"""The learned matcher's inference defaults, importable without PyTorch."""

#: the score a model match needs (the README's figures use it)
DEFAULT_THRESHOLD = 0.7
#: a pair is accepted only if it beats every rival candidate of either entity by this much
#: (chosen on the val split: fewer wrong *and* more correct labels than no margin)
DEFAULT_MARGIN = 0.2
#: the score a match of the contrastive baseline (``clr``) needs
DEFAULT_CLR_THRESHOLD = 0.9
