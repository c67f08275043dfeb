"""Shared geometry behind the :class:`~hpn.fluents.placement.Space` interface: a line and a plane."""
