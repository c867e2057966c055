from synchrofem.cli import main

raise SystemExit(main())
