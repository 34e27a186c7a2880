"""Deprecated alias of :mod:`homog.validate` (the checks became public in issue 24).

Kept for one release so that code written against the old private name -- branches in flight when the module was
renamed -- still imports; new code imports ``homog.validate``.  Nothing in this repository imports this alias
(tests/test_validate.py checks that).
"""
from .validate import *  # noqa: F401,F403
from .validate import __all__  # noqa: F401
