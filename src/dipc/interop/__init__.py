"""Bridges from dipc's models to other tools: :mod:`dipc.interop.control` (python-control, the
optional extra ``control``)."""
