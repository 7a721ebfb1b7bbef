"""hidex-bench: reproduce the paper's experiments and measure the mechanics hot paths."""
