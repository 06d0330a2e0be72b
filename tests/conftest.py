"""Shared test set-up: test helper modules in this folder are importable (``from geometries import ...``)."""
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
