"""``python -m peoplepose``."""

from peoplepose.cli import main

raise SystemExit(main())
