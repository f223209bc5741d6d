"""Analysis: model checks, metrics and figures."""
