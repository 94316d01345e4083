"""``python -m mtshapelets``: the command line."""

from mtshapelets.cli import main

raise SystemExit(main())
