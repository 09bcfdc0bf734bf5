"""``python -m antires_sym``: the same as the ``antires`` console script."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
