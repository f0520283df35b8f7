"""``python -m designer.spec``: print or write the JSON Schema."""

from .schema import main

raise SystemExit(main())
