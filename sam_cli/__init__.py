"""sam: experiment runner for the Scalar Arching Model of granular silos."""

__version__ = "0.1.0"
