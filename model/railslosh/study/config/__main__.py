"""``python -m railslosh.study.config my.yaml``: check a study file, run nothing."""

from railslosh.study.config.checks import main

raise SystemExit(main())
