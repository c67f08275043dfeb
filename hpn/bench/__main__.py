"""``python -m hpn.bench``: the benchmark (see :mod:`hpn.bench`)."""

import sys

from hpn.bench import main

if __name__ == "__main__":
    sys.exit(main())
