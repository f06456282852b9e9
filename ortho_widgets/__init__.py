"""Turn a front and a side drawing of a character into a 3D model."""
