"""`python -m loadmaster` is the `loadmaster` command."""

from loadmaster.cli import main

raise SystemExit(main())
