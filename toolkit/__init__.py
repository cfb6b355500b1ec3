"""cortical: self-organized forward models (cortical maps) of URDF manipulators, and planning
by gradient descent in additive potential fields sampled on them."""

__version__ = "0.1.0"
