"""``python -m designer``: the ``gabor-designer`` command line (see :mod:`designer.cli`)."""

from .cli import main

if __name__ == "__main__":
    main()
