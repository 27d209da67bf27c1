"""``python -m pyanalysis``: see :mod:`pyanalysis.cli`."""

from pyanalysis.cli import main

raise SystemExit(main())
