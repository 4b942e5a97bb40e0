"""Runs one test module with unittest; exit 77 (meson: skipped) without numpy."""
import importlib
import os
import sys
import unittest

try:
    import numpy  # noqa: F401
except ImportError:
    print('SKIP: numpy is not installed for %s (Debian: apt-get install python3-numpy)'
          % sys.executable)
    sys.exit(77)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
module = importlib.import_module(sys.argv[1])
result = unittest.TextTestRunner(verbosity=2).run(
    unittest.defaultTestLoader.loadTestsFromModule(module))
sys.exit(0 if result.wasSuccessful() else 1)
