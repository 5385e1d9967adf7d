"""``python -m kirchtaylor``: the console script (Ctrl-C handled to the last instant)."""

from _kirchtaylor_launcher import main

raise SystemExit(main())
