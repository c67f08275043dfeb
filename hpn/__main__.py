"""``python -m hpn``: the ``hpn`` command (see :mod:`hpn.cli`)."""

from hpn.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
