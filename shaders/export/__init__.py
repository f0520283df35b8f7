"""Templates of exported shaders (package data; see ``designer.export``)."""
