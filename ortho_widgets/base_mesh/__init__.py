"""The paper's global step: one generalized cylinder per part from its alignment strokes and the edges."""
