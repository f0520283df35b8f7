"""Root of the test suite: ``tests/`` importable from every test.

Being here, in ``tests/`` (no ``__init__.py``), puts ``tests/`` on ``sys.path`` for every test
module, also ``tests/gpu/...`` run alone, so the helper modules beside it (``goldens``,
``spec_helpers``) import everywhere.
"""
